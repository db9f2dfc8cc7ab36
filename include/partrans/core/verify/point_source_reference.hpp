#pragma once
// The exact steady concentration of a continuous point source in a uniform flow, in free
// space: the Green's function of U dc/dx_0 = D lap c + Q delta(x - x_s), with U > 0 along
// axis 0, diffusivity D > 0 and source strength Q (tracer per unit time). With
// r = |x - x_s|, X = x_0 - x_s0 and k = U / (2 D):
//   3D: c(x) = Q / (4 pi D r) exp(-k (r - X))
//   2D: c(x) = Q / (2 pi D) exp(k X) K0(k r), a line source along the missing axis, Q per
//       unit time and unit length; K0 is the modified Bessel function of the second kind.
// It is the answer a particle run with a constant source converges to once steady, where the
// domain is large enough to be free space (boundaries several D / U upstream and several
// plume widths sqrt(2 D X / U) across) and away from the source by more than the source's
// own spread (its kernel width or release patch): the reference is singular at r = 0
// (+infinity there). Integrated over any plane x_0 = const downstream, the advective-
// diffusive flux U c - D dc/dx_0 is Q; upstream it is zero.
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "partrans/core/error.hpp"
#include "partrans/core/vec.hpp"

namespace partrans {

namespace detail {

/// exp(z) K0(z) for z > 0, finite for any z: the Bessel function of <cmath> below z = 50,
/// the large-z asymptotic series (8 terms, relative error below 2e-13 from z = 50 on) above,
/// where K0 alone underflows (z > ~700) and exp(z) overflows.
inline double scaled_bessel_k0(double z) {
  constexpr double switch_z = 50;
  if (z < switch_z) return std::exp(z) * std::cyl_bessel_k(0.0, z);
  // sqrt(pi / (2z)) sum_k a_k / z^k, a_0 = 1, a_k = -a_{k-1} (2k - 1)^2 / (8k).
  double sum = 0, term = 1;
  for (int k = 1; k <= 8; ++k) {
    sum += term;
    term *= -double((2 * k - 1) * (2 * k - 1)) / (8.0 * k * z);
  }
  return std::sqrt(std::numbers::pi / (2 * z)) * sum;
}

inline void check_point_source(double rate, double speed, double diffusivity) {
  PARTRANS_REQUIRE(std::isfinite(rate), ConfigError, "point_source_concentration: the rate must be finite");
  PARTRANS_REQUIRE(std::isfinite(speed) && speed > 0, ConfigError,
                   "point_source_concentration: the speed must be positive and finite");
  PARTRANS_REQUIRE(std::isfinite(diffusivity) && diffusivity > 0, ConfigError,
                   "point_source_concentration: the diffusivity must be positive and finite");
}

}  // namespace detail

/// Steady concentration at `x` of a source of strength `rate` at `source` in the flow
/// `speed` e_0 with `diffusivity` (2D: a line source, `rate` per unit length). +infinity at
/// the source itself; finite (possibly 0 by underflow far upstream) everywhere else. Throws
/// ConfigError unless `rate` is finite and `speed`, `diffusivity` are positive and finite.
template <int D>
double point_source_concentration(const Vec<D>& x, const Vec<D>& source, double rate, double speed,
                                  double diffusivity) {
  static_assert(D == 2 || D == 3, "the point source reference needs 2 or 3 dimensions");
  detail::check_point_source(rate, speed, diffusivity);
  const Vec<D> d = x - source;
  double cross2 = 0;  // squared distance from the axis through the source
  for (int a = 1; a < D; ++a) cross2 += d[a] * d[a];
  const double along = d[0];
  const double r = std::sqrt(along * along + cross2);
  if (r == 0) return std::numeric_limits<double>::infinity();
  // r - X without the cancellation downstream near the axis, where r and X agree.
  const double behind = along > 0 ? cross2 / (r + along) : r - along;
  const double k = speed / (2 * diffusivity);
  const double decay = std::exp(-k * behind);
  if constexpr (D == 3)
    return rate / (4 * std::numbers::pi * diffusivity * r) * decay;
  else
    return rate / (2 * std::numbers::pi * diffusivity) * decay * detail::scaled_bessel_k0(k * r);
}

/// point_source_concentration at `targets.point(i)` for i < `targets.size()`.
template <int D, class Targets>
std::vector<double> point_source_reference(const Targets& targets, const Vec<D>& source, double rate, double speed,
                                           double diffusivity) {
  detail::check_point_source(rate, speed, diffusivity);
  std::vector<double> c(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i)
    c[i] = point_source_concentration<D>(targets.point(i), source, rate, speed, diffusivity);
  return c;
}

}  // namespace partrans
