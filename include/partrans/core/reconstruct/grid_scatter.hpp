#pragma once
// Kernel sums onto the nodes of a tensor grid by scattering from the particles:
//   num[i] = sum_p a(p) zeta(x_i - x_p),   den[i] = sum_p b(p) zeta(x_i - x_p).
// Each particle visits only the box of nodes around it that its support can reach, with the
// kernel evaluated along contiguous rows of nodes (radial kernels in vector lanes, lanes.hpp),
// instead of every target searching the particles of its neighbouring cells.
//
// Threads never write the same node at the same time, and every node receives its terms in
// the same order whatever the thread count: the grid is cut into tiles at least as wide as a
// particle's box, each particle (or periodic image) is listed with the tile of its box's
// first node, and the tiles are processed in 2^D colour sweeps (tile index parities), so
// that two tiles of one colour are a whole tile apart and their boxes cannot overlap. Inside
// a tile, particles go in store order. The order of the terms is not that of the gather in
// reconstruction.hpp, so the sums agree with it to round-off, not bit for bit; each term,
// zeta(x_i - x_p) times a(p), has the same bits.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include <omp.h>

#include "partrans/core/detail/node_search.hpp"
#include "partrans/core/detail/periodic_images.hpp"
#include "partrans/core/grid/grid.hpp"
#include "partrans/core/particles/particles.hpp"
#include "partrans/core/detail/scatter_sweeps.hpp"
#include "partrans/core/detail/scatter_deposit.hpp"
#include "partrans/core/detail/scatter_binning.hpp"

namespace partrans {

namespace detail {

/// v holding n zeros: zeroed in place by the threads when it already has n values (no
/// allocation, no page faults), else allocated.
inline void zeroed(std::vector<double>& v, std::size_t n) {
  if (v.size() != n) {
    v.assign(n, 0.0);
    return;
  }
  double* p = v.data();
  const auto m = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < m; ++i) p[i] = 0.0;
}

/// scatter_to_grid, and scatter_numerator_to_grid without `den` (WithDen false): the binning
/// (detail/scatter_binning.hpp), then the deposits (detail/scatter_deposit.hpp) tile by tile in the colour sweeps
/// (detail/scatter_sweeps.hpp).
template <int D, class K, bool WithDen, class A, class B>
void scatter(const ParticleStore<D>& particles, const Grid<D>& grid, double eps, const std::array<bool, D>& periodic,
             const std::array<double, D>& period, A&& a, B&& b, std::vector<double>& num, std::vector<double>* den) {
  zeroed(num, grid.node_count());
  if constexpr (WithDen) zeroed(*den, grid.node_count());
  // Boxes are widened by a relative 1e-12 so that no node the kernel's own test would accept
  // is missed by rounding; nodes outside the support add an exact zero.
  const double reach = K::support * eps * (1 + 1e-12);
  const Tiling<D> tiling(grid, reach);
  std::array<const double*, D> node{};
  for (int d = 0; d < D; ++d) node[d] = grid.axis(d).nodes().data();

  // Periodic images (periodic_images.hpp): a particle's image is its position less the shift.
  const PeriodicImages<D> periodic_images(periodic);
  const int images = periodic_images.count();
  auto image_point = [&](std::size_t p, int image) {
    const std::array<int, D> s = periodic_images.shift(image);
    Vec<D> x;
    for (int d = 0; d < D; ++d) {
      x[d] = particles.position[d][p];
      if (periodic[d]) x[d] -= double(s[d]) * period[d];
    }
    return x;
  };
  // The node box of a point, [first, last] along each axis; the binning needs only the tile
  // of its first node, and whether any node is in reach (false: none).
  std::array<NodeSearch, D> search = [&]<std::size_t... Axes>(std::index_sequence<Axes...>) {
    return std::array<NodeSearch, D>{NodeSearch(grid.axis(Axes))...};
  }(std::make_index_sequence<D>{});
  auto tile_of = [&](const Vec<D>& x, std::size_t& tile_index) {
    tile_index = 0;
    for (int d = D - 1; d >= 0; --d) {
      const std::ptrdiff_t first = search[d].first_at_least(x[d] - reach);
      if (first == std::ptrdiff_t(tiling.shape[d]) || node[d][first] > x[d] + reach) return false;
      tile_index = tile_index * tiling.tiles[d] + tiling.tile_of_node[d][std::size_t(first)];
    }
    return true;
  };

  // Entries are particle * images + image.
  const TileBins bins = bin_by_tile(particles.size(), tiling.count, [&](std::size_t p, auto&& f) {
    if constexpr (!WithDen)
      if (a(p) == 0) return;  // adds only zeros to num (see scatter_numerator_to_grid)
    std::size_t t;
    for (int image = 0; image < images; ++image)
      if (tile_of(image_point(p, image), t)) f(p * std::size_t(images) + std::size_t(image), t);
  });

  DepositTarget<D> target;
  target.node = node;
  target.row_stride1 = D > 1 ? static_cast<std::ptrdiff_t>(tiling.shape[0]) : 0;
  target.row_stride2 = D > 2 ? static_cast<std::ptrdiff_t>(tiling.shape[0] * tiling.shape[1]) : 0;
  target.num = num.data();
  target.den = WithDen ? den->data() : nullptr;
  target.eps = eps;
  target.reach = reach;
  for_each_tile_in_colour_sweeps<D>(
      tiling.tiles, tiling.count, [&](std::size_t t) { return bins.entries_in(t); },
      [&](std::size_t t) {
        for (std::size_t k = bins.start[t]; k < bins.start[t + 1]; ++k) {
          const std::size_t entry = bins.entries[k];
          const std::size_t p = entry / std::size_t(images);
          const Vec<D> x = image_point(p, static_cast<int>(entry % std::size_t(images)));
          std::array<std::ptrdiff_t, D> first, last;
          for (int d = 0; d < D; ++d) {
            first[d] = search[d].first_at_least(x[d] - reach);
            last[d] = search[d].last_at_most(x[d] + reach);
          }
          deposit<D, K, WithDen>(target, x, first, last, a(p), WithDen ? b(p) : 0.0);
        }
      });
}

}  // namespace detail

/// Adds the kernel sums of `particles` (and of their periodic images, shifted by a period
/// along each axis with `periodic[a]`) onto `num` and `den`, which hold one value per node of
/// `grid` and are overwritten (in place when they have that size already). K is a kernel
/// type of kernels.hpp; A and B map a particle index to its numerator and denominator weights.
template <int D, class K, class A, class B>
void scatter_to_grid(const ParticleStore<D>& particles, const Grid<D>& grid, double eps,
                     const std::array<bool, D>& periodic, const std::array<double, D>& period, A&& a, B&& b,
                     std::vector<double>& num, std::vector<double>& den) {
  detail::scatter<D, K, true>(particles, grid, eps, periodic, period, a, b, num, &den);
}

/// `num` of scatter_to_grid alone, with the same bits: the particles whose weight a(p) is
/// zero are skipped, since their terms are zeros, which leave a sum that starts at +0 as it
/// is (a plume in clean fluid: most particles carry no tracer).
template <int D, class K, class A>
void scatter_numerator_to_grid(const ParticleStore<D>& particles, const Grid<D>& grid, double eps,
                               const std::array<bool, D>& periodic, const std::array<double, D>& period, A&& a,
                               std::vector<double>& num) {
  detail::scatter<D, K, false>(particles, grid, eps, periodic, period, a, [](std::size_t) { return 0.0; }, num,
                               nullptr);
}

}  // namespace partrans
