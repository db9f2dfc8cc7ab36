#pragma once
// How divergent a field is, as partrans reports it: the relative divergence
//   div_rel_rms = h rms(div u) / rms(|u|)
// over a set of points, h a length scale (the grid or particle spacing): the relative change
// of a particle's volume while it crosses one spacing.
#include <cmath>
#include <vector>

#include "partrans/core/velocity_field.hpp"

namespace partrans {

/// Targets: the first `count` points of the Halton sequence (bases 2, 3, 5) in a box. Spread
/// evenly without lying on any grid, so statistics of an interpolant are not biased by
/// where its derivatives jump (the nodes) or vanish by construction (cell centres).
template <int D>
struct HaltonTargets {
  Box<D> box;
  std::size_t count = 4096;
  std::size_t size() const { return count; }
  Vec<D> point(std::size_t i) const {
    constexpr unsigned bases[3] = {2, 3, 5};
    Vec<D> x;
    for (int a = 0; a < D; ++a) {
      double f = 1, r = 0;
      for (std::size_t k = i + 1; k > 0; k /= bases[a]) {
        f /= bases[a];
        r += f * double(k % bases[a]);
      }
      x[a] = box.lower[a] + r * box.extent(a);
    }
    return x;
  }
};

struct DivergenceStats {
  double rms_divergence = 0;
  double max_divergence = 0;  ///< max |div u|
  double rms_speed = 0;
  double relative_rms = 0;    ///< h rms(div u) / rms(|u|)
};

template <int D, class Targets>
DivergenceStats divergence_stats(const VelocityField<D>& field, const Targets& targets, double t, double h) {
  const std::size_t n = targets.size();
  std::array<std::vector<double>, D> x, u;
  for (int a = 0; a < D; ++a) x[a].resize(n), u[a].resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto p = targets.point(i);
    for (int a = 0; a < D; ++a) x[a][i] = p[a];
  }
  std::vector<double> div(n);
  ConstPoints<D> in;
  MutablePoints<D> out;
  for (int a = 0; a < D; ++a) in.axis[a] = x[a].data(), out.axis[a] = u[a].data();
  in.size = out.size = n;
  field.evaluate(t, in, out, div.data());
  DivergenceStats s;
  double d2 = 0, u2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    d2 += div[i] * div[i];
    s.max_divergence = std::max(s.max_divergence, std::abs(div[i]));
    for (int a = 0; a < D; ++a) u2 += u[a][i] * u[a][i];
  }
  s.rms_divergence = std::sqrt(d2 / double(n));
  s.rms_speed = std::sqrt(u2 / double(n));
  s.relative_rms = s.rms_speed > 0 ? h * s.rms_divergence / s.rms_speed : 0.0;
  return s;
}

}  // namespace partrans
