#pragma once
// The deposit kernel of the scatter onto a grid (grid_scatter.hpp): one particle image's
// terms a zeta(x_i - x) and b zeta(x_i - x) added to the nodes of its box, row by row along
// axis 0. Radial kernels compute a row in blocks of vector lanes (lanes.hpp), the last one
// partial, lane by lane the same operations as K::value, so the terms have K::value's bits.
// Not thread-safe for overlapping boxes: the colour sweeps keep threads apart.
#include <algorithm>
#include <array>
#include <cstddef>

#include "partrans/core/detail/lanes.hpp"
#include "partrans/core/vec.hpp"

namespace partrans::detail {

/// Where deposits go: the grid's node coordinates per axis, the strides of rows along axes 1
/// and 2, the sums (one value per node; `den` null without a denominator), the smoothing
/// length and the reach of the support (widened, see grid_scatter.hpp).
template <int D>
struct DepositTarget {
  std::array<const double*, D> node{};
  std::ptrdiff_t row_stride1 = 0, row_stride2 = 0;
  double* num = nullptr;
  double* den = nullptr;
  double eps = 0, reach = 0;
};

/// Adds the terms of the image at `x` with weights `ap` and `bp` to the nodes first..last
/// (inclusive, along each axis) of `target`; `bp` is not used without WithDen.
template <int D, class K, bool WithDen>
inline void deposit(const DepositTarget<D>& target, const Vec<D>& x, const std::array<std::ptrdiff_t, D>& first,
                    const std::array<std::ptrdiff_t, D>& last, double ap, double bp) {
  // One row along axis 0 at offsets d1, d2 along the other axes; the squared distance is
  // summed in the order of norm(), ((dx0^2 + dx1^2) + dx2^2), for the bits of value().
  // A term whose kernel value is zero is skipped, as in the gather (a weight that is not
  // finite must not reach nodes outside its support).
  auto row = [&](std::ptrdiff_t offset, double d1, double d2) {
    // Everything the loop reads is a local copy, so that the compiler sees no aliasing.
    double* __restrict nrow = target.num + offset;
    double* __restrict drow = WithDen ? target.den + offset : nullptr;
    const double* __restrict x0 = target.node[0];
    const std::ptrdiff_t i0 = first[0], i1 = last[0];
    const double xp = x[0], e = target.eps, an = ap, bd = bp;
    if constexpr (K::radial && D > 1) {
      // Rows that miss the (widened) support sphere are skipped; inside, the whole row of
      // the box is computed, which keeps rows full-width for the vector units.
      if (d1 * d1 + d2 * d2 > target.reach * target.reach) return;
    }
    if constexpr (K::radial) {
      // The row in blocks of vector lanes, the last one partial: a box row is often
      // shorter than the vector width (7 nodes at eps = 1.5 h), which a compiler's
      // vectorised loop would leave to its scalar remainder. Lane by lane the same
      // operations as K::value.
      using lanes::Real;
      const double scale = K::template scale<D>(e), d1sq = d1 * d1, d2sq = d2 * d2;
      for (std::ptrdiff_t i = i0; i <= i1; i += lanes::width) {
        const std::ptrdiff_t m = std::min<std::ptrdiff_t>(lanes::width, i1 + 1 - i);
        const Real d0 = lanes::load_or_zero(x0 + i, m) - xp;
        Real r2 = d0 * d0;
        if constexpr (D > 1) r2 += d1sq;
        if constexpr (D > 2) r2 += d2sq;
        const Real q = lanes::sqrt(r2) / e;
        Real profile;
        if constexpr (requires { K::profile(q); }) {
          profile = K::profile(q);
        } else {  // a profile of one value only (std::exp): lane by lane
          profile = lanes::from_lanes<Real>([&](int l) { return K::profile(q[l]); });
        }
        const Real w = scale * profile;
        const Real wn = an * w, wd = bd * w;
        const auto none = w == 0;
        lanes::store(nrow + i, lanes::load_or_zero(nrow + i, m) + (none ? Real{} : wn), m);
        if constexpr (WithDen) lanes::store(drow + i, lanes::load_or_zero(drow + i, m) + (none ? Real{} : wd), m);
      }
    } else {
      for (std::ptrdiff_t i = i0; i <= i1; ++i) {
        Vec<D> dx;
        dx[0] = x0[i] - xp;
        if constexpr (D > 1) dx[1] = d1;
        if constexpr (D > 2) dx[2] = d2;
        const double w = K::template value<D>(dx, e);
        const double wn = an * w, wd = bd * w;
        nrow[i] += w == 0 ? 0.0 : wn;
        if constexpr (WithDen) drow[i] += w == 0 ? 0.0 : wd;
      }
    }
  };
  if constexpr (D == 1) {
    row(0, 0, 0);
  } else if constexpr (D == 2) {
    for (std::ptrdiff_t j = first[1]; j <= last[1]; ++j) {
      row(j * target.row_stride1, target.node[1][j] - x[1], 0);
    }
  } else {
    for (std::ptrdiff_t k = first[2]; k <= last[2]; ++k) {
      for (std::ptrdiff_t j = first[1]; j <= last[1]; ++j)
        row(j * target.row_stride1 + k * target.row_stride2, target.node[1][j] - x[1], target.node[2][k] - x[2]);
    }
  }
}

}  // namespace partrans::detail
