// Runge-Kutta stepping of positions and log-volumes (integrator.hpp): measured orders of
// Euler, RK2 and RK4 on trajectories and on volumes, the exact volume growth of docs/method.md §6, case 4,
// the time nodes of the stages, independence from the thread count, and the same bits from
// a field's fused `advance` as from the batched stages.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <numbers>
#include <type_traits>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/integrate/integrator.hpp"

using namespace partrans;
using std::numbers::pi;

namespace {

/// dx/dt = x^2 in 1D: x(t) = x0 / (1 - x0 t), div u = 2x, so V(t) = v0 / (1 - x0 t)^2. A
/// field whose divergence varies along the path, to measure the order of the volumes.
class Riccati : public PointwiseField<1, Riccati> {
public:
  Box<1> domain() const override { return {{-10}, {10}}; }
  std::string describe() const override { return "u = x^2"; }
  void at(double, const Vec<1>& x, Vec<1>& u, double* g) const {
    u[0] = x[0] * x[0];
    if (g) g[0] = 2 * x[0];
  }
};

/// u = (t^3, 0): tests the times at which the stages evaluate the field.
class CubicInTime : public PointwiseField<2, CubicInTime> {
public:
  Box<2> domain() const override { return {{-10, -10}, {10, 10}}; }
  std::string describe() const override { return "u = t^3"; }
  void at(double t, const Vec<2>&, Vec<2>& u, double* g) const {
    u = {t * t * t, t};
    if (g)
      for (int k = 0; k < 4; ++k) g[k] = 0;
  }
};

/// Max distance from the start after one turn of solid-body rotation in `steps` steps.
double rotation_error(TimeScheme scheme, int steps) {
  const Box<2> box{{0, 0}, {1, 1}};
  const SolidBodyRotation<2> f(box, {0.5, 0.5}, 2 * pi);
  ParticleStore<2> ps;
  for (double r : {0.05, 0.2, 0.4})
    for (double angle : {0.0, 1.0, 2.5, 4.0}) ps.add({0.5 + r * std::cos(angle), 0.5 + r * std::sin(angle)}, 1e-4, 1);
  const ParticleStore<2> start = ps;
  Integrator<2> integ(scheme);
  const double dt = 1.0 / steps;
  for (int n = 0; n < steps; ++n) integ.step(f, ps, n * dt, dt);
  double e = 0;
  for (std::size_t p = 0; p < ps.size(); ++p) e = std::max(e, norm(ps.point(p) - start.point(p)));
  return e;
}

struct RiccatiErrors {
  double position, log_volume;
};

/// Forwards `evaluate` only, as a field that wraps another does: the integrator falls back
/// to the batched stages.
template <int D>
class EvaluateOnly : public VelocityField<D> {
public:
  explicit EvaluateOnly(const VelocityField<D>& f) : f_(f) {}
  Box<D> domain() const override { return f_.domain(); }
  std::array<bool, D> periodic() const override { return f_.periodic(); }
  void evaluate(double t, ConstPoints<D> x, MutablePoints<D> u, double* div) const override { f_.evaluate(t, x, u, div); }
  void sample(double t, const Vec<D>& x, Vec<D>& u, std::array<double, D * D>& g) const override { f_.sample(t, x, u, g); }
  std::string describe() const override { return "evaluate only"; }

private:
  const VelocityField<D>& f_;
};

RiccatiErrors riccati_error(TimeScheme scheme, int steps) {
  const Riccati f;
  ParticleStore<1> ps;
  const double x0[] = {0.3, 0.5, -0.8}, v0 = 0.01, T = 1.0;
  for (double x : x0) ps.add({x}, v0, 1);
  Integrator<1> integ(scheme);
  const double dt = T / steps;
  for (int n = 0; n < steps; ++n) integ.step(f, ps, n * dt, dt);
  RiccatiErrors e{0, 0};
  for (std::size_t p = 0; p < ps.size(); ++p) {
    const double d = 1 - x0[p] * T;
    e.position = std::max(e.position, std::abs(ps.position[0][p] - x0[p] / d));
    e.log_volume = std::max(e.log_volume, std::abs(ps.log_volume[p] - std::log(v0 / (d * d))));
  }
  return e;
}

}  // namespace

