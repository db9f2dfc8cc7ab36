#pragma once
// The exact reference at any time, c(x, t) = c0(X(0; x, t)): each target point is traced
// back to the start time in the exact (divergence-free) field with RK4, and the initial
// concentration is read there. Exact for a passive tracer in a divergence-free field, at
// any time, not only at the return time of a reversing flow.
#include <cmath>
#include <vector>

#include "partrans/core/integrate/integrator.hpp"
#include "partrans/core/sources/seeding.hpp"

namespace partrans {

/// Concentration at `targets.point(i)` at time `t`, for the field `exact` started at `t0`
/// with concentration `c0`. RK4 steps of at most `max_dt` (the reference error scales as
/// max_dt^4; the tests show max_dt = T/2000 is below 1e-10 on the verification flows).
/// Points whose trace leaves the domain take c0 at their last position inside it.
template <int D, class Targets>
std::vector<double> trace_back_reference(const VelocityField<D>& exact, const ScalarFunction<D>& c0,
                                         const Targets& targets, double t0, double t, double max_dt) {
  ParticleStore<D> points;
  points.reserve(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) points.add(targets.point(i), 1.0, 0.0);
  if (t > t0) {
    const auto steps = static_cast<std::size_t>(std::ceil((t - t0) / max_dt - 1e-9));
    const double dt = (t - t0) / double(steps);
    Integrator<D> rk4(TimeScheme::rk4);
    const Box<D> box = exact.domain();
    for (std::size_t s = 0; s < steps; ++s) {
      rk4.step(exact, points, t - double(s) * dt, -dt);
      for (int a = 0; a < D; ++a)
        for (double& x : points.position[a]) x = std::clamp(x, box.lower[a], box.upper[a]);
    }
  }
  std::vector<double> c(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) c[i] = c0(points.point(i));
  return c;
}

}  // namespace partrans
