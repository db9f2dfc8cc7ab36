// Analytic flows (analytic_flows.hpp): every Jacobian against central finite differences of
// the velocity, the divergence each flow must have, and the symmetries the verification
// cases rely on (time reversal, no flux through the walls, periodicity).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "partrans/core/verify/analytic_flows.hpp"

using namespace partrans;
using std::numbers::pi;

namespace {

template <int D>
Vec<D> random_point(const Box<D>& b, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  Vec<D> x;
  for (int a = 0; a < D; ++a) x[a] = b.lower[a] + u(rng) * b.extent(a);
  return x;
}

/// Jacobian against central differences (step 1e-5; truncation about 1e-8 for these fields),
/// and the divergence from evaluate() against the trace.
template <int D>
void check_jacobian(const VelocityField<D>& f, const std::vector<double>& times, std::mt19937& rng) {
  const double h = 1e-5;
  for (double t : times)
    for (int trial = 0; trial < 100; ++trial) {
      const Vec<D> x = random_point(f.domain(), rng);
      Vec<D> u;
      std::array<double, D * D> J, dummy;
      f.sample(t, x, u, J);
      for (int b = 0; b < D; ++b) {
        Vec<D> xp = x, xm = x, up, um;
        xp[b] += h, xm[b] -= h;
        f.sample(t, xp, up, dummy);
        f.sample(t, xm, um, dummy);
        for (int c = 0; c < D; ++c)
          EXPECT_NEAR(J[c * D + b], (up[c] - um[c]) / (2 * h), 1e-6)
              << f.describe() << ": d u_" << c << " / d x_" << b << " at t = " << t;
      }
      // evaluate() on one point: same velocity, divergence = trace.
      std::array<double, D> xs, us;
      ConstPoints<D> cx;
      MutablePoints<D> mu;
      for (int a = 0; a < D; ++a) xs[a] = x[a], cx.axis[a] = &xs[a], mu.axis[a] = &us[a];
      cx.size = mu.size = 1;
      double div;
      f.evaluate(t, cx, mu, &div);
      double trace = 0;
      for (int a = 0; a < D; ++a) trace += J[a * D + a];
      EXPECT_EQ(div, trace);
      for (int a = 0; a < D; ++a) EXPECT_EQ(us[a], u[a]);
    }
}

/// Max |div u| over random points and times.
template <int D>
double max_divergence(const VelocityField<D>& f, const std::vector<double>& times, std::mt19937& rng) {
  double m = 0;
  for (double t : times)
    for (int trial = 0; trial < 200; ++trial) {
      Vec<D> u;
      std::array<double, D * D> J;
      f.sample(t, random_point(f.domain(), rng), u, J);
      double d = 0;
      for (int a = 0; a < D; ++a) d += J[a * D + a];
      m = std::max(m, std::abs(d));
    }
  return m;
}

const Box<2> unit2{{0, 0}, {1, 1}};
const Box<3> unit3{{0, 0, 0}, {1, 1, 1}};

}  // namespace

TEST(AnalyticFlows, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(2024);
  check_jacobian<2>(SolidBodyRotation<2>(unit2, {0.5, 0.4}, 2 * pi), {0}, rng);
  check_jacobian<3>(SolidBodyRotation<3>(unit3, {0.5, 0.4, 0.1}, -1.3), {0}, rng);
  check_jacobian<2>(UniformFlow<2>(unit2, {1, -2}), {0}, rng);
  check_jacobian<3>(UniformFlow<3>(unit3, {1, -2, 0.5}), {0}, rng);
  check_jacobian<1>(LinearExpansion<1>({{-1}, {2}}, {0.3}, 0.7), {0}, rng);
  check_jacobian<2>(LinearExpansion<2>(unit2, {0.3, 0.2}, -0.4), {0}, rng);
  check_jacobian<3>(LinearExpansion<3>(unit3, {0.3, 0.2, 0.9}, 0.25), {0}, rng);
  check_jacobian<2>(Swirl(1.5), {0, 0.4, 1.1}, rng);
  check_jacobian<3>(Deformation3D(3), {0, 0.7, 2.2}, rng);
  check_jacobian<3>(ABCFlow(1, std::sqrt(2.0 / 3), std::sqrt(1.0 / 3)), {0}, rng);
}

TEST(AnalyticFlows, DivergenceFreeFlowsHaveZeroDivergence) {
  std::mt19937 rng(7);
  EXPECT_LT(max_divergence<2>(SolidBodyRotation<2>(unit2, {0.5, 0.5}, 3), {0}, rng), 1e-15);
  EXPECT_LT(max_divergence<3>(SolidBodyRotation<3>(unit3, {0.5, 0.5, 0.5}, 3), {0}, rng), 1e-15);
  EXPECT_LT(max_divergence<2>(Swirl(1.5), {0, 0.3, 0.75, 1.4}, rng), 1e-13);
  EXPECT_LT(max_divergence<3>(Deformation3D(3), {0, 0.3, 1.75, 2.9}, rng), 1e-13);
  EXPECT_LT(max_divergence<3>(ABCFlow(1, 0.8, 0.6), {0}, rng), 1e-15);
}

