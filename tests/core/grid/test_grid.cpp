// Structured grids (grid.hpp): axis construction and validation, cell location, index order.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "partrans/core/grid/grid.hpp"

using namespace partrans;
using ::testing::HasSubstr;

TEST(Axis, UniformNodesSpacingAndExactEnds) {
  const Axis a = Axis::uniform(-0.3, 1.7, 11);
  ASSERT_EQ(a.size(), 11u);
  EXPECT_TRUE(a.is_uniform());
  EXPECT_DOUBLE_EQ(a.spacing(), 0.2);
  EXPECT_EQ(a.first(), -0.3);
  EXPECT_EQ(a.last(), 1.7);  // set exactly, not accumulated
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a.node(i), -0.3 + 0.2 * double(i), 1e-15);
}

TEST(Axis, FromNodesDetectsUniformSpacing) {
  EXPECT_TRUE(Axis::from_nodes({0, 0.5, 1.0, 1.5}).is_uniform());
  const Axis r = Axis::from_nodes({0, 0.1, 0.5, 1.5});
  EXPECT_FALSE(r.is_uniform());
  EXPECT_DOUBLE_EQ(r.spacing(), 0.5);  // mean spacing
}

TEST(Axis, RejectsBadInputWithMessage) {
  try {
    Axis::from_nodes({0, 1, 1, 2});
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("strictly increasing"));
    EXPECT_THAT(e.what(), HasSubstr("node 2"));
  }
  EXPECT_THROW(Axis::from_nodes({1.0}), ConfigError);
  EXPECT_THROW(Axis::uniform(0, 1, 1), ConfigError);
  EXPECT_THROW(Axis::uniform(1, 0, 5), ConfigError);
}

// Property: cell(x) brackets x for points inside, on uniform and rectilinear axes alike, and
// clamps points outside (and NaN) to the end cells.
TEST(Axis, CellBracketsThePoint) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> gap(0.2, 1.8), u(0, 1);
  std::vector<double> nodes{-1};
  for (int i = 0; i < 40; ++i) nodes.push_back(nodes.back() + 0.05 * gap(rng));
  for (const Axis& a : {Axis::uniform(-1, 1, 41), Axis::from_nodes(nodes)}) {
    const double tol = 1e-12;
    for (int trial = 0; trial < 2000; ++trial) {
      const double x = a.first() + u(rng) * (a.last() - a.first());
      const std::size_t i = a.cell(x);
      ASSERT_LE(i, a.size() - 2);
      EXPECT_LE(a.node(i), x + tol);
      EXPECT_GE(a.node(i + 1), x - tol);
    }
    for (std::size_t k = 0; k < a.size(); ++k) {  // nodes themselves
      const std::size_t i = a.cell(a.node(k));
      EXPECT_LE(a.node(i), a.node(k) + tol);
      EXPECT_GE(a.node(i + 1), a.node(k) - tol);
    }
    EXPECT_EQ(a.cell(a.first() - 10), 0u);
    EXPECT_EQ(a.cell(a.last() + 10), a.size() - 2);
    EXPECT_LE(a.cell(std::nan("")), a.size() - 2);  // a valid cell, whichever
  }
}

TEST(Grid, IndexOrderIsXFastestAndRoundTrips) {
  const Grid<3> g = Grid<3>::uniform({{0, 0, 0}, {1, 2, 3}}, {3, 4, 5});
  EXPECT_EQ(g.node_count(), 60u);
  EXPECT_EQ(g.linear_index({1, 0, 0}), 1u);
  EXPECT_EQ(g.linear_index({0, 1, 0}), 3u);
  EXPECT_EQ(g.linear_index({0, 0, 1}), 12u);
  for (std::size_t k = 0; k < g.node_count(); ++k) {
    const auto ijk = g.multi_index(k);
    EXPECT_EQ(g.linear_index(ijk), k);
    const Vec<3> x = g.node(k);
    for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(x[a], g.axis(a).node(ijk[a]));
  }
}

TEST(Grid, BoundsShapeAndUniformity) {
  const Grid<2> g({Axis::uniform(-1, 1, 5), Axis::from_nodes({0, 0.1, 0.4, 2})});
  EXPECT_FALSE(g.is_uniform());
  EXPECT_EQ(g.shape(), (std::array<std::size_t, 2>{5, 4}));
  const Box<2> b = g.bounds();
  EXPECT_EQ(b.lower, (Vec<2>{-1, 0}));
  EXPECT_EQ(b.upper, (Vec<2>{1, 2}));
  EXPECT_DOUBLE_EQ(b.measure(), 4.0);
  EXPECT_TRUE(b.contains({1, 2}));  // closed box
  EXPECT_FALSE(b.contains({1.0000001, 1}));
  EXPECT_FALSE(b.contains({std::nan(""), 1}));
  EXPECT_TRUE(Grid<2>::uniform(b, {3, 3}).is_uniform());
}
