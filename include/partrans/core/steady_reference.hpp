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

#include "partrans/core/inflow.hpp"
#include "partrans/core/integrator.hpp"

namespace partrans {

template <int D, class Targets>
std::vector<double> backward_characteristics(const VelocityField<D>& field, const std::vector<InflowPatch<D>>& patches,
                                             const Targets& targets, double dt, double max_time,
                                             double outside = 0.0) {
  const Box<D> box = field.domain();
  ParticleStore<D> pts;
  pts.reserve(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) pts.add(targets.point(i), 1.0, 0.0);
  std::vector<double> c(targets.size(), outside);
  std::vector<char> done(targets.size(), 0);
  // Positions of the points still inside, traced in steps of dt; a point that leaves gets the
  // concentration at the face point where its last step crossed (linear between the steps).
  Integrator<D> rk4(TimeScheme::rk4);
  std::vector<Vec<D>> before(targets.size());
  const auto steps = static_cast<std::size_t>(std::ceil(max_time / dt));
  for (std::size_t s = 0; s < steps; ++s) {
    for (std::size_t i = 0; i < pts.size(); ++i) before[i] = pts.point(i);
    rk4.step(field, pts, 0.0, -dt);
    bool any_left = false;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (done[i]) continue;
      const Vec<D> x = pts.point(i);
      if (box.contains(x)) {
        any_left = true;
        continue;
      }
      // Where the segment before -> x first crosses a face.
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
      done[i] = 1;
      if (axis < 0) continue;
      const Vec<D> hit = before[i] + frac * (x - before[i]);
      for (const auto& p : patches)
        if (p.axis == axis && p.upper_side == upper && p.covers(hit)) {
          c[i] = p.concentration;
          break;
        }
      // Keep it still so it does not wander outside the field's definition.
      for (int a = 0; a < D; ++a) pts.position[a][i] = std::clamp(hit[a], box.lower[a], box.upper[a]);
    }
    // Points done are frozen at their face point; the velocity there does not matter.
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (done[i])
        for (int a = 0; a < D; ++a) pts.position[a][i] = std::clamp(pts.position[a][i], box.lower[a], box.upper[a]);
    if (!any_left) break;
  }
  return c;
}

}  // namespace partrans
