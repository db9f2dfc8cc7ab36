#pragma once
// The steady answer of pure advection from inflow patches, by backward characteristics:
// c(x) = c_in(X_back(x)), each target point traced back in a steady field until it leaves the
// domain; the concentration is that of the inflow patch whose face point it crossed (the
// first patch that covers it, as Inflow<D> assigns points), or `outside` if none does (an
// outflow face, or a point that never leaves within `max_time`). This is the
// incompressible-consistent steady solution the particle methods are compared with.
#include <cmath>
#include <limits>
#include <vector>

#include "partrans/core/sources/inflow.hpp"
#include "partrans/core/integrate/integrator.hpp"

namespace partrans {

template <int D, class Targets>
std::vector<double> backward_characteristics(const VelocityField<D>& field, const std::vector<InflowPatch<D>>& patches,
                                             const Targets& targets, double dt, double max_time,
                                             double outside = 0.0) {
  const Box<D> box = field.domain();
  // Only the points still inside are traced: each step costs what is left, so a few points
  // in a stagnant corner do not make the whole set run to max_time.
  ParticleStore<D> active;
  active.reserve(targets.size());
  std::vector<std::size_t> target_of;  // active particle -> target index
  target_of.reserve(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    active.add(targets.point(i), 1.0, 0.0);
    target_of.push_back(i);
  }
  std::vector<double> c(targets.size(), outside);
  Integrator<D> rk4(TimeScheme::rk4);
  std::vector<Vec<D>> before;
  std::vector<char> keep;
  const auto steps = static_cast<std::size_t>(std::ceil(max_time / dt));
  for (std::size_t s = 0; s < steps && active.size() > 0; ++s) {
    before.resize(active.size());
    for (std::size_t i = 0; i < active.size(); ++i) before[i] = active.point(i);
    rk4.step(field, active, 0.0, -dt);
    keep.assign(active.size(), 1);
    for (std::size_t i = 0; i < active.size(); ++i) {
      const Vec<D> x = active.point(i);
      if (box.contains(x)) continue;
      keep[i] = 0;
      // Where the segment before -> x first crosses a face (linear between the steps).
      double frac = 1;
      int axis = -1;
      bool upper = false;
      for (int a = 0; a < D; ++a) {
        const double d = x[a] - before[i][a];
        if (x[a] < box.lower[a] && d != 0) {
          const double f = (box.lower[a] - before[i][a]) / d;
          if (f < frac) frac = f, axis = a, upper = false;
        } else if (x[a] > box.upper[a] && d != 0) {
          const double f = (box.upper[a] - before[i][a]) / d;
          if (f < frac) frac = f, axis = a, upper = true;
        }
      }
      if (axis < 0) continue;
      const Vec<D> hit = before[i] + frac * (x - before[i]);
      for (const auto& p : patches)
        if (p.axis == axis && p.upper_side == upper && p.covers(hit)) {
          c[target_of[i]] = p.concentration;
          break;
        }
    }
    std::size_t kept = 0;
    for (std::size_t i = 0; i < target_of.size(); ++i)
      if (keep[i]) target_of[kept++] = target_of[i];
    target_of.resize(kept);
    active.compact(keep);
  }
  return c;
}

}  // namespace partrans