// Orders log2(e(dt) / e(dt/2)) of the max position error after one turn. Measured: Euler
// 1.01 (1000/2000 steps), RK2 2.00 (100/200), RK4 4.00 (40/80, error 8e-7 at 80). On the
// Riccati field, position / log-volume: Euler 1.00 / 1.00, RK2 1.99 / 1.99, RK4 4.00 / 3.97.
TEST(IntegratorOrder, EulerIsFirstOrderOnRotation) {
  const double order = std::log2(rotation_error(TimeScheme::euler, 1000) / rotation_error(TimeScheme::euler, 2000));
  EXPECT_GT(order, 0.9);
  EXPECT_LT(order, 1.2);
}

TEST(IntegratorOrder, RK2IsSecondOrderOnRotation) {
  const double order = std::log2(rotation_error(TimeScheme::rk2, 100) / rotation_error(TimeScheme::rk2, 200));
  EXPECT_GT(order, 1.8);
  EXPECT_LT(order, 2.3);
}

TEST(IntegratorOrder, RK4IsFourthOrderOnRotation) {
  const double e1 = rotation_error(TimeScheme::rk4, 40), e2 = rotation_error(TimeScheme::rk4, 80);
  EXPECT_GT(std::log2(e1 / e2), 3.8);
  EXPECT_LT(std::log2(e1 / e2), 4.3);
  EXPECT_LT(e2, 1e-6);
}

TEST(IntegratorOrder, VolumesConvergeAtTheSchemeOrder) {
  // ln V uses the same stages as x, so it reaches the same order.
  struct Case {
    TimeScheme scheme;
    int steps;
    double lo, hi;
  };
  for (const Case c : {Case{TimeScheme::euler, 400, 0.9, 1.2}, Case{TimeScheme::rk2, 100, 1.8, 2.3},
                       Case{TimeScheme::rk4, 25, 3.8, 4.3}}) {
    const auto e1 = riccati_error(c.scheme, c.steps), e2 = riccati_error(c.scheme, 2 * c.steps);
    const double op = std::log2(e1.position / e2.position), ov = std::log2(e1.log_volume / e2.log_volume);
    EXPECT_GT(op, c.lo) << "order " << order_of(c.scheme);
    EXPECT_LT(op, c.hi) << "order " << order_of(c.scheme);
    EXPECT_GT(ov, c.lo) << "order " << order_of(c.scheme);
    EXPECT_LT(ov, c.hi) << "order " << order_of(c.scheme);
  }
}

// docs/method.md §6, case 4: u = alpha (x - c) gives V_p(t) = v_p exp(3 alpha t). The divergence is
// constant, so any scheme integrates ln V exactly here (the order of ln V is measured on the
// Riccati field above); the positions are checked to RK4's accuracy.
TEST(Integrator, VolumesOnLinearExpansionMatchExponential) {
  const double alpha = 0.4;
  const Vec<3> c{0.5, 0.5, 0.5};
  const LinearExpansion<3> f({{0, 0, 0}, {1, 1, 1}}, c, alpha);
  ParticleStore<3> ps;
  for (int k = 0; k < 27; ++k)
    ps.add({0.2 + 0.3 * (k % 3), 0.2 + 0.3 * (k / 3 % 3), 0.2 + 0.3 * (k / 9)}, 1e-3 * (1 + k), 1);
  const ParticleStore<3> start = ps;
  Integrator<3> integ(TimeScheme::rk4);
  const double dt = 0.01;
  const int steps = 100;
  for (int n = 0; n < steps; ++n) integ.step(f, ps, n * dt, dt);
  const double t = steps * dt;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    const double exact = start.nominal_volume[p] * std::exp(3 * alpha * t);
    EXPECT_NEAR(ps.volume(p) / exact, 1, 1e-10);
    EXPECT_EQ(ps.nominal_volume[p], start.nominal_volume[p]);
    for (int a = 0; a < 3; ++a)  // x(t) = c + (x0 - c) e^(alpha t), to RK4 accuracy
      EXPECT_NEAR(ps.position[a][p], c[a] + (start.position[a][p] - c[a]) * std::exp(alpha * t), 1e-10);
  }
}

