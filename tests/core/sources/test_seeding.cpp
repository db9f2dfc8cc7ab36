// Lattice seeding (seeding.hpp): particle count, positions at cell centres, volumes and
// weights, rounding of the spacing, skipping zeros, and rejection of bad input with messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "partrans/core/integrate/mass_ledger.hpp"
#include "partrans/core/sources/seeding.hpp"

using namespace partrans;
using ::testing::HasSubstr;

TEST(SeedLattice, CountPositionsAndVolumes2D) {
  ParticleStore<2> ps;
  const Box<2> region{{-1, 0}, {1, 0.5}};
  seed_lattice<2>(ps, region, 0.1, [](const Vec<2>& x) { return 1 + x[0]; });
  ASSERT_EQ(ps.size(), 20u * 5u);
  for (std::size_t p = 0; p < ps.size(); ++p) {
    EXPECT_NEAR(ps.nominal_volume[p], 0.01, 1e-16);
    EXPECT_NEAR(ps.volume(p), 0.01, 1e-16);  // V_p starts at v_p
    EXPECT_EQ(ps.concentration[p], 1 + ps.position[0][p]);
    EXPECT_EQ(ps.weight[p], ps.concentration[p] * ps.nominal_volume[p]);
    EXPECT_EQ(ps.id[p], p);
    // Cell centres: (i + 1/2) h from the lower corner.
    for (int a = 0; a < 2; ++a) {
      const double s = (ps.position[a][p] - region.lower[a]) / 0.1 - 0.5;
      EXPECT_NEAR(s, std::round(s), 1e-12);
      EXPECT_TRUE(region.contains(ps.point(p)));
    }
  }
  // The volumes tile the region, and the mass is the midpoint rule of c (exact: linear c).
  EXPECT_NEAR(compensated_total(ps.nominal_volume), region.measure(), 1e-14);
  EXPECT_NEAR(compensated_total(ps.weight), 1.0, 1e-14);
}

TEST(SeedLattice, SpacingRoundsToWholeCellsPerAxis3D) {
  // 1 / 0.3 rounds to 3 cells (h = 1/3), 0.5 / 0.3 to 2 (h = 0.25), 0.1 / 0.3 to 1 (minimum).
  const Box<3> region{{0, 0, 0}, {1, 0.5, 0.1}};
  EXPECT_EQ(lattice_shape<3>(region, 0.3), (std::array<std::size_t, 3>{3, 2, 1}));
  ParticleStore<3> ps;
  seed_lattice<3>(ps, region, 0.3, [](const Vec<3>&) { return 2.0; });
  ASSERT_EQ(ps.size(), 6u);
  for (std::size_t p = 0; p < ps.size(); ++p) EXPECT_NEAR(ps.nominal_volume[p], 0.1 / 3 * 0.25, 1e-16);
  EXPECT_NEAR(compensated_total(ps.weight), 2 * region.measure(), 1e-15);
}

TEST(SeedLattice, AppendsAndSkipsZerosOnRequest) {
  ParticleStore<1> ps;
  ps.add({5}, 1, 1);
  auto half = [](const Vec<1>& x) { return x[0] < 0.5 ? 0.0 : 1.0; };
  seed_lattice<1>(ps, {{0}, {1}}, 0.1, half, /*skip_zero=*/true);
  ASSERT_EQ(ps.size(), 1u + 5u);
  for (std::size_t p = 1; p < ps.size(); ++p) {
    EXPECT_GT(ps.position[0][p], 0.5);
    EXPECT_EQ(ps.id[p], p);  // ids continue after existing particles
  }
  seed_lattice<1>(ps, {{0}, {1}}, 0.1, half);  // kept by default (rsf needs them)
  EXPECT_EQ(ps.size(), 1u + 5u + 10u);
}

TEST(SeedLattice, NonFiniteConcentrationRejectedWithPosition) {
  ParticleStore<2> ps;
  auto bad = [](const Vec<2>& x) {
    return (x[0] > 0.6 && x[1] > 0.2) ? std::numeric_limits<double>::quiet_NaN() : 1.0;
  };
  try {
    seed_lattice<2>(ps, {{0, 0}, {1, 1}}, 0.25, bad);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    // First offending cell in lattice order: x = 0.625, y = 0.375.
    EXPECT_THAT(e.what(), ::testing::StartsWith("seed: "));
    EXPECT_THAT(e.what(), HasSubstr("nan"));
    EXPECT_THAT(e.what(), HasSubstr("(0.625, 0.375)"));
    EXPECT_THAT(e.what(), HasSubstr("expected a finite value"));
  }
  EXPECT_THROW(seed_lattice<2>(ps, {{0, 0}, {1, 1}}, 0.25,
                               [](const Vec<2>&) { return std::numeric_limits<double>::infinity(); }),
               InputError);
}

TEST(SeedLattice, RejectsBadSpacingAndEmptyRegion) {
  ParticleStore<2> ps;
  auto one = [](const Vec<2>&) { return 1.0; };
  try {
    seed_lattice<2>(ps, {{0, 0}, {1, 1}}, 0, one);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("seed: spacing must be positive"));
  }
  try {
    seed_lattice<2>(ps, {{0, 0.5}, {1, 0.5}}, 0.1, one);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("seed: region is empty along y"));
  }
  EXPECT_TRUE(ps.empty());
}
