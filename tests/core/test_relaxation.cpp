// Weight relaxation (relaxation.hpp): Gamma_p moves the fraction f of the way to c_p V_p, and
// the returned change is the change of the total weight.
#include <gtest/gtest.h>

#include <cmath>

#include "partrans/core/mass_ledger.hpp"
#include "partrans/core/relaxation.hpp"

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
