// A field degraded as PIV degrades it (synthetic_measurement.hpp): the window is a centred
// top-hat (a linear field is unchanged away from the faces for odd and even widths, a sine
// is damped by the top-hat's transfer function), the stride keeps the right nodes and grid,
// and the lost vectors are drawn at the asked fraction, reproducibly, for any thread count.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <omp.h>

#include "partrans/core/verify/synthetic_measurement.hpp"

using namespace partrans;
using ::testing::HasSubstr;

namespace {

/// One snapshot of f(x) at the nodes of `grid`.
template <int D, class F>
std::vector<Snapshot> sampled(const Grid<D>& grid, F f) {
  Snapshot s{0.0, std::vector<double>(grid.node_count() * D)};
  for (std::size_t node = 0; node < grid.node_count(); ++node) {
    const Vec<D> u = f(grid.node(node));
    for (int c = 0; c < D; ++c) s.values[node * D + c] = u[c];
  }
  return {s};
}

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(WindowAverage, LinearFieldIsUnchangedAwayFromTheFacesForOddAndEvenWidths) {
  const Grid<3> grid = Grid<3>::uniform({{0, -1, 0}, {2, 1, 1}}, {21, 17, 13});
  const auto linear = [](const Vec<3>& x) { return Vec<3>{1 + 2 * x[0] - x[1] + 0.5 * x[2], 3 * x[1], -x[0] + x[2]}; };
  for (std::size_t width : {2, 3, 4, 5}) {
    auto snaps = sampled<3>(grid, linear);
    window_average<3>(grid, snaps, width);
    // A shift by half a spacing (a moving average over an even count of nodes) would move
    // each value by half a spacing times the gradient: 0.05 and more here.
    const std::size_t half = width / 2;
    std::size_t checked = 0;
    for (std::size_t node = 0; node < grid.node_count(); ++node) {
      const auto ijk = grid.multi_index(node);
      bool inside = true;
      for (int a = 0; a < 3; ++a) inside = inside && ijk[a] >= half && ijk[a] + half < grid.shape(a);
      if (!inside) continue;
      const Vec<3> u = linear(grid.node(node));
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(snaps[0].values[node * 3 + c], u[c], 1e-13) << width << " " << node;
      ++checked;
    }
    EXPECT_GT(checked, 1000u);
  }
}

TEST(WindowAverage, SineIsDampedByTheTopHatTransferFunctionAlongAPeriodicAxis) {
  // x periodic over [0, 1] (65 nodes, node 64 repeating node 0), y not periodic and the field
  // constant along it, so the truncation at y's faces changes nothing.
  const std::size_t n = 65;
  const Grid<2> grid = Grid<2>::uniform({{0, 0}, {1, 0.5}}, {n, 9});
  const double h = 1.0 / double(n - 1);
  for (int mode : {1, 3, 8}) {
    const double k = 2 * std::numbers::pi * mode;
    const auto wave = [k](const Vec<2>& x) { return Vec<2>{std::sin(k * x[0]), 2 * std::cos(k * x[0])}; };
    for (std::size_t width : {2, 3, 4, 5, 6}) {
      auto snaps = sampled<2>(grid, wave);
      window_average<2>(grid, snaps, width, {true, false});
      // The top-hat sampled at the nodes: odd widths sum `width` equal weights, even ones
      // width + 1 with half weights at the ends (the trapezoidal rule), theta = k h / 2:
      //   odd: sin(w theta) / (w sin(theta)),  even: sin(w theta) / (w tan(theta)),
      // both the continuous top-hat's sin(k w h / 2) / (k w h / 2) to O(theta^2).
      const double w = double(width), theta = k * h / 2;
      const double damping =
          width % 2 ? std::sin(w * theta) / (w * std::sin(theta)) : std::sin(w * theta) / (w * std::tan(theta));
      const double continuous = std::sin(w * theta) / (w * theta);
      EXPECT_NEAR(damping, continuous, theta * theta * std::abs(continuous)) << mode << " " << width;
      for (std::size_t node = 0; node < grid.node_count(); ++node) {
        const Vec<2> u = wave(grid.node(node));
        EXPECT_NEAR(snaps[0].values[node * 2], damping * u[0], 2e-15) << mode << " " << width << " " << node;
        EXPECT_NEAR(snaps[0].values[node * 2 + 1], damping * u[1], 4e-15) << mode << " " << width << " " << node;
      }
      // The repeated node holds the same values as node 0 (same sum, same order).
      for (std::size_t j = 0; j < grid.shape(1); ++j)
        for (int c = 0; c < 2; ++c)
          EXPECT_EQ(snaps[0].values[grid.linear_index({n - 1, j}) * 2 + c],
                    snaps[0].values[grid.linear_index({0, j}) * 2 + c]);
    }
  }
}

TEST(WindowAverage, TruncatedAtTheFacesAndIndependentOfTheThreadCount) {
  const Grid<2> grid = Grid<2>::uniform({{0, 0}, {1, 1}}, {33, 29});
  const auto f = [](const Vec<2>& x) { return Vec<2>{std::exp(x[0]) * std::sin(5 * x[1]), x[0] * x[0] - x[1]}; };
  const int saved = omp_get_max_threads();
  std::vector<std::vector<double>> results;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    auto snaps = sampled<2>(grid, f);
    window_average<2>(grid, snaps, 4);
    results.push_back(snaps[0].values);
  }
  omp_set_num_threads(saved);
  EXPECT_EQ(results[0], results[1]);
  EXPECT_EQ(results[0], results[2]);
  // Corner node (0, 0): nodes 0..2 along each axis, weights 1, 1, 1/2, renormalised by 2.5.
  auto snaps = sampled<2>(grid, f);
  double expected = 0;
  const double w[3] = {1, 1, 0.5};
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j) expected += w[i] * w[j] * snaps[0].values[grid.linear_index({i, j}) * 2];
  EXPECT_NEAR(results[0][0], expected / 6.25, 1e-15);
  // Width 1 changes nothing.
  window_average<2>(grid, snaps, 1);
  EXPECT_EQ(snaps[0].values, sampled<2>(grid, f)[0].values);
}