TEST(Integrator, StagesEvaluateAtTheSchemeTimes) {
  // u = (t^3, t): RK4's stage times integrate a cubic in time exactly in one step (Simpson);
  // RK2's midpoint a linear one; Euler only a constant.
  const CubicInTime f;
  const double t0 = 0.3, dt = 0.5, t1 = t0 + dt;
  auto one_step = [&](TimeScheme s) {
    ParticleStore<2> ps;
    ps.add({1, 2}, 1, 1);
    Integrator<2> integ(s);
    integ.step(f, ps, t0, dt);
    return ps.point(0);
  };
  const Vec<2> rk4 = one_step(TimeScheme::rk4), rk2 = one_step(TimeScheme::rk2), eu = one_step(TimeScheme::euler);
  EXPECT_NEAR(rk4[0], 1 + (std::pow(t1, 4) - std::pow(t0, 4)) / 4, 1e-15);
  EXPECT_NEAR(rk2[1], 2 + (t1 * t1 - t0 * t0) / 2, 1e-15);
  EXPECT_NEAR(eu[1], 2 + t0 * dt, 1e-15);
  EXPECT_EQ(order_of(TimeScheme::euler), 1);
  EXPECT_EQ(order_of(TimeScheme::rk2), 2);
  EXPECT_EQ(order_of(TimeScheme::rk4), 4);
}

TEST(Integrator, EmptyStoreAndGrowingStoreAreHandled) {
  const SolidBodyRotation<2> f({{0, 0}, {1, 1}}, {0.5, 0.5}, 1);
  Integrator<2> integ(TimeScheme::rk4);
  ParticleStore<2> ps;
  integ.step(f, ps, 0, 0.1);
  EXPECT_TRUE(ps.empty());
  // Scratch grows with the store: a step after more particles are added moves all of them.
  ps.add({0.7, 0.5}, 1, 1);
  integ.step(f, ps, 0, 0.1);
  for (int k = 0; k < 100; ++k) ps.add({0.7, 0.5}, 1, 1);
  integ.step(f, ps, 0, 0.1);
  ParticleStore<2> ref;
  ref.add({0.7, 0.5}, 1, 1);
  Integrator<2> fresh(TimeScheme::rk4);
  fresh.step(f, ref, 0, 0.1);
  for (std::size_t p = 1; p < ps.size(); ++p) EXPECT_EQ(ps.point(p), ref.point(0));
}

TEST(Integrator, SameResultAtOneAndTwoThreads) {
  const Deformation3D f(3);
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    ParticleStore<3> ps;
    for (int k = 0; k < 2000; ++k)
      ps.add({0.1 + 0.8 * std::fmod(k * 0.618034, 1.0), 0.1 + 0.8 * std::fmod(k * 0.41421, 1.0),
              0.1 + 0.8 * std::fmod(k * 0.7320508, 1.0)},
             1e-4, 1);
    Integrator<3> integ(TimeScheme::rk4);
    for (int n = 0; n < 10; ++n) integ.step(f, ps, n * 0.05, 0.05);
    return ps;
  };
  const int saved = omp_get_max_threads();
  const auto one = run(1), two = run(2);
  omp_set_num_threads(saved);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(one.position[a], two.position[a]);
  EXPECT_EQ(one.log_volume, two.log_volume);
}

