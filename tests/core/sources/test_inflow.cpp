// Inflow through boundary patches (inflow.hpp): the injected mass follows the flux integral
// c u.n A t within one particle per emission point whatever the step, particles enter on a
// regular lattice with the lattice's volume, patch areas are exact, earlier patches take
// precedence, nothing enters against the flow, and bad patches are rejected with messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/sources/inflow.hpp"

using namespace partrans;
using ::testing::HasSubstr;

namespace {

template <int D>
InflowPatch<D> face_patch(int axis, bool upper, double c, double h) {
  InflowPatch<D> p;
  p.axis = axis;
  p.upper_side = upper;
  p.shape = PatchShape::face;
  p.concentration = c;
  p.spacing = h;
  return p;
}

/// Emits for `steps` steps of dt into an empty store (no transport) and returns the store.
template <int D>
ParticleStore<D> run_emission(Inflow<D>& inflow, const VelocityField<D>& f, double dt, int steps, MassLedger& ledger) {
  ParticleStore<D> ps;
  for (int n = 0; n < steps; ++n) inflow.emit(f, n * dt, dt, ps, ledger);
  return ps;
}

}  // namespace

// With steps shorter than half a particle (U dt < h/2), of a few particles (U dt > h), and
// incommensurate with h, the injected mass stays within one particle per emission point of
// the flux integral c U A t.
TEST(Inflow, InjectedMassFollowsFluxWithinOneParticlePerPoint2D) {
  const Box<2> box{{0, 0}, {1, 0.5}};
  const double U = 1.3, c = 2.0, h = 0.02, A = 0.5;
  const UniformFlow<2> f(box, {U, 0.2});  // tangential velocity does not count
  for (double dt : {0.001, 0.0037, 0.05}) {
    Inflow<2> inflow({face_patch<2>(0, false, c, h)}, box);
    EXPECT_NEAR(inflow.patch_area(0), A, 1e-15);
    MassLedger ledger;
    const int steps = static_cast<int>(std::lround(0.4 / dt));
    const auto ps = run_emission(inflow, f, dt, steps, ledger);
    const double t = steps * dt, exact = c * U * A * t;
    const double one_per_point = c * A * h;  // one particle at each emission point
    EXPECT_LE(std::abs(ledger.injected.value() - exact), one_per_point) << "dt = " << dt;
    // The ledger books exactly what was emitted.
    EXPECT_NEAR(ledger.injected.value(), compensated_total(ps.weight), 1e-14);
  }
}

TEST(Inflow, InjectedMassFollowsFluxWithinOneParticlePerPoint3D) {
  const Box<3> box{{0, 0, 0}, {1, 0.4, 0.3}};
  const double U = 0.7, c = 1.5, h = 0.05;
  // Upper z face, flow downwards (inward), through a rectangle.
  InflowPatch<3> rect = face_patch<3>(2, true, c, h);
  rect.shape = PatchShape::rectangle;
  rect.center = {0.5, 0.2, 0};
  rect.size = {0.6, 0.2, 0};
  const UniformFlow<3> f(box, {0.1, 0, -U});
  for (double dt : {0.002, 0.013, 0.11}) {
    Inflow<3> inflow({rect}, box);
    const double A = inflow.patch_area(0);
    EXPECT_NEAR(A, 0.6 * 0.2, 1e-14);
    MassLedger ledger;
    const int steps = static_cast<int>(std::lround(0.5 / dt));
    const auto ps = run_emission(inflow, f, dt, steps, ledger);
    const double exact = c * U * A * steps * dt;
    EXPECT_LE(std::abs(ledger.injected.value() - exact), c * A * h) << "dt = " << dt;
    for (std::size_t p = 0; p < ps.size(); ++p) {  // inside, below the upper face, in the rectangle
      EXPECT_LE(ps.position[2][p], 0.3);
      EXPECT_GE(ps.position[2][p], 0.3 - U * steps * dt);
      EXPECT_LE(std::abs(ps.position[0][p] - 0.5), 0.3);
      EXPECT_LE(std::abs(ps.position[1][p] - 0.2), 0.1);
    }
  }
}

TEST(Inflow, LongRunInjectsFluxWithinAThousandth) {
  const Box<2> box{{0, 0}, {1, 1}};
  const double U = 0.9, c = 1.0, h = 0.05;
  const UniformFlow<2> f(box, {0, U});
  Inflow<2> inflow({face_patch<2>(1, false, c, h)}, box);
  MassLedger ledger;
  const double dt = 0.0123;
  const int steps = 5000;
  run_emission(inflow, f, dt, steps, ledger);
  const double exact = c * U * 1.0 * steps * dt;
  EXPECT_NEAR(ledger.injected.value() / exact, 1.0, 1e-3);
}

