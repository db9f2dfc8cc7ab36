// Nodes without data: a field with a validity mask gives NaN where its stencil touches them
// (grid_field.hpp), the transport removes such particles into the ledger's `invalid`
// account, and fill_invalid (invalid_data.hpp) fills holes from the valid data.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/field/invalid_data.hpp"
#include "partrans/core/sources/seeding.hpp"
#include "partrans/core/integrate/transport.hpp"

using namespace partrans;
using ::testing::HasSubstr;

namespace {

const Box<2> kBox{{0, 0}, {1, 1}};

/// u = (1 + x + 2y, 0.5 - y) sampled on a 11 x 11 grid.
std::vector<Snapshot> linear_snapshot(const Grid<2>& grid) {
  Snapshot s{0.0, std::vector<double>(grid.node_count() * 2)};
  for (std::size_t k = 0; k < grid.node_count(); ++k) {
    const auto x = grid.node(k);
    s.values[2 * k] = 1 + x[0] + 2 * x[1];
    s.values[2 * k + 1] = 0.5 - x[1];
  }
  return {s};
}

}  // namespace

TEST(InvalidData, NaNOnlyWhereTheStencilTouchesAnInvalidNode) {
  const Grid<2> grid = Grid<2>::uniform(kBox, {11, 11});
  auto snaps = linear_snapshot(grid);
  ValidityMask valid(grid.node_count(), 1);
  const std::size_t hole = grid.linear_index({5, 5});  // the node at (0.5, 0.5)
  valid[hole] = 0;
  snaps[0].values[2 * hole] = std::numeric_limits<double>::quiet_NaN();  // allowed at invalid nodes
  const GridVelocityField<2> f(grid, snaps, Interpolation::linear, {}, "masked", valid);
  Vec<2> u;
  std::array<double, 4> g;
  f.sample(0, {0.45, 0.55}, u, g);  // a cell with the hole as a corner
  EXPECT_TRUE(std::isnan(u[0]) && std::isnan(u[1]) && std::isnan(g[0]));
  f.sample(0, {0.25, 0.35}, u, g);  // far from it: exact (bilinear reproduces linear)
  EXPECT_NEAR(u[0], 1 + 0.25 + 0.7, 1e-14);
  EXPECT_NEAR(u[1], 0.5 - 0.35, 1e-14);
  f.sample(0, {0.6, 0.3}, u, g);  // a cell two rows below the hole
  EXPECT_TRUE(std::isfinite(u[0]));
  // A NaN at a node marked valid is still an error, naming the node.
  snaps[0].values[2 * grid.linear_index({2, 3})] = std::numeric_limits<double>::quiet_NaN();
  try {
    GridVelocityField<2>(grid, snaps, Interpolation::linear, {}, "masked", valid);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("masked: non-finite velocity (component x) in snapshot 0 at node 35"));
  }
}

TEST(InvalidData, ParticlesReachingNoDataAreRemovedAndBooked) {
  // A uniform flow in +x through a grid whose column x = 0.7 has no data: every particle
  // that gets there is removed into `invalid`, none leaves through x = 1.
  const Grid<2> grid = Grid<2>::uniform(kBox, {11, 11});
  Snapshot s{0.0, std::vector<double>(grid.node_count() * 2, 0.0)};
  ValidityMask valid(grid.node_count(), 1);
  for (std::size_t k = 0; k < grid.node_count(); ++k) {
    s.values[2 * k] = 1.0;
    if (grid.multi_index(k)[0] == 7) valid[k] = 0;
  }
  const GridVelocityField<2> f(grid, {s}, Interpolation::linear, {}, "column", valid);
  ParticleStore<2> ps;
  seed_lattice<2>(ps, Box<2>{{0.0, 0.0}, {0.5, 1.0}}, 0.05, [](const Vec<2>& x) { return 1 + x[1]; });
  Transport<2> tr(f, std::move(ps), {});
  for (int n = 0; n < 100; ++n) tr.step(n * 0.01, 0.01);
  const auto& l = tr.ledger();
  EXPECT_NEAR(l.invalid.value(), l.initial, 1e-12);  // all of it met the column
  EXPECT_EQ(l.outflow.value(), 0.0);
  EXPECT_LE(std::abs(l.residual()), 1e-14 * l.scale());
  EXPECT_EQ(tr.particles().size(), 0u);
}

TEST(InvalidData, FillIsExactForAnIsolatedHoleInALinearField) {
  const Grid<2> grid = Grid<2>::uniform(kBox, {11, 11});
  auto snaps = linear_snapshot(grid);
  const auto exact = snaps[0].values;
  ValidityMask valid(grid.node_count(), 1);
  for (auto ij : {std::array<std::size_t, 2>{3, 4}, {7, 7}}) {
    const std::size_t k = grid.linear_index(ij);
    valid[k] = 0;
    snaps[0].values[2 * k] = snaps[0].values[2 * k + 1] = std::numeric_limits<double>::quiet_NaN();
  }
  EXPECT_EQ(fill_invalid<2>(grid, snaps, valid, "holes"), 1u);
  for (std::size_t k = 0; k < exact.size(); ++k) EXPECT_NEAR(snaps[0].values[k], exact[k], 1e-14);
}

TEST(InvalidData, FillReachesEveryNodeOfALargeHoleAndRefusesAnEmptyField) {
  const Grid<3> grid = Grid<3>::uniform({{0, 0, 0}, {1, 1, 1}}, {9, 9, 9});
  std::vector<Snapshot> snaps{{0.0, std::vector<double>(grid.node_count() * 3, 2.0)}};
  ValidityMask valid(grid.node_count(), 1);
  for (std::size_t k = 0; k < grid.node_count(); ++k) {
    const auto ijk = grid.multi_index(k);
    if (ijk[0] < 6 && ijk[1] < 6) valid[k] = 0;  // a big block at one corner
  }
  const std::size_t layers = fill_invalid<3>(grid, snaps, valid, "block");
  EXPECT_GE(layers, 6u);
  for (double v : snaps[0].values) EXPECT_DOUBLE_EQ(v, 2.0);  // a constant field stays constant
  const ValidityMask none(grid.node_count(), 0);
  EXPECT_THROW(fill_invalid<3>(grid, snaps, none, "empty"), InputError);
}
