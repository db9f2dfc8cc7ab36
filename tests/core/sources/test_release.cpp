// Releases inside the domain (release.hpp): the schedule's amounts are exact integrals of the
// piecewise-constant rate; a rate release adds exactly its amount to the particles in reach,
// in proportion to their share, and books it; a concentration release holds c inside; an
// amount with no particle in reach is reported, not lost silently; bad releases are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "partrans/core/integrate/mass_ledger.hpp"
#include "partrans/core/integrate/transport.hpp"
#include "partrans/core/sources/release.hpp"
#include "partrans/core/sources/seeding.hpp"
#include "partrans/core/verify/analytic_flows.hpp"

using namespace partrans;

TEST(ReleaseSchedule, AmountsAreExactIntegrals) {
  const ReleaseSchedule s{{1.0, 2.0, 4.0}, {3.0, 0.5, 0.0}};
  EXPECT_DOUBLE_EQ(s.amount(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(s.amount(0.5, 1.5), 1.5);
  EXPECT_DOUBLE_EQ(s.amount(1.5, 3.0), 1.5 + 0.5);
  EXPECT_DOUBLE_EQ(s.amount(0, 10), 3.0 + 1.0);
  EXPECT_EQ(s.rate_at(0.9), 0.0);
  EXPECT_EQ(s.rate_at(2.0), 0.5);
  EXPECT_TRUE(s.active(3.9, 4.1));
  EXPECT_FALSE(s.active(4.0, 5.0));
  EXPECT_DOUBLE_EQ(ReleaseSchedule::from(1.0, 2.0).amount(0, 4), 6.0);  // no end
  const auto b = ReleaseSchedule::between(0.2, 0.7, 2.0);
  double total = 0;
  for (int k = 0; k < 10; ++k) total += b.amount(0.1 * k, 0.1 * (k + 1));
  EXPECT_NEAR(total, 1.0, 1e-15);
}

TEST(Release, RateReleaseAddsExactlyItsAmountNearThePoint) {
  ParticleStore<2> ps;
  seed_lattice<2>(ps, {{0, 0}, {1, 1}}, 0.02, [](const Vec<2>&) { return 0.1; });
  const ParticleStore<2> before = ps;
  Release<2> point;
  point.center = {0.4, 0.6};
  point.radius = 0.03;
  point.schedule = ReleaseSchedule::between(0, 1, 2.5);
  point.label = "source[0]";
  MassLedger ledger;
  const auto r = apply_releases<2>({point}, 0.0, 0.1, ps, ledger);
  EXPECT_NEAR(r.released, 0.25, 1e-15);
  EXPECT_NEAR(ledger.injected.value(), 0.25, 1e-15);
  double added = 0;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    const double dm = ps.weight[p] - before.weight[p];
    added += dm;
    if (norm(ps.point(p) - point.center) >= 2 * point.radius) {
      EXPECT_EQ(dm, 0.0);
    }
    EXPECT_NEAR(ps.concentration[p], ps.weight[p] / ps.volume(p), 1e-12);
  }
  EXPECT_NEAR(added, 0.25, 1e-14);
  EXPECT_EQ(r.unreleased, 0.0);
}

TEST(Release, BoxAndSphereShareByVolume) {
  ParticleStore<3> ps;
  seed_lattice<3>(ps, {{0, 0, 0}, {1, 1, 1}}, 0.1, [](const Vec<3>&) { return 0.0; });
  for (const auto shape : {ReleaseShape::box, ReleaseShape::sphere}) {
    ParticleStore<3> q = ps;
    Release<3> r;
    r.shape = shape;
    r.center = {0.5, 0.5, 0.5};
    r.size = {0.4, 0.4, 0.4};
    r.radius = 0.25;
    r.schedule = ReleaseSchedule::between(0, 1, 1.0);
    r.label = "box";
    MassLedger ledger;
    apply_releases<3>({r}, 0.0, 0.5, q, ledger);
    double inside = 0, in_mass = 0;
    for (std::size_t p = 0; p < q.size(); ++p)
      if (r.reaches(q.point(p))) {
        inside += 1;
        in_mass += q.weight[p];
      } else {
        EXPECT_EQ(q.weight[p], 0.0);
      }
    ASSERT_GT(inside, 0);
    for (std::size_t p = 0; p < q.size(); ++p)
      if (r.reaches(q.point(p))) {
        EXPECT_NEAR(q.weight[p], 0.5 / inside, 1e-15);  // equal volumes
      }
    EXPECT_NEAR(in_mass, 0.5, 1e-14);
  }
}

TEST(Release, ConcentrationReleaseHoldsTheConcentrationAndBooksTheChange) {
  ParticleStore<2> ps;
  seed_lattice<2>(ps, {{0, 0}, {1, 1}}, 0.05, [](const Vec<2>& x) { return x[0]; });
  const double total_before = compensated_total(ps.weight);
  Release<2> r;
  r.shape = ReleaseShape::sphere;
  r.center = {0.5, 0.5};
  r.radius = 0.2;
  r.holds_concentration = true;
  r.concentration = 2.0;
  r.schedule = ReleaseSchedule::between(0, 1, 1.0);
  r.label = "reservoir";
  MassLedger ledger;
  apply_releases<2>({r}, 0.0, 0.1, ps, ledger);
  for (std::size_t p = 0; p < ps.size(); ++p)
    if (r.reaches(ps.point(p))) {
      EXPECT_EQ(ps.concentration[p], 2.0);
    }
  EXPECT_NEAR(compensated_total(ps.weight) - total_before, ledger.injected.value(), 1e-14);
  // Inactive after its stop time: nothing changes.
  const ParticleStore<2> held = ps;
  apply_releases<2>({r}, 1.0, 0.1, ps, ledger);
  EXPECT_EQ(ps.weight, held.weight);
}

TEST(Release, AnAmountWithNoParticleInReachIsReported) {
  ParticleStore<2> ps;
  ps.add({0.9, 0.9}, 0.01, 0.0);
  Release<2> r;
  r.center = {0.1, 0.1};
  r.radius = 0.01;
  r.schedule = ReleaseSchedule::between(0, 1, 1.0);
  r.label = "source[3]";
  MassLedger ledger;
  const auto rep = apply_releases<2>({r}, 0.0, 0.2, ps, ledger);
  EXPECT_DOUBLE_EQ(rep.unreleased, 0.2);
  EXPECT_EQ(rep.first_unreleased, "source[3]");
  EXPECT_EQ(ledger.injected.value(), 0.0);
  EXPECT_EQ(ps.weight[0], 0.0);
}

TEST(Release, TransportAppliesReleasesAndTheLedgerCloses) {
  const UniformFlow<2> flow({{0, 0}, {1, 1}}, {0.0, 0.0});
  ParticleStore<2> ps;
  seed_lattice<2>(ps, flow.domain(), 0.05, [](const Vec<2>&) { return 0.0; });
  Transport<2> tr(flow, std::move(ps), TransportOptions{});
  Release<2> r;
  r.center = {0.5, 0.5};
  r.radius = 0.06;
  r.schedule = ReleaseSchedule{{0.0, 0.3}, {1.0, 4.0}};
  r.label = "source[0]";
  tr.set_releases({r});
  for (int k = 0; k < 5; ++k) tr.step(0.1 * k, 0.1);
  EXPECT_NEAR(tr.ledger().injected.value(), 0.3 * 1.0 + 0.2 * 4.0, 1e-14);
  EXPECT_NEAR(tr.ledger().residual(), 0.0, 1e-15);
}

TEST(Release, BadReleasesAreRefused) {
  Release<2> r;
  r.label = "source[1]";
  r.radius = 0;
  EXPECT_THROW(r.check(), ConfigError);
  r.radius = 0.1;
  r.schedule = ReleaseSchedule::between(0, 1, -1.0);
  EXPECT_THROW(r.check(), ConfigError);
  r.schedule = ReleaseSchedule::between(0, 1, NAN);
  EXPECT_THROW(r.check(), ConfigError);
  r.schedule = ReleaseSchedule{{1.0, 0.5}, {1.0, 1.0}};
  EXPECT_THROW(r.check(), ConfigError);
  r.schedule = ReleaseSchedule::between(0, 1, 1.0);
  EXPECT_NO_THROW(r.check());
}