TEST(Inflow, UnsteadyNormalVelocityIsIntegratedInTime) {
  // u.n rising linearly from 0.5 to 1.5 over [0, 1] (two snapshots): the flux integral is
  // c A * 1; the columns use Simpson's rule in time, exact for this field.
  const Box<2> box{{0, 0}, {1, 1}};
  const Grid<2> g = Grid<2>::uniform(box, {3, 3});
  std::vector<Snapshot> snaps;
  for (double t : {0.0, 1.0}) {
    Snapshot s{t, std::vector<double>(g.node_count() * 2, 0.0)};
    for (std::size_t k = 0; k < g.node_count(); ++k) s.values[2 * k] = 0.5 + t;
    snaps.push_back(s);
  }
  const GridVelocityField<2> f(g, snaps, Interpolation::linear);
  const double c = 2, h = 0.01;
  Inflow<2> inflow({face_patch<2>(0, false, c, h)}, box);
  MassLedger ledger;
  run_emission(inflow, f, 0.07, 14, ledger);  // to t = 0.98
  const double t = 0.98, exact = c * 1.0 * (0.5 * t + 0.5 * t * t);
  EXPECT_LE(std::abs(ledger.injected.value() - exact), c * 1.0 * h);
}

TEST(Inflow, ParticlesEnterOnARegularLatticeWithLatticeVolumes) {
  // Emitted at the depth the column has reached: in a uniform flow, once moved on with the
  // flow, the particles of a point sit a whole number of spacings apart.
  const Box<2> box{{0, 0}, {1, 1}};
  const double U = 1.0, h = 0.04, dt = 0.0073;
  const UniformFlow<2> f(box, {U, 0});
  Inflow<2> inflow({face_patch<2>(0, false, 3.0, h)}, box);
  ASSERT_EQ(inflow.point_count(), 25u);
  MassLedger ledger;
  ParticleStore<2> ps;
  const int steps = 60;
  std::vector<double> emitted_at;  // time at the end of the emitting step
  for (int n = 0; n < steps; ++n) {
    const std::size_t before = ps.size();
    inflow.emit(f, n * dt, dt, ps, ledger);
    for (std::size_t p = before; p < ps.size(); ++p) emitted_at.push_back((n + 1) * dt);
  }
  ASSERT_GT(ps.size(), 0u);
  const double t = steps * dt;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    const double x_now = ps.position[0][p] + U * (t - emitted_at[p]);  // carried to time t
    const double k = (U * t - x_now) / h - 0.5;  // k-th particle of its point
    EXPECT_NEAR(k, std::round(k), 1e-9);
    EXPECT_NEAR(ps.nominal_volume[p], h * h, 1e-16);
    EXPECT_NEAR(ps.weight[p], 3.0 * h * h, 1e-15);
    EXPECT_EQ(ps.concentration[p], 3.0);
    EXPECT_NEAR(std::fmod(ps.position[1][p], h), 0.5 * h, 1e-12);  // tangential lattice
  }
  EXPECT_EQ(ps.size(), 25u * static_cast<std::size_t>(std::floor(U * t / h + 0.5)));
}

TEST(Inflow, DiscPatchAreaIsExact) {
  const Box<3> box{{0, 0, 0}, {1, 1, 1}};
  InflowPatch<3> disc = face_patch<3>(0, false, 1, 0.02);
  disc.shape = PatchShape::disc;
  disc.center = {0, 0.5, 0.5};
  disc.radius = 0.13;
  const Inflow<3> in3({disc}, box);
  EXPECT_NEAR(in3.patch_area(0), std::numbers::pi * 0.13 * 0.13, 1e-14);
  const Box<2> box2{{0, 0}, {1, 1}};
  InflowPatch<2> seg = face_patch<2>(1, true, 1, 0.03);
  seg.shape = PatchShape::disc;
  seg.center = {0.4, 0};
  seg.radius = 0.1;
  const Inflow<2> in2({seg}, box2);
  EXPECT_NEAR(in2.patch_area(0), 0.2, 1e-14);
}

TEST(Inflow, DiscAreaStaysExactBesideAnEarlierPatchThatDoesNotOverlapIt) {
  // Two jets on the same face, apart: the second disc keeps its exact area.
  const Box<3> box{{0, 0, 0}, {1, 1, 1}};
  InflowPatch<3> first = face_patch<3>(0, false, 1, 0.02);
  first.shape = PatchShape::disc;
  first.center = {0, 0.25, 0.5};
  first.radius = 0.1;
  InflowPatch<3> second = first;
  second.center = {0, 0.75, 0.5};
  second.radius = 0.13;
  const Inflow<3> in({first, second}, box);
  EXPECT_NEAR(in.patch_area(0), std::numbers::pi * 0.1 * 0.1, 1e-14);
  EXPECT_NEAR(in.patch_area(1), std::numbers::pi * 0.13 * 0.13, 1e-14);
}

