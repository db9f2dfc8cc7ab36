#pragma once
// Explicit Runge-Kutta stepping of particle positions and of ln V (docs/method.md §2):
//   dx/dt = u(x, t),   d(ln V)/dt = div u(x, t),
// integrated with the same stages, so volumes are as accurate as trajectories. The schemes
// offered (Euler, midpoint RK2, classical RK4) have only a sub-diagonal Butcher matrix, so a
// step needs three scratch arrays per coordinate whatever the order.
#include <array>
#include <string>
#include <vector>

#include "partrans/core/particles.hpp"
#include "partrans/core/velocity_field.hpp"

namespace partrans {

enum class TimeScheme { euler, rk2, rk4 };

/// Formal order of a scheme.
constexpr int order_of(TimeScheme s) { return s == TimeScheme::euler ? 1 : s == TimeScheme::rk2 ? 2 : 4; }

/// Advances positions and log-volumes. Holds scratch space sized to the largest particle
/// count seen, so steps do not allocate. Not thread-safe (one per simulation); the field's
/// evaluation runs the parallel loops, each particle's update is independent.
template <int D>
class Integrator {
public:
  explicit Integrator(TimeScheme scheme) : scheme_(scheme) {}
  TimeScheme scheme() const { return scheme_; }

  /// One step from t to t + dt for every particle in `particles`.
  void step(const VelocityField<D>& field, ParticleStore<D>& particles, double t, double dt) {
    const std::size_t n = particles.size();
    if (n == 0) return;
    resize(n);
    // Sub-diagonal coefficients a_i (stage i evaluated at x + dt a_i k_{i-1}), nodes c_i, weights b_i.
    static constexpr double euler_a[] = {0}, euler_c[] = {0}, euler_b[] = {1};
    static constexpr double rk2_a[] = {0, 0.5}, rk2_c[] = {0, 0.5}, rk2_b[] = {0, 1};
    static constexpr double rk4_a[] = {0, 0.5, 0.5, 1}, rk4_c[] = {0, 0.5, 0.5, 1},
                            rk4_b[] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
    const double *sa, *sc, *sb;
    int stages;
    switch (scheme_) {
      case TimeScheme::euler: sa = euler_a, sc = euler_c, sb = euler_b, stages = 1; break;
      case TimeScheme::rk2: sa = rk2_a, sc = rk2_c, sb = rk2_b, stages = 2; break;
      default: sa = rk4_a, sc = rk4_c, sb = rk4_b, stages = 4; break;
    }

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
          for (std::ptrdiff_t p = 0; p < np; ++p) xs[p] = x[p] + h * k[p];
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
        for (int a = 0; a < D; ++a) acc_[a][p] = (first ? 0.0 : acc_[a][p]) + b * k_[a][p];
        accdiv_[p] = (first ? 0.0 : accdiv_[p]) + b * kdiv_[p];
      }
    }
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t p = 0; p < np; ++p) {
      for (int a = 0; a < D; ++a) particles.position[a][p] += dt * acc_[a][p];
      particles.log_volume[p] += dt * accdiv_[p];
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
