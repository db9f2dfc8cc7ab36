#pragma once
// The velocity-field interface every source of velocity implements: analytic flows, gridded
// snapshots, and later readers' fields. Evaluation is batched (one virtual call per stage, or
// per whole Runge-Kutta step, for all particles) so the per-particle work is inlined and the
// interface fits a GPU later.
#include <algorithm>
#include <array>
#include <cmath>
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

/// An explicit Runge-Kutta scheme whose Butcher matrix has only a sub-diagonal (Euler,
/// midpoint RK2, classical RK4): stage s is evaluated at time t + c[s] dt and at
/// x + dt a[s] k_{s-1} (stage 0 at x), and the step is x + dt sum_s b[s] k_s. Every
/// implementation forms these with fused multiply-adds in this order (x + h k, then the sum
/// b[0] k_0 + b[1] k_1 + ..., then x + dt sum), so all give the same bits.
struct RkTableau {
  int stages = 1;
  std::array<double, 4> a{}, c{}, b{};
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

  /// One step of `scheme` from t to t + dt of the points `x` and their `log_volume`
  /// (d ln V/dt = div u), running all stages of a point before the next point, so no stage
  /// values go through memory. Returns false when the field does not offer it: the caller
  /// then runs the stages as batched `evaluate` calls (integrator.hpp), with the same bits.
  virtual bool advance(const RkTableau& /*scheme*/, double /*t*/, double /*dt*/, MutablePoints<D> /*x*/,
                       double* /*log_volume*/) const {
    return false;
  }

  /// Velocity and its Jacobian `grad[c * D + a] = d u_c / d x_a` at one point.
  virtual void sample(double t, const Vec<D>& x, Vec<D>& u, std::array<double, D * D>& grad) const = 0;

  /// One line for logs: the kind of field and its parameters.
  virtual std::string describe() const = 0;
};

/// Implements the batched `evaluate` and `advance` from an inlined pointwise
/// `Derived::at(t, x, u, grad)` (`grad` may be null), so no virtual call is made per point.
/// A Derived may hide `point_evaluator` with a cheaper one that gives the same bits.
template <int D, class Derived>
class PointwiseField : public VelocityField<D> {
public:
  void evaluate(double t, ConstPoints<D> x, MutablePoints<D> u, double* div) const override {
    evaluate_with(derived().point_evaluator(t), x, u, div);
  }

  bool advance(const RkTableau& scheme, double t, double dt, MutablePoints<D> x, double* log_volume) const override {
    advance_with([this](double ts) { return derived().point_evaluator(ts); }, scheme, t, dt, x, log_volume);
    return true;
  }

  void sample(double t, const Vec<D>& x, Vec<D>& u, std::array<double, D * D>& grad) const override {
    derived().at(t, x, u, grad.data());
  }

  /// A callable `e(x, u)` for time t that writes u(x, t) and returns div u: here from `at`,
  /// as the trace of its Jacobian summed over the axes in order.
  auto point_evaluator(double t) const {
    return [&self = derived(), t](const Vec<D>& x, Vec<D>& u) {
      std::array<double, D * D> g;
      self.at(t, x, u, g.data());
      double d = 0;
      for (int a = 0; a < D; ++a) d += g[a * D + a];
      return d;
    };
  }

protected:
  template <class Eval>
  static void evaluate_with(const Eval& e, ConstPoints<D> x, MutablePoints<D> u, double* div) {
    const auto n = static_cast<std::ptrdiff_t>(x.size);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t p = 0; p < n; ++p) {
      Vec<D> xp, up;
      for (int a = 0; a < D; ++a) xp[a] = x.axis[a][p];
      div[p] = e(xp, up);
      for (int a = 0; a < D; ++a) u.axis[a][p] = up[a];
    }
  }

  /// The stages of a point in registers, with the arithmetic of the batched stages of
  /// integrator.hpp in the same order, so both give the same bits. `make(t)` gives the
  /// evaluator at time t. Points go in blocks, stage by stage within a block: a point's
  /// stages depend on each other, the block's points do not, so the processor overlaps them.
  template <class MakeEval>
  static void advance_with(MakeEval&& make, const RkTableau& s, double t, double dt, MutablePoints<D> x,
                           double* log_volume) {
    using Eval = decltype(make(t));
    const std::array<Eval, 4> e{make(t + s.c[0] * dt), make(t + s.c[1] * dt), make(t + s.c[2] * dt),
                                make(t + s.c[3] * dt)};
    constexpr std::ptrdiff_t block = 8;
    const auto n = static_cast<std::ptrdiff_t>(x.size);
    const std::ptrdiff_t blocks = (n + block - 1) / block;
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t blk = 0; blk < blocks; ++blk) {
      const std::ptrdiff_t p0 = blk * block, m = std::min(block, n - p0);
      std::array<Vec<D>, block> x0, k, acc;
      std::array<double, block> accdiv;
      for (std::ptrdiff_t q = 0; q < m; ++q)
        for (int a = 0; a < D; ++a) x0[q][a] = x.axis[a][p0 + q];
      for (int st = 0; st < s.stages; ++st) {
        const bool first = (st == 0);
        const double h = dt * s.a[st], b = s.b[st];
        for (std::ptrdiff_t q = 0; q < m; ++q) {
          Vec<D> xs;
          for (int a = 0; a < D; ++a) xs[a] = first ? x0[q][a] : std::fma(h, k[q][a], x0[q][a]);
          const double kdiv = e[st](xs, k[q]);
          for (int a = 0; a < D; ++a) acc[q][a] = std::fma(b, k[q][a], first ? 0.0 : acc[q][a]);
          accdiv[q] = std::fma(b, kdiv, first ? 0.0 : accdiv[q]);
        }
      }
      for (std::ptrdiff_t q = 0; q < m; ++q) {
        for (int a = 0; a < D; ++a) x.axis[a][p0 + q] = std::fma(dt, acc[q][a], x0[q][a]);
        log_volume[p0 + q] = std::fma(dt, accdiv[q], log_volume[p0 + q]);
      }
    }
  }

private:
  const Derived& derived() const { return static_cast<const Derived&>(*this); }
};

}  // namespace partrans
