// Domain boundaries (boundaries.hpp): periodic axes wrap positions into the domain, other
// axes remove what left and book its weight as outflow, keeping the order of the rest.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "partrans/core/particles/boundaries.hpp"

using namespace partrans;

TEST(ApplyBoundaries, PeriodicAxesWrap) {
  const Box<2> box{{-1, 0}, {1, 2}};  // period 2 along x
  ParticleStore<2> ps;
  const double xs[] = {1.1, -1.3, 5.5, -6.25, 0.3, 1.0, -1.0};
  const double wrapped[] = {-0.9, 0.7, -0.5, -0.25, 0.3, -1.0, -1.0};
  for (double x : xs) ps.add({x, 1.0}, 0.1, 1);
  MassLedger ledger;
  std::vector<char> keep;
  EXPECT_EQ(apply_boundaries<2>(ps, box, {true, false}, ledger, keep), 0u);
  ASSERT_EQ(ps.size(), 7u);
  for (std::size_t p = 0; p < ps.size(); ++p) {
    EXPECT_NEAR(ps.position[0][p], wrapped[p], 1e-14) << "x = " << xs[p];
    EXPECT_GE(ps.position[0][p], -1.0);
    EXPECT_LT(ps.position[0][p], 1.0);  // upper face maps to the lower one
  }
  EXPECT_EQ(ps.position[0][4], 0.3);  // inside: untouched, bit for bit
  EXPECT_EQ(ledger.outflow.value(), 0.0);
}

TEST(ApplyBoundaries, RemovalIsBookedAsOutflow) {
  const Box<3> box{{0, 0, 0}, {1, 1, 1}};
  ParticleStore<3> ps;
  // Inside, on a face (closed box: kept), outside on each axis, NaN.
  const Vec<3> pts[] = {{0.5, 0.5, 0.5}, {1.0, 0.0, 0.5}, {1.01, 0.5, 0.5}, {0.5, -1e-12, 0.5},
                        {0.2, 0.3, 7},   {0.1, 0.9, 0.9}, {std::nan(""), 0.5, 0.5}};
  const bool inside[] = {true, true, false, false, false, true, false};
  double removed_mass = 0, nan_mass = 0;
  for (int k = 0; k < 7; ++k) {
    ps.add(pts[k], 0.01 * (k + 1), 2.0 + k);
    if (k == 6) nan_mass = ps.weight.back();  // no data there: booked as invalid, not outflow
    else if (!inside[k]) removed_mass += ps.weight.back();
  }
  MassLedger ledger;
  ledger.outflow.add(0.125);  // accumulates across steps
  std::vector<char> keep;
  EXPECT_EQ(apply_boundaries<3>(ps, box, {false, false, false}, ledger, keep), 4u);
  EXPECT_NEAR(ledger.outflow.value(), 0.125 + removed_mass, 1e-16);
  EXPECT_NEAR(ledger.invalid.value(), nan_mass, 1e-16);
  ASSERT_EQ(ps.size(), 3u);
  EXPECT_EQ(ps.id, (std::vector<std::uint64_t>{0, 1, 5}));  // order kept
  EXPECT_EQ(ps.point(1), pts[1]);
}

TEST(ApplyBoundaries, MixedPeriodicAndOpenAxes) {
  // Periodic in x, open in y: a particle out in x and in y is removed (and not wrapped into
  // a kept state); one out only in x is wrapped and kept.
  const Box<2> box{{0, 0}, {1, 1}};
  ParticleStore<2> ps;
  ps.add({1.2, 0.5}, 0.1, 1);
  ps.add({1.2, 1.5}, 0.1, 3);
  MassLedger ledger;
  std::vector<char> keep;
  EXPECT_EQ(apply_boundaries<2>(ps, box, {true, false}, ledger, keep), 1u);
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_NEAR(ps.position[0][0], 0.2, 1e-15);
  EXPECT_NEAR(ledger.outflow.value(), 0.3, 1e-16);
}