// The fused path (all stages of a particle at once: PointwiseField::advance, and the gridded
// field's linear path) gives the bits of the batched stages, for every scheme, on analytic and
// gridded fields with time interpolation between snapshots, including particles that leave the
// grid during a stage, and for a store size that is not a multiple of the block of points.
TEST(Integrator, FusedStepGivesTheBitsOfTheBatchedStages) {
  const Deformation3D deformation(3);
  const Grid<3> g = Grid<3>::uniform(deformation.domain(), {12, 10, 11});
  const auto snaps = sample_on_grid<3>(deformation, g, {0.0, 0.2, 0.45});
  const GridVelocityField<3> linear(g, snaps, Interpolation::linear, {true, false, false});
  const GridVelocityField<3, float> linear32(g, snaps, Interpolation::linear);
  const GridVelocityField<3> cubic(g, snaps, Interpolation::cubic);
  ParticleStore<3> start;
  for (int k = 0; k < 1003; ++k)
    start.add({-0.05 + 1.1 * std::fmod(k * 0.618034, 1.0), -0.05 + 1.1 * std::fmod(k * 0.41421, 1.0),
               std::fmod(k * 0.7320508, 1.0)},
              1e-4, 1);
  const VelocityField<3>* fields[] = {&deformation, &linear, &linear32, &cubic};
  for (const VelocityField<3>* f : fields)
    for (TimeScheme scheme : {TimeScheme::euler, TimeScheme::rk2, TimeScheme::rk4}) {
      ParticleStore<3> fused = start, staged = start, fallback = start;
      Integrator<3> a(scheme), b(scheme), c(scheme);
      const EvaluateOnly<3> wrapped(*f);
      for (int n = 0; n < 6; ++n) {
        a.step(*f, fused, n * 0.1, 0.1);
        b.step_staged(*f, staged, n * 0.1, 0.1);
        c.step(wrapped, fallback, n * 0.1, 0.1);
      }
      for (int d = 0; d < 3; ++d) {
        EXPECT_EQ(fused.position[d], staged.position[d]) << f->describe() << ", order " << order_of(scheme);
        EXPECT_EQ(fallback.position[d], staged.position[d]) << f->describe() << ", order " << order_of(scheme);
      }
      EXPECT_EQ(fused.log_volume, staged.log_volume) << f->describe() << ", order " << order_of(scheme);
      EXPECT_EQ(fallback.log_volume, staged.log_volume) << f->describe() << ", order " << order_of(scheme);
    }
}

TEST(Integrator, LanesOfAUniformGridGiveTheBitsOfTheBatchedStagesIn1DAnd2D) {
  // The uniform-grid step computes a block of points in vector lanes (grid_field.hpp);
  // in 2D (periodic on both axes, two snapshots in time) and 1D it must give the bits of the
  // batched stages, for a particle count that leaves a partial block.
  const Swirl swirl(2);
  const Grid<2> g2 = Grid<2>::uniform(swirl.domain(), {17, 13});
  const GridVelocityField<2> periodic(g2, sample_on_grid<2>(swirl, g2, {0.0, 0.3}), Interpolation::linear,
                                      {true, true});
  const GridVelocityField<2, float> walls(g2, sample_on_grid<2>(swirl, g2, {0.0}), Interpolation::linear);
  ParticleStore<2> start2;
  for (int k = 0; k < 203; ++k)
    start2.add({-0.1 + 1.2 * std::fmod(k * 0.618034, 1.0), -0.1 + 1.2 * std::fmod(k * 0.41421, 1.0)}, 1e-3, 1);
  const LinearExpansion<1> expansion(Box<1>{{-1}, {2}}, {0.3}, 0.7);
  const Grid<1> g1 = Grid<1>::uniform(expansion.domain(), {23});
  const GridVelocityField<1> line(g1, sample_on_grid<1>(expansion, g1, {0.0}), Interpolation::linear);
  ParticleStore<1> start1;
  for (int k = 0; k < 13; ++k) start1.add({-1.2 + 3.4 * std::fmod(k * 0.618034, 1.0)}, 1e-2, 1);
  auto check = [](const auto& field, const auto& start, auto dimension) {
    constexpr int D = decltype(dimension)::value;
    auto fused = start, staged = start;
    Integrator<D> a(TimeScheme::rk4), b(TimeScheme::rk4);
    for (int n = 0; n < 5; ++n) {
      a.step(field, fused, n * 0.07, 0.07);
      b.step_staged(field, staged, n * 0.07, 0.07);
    }
    for (int d = 0; d < D; ++d) EXPECT_EQ(fused.position[d], staged.position[d]) << field.describe();
    EXPECT_EQ(fused.log_volume, staged.log_volume) << field.describe();
  };
  check(periodic, start2, std::integral_constant<int, 2>{});
  check(walls, start2, std::integral_constant<int, 2>{});
  check(line, start1, std::integral_constant<int, 1>{});
}