TEST(AnalyticFlows, ExpansionDivergenceIsDimensionTimesAlpha) {
  std::mt19937 rng(8);
  auto div_range = [&](const auto& f, auto dim) {
    constexpr int D = decltype(dim)::value;
    double lo = INFINITY, hi = -INFINITY;
    for (int trial = 0; trial < 100; ++trial) {
      Vec<D> u;
      std::array<double, D * D> J;
      f.sample(0, random_point(f.domain(), rng), u, J);
      double d = 0;
      for (int a = 0; a < D; ++a) d += J[a * D + a];
      lo = std::min(lo, d), hi = std::max(hi, d);
    }
    return std::pair{lo, hi};
  };
  const auto [l1, h1] = div_range(LinearExpansion<1>({{0}, {1}}, {0.5}, 0.7), std::integral_constant<int, 1>{});
  EXPECT_DOUBLE_EQ(l1, 0.7);
  EXPECT_DOUBLE_EQ(h1, 0.7);
  const auto [l2, h2] = div_range(LinearExpansion<2>(unit2, {0.5, 0.5}, -0.4), std::integral_constant<int, 2>{});
  EXPECT_DOUBLE_EQ(l2, -0.8);
  EXPECT_DOUBLE_EQ(h2, -0.8);
  const auto [l3, h3] = div_range(LinearExpansion<3>(unit3, {0.5, 0.5, 0.5}, 0.25), std::integral_constant<int, 3>{});
  EXPECT_DOUBLE_EQ(l3, 0.75);
  EXPECT_DOUBLE_EQ(h3, 0.75);
}

TEST(AnalyticFlows, SolidBodyRotationIsCounterClockwiseAtOmega) {
  const SolidBodyRotation<2> f(unit2, {0.5, 0.5}, 2.0);
  Vec<2> u;
  std::array<double, 4> J;
  f.sample(0, {0.75, 0.5}, u, J);  // east of the centre: moving north at omega r
  EXPECT_DOUBLE_EQ(u[0], 0);
  EXPECT_DOUBLE_EQ(u[1], 0.5);
  const SolidBodyRotation<3> f3(unit3, {0.5, 0.5, 0}, 2.0);
  Vec<3> u3;
  std::array<double, 9> J3;
  f3.sample(0, {0.5, 0.75, 0.9}, u3, J3);  // north: moving west, no z motion
  EXPECT_DOUBLE_EQ(u3[0], -0.5);
  EXPECT_DOUBLE_EQ(u3[1], 0);
  EXPECT_DOUBLE_EQ(u3[2], 0);
}

// The deformation cases come back at t = T because g(T - t) = -g(t); they have no normal
// velocity on the walls of the unit box, so no tracer leaves.
TEST(AnalyticFlows, DeformationsReverseAndHaveNoWallFlux) {
  std::mt19937 rng(9);
  const Swirl s(1.5);
  const Deformation3D d(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec<2> x = random_point(unit2, rng);
    Vec<2> u0, u1, uh;
    std::array<double, 4> J;
    const double t = 0.3;
    s.sample(t, x, u0, J);
    s.sample(1.5 - t, x, u1, J);
    s.sample(0.75, x, uh, J);
    for (int a = 0; a < 2; ++a) {
      EXPECT_NEAR(u1[a], -u0[a], 1e-15);
      EXPECT_NEAR(uh[a], 0, 1e-15);
    }
    const Vec<3> y = random_point(unit3, rng);
    Vec<3> v0, v1;
    std::array<double, 9> K;
    d.sample(0.4, y, v0, K);
    d.sample(2.6, y, v1, K);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(v1[a], -v0[a], 1e-15);
    // Walls: the normal component vanishes on the faces of the unit square / cube.
    for (int a = 0; a < 2; ++a)
      for (double wall : {0.0, 1.0}) {
        Vec<2> xw = x;
        xw[a] = wall;
        s.sample(0.2, xw, u0, J);
        EXPECT_NEAR(u0[a], 0, 1e-15);
      }
    for (int a = 0; a < 3; ++a)
      for (double wall : {0.0, 1.0}) {
        Vec<3> yw = y;
        yw[a] = wall;
        d.sample(0.2, yw, v0, K);
        EXPECT_NEAR(v0[a], 0, 1e-15);
      }
  }
}

TEST(AnalyticFlows, ABCIsPeriodicOnItsDomain) {
  const ABCFlow f(1, 0.8, 0.6);
  EXPECT_EQ(f.periodic(), (std::array<bool, 3>{true, true, true}));
  const double tp = 2 * pi;
  EXPECT_NEAR(f.domain().upper[2], tp, 1e-15);
  std::mt19937 rng(10);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec<3> x = random_point(f.domain(), rng);
    Vec<3> u, v;
    std::array<double, 9> J;
    f.sample(0, x, u, J);
    f.sample(0, {x[0] + tp, x[1] - tp, x[2] + 2 * tp}, v, J);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(u[a], v[a], 1e-13);
  }
}

TEST(AnalyticFlows, RejectNonPositivePeriods) {
  try {
    Swirl s(0);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("Swirl: period must be positive"));
  }
  EXPECT_THROW(Deformation3D(-1), ConfigError);
}