TEST(Inflow, EarlierPatchTakesItsPointsFromALaterFill) {
  // A jet listed first and an ambient fill of the whole face: the fill fills around the jet,
  // and the two areas add up to the face.
  const Box<2> box{{0, 0}, {1, 1}};
  InflowPatch<2> jet = face_patch<2>(0, false, 1.0, 0.02);
  jet.shape = PatchShape::rectangle;
  jet.center = {0, 0.5};
  jet.size = {0, 0.2};
  const InflowPatch<2> fill = face_patch<2>(0, false, 0.0, 0.02);
  const Inflow<2> both({jet, fill}, box);
  EXPECT_NEAR(both.patch_area(0), 0.2, 1e-14);
  EXPECT_NEAR(both.patch_area(0) + both.patch_area(1), 1.0, 0.02 + 1e-14);
  EXPECT_EQ(both.point_count(), 50u);
  // The fill emits zero-weight particles (rsf needs them), booked as zero mass.
  const UniformFlow<2> f(box, {1, 0});
  Inflow<2> in({jet, fill}, box);
  MassLedger ledger;
  const auto ps = run_emission(in, f, 0.01, 20, ledger);
  std::size_t zero = 0;
  for (double w : ps.weight) zero += (w == 0);
  EXPECT_GT(zero, 0u);
  EXPECT_LT(zero, ps.size());
  EXPECT_NEAR(ledger.injected.value(), 1.0 * 1.0 * 0.2 * 0.2, 1.0 * 0.2 * 0.02);
}

TEST(Inflow, NothingEntersAgainstTheFlow) {
  const Box<2> box{{0, 0}, {1, 1}};
  const UniformFlow<2> out(box, {-1, 0});  // leaving through x = 0
  Inflow<2> inflow({face_patch<2>(0, false, 1.0, 0.05)}, box);
  MassLedger ledger;
  auto ps = run_emission(inflow, out, 0.01, 100, ledger);
  EXPECT_TRUE(ps.empty());
  EXPECT_EQ(ledger.injected.value(), 0.0);
  // When the flow turns inward the patch refills from empty: the first particles enter after
  // half a spacing of travel, as from the start.
  const UniformFlow<2> in(box, {1, 0});
  for (int n = 0; n < 2; ++n) inflow.emit(in, 1 + n * 0.01, 0.01, ps, ledger);
  EXPECT_TRUE(ps.empty());
  inflow.emit(in, 1.02, 0.01, ps, ledger);  // 0.03 > 0.025
  EXPECT_EQ(ps.size(), 20u);
}

TEST(Inflow, RejectsBadPatchesWithMessages) {
  const Box<2> box{{0, 0}, {1, 1}};
  auto message = [&](InflowPatch<2> p) -> std::string {
    try {
      Inflow<2> in({face_patch<2>(1, false, 0, 0.1), p}, box);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  };
  InflowPatch<2> p = face_patch<2>(0, false, 1, 0);
  EXPECT_THAT(message(p), HasSubstr("inflow[1]: spacing must be positive"));
  p.spacing = 0.05;
  p.shape = PatchShape::rectangle;
  p.center = {0, 0.9};
  p.size = {0, 0.4};
  EXPECT_THAT(message(p), HasSubstr("inflow[1]: patch extends beyond the domain face along y"));
  // On the face the first patch already fills, every point is taken.
  p.shape = PatchShape::disc;
  p.axis = 1;
  p.center = {0.5, 0};
  p.radius = 0.2;
  EXPECT_THAT(message(p), HasSubstr("inflow[1]: the patch holds no emission point"));
  EXPECT_THAT(message(p), HasSubstr("(the patches listed before it cover it)"));
  p.label = "ambient.faces: ymin";  // a caller's name for the patch replaces inflow[1]
  EXPECT_THAT(message(p), HasSubstr("ambient.faces: ymin: the patch holds no emission point"));
  p.label.clear();
  // A rectangle of no or negative size (which once looped over 2^64 lattice points), and a
  // spacing wider than the patch.
  p.axis = 0;
  p.shape = PatchShape::rectangle;
  p.center = {0, 0.5};
  for (const double side : {0.0, -0.2}) {
    p.size = {0, side};
    EXPECT_THAT(message(p), HasSubstr("inflow[1]: the patch has no extent along y")) << side;
  }
  p.size = {0, 0.2};
  p.spacing = 0.5;
  EXPECT_THAT(message(p), HasSubstr("inflow[1]: spacing 0.5 is larger than the patch (0.2 along y)"));
}