TEST(KeepEvery, KeepsEveryStrideThNodeAndEndsTheDomainAtTheLastKeptNode) {
  const std::array<Axis, 2> axes = {Axis::uniform(0, 1, 11), Axis::from_nodes({0, 0.1, 0.3, 0.6, 1.0, 1.5, 2.1})};
  const Grid<2> grid(axes);
  const auto f = [](const Vec<2>& x) { return Vec<2>{x[0] + 10 * x[1], x[0] * x[1]}; };
  const auto snaps = sampled<2>(grid, f);
  ValidityMask valid(grid.node_count(), 1);
  valid[grid.linear_index({4, 2})] = 0;
  valid[grid.linear_index({3, 2})] = 0;
  const auto kept = keep_every<2>(grid, snaps, 2, {}, valid);
  ASSERT_EQ(kept.grid.shape(0), 6u);
  ASSERT_EQ(kept.grid.shape(1), 4u);
  EXPECT_TRUE(kept.grid.axis(0).is_uniform());
  EXPECT_NEAR(kept.grid.axis(0).spacing(), 0.2, 1e-15);
  EXPECT_EQ(kept.grid.axis(1).nodes(), (std::vector<double>{0, 0.3, 1.0, 2.1}));
  for (std::size_t node = 0; node < kept.grid.node_count(); ++node) {
    const auto ijk = kept.grid.multi_index(node);
    const std::size_t source = grid.linear_index({2 * ijk[0], 2 * ijk[1]});
    for (int a = 0; a < 2; ++a) EXPECT_NEAR(kept.grid.node(node)[a], grid.node(source)[a], 1e-15);
    for (int c = 0; c < 2; ++c) EXPECT_EQ(kept.snapshots[0].values[node * 2 + c], snaps[0].values[source * 2 + c]);
    EXPECT_EQ(kept.valid[node], valid[source]) << node;
  }
  EXPECT_EQ(kept.valid[kept.grid.linear_index({2, 1})], 0);  // source (4, 2); (3, 2) is not kept
  // Stride 3 on 11 nodes keeps 0, 3, 6, 9: the domain ends at x = 0.9; on 7 nodes 0, 3, 6.
  const auto third = keep_every<2>(grid, snaps, 3);
  EXPECT_EQ(third.grid.shape(0), 4u);
  EXPECT_DOUBLE_EQ(third.grid.bounds().upper[0], 0.9);
  EXPECT_DOUBLE_EQ(third.grid.bounds().upper[1], 2.1);
  EXPECT_TRUE(third.valid.empty());
  // Stride 1: the same grid and values.
  const auto same = keep_every<2>(grid, snaps, 1);
  EXPECT_EQ(same.snapshots[0].values, snaps[0].values);
}

TEST(KeepEvery, TooFewNodesAndIncompatiblePeriodicAxesAreRefused) {
  const Grid<2> grid = Grid<2>::uniform({{0, 0}, {1, 1}}, {11, 7});
  EXPECT_THAT(error_of([&] { strided_grid<2>(grid, 7); }),
              HasSubstr("keep_every: a stride of 7 leaves 1 of the 7 nodes along y; expected at least 2"));
  EXPECT_EQ(strided_grid<2>(grid, 6).shape(1), 2u);
  EXPECT_THAT(error_of([&] {
                strided_grid<2>(grid, 3, {true, false});
              }),
              HasSubstr("the periodic axis x has 10 cells per period, not a multiple of 3"));
  // 10 cells, stride 2 or 5: the kept nodes repeat with the period.
  EXPECT_EQ(strided_grid<2>(grid, 5, {true, false}).shape(0), 3u);
  EXPECT_DOUBLE_EQ(strided_grid<2>(grid, 2, {true, false}).bounds().upper[0], 1.0);
}

