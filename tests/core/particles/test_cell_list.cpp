// Cell list (cell_list.hpp): the particles within a radius found through the bins are exactly
// those a brute-force search finds, in 1D, 2D and 3D, for clustered and degenerate clouds and
// for queries outside the cloud; each particle is visited once, in a fixed order; a list
// rebuilt in place bins as a new one does.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "partrans/core/particles/cell_list.hpp"

using namespace partrans;

namespace {

template <int D>
struct Cloud {
  std::array<std::vector<double>, D> x;
  ConstPoints<D> view() const {
    ConstPoints<D> v;
    for (int a = 0; a < D; ++a) v.axis[a] = x[a].data();
    v.size = x[0].size();
    return v;
  }
  Vec<D> point(std::size_t p) const {
    Vec<D> y;
    for (int a = 0; a < D; ++a) y[a] = x[a][p];
    return y;
  }
};

/// Uniform points in [0,1]^D, or (clustered) half of them in a small ball around 0.3.
template <int D>
Cloud<D> random_cloud(std::size_t n, bool clustered, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1), small(-0.01, 0.01);
  Cloud<D> c;
  for (std::size_t p = 0; p < n; ++p)
    for (int a = 0; a < D; ++a) c.x[a].push_back(clustered && p % 2 ? 0.3 + small(rng) : u(rng));
  return c;
}

/// Compares the cell list with brute force at `queries` random points of [-0.2, 1.2]^D.
template <int D>
void check_against_brute_force(const Cloud<D>& cloud, double cell, double radius, int queries, std::mt19937& rng) {
  const CellList<D> cl(cloud.view(), cell);
  EXPECT_GE(cl.cell_size(), cell);
  std::uniform_real_distribution<double> u(-0.2, 1.2);
  const std::size_t n = cloud.x[0].size();
  for (int q = 0; q < queries; ++q) {
    Vec<D> y;
    for (auto& v : y) v = u(rng);
    if (q == 0) y = cloud.point(0);  // a query on a particle
    std::vector<std::size_t> visited;
    cl.for_each_near(y, radius, [&](std::size_t p) { visited.push_back(p); });
    // No particle visited twice.
    std::set<std::size_t> seen(visited.begin(), visited.end());
    ASSERT_EQ(seen.size(), visited.size());
    std::set<std::size_t> found, brute;
    for (std::size_t p : visited)
      if (norm(cloud.point(p) - y) <= radius) found.insert(p);
    for (std::size_t p = 0; p < n; ++p)
      if (norm(cloud.point(p) - y) <= radius) brute.insert(p);
    ASSERT_EQ(found, brute) << "query " << q;
    // A second query visits the same particles in the same order (sums are reproducible).
    std::vector<std::size_t> again;
    cl.for_each_near(y, radius, [&](std::size_t p) { again.push_back(p); });
    ASSERT_EQ(again, visited);
  }
}

}  // namespace

template <class T>
class CellListVsBruteForce : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 1>, std::integral_constant<int, 2>,
                              std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(CellListVsBruteForce, Dims);

TYPED_TEST(CellListVsBruteForce, UniformCloud) {
  constexpr int D = TypeParam::value;
  std::mt19937 rng(123 + D);
  const auto cloud = random_cloud<D>(2000, false, rng);
  for (double r : {0.01, 0.05, 0.2}) check_against_brute_force<D>(cloud, r, r, 300, rng);
  // A radius larger than the cells (the caller may query farther than it binned for).
  check_against_brute_force<D>(cloud, 0.05, 0.17, 100, rng);
}

TYPED_TEST(CellListVsBruteForce, ClusteredCloudWithEnlargedCells) {
  constexpr int D = TypeParam::value;
  std::mt19937 rng(456 + D);
  const auto cloud = random_cloud<D>(500, true, rng);
  // Tiny cells would mean far more cells than points: the list enlarges them, results stay.
  const CellList<D> cl(cloud.view(), 1e-5);
  EXPECT_GT(cl.cell_size(), 1e-5);
  check_against_brute_force<D>(cloud, 1e-5, 0.003, 200, rng);
  check_against_brute_force<D>(cloud, 0.004, 0.004, 200, rng);
}

TEST(CellList, DegenerateClouds) {
  std::mt19937 rng(9);
  // All points identical: zero extent on every axis.
  Cloud<3> same;
  for (int p = 0; p < 20; ++p)
    for (int a = 0; a < 3; ++a) same.x[a].push_back(0.5);
  check_against_brute_force<3>(same, 0.1, 0.1, 100, rng);
  // Points on a line in 2D.
  Cloud<2> line;
  for (int p = 0; p < 200; ++p) line.x[0].push_back(p / 200.0), line.x[1].push_back(0.25);
  check_against_brute_force<2>(line, 0.02, 0.03, 200, rng);
}

TEST(CellList, EmptyCloudVisitsNothing) {
  Cloud<2> empty;
  const CellList<2> cl(empty.view(), 0.1);
  int calls = 0;
  cl.for_each_near({0, 0}, 1.0, [&](std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(CellList, RejectsNonPositiveCellSize) {
  Cloud<1> c;
  c.x[0] = {0, 1};
  try {
    CellList<1> cl(c.view(), 0);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("CellList: cell size must be positive"));
  }
}

// A list rebuilt in place over a larger, a smaller, a clustered, a degenerate and an empty
// cloud in turn bins each as a new list does: the same cell size and, at every query, the
// same particles in the same order.
TEST(CellList, RebuildBinsAsANewList) {
  std::mt19937 rng(10);
  Cloud<2> same;
  for (int p = 0; p < 20; ++p) same.x[0].push_back(0.5), same.x[1].push_back(0.5);
  const std::vector<Cloud<2>> clouds{random_cloud<2>(3000, false, rng), random_cloud<2>(200, false, rng),
                                     random_cloud<2>(1000, true, rng), same, Cloud<2>{}};
  CellList<2> rebuilt;
  std::uniform_real_distribution<double> u(-0.2, 1.2);
  for (const Cloud<2>& cloud : clouds) {
    for (double cell : {0.05, 1e-5}) {
      rebuilt.rebuild(cloud.view(), cell);
      const CellList<2> fresh(cloud.view(), cell);
      EXPECT_EQ(rebuilt.cell_size(), fresh.cell_size());
      for (int q = 0; q < 100; ++q) {
        const Vec<2> y{u(rng), u(rng)};
        std::vector<std::size_t> a, b;
        rebuilt.for_each_near(y, 0.1, [&](std::size_t p) { a.push_back(p); });
        fresh.for_each_near(y, 0.1, [&](std::size_t p) { b.push_back(p); });
        ASSERT_EQ(a, b) << "cloud of " << cloud.x[0].size() << ", query " << q;
      }
    }
  }
}
