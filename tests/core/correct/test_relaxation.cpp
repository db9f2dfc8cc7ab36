// Weight relaxation (relaxation.hpp): Gamma_p moves the fraction f of the way to c_p V_p, and
// the returned change is the change of the total weight.
#include <gtest/gtest.h>

#include <cmath>

#include "partrans/core/integrate/mass_ledger.hpp"
#include "partrans/core/correct/relaxation.hpp"

#include <numbers>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/verify/error_norms.hpp"
#include "partrans/core/verify/perturbations.hpp"
#include "partrans/core/sources/profiles.hpp"
#include "partrans/core/verify/reference.hpp"
#include "partrans/core/integrate/transport.hpp"

using namespace partrans;

namespace {
ParticleStore<2> grown_particles() {
  ParticleStore<2> ps;
  for (int k = 0; k < 50; ++k) {
    ps.add({0.01 * k, 0}, 1e-3, 0.5 + 0.01 * k);
    ps.log_volume.back() += 0.02 * (k - 25);  // some grew, some shrank
  }
  return ps;
}
}  // namespace

TEST(RelaxWeights, FactorOneGivesConcentrationTimesCurrentVolume) {
  auto ps = grown_particles();
  const double before = compensated_total(ps.weight);
  const double change = relax_weights(ps, 1.0);
  for (std::size_t p = 0; p < ps.size(); ++p)
    EXPECT_NEAR(ps.weight[p], ps.concentration[p] * ps.volume(p), 1e-18);
  EXPECT_NEAR(compensated_total(ps.weight) - before, change, 1e-17);
  EXPECT_NE(change, 0.0);
}

TEST(RelaxWeights, FactorMovesAFractionOfTheWay) {
  for (double f : {0.0, 0.25, 0.5}) {
    auto ps = grown_particles();
    const auto w0 = ps.weight;
    const double before = compensated_total(ps.weight);
    const double change = relax_weights(ps, f);
    for (std::size_t p = 0; p < ps.size(); ++p) {
      const double target = ps.concentration[p] * ps.volume(p);
      EXPECT_NEAR(ps.weight[p], w0[p] + f * (target - w0[p]), 1e-18) << "f = " << f;
    }
    EXPECT_NEAR(compensated_total(ps.weight) - before, change, 1e-17);
    if (f == 0) {
      EXPECT_EQ(ps.weight, w0);
      EXPECT_EQ(change, 0.0);
    }
  }
  // Repeated steps with f = 0.5 converge geometrically to the target.
  auto ps = grown_particles();
  for (int n = 0; n < 60; ++n) relax_weights(ps, 0.5);
  for (std::size_t p = 0; p < ps.size(); ++p)
    EXPECT_NEAR(ps.weight[p], ps.concentration[p] * ps.volume(p), 1e-18);
}

// The accuracy ordering the method predicts (docs/method.md §3): on the swirl with a gradient
// divergence error, at t = T/2 (the flow reverses afterwards and undoes most errors), the
// relaxed weights are closer to the exact solution of the divergence-free problem than the
// frozen ones. Same set-up as `partrans verify`'s swirl, at 64 particles per axis.
TEST(Relaxation, BeatsFrozenWeightsAtHalfPeriodOnASwirlWithAGradientError) {
  const double T = 1.5;
  const Swirl swirl(T);
  const GradientPerturbation<2> field(swirl, 0.05, 4, [T](double t) { return std::cos(std::numbers::pi * t / T); });
  const Profile<2> bell{ProfileShape::cosine_bell, {0.5, 0.75}, 0.15, 1.0};
  const std::size_t n = 64;
  const double h = 1.0 / n;
  ParticleStore<2> ps;
  seed_lattice<2>(ps, swirl.domain(), h, bell);
  TransportOptions opt;
  opt.method = Method::relax;
  Transport<2> tr(field, std::move(ps), opt);
  const std::size_t steps = 192;  // dt = T / 192: CFL 0.5 on the particle spacing
  const double dt = T / double(steps);
  for (std::size_t s = 0; s < steps / 2; ++s) tr.step(double(s) * dt, dt);

  const Grid<2> grid = Grid<2>::uniform(swirl.domain(), {101, 101});
  const auto exact = trace_back_reference<2>(swirl, bell, GridTargets<2>{grid}, 0.0, 0.5 * T, T / 2000);
  ReconstructionOptions<2> ro;
  ro.epsilon = 1.5 * h;
  ro.method = Method::relax;
  const double relaxed = error_norms(reconstruct<2>(tr.particles(), GridTargets<2>{grid}, ro).concentration, exact).l2;
  ParticleStore<2> frozen = tr.particles();
  for (std::size_t p = 0; p < frozen.size(); ++p) frozen.weight[p] = frozen.concentration[p] * frozen.nominal_volume[p];
  ro.method = Method::plain;
  const double plain = error_norms(reconstruct<2>(frozen, GridTargets<2>{grid}, ro).concentration, exact).l2;
  // Measured: plain 0.2415, relax 0.1741 (ratio 0.72).
  EXPECT_LT(relaxed, 0.8 * plain) << "plain " << plain << ", relax " << relaxed;
  EXPECT_GT(plain, 0.2);  // the error is really there
}