TEST(DrawMissing, FractionIsCloseReproducibleAndDependsOnSeedAndSnapshotOnly) {
  const Grid<2> grid = Grid<2>::uniform({{0, 0}, {1, 1}}, {120, 100});
  const double fraction = 0.03, n = double(grid.node_count());
  const auto lost = [](const ValidityMask& v) { return double(std::count(v.begin(), v.end(), 0)); };
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const ValidityMask one = draw_missing<2>(grid, fraction, 7, 0);
  omp_set_num_threads(2);
  const ValidityMask two = draw_missing<2>(grid, fraction, 7, 0);
  omp_set_num_threads(saved);
  EXPECT_EQ(one, two);
  // Binomial: within 4 standard deviations of fraction x nodes.
  EXPECT_NEAR(lost(one), fraction * n, 4 * std::sqrt(n * fraction * (1 - fraction)));
  EXPECT_EQ(draw_missing<2>(grid, fraction, 7, 0), one);
  const ValidityMask other_seed = draw_missing<2>(grid, fraction, 8, 0),
                     other_snapshot = draw_missing<2>(grid, fraction, 7, 1);
  EXPECT_NE(other_seed, one);
  EXPECT_NE(other_snapshot, one);
  // Independent draws: about fraction^2 of the nodes lost in both.
  double both = 0;
  for (std::size_t k = 0; k < one.size(); ++k) both += !one[k] && !other_seed[k];
  EXPECT_LT(both, 4 * fraction * fraction * n + 10);
  // A larger fraction loses a superset (the same uniform number per node).
  const ValidityMask more = draw_missing<2>(grid, 0.1, 7, 0);
  for (std::size_t k = 0; k < one.size(); ++k)
    if (!one[k]) {
      EXPECT_EQ(more[k], 0);
    }
  EXPECT_NEAR(lost(more), 0.1 * n, 4 * std::sqrt(n * 0.1 * 0.9));
  EXPECT_EQ(lost(draw_missing<2>(grid, 0.0, 7, 0)), 0.0);
  // Along a periodic axis the last node is drawn as node 0.
  const ValidityMask periodic = draw_missing<2>(grid, 0.3, 7, 0, {true, false});
  for (std::size_t j = 0; j < grid.shape(1); ++j)
    EXPECT_EQ(periodic[grid.linear_index({119, j})], periodic[grid.linear_index({0, j})]);
}

TEST(FillMissing, LostVectorsOfALinearFieldAreFilledExactlyAndTheOthersKept) {
  // Isolated holes of a linear field: the mean of the axis neighbours is exact. Each snapshot
  // loses other nodes; the repeated node of a periodic axis takes node 0's value.
  const Grid<2> grid = Grid<2>::uniform({{0, 0}, {1, 1}}, {41, 31});
  const auto linear = [](const Vec<2>& x) { return Vec<2>{2 + x[0] - 3 * x[1], 0.5 * x[0]}; };
  std::vector<Snapshot> snaps = sampled<2>(grid, linear);
  snaps.push_back(snaps[0]);
  snaps[1].time = 1;
  const auto original = snaps;
  const std::size_t lost = fill_missing<2>(grid, snaps, 0.02, 3, {false, false}, "test");
  const ValidityMask v0 = draw_missing<2>(grid, 0.02, 3, 0), v1 = draw_missing<2>(grid, 0.02, 3, 1);
  EXPECT_EQ(lost, std::size_t(std::count(v0.begin(), v0.end(), 0) + std::count(v1.begin(), v1.end(), 0)));
  EXPECT_GT(lost, 10u);
  std::size_t exact = 0;
  for (std::size_t s = 0; s < 2; ++s) {
    const ValidityMask& v = s == 0 ? v0 : v1;
    for (std::size_t k = 0; k < snaps[s].values.size(); ++k) {
      const std::size_t node = k / 2;
      if (v[node]) {
        EXPECT_EQ(snaps[s].values[k], original[s].values[k]);
        continue;
      }
      // Exact inside, with the four neighbours known; near a face or a neighbouring hole the
      // means are one-sided, off by a fraction of a spacing times the gradient.
      const auto ij = grid.multi_index(node);
      const bool isolated = ij[0] > 0 && ij[0] + 1 < 41 && ij[1] > 0 && ij[1] + 1 < 31 && v[node - 1] && v[node + 1] &&
                            v[node - 41] && v[node + 41];
      EXPECT_NEAR(snaps[s].values[k], original[s].values[k], isolated ? 1e-12 : 0.2) << s << " " << k;
      exact += isolated;
    }
  }
  EXPECT_GT(exact, 10u);
  std::vector<Snapshot> periodic = sampled<2>(grid, [](const Vec<2>& x) {
    return Vec<2>{std::sin(2 * std::numbers::pi * x[0]) + x[1], 1.0};
  });
  fill_missing<2>(grid, periodic, 0.3, 3, {true, false}, "test");
  const ValidityMask vp = draw_missing<2>(grid, 0.3, 3, 0, {true, false});
  std::size_t repeated = 0;
  for (std::size_t j = 0; j < grid.shape(1); ++j)
    if (!vp[grid.linear_index({0, j})]) {
      EXPECT_EQ(vp[grid.linear_index({40, j})], 0);
      EXPECT_EQ(periodic[0].values[grid.linear_index({40, j}) * 2], periodic[0].values[grid.linear_index({0, j}) * 2]);
      ++repeated;
    }
  EXPECT_GT(repeated, 3u);
}
