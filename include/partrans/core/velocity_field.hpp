#pragma once
// The velocity-field interface every source of velocity implements: analytic flows, gridded
// snapshots, and later readers' fields. Evaluation is batched (one virtual call per stage for
// all particles) so the per-particle work is inlined and the interface fits a GPU later.
#include <array>
#include <cstddef>
#include <string>

#include "partrans/core/vec.hpp"

namespace partrans {

/// Particle coordinates or velocities as structure-of-arrays: component a of point p is
/// `axis[a][p]`.
template <int D>
struct ConstPoints {
  std::array<const double*, D> axis{};
  std::size_t size = 0;
};
template <int D>
struct MutablePoints {
  std::array<double*, D> axis{};
  std::size_t size = 0;
};

/// A velocity field u(x, t) in D dimensions, with the divergence of exactly the function
/// that is evaluated. Implementations are immutable once built: every method is const and
/// safe to call from several threads.
template <int D>
class VelocityField {
public:
  virtual ~VelocityField() = default;

  /// Region where the field is defined. Particles that leave it through a non-periodic
  /// face are removed as outflow.
  virtual Box<D> domain() const = 0;

  /// Axes along which the field is periodic with the period of `domain()`.
  virtual std::array<bool, D> periodic() const { return {}; }

  /// u and div u at `x.size` points at time t into `u` (same layout) and `div[p]`.
  /// Runs its own parallel loop over the points.
  virtual void evaluate(double t, ConstPoints<D> x, MutablePoints<D> u, double* div) const = 0;

  /// Velocity and its Jacobian `grad[c * D + a] = d u_c / d x_a` at one point.
  virtual void sample(double t, const Vec<D>& x, Vec<D>& u, std::array<double, D * D>& grad) const = 0;

  /// One line for logs: the kind of field and its parameters.
  virtual std::string describe() const = 0;
};

/// Implements the batched `evaluate` from an inlined pointwise `Derived::at(t, x, u, grad)`
/// (`grad` may be null), so no virtual call is made per point.
template <int D, class Derived>
class PointwiseField : public VelocityField<D> {
public:
  void evaluate(double t, ConstPoints<D> x, MutablePoints<D> u, double* div) const override {
    const auto& self = static_cast<const Derived&>(*this);
    const auto n = static_cast<std::ptrdiff_t>(x.size);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t p = 0; p < n; ++p) {
      Vec<D> xp, up;
      std::array<double, D * D> g;
      for (int a = 0; a < D; ++a) xp[a] = x.axis[a][p];
      self.at(t, xp, up, g.data());
      double d = 0;
      for (int a = 0; a < D; ++a) {
        u.axis[a][p] = up[a];
        d += g[a * D + a];
      }
      div[p] = d;
    }
  }

  void sample(double t, const Vec<D>& x, Vec<D>& u, std::array<double, D * D>& grad) const override {
    static_cast<const Derived&>(*this).at(t, x, u, grad.data());
  }
};

}  // namespace partrans
