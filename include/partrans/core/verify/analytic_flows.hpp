#pragma once
// Analytic velocity fields with exact derivatives, behind the VelocityField interface so that
// any case runs on the analytic field or on the same field sampled on a grid.
//   - SolidBodyRotation (2D; 3D about the z axis), UniformFlow, LinearExpansion: any D
//   - Swirl: LeVeque's time-reversing swirling deformation on [0,1]^2 (docs/method.md §6, case 2)
//   - Deformation3D: Enright's time-reversing deformation on [0,1]^3 (docs/method.md §6, case 3)
//   - ABCFlow: steady Arnold-Beltrami-Childress flow, periodic on [0, 2 pi]^3
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "partrans/core/error.hpp"
#include "partrans/core/field/velocity_field.hpp"

namespace partrans {

/// Rotation at angular velocity `omega` (rad per unit time, counter-clockwise) about `center`
/// (about the z axis through `center` in 3D). Divergence-free.
template <int D>
class SolidBodyRotation : public PointwiseField<D, SolidBodyRotation<D>> {
  static_assert(D == 2 || D == 3, "rotation needs 2 or 3 dimensions");

public:
  SolidBodyRotation(Box<D> domain, Vec<D> center, double omega)
      : domain_(domain), center_(center), omega_(omega) {}
  Box<D> domain() const override { return domain_; }
  std::string describe() const override {
    return fmt::format("solid-body rotation, omega = {} about ({}, {})", omega_, center_[0], center_[1]);
  }
  void at(double, const Vec<D>& x, Vec<D>& u, double* g) const {
    u = Vec<D>{};
    u[0] = -omega_ * (x[1] - center_[1]);
    u[1] = omega_ * (x[0] - center_[0]);
    if (g) {
      for (int k = 0; k < D * D; ++k) g[k] = 0;
      g[0 * D + 1] = -omega_;
      g[1 * D + 0] = omega_;
    }
  }

private:
  Box<D> domain_;
  Vec<D> center_;
  double omega_;
};

/// Constant velocity.
template <int D>
class UniformFlow : public PointwiseField<D, UniformFlow<D>> {
public:
  UniformFlow(Box<D> domain, Vec<D> velocity, std::array<bool, D> periodic = {})
      : domain_(domain), velocity_(velocity), periodic_(periodic) {}
  Box<D> domain() const override { return domain_; }
  std::array<bool, D> periodic() const override { return periodic_; }
  std::string describe() const override { return "uniform flow"; }
  void at(double, const Vec<D>&, Vec<D>& u, double* g) const {
    u = velocity_;
    if (g)
      for (int k = 0; k < D * D; ++k) g[k] = 0;
  }

private:
  Box<D> domain_;
  Vec<D> velocity_;
  std::array<bool, D> periodic_;
};

/// u = alpha (x - center): divergence D alpha, so a volume grows as exp(D alpha t).
template <int D>
class LinearExpansion : public PointwiseField<D, LinearExpansion<D>> {
public:
  LinearExpansion(Box<D> domain, Vec<D> center, double alpha)
      : domain_(domain), center_(center), alpha_(alpha) {}
  Box<D> domain() const override { return domain_; }
  std::string describe() const override { return fmt::format("linear expansion, alpha = {}", alpha_); }
  void at(double, const Vec<D>& x, Vec<D>& u, double* g) const {
    for (int a = 0; a < D; ++a) u[a] = alpha_ * (x[a] - center_[a]);
    if (g)
      for (int k = 0; k < D * D; ++k) g[k] = (k % (D + 1) == 0) ? alpha_ : 0.0;
  }

private:
  Box<D> domain_;
  Vec<D> center_;
  double alpha_;
};

/// LeVeque's swirl: u = sin^2(pi x) sin(2 pi y) g, v = -sin^2(pi y) sin(2 pi x) g,
/// g = cos(pi t / T). The flow reverses, so at t = T the exact solution is the initial one.
class Swirl : public PointwiseField<2, Swirl> {
public:
  explicit Swirl(double period, Box<2> domain = {{0, 0}, {1, 1}}) : period_(period), domain_(domain) {
    PARTRANS_REQUIRE(period > 0, ConfigError, "Swirl: period must be positive");
  }
  Box<2> domain() const override { return domain_; }
  std::string describe() const override { return fmt::format("LeVeque swirl, T = {}", period_); }
  void at(double t, const Vec<2>& x, Vec<2>& u, double* g) const {
    using std::numbers::pi;
    const double gt = std::cos(pi * t / period_);
    const double sx = std::sin(pi * x[0]), sy = std::sin(pi * x[1]);
    const double s2x = std::sin(2 * pi * x[0]), s2y = std::sin(2 * pi * x[1]);
    const double c2x = std::cos(2 * pi * x[0]), c2y = std::cos(2 * pi * x[1]);
    u[0] = sx * sx * s2y * gt;
    u[1] = -sy * sy * s2x * gt;
    if (g) {
      g[0] = pi * s2x * s2y * gt;           // du/dx (2 sin cos = sin 2)
      g[1] = 2 * pi * sx * sx * c2y * gt;   // du/dy
      g[2] = -2 * pi * sy * sy * c2x * gt;  // dv/dx
      g[3] = -pi * s2y * s2x * gt;          // dv/dy
    }
  }

private:
  double period_;
  Box<2> domain_;
};

/// Enright's 3D deformation: u = 2 sin^2(pi x) sin(2 pi y) sin(2 pi z) g,
/// v = -sin(2 pi x) sin^2(pi y) sin(2 pi z) g, w = -sin(2 pi x) sin(2 pi y) sin^2(pi z) g.
class Deformation3D : public PointwiseField<3, Deformation3D> {
public:
  explicit Deformation3D(double period, Box<3> domain = {{0, 0, 0}, {1, 1, 1}})
      : period_(period), domain_(domain) {
    PARTRANS_REQUIRE(period > 0, ConfigError, "Deformation3D: period must be positive");
  }
  Box<3> domain() const override { return domain_; }
  std::string describe() const override { return fmt::format("Enright 3D deformation, T = {}", period_); }
  void at(double t, const Vec<3>& x, Vec<3>& u, double* g) const {
    using std::numbers::pi;
    const double gt = std::cos(pi * t / period_);
    double s[3], s2[3], c2[3];
    for (int a = 0; a < 3; ++a) {
      s[a] = std::sin(pi * x[a]);
      s2[a] = std::sin(2 * pi * x[a]);
      c2[a] = std::cos(2 * pi * x[a]);
    }
    u[0] = 2 * s[0] * s[0] * s2[1] * s2[2] * gt;
    u[1] = -s2[0] * s[1] * s[1] * s2[2] * gt;
    u[2] = -s2[0] * s2[1] * s[2] * s[2] * gt;
    if (g) {
      // d(sin^2(pi x))/dx = pi sin(2 pi x); d(sin(2 pi x))/dx = 2 pi cos(2 pi x).
      g[0] = 2 * pi * s2[0] * s2[1] * s2[2] * gt;
      g[1] = 2 * s[0] * s[0] * 2 * pi * c2[1] * s2[2] * gt;
      g[2] = 2 * s[0] * s[0] * s2[1] * 2 * pi * c2[2] * gt;
      g[3] = -2 * pi * c2[0] * s[1] * s[1] * s2[2] * gt;
      g[4] = -s2[0] * pi * s2[1] * s2[2] * gt;
      g[5] = -s2[0] * s[1] * s[1] * 2 * pi * c2[2] * gt;
      g[6] = -2 * pi * c2[0] * s2[1] * s[2] * s[2] * gt;
      g[7] = -s2[0] * 2 * pi * c2[1] * s[2] * s[2] * gt;
      g[8] = -s2[0] * s2[1] * pi * s2[2] * gt;
    }
  }

private:
  double period_;
  Box<3> domain_;
};

/// Steady ABC flow u = (A sin z + C cos y, B sin x + A cos z, C sin y + B cos x),
/// divergence-free, periodic on [0, 2 pi]^3.
class ABCFlow : public PointwiseField<3, ABCFlow> {
public:
  ABCFlow(double a, double b, double c) : a_(a), b_(b), c_(c) {}
  Box<3> domain() const override {
    const double tp = 2 * std::numbers::pi;
    return {{0, 0, 0}, {tp, tp, tp}};
  }
  std::array<bool, 3> periodic() const override { return {true, true, true}; }
  std::string describe() const override { return fmt::format("ABC flow, A = {}, B = {}, C = {}", a_, b_, c_); }
  void at(double, const Vec<3>& x, Vec<3>& u, double* g) const {
    u[0] = a_ * std::sin(x[2]) + c_ * std::cos(x[1]);
    u[1] = b_ * std::sin(x[0]) + a_ * std::cos(x[2]);
    u[2] = c_ * std::sin(x[1]) + b_ * std::cos(x[0]);
    if (g) {
      g[0] = 0, g[1] = -c_ * std::sin(x[1]), g[2] = a_ * std::cos(x[2]);
      g[3] = b_ * std::cos(x[0]), g[4] = 0, g[5] = -a_ * std::sin(x[2]);
      g[6] = -b_ * std::sin(x[0]), g[7] = c_ * std::cos(x[1]), g[8] = 0;
    }
  }

private:
  double a_, b_, c_;
};

}  // namespace partrans
