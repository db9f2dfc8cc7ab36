#pragma once
// Explicit Runge-Kutta stepping of particle positions and of ln V (docs/method.md §2):
//   dx/dt = u(x, t),   d(ln V)/dt = div u(x, t),
// integrated with the same stages, so volumes are as accurate as trajectories. The schemes
// offered (Euler, midpoint RK2, classical RK4) have only a sub-diagonal Butcher matrix, so a
// stage needs only the previous stage's slope: a particle's stages fit in registers, and the
// batched form needs three scratch arrays per coordinate whatever the order.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "partrans/core/choice.hpp"
#include "partrans/core/particles/particles.hpp"
#include "partrans/core/field/velocity_field.hpp"

namespace partrans {

enum class TimeScheme { euler, rk2, rk4 };

inline constexpr std::array<Choice<TimeScheme>, 3> time_scheme_choices = {{
    {"euler", TimeScheme::euler, "forward Euler, first order (for convergence studies)"},
    {"rk2", TimeScheme::rk2, "Heun's second-order Runge-Kutta"},
    {"rk4", TimeScheme::rk4, "classical fourth-order Runge-Kutta"},
}};

/// Formal order of a scheme.
constexpr int order_of(TimeScheme s) { return s == TimeScheme::euler ? 1 : s == TimeScheme::rk2 ? 2 : 4; }

/// The Butcher tableau of a scheme (sub-diagonal a_i: stage i at x + dt a_i k_{i-1}, nodes
/// c_i, weights b_i).
inline const RkTableau& tableau(TimeScheme s) {
  static constexpr RkTableau euler{1, {0}, {0}, {1}};
  static constexpr RkTableau rk2{2, {0, 0.5}, {0, 0.5}, {0, 1}};
  static constexpr RkTableau rk4{4, {0, 0.5, 0.5, 1}, {0, 0.5, 0.5, 1}, {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6}};
  return s == TimeScheme::euler ? euler : s == TimeScheme::rk2 ? rk2 : rk4;
}

/// Advances positions and log-volumes. A field that offers `advance` (every PointwiseField:
/// analytic flows, gridded fields) runs all stages of a particle at once, with no scratch
/// arrays and one pass over the particles; for the others (a field that wraps another, as
/// GradientPerturbation does) the stages are batched `evaluate` calls through scratch space
/// sized to the largest particle count seen, so steps do not allocate. Both give the same
/// bits. Not thread-safe (one per simulation); the field runs the parallel loops, each
/// particle's update is independent.
template <int D>
class Integrator {
public:
  explicit Integrator(TimeScheme scheme) : scheme_(scheme) {}
  TimeScheme scheme() const { return scheme_; }

  /// One step from t to t + dt for every particle in `particles`.
  void step(const VelocityField<D>& field, ParticleStore<D>& particles, double t, double dt) {
    const std::size_t n = particles.size();
    if (n == 0) return;
    const RkTableau& tab = tableau(scheme_);
    MutablePoints<D> x;
    for (int a = 0; a < D; ++a) x.axis[a] = particles.position[a].data();
    x.size = n;
    if (field.advance(tab, t, dt, x, particles.log_volume.data())) return;
    step_staged(field, particles, t, dt);
  }

  /// The same step as batched evaluations of each stage, whatever the field offers (`step`
  /// uses it for fields without `advance`; public so that both can be compared).
  void step_staged(const VelocityField<D>& field, ParticleStore<D>& particles, double t, double dt) {
    const std::size_t n = particles.size();
    if (n == 0) return;
    resize(n);
    const RkTableau& tab = tableau(scheme_);
    const double *sa = tab.a.data(), *sc = tab.c.data(), *sb = tab.b.data();
    const int stages = tab.stages;

    const auto np = static_cast<std::ptrdiff_t>(n);
    for (int s = 0; s < stages; ++s) {
      ConstPoints<D> at;
      at.size = n;
      if (s == 0) {
        at = particles.positions();
      } else {
        const double h = dt * sa[s];
        for (int a = 0; a < D; ++a) {
          const double* x = particles.position[a].data();
          const double* k = k_[a].data();
          double* xs = stage_[a].data();
#pragma omp parallel for schedule(static)
          for (std::ptrdiff_t p = 0; p < np; ++p) xs[p] = std::fma(h, k[p], x[p]);
          at.axis[a] = xs;
        }
      }
      MutablePoints<D> k;
      for (int a = 0; a < D; ++a) k.axis[a] = k_[a].data();
      k.size = n;
      field.evaluate(t + sc[s] * dt, at, k, kdiv_.data());
      const double b = sb[s];
      const bool first = (s == 0);
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t p = 0; p < np; ++p) {
        for (int a = 0; a < D; ++a) acc_[a][p] = std::fma(b, k_[a][p], first ? 0.0 : acc_[a][p]);
        accdiv_[p] = std::fma(b, kdiv_[p], first ? 0.0 : accdiv_[p]);
      }
    }
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t p = 0; p < np; ++p) {
      for (int a = 0; a < D; ++a) particles.position[a][p] = std::fma(dt, acc_[a][p], particles.position[a][p]);
      particles.log_volume[p] = std::fma(dt, accdiv_[p], particles.log_volume[p]);
    }
  }

private:
  void resize(std::size_t n) {
    if (kdiv_.size() >= n) return;
    for (int a = 0; a < D; ++a) {
      stage_[a].resize(n);
      k_[a].resize(n);
      acc_[a].resize(n);
    }
    kdiv_.resize(n);
    accdiv_.resize(n);
  }

  TimeScheme scheme_;
  std::array<std::vector<double>, D> stage_, k_, acc_;
  std::vector<double> kdiv_, accdiv_;
};

}  // namespace partrans
