// Sorting particles by cell (particle_sort.hpp): bins laid out x fastest, every array moved
// with its particle, stable inside a bin, the same bits at any thread count, points outside
// the box in the nearest bin, the bin count capped, and reconstructions from a sorted store
// equal to round-off to those from the unsorted one.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "partrans/core/particles/particle_sort.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"

using namespace partrans;

namespace {

/// Random particles, in id order, partly beyond the box [0, 1]^D, with distinct attributes.
template <int D>
ParticleStore<D> random_cloud(std::size_t count, std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(-0.1, 1.1), c(0.5, 1.5), vol(0.001, 0.002);
  ParticleStore<D> ps;
  for (std::size_t p = 0; p < count; ++p) {
    Vec<D> x;
    for (auto& v : x) v = pos(rng);
    ps.add(x, vol(rng), c(rng));
    ps.log_volume.back() += 0.01 * double(p % 7);  // not ln v_p, to see that it travels
    ps.weight.back() *= 1.5;
  }
  return ps;
}

template <int D>
Box<D> unit_box() {
  Box<D> b;
  b.upper.fill(1);
  return b;
}

}  // namespace

template <class T>
class ParticleSortDims : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(ParticleSortDims, Dims);

TYPED_TEST(ParticleSortDims, OrdersByBinStablyAndMovesEveryArray) {
  constexpr int D = TypeParam::value;
  std::mt19937 rng(3);
  const ParticleStore<D> start = random_cloud<D>(5000, rng);
  ParticleStore<D> ps = start;
  ParticleSorter<D> sorter(unit_box<D>(), 0.1);
  for (int a = 0; a < D; ++a) EXPECT_EQ(sorter.bins_per_axis()[a], 10u);
  sorter.sort(ps);
  ASSERT_EQ(ps.size(), start.size());
  for (int a = 0; a < D; ++a) EXPECT_EQ(ps.position[a].size(), start.size());
  EXPECT_EQ(ps.next_id, start.next_id);
  std::vector<char> seen(start.size(), 0);
  for (std::size_t k = 0; k < ps.size(); ++k) {
    const std::uint64_t id = ps.id[k];  // ids are the original indices
    ASSERT_LT(id, start.size());
    EXPECT_FALSE(seen[id]);
    seen[id] = 1;
    EXPECT_EQ(ps.point(k), start.point(id));
    EXPECT_EQ(ps.nominal_volume[k], start.nominal_volume[id]);
    EXPECT_EQ(ps.log_volume[k], start.log_volume[id]);
    EXPECT_EQ(ps.concentration[k], start.concentration[id]);
    EXPECT_EQ(ps.weight[k], start.weight[id]);
    if (k > 0) {
      const std::size_t b0 = sorter.bin(ps.point(k - 1)), b1 = sorter.bin(ps.point(k));
      ASSERT_LE(b0, b1) << "place " << k;
      if (b0 == b1) {
        EXPECT_LT(ps.id[k - 1], ps.id[k]) << "stable inside a bin";
      }
    }
  }
  // The one-off function gives the same order.
  ParticleStore<D> once = start;
  sort_by_cell(once, unit_box<D>(), 0.1);
  EXPECT_EQ(once.id, ps.id);
  // Sorted already: sorting again changes nothing.
  ParticleStore<D> again = ps;
  sorter.sort(again);
  EXPECT_EQ(again.id, ps.id);
  for (int a = 0; a < D; ++a) EXPECT_EQ(again.position[a], ps.position[a]);
}

TEST(ParticleSorter, BinsAreLaidOutXFastestAndOutsidePointsGoToTheNearest) {
  const Box<3> box{{0, 0, 0}, {1, 2, 3}};
  const ParticleSorter<3> sorter(box, 0.5);
  EXPECT_EQ(sorter.bins_per_axis(), (std::array<std::size_t, 3>{2, 4, 6}));
  EXPECT_EQ(sorter.bin_count(), 48u);
  EXPECT_EQ(sorter.bin({0.1, 0.1, 0.1}), 0u);
  EXPECT_EQ(sorter.bin({0.6, 0.1, 0.1}), 1u);
  EXPECT_EQ(sorter.bin({0.1, 0.6, 0.1}), 2u);
  EXPECT_EQ(sorter.bin({0.1, 0.1, 0.6}), 8u);
  EXPECT_EQ(sorter.bin({1.0, 2.0, 3.0}), 47u);   // the upper faces belong to the last bins
  EXPECT_EQ(sorter.bin({-5, 9, 0.6}), 1u * 8 + 3 * 2);
  EXPECT_EQ(sorter.bin({std::numeric_limits<double>::quiet_NaN(), 0.6, INFINITY}), 5u * 8 + 1 * 2);
  // A spacing that divides the extent gives that many bins, despite round-off in the division.
  const double two_pi = 2 * 3.141592653589793;
  const ParticleSorter<3> grid_cells({{0, 0, 0}, {two_pi, two_pi, two_pi}}, two_pi / 127);
  EXPECT_EQ(grid_cells.bins_per_axis(), (std::array<std::size_t, 3>{127, 127, 127}));
}

TEST(ParticleSorter, CapsTheBinCountByDoublingTheSpacing) {
  const ParticleSorter<3> sorter(unit_box<3>(), 1e-4);  // 10^12 bins asked for
  EXPECT_LE(sorter.bin_count(), ParticleSorter<3>::max_bins);
  EXPECT_GT(sorter.bin_count(), ParticleSorter<3>::max_bins / 8);
  EXPECT_GE(sorter.spacing(), 1e-4);
  EXPECT_THROW(ParticleSorter<2>(unit_box<2>(), 0.0), ConfigError);
  EXPECT_THROW(ParticleSorter<2>(unit_box<2>(), -1.0), ConfigError);
}

TEST(ParticleSorter, SameBitsAtOneAndTwoThreadsAndReusedScratch) {
  std::mt19937 rng(9);
  const ParticleStore<3> start = random_cloud<3>(20000, rng);
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    ParticleStore<3> ps = start;
    ParticleSorter<3> sorter(unit_box<3>(), 0.07);
    sorter.sort(ps);
    return ps;
  };
  const int saved = omp_get_max_threads();
  const ParticleStore<3> one = run(1), two = run(2);
  omp_set_num_threads(saved);
  EXPECT_EQ(one.id, two.id);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(one.position[a], two.position[a]);
  EXPECT_EQ(one.weight, two.weight);
  // One sorter for stores that shrink and grow between sorts.
  ParticleSorter<3> sorter(unit_box<3>(), 0.07);
  ParticleStore<3> ps = start;
  sorter.sort(ps);
  std::vector<char> keep(ps.size(), 1);
  for (std::size_t p = 0; p < keep.size(); p += 3) keep[p] = 0;
  ps.compact(keep);
  for (int k = 0; k < 9000; ++k) ps.add({0.01 * (k % 100), 0.5, 0.001 * k / 9}, 1e-3, 1);
  const std::size_t n = ps.size();
  sorter.sort(ps);
  ASSERT_EQ(ps.size(), n);
  EXPECT_EQ(ps.id.size(), n);
  for (std::size_t k = 1; k < n; ++k) ASSERT_LE(sorter.bin(ps.point(k - 1)), sorter.bin(ps.point(k)));
}

// Reconstruction sums over particles in cell-list order, which inside a cell is the store
// order: sorting changes the order of the terms only, so every method gives the same field
// to round-off.
TEST(ParticleSorter, ReconstructionIsUnchangedToRoundOff) {
  std::mt19937 rng(21);
  ParticleStore<2> start;
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) {
      const Vec<2> x{(i + 0.5 + jitter(rng)) / 60, (j + 0.5 + jitter(rng)) / 60};
      start.add(x, 1.0 / 3600 * (1 + 0.5 * jitter(rng)), 1 + std::sin(6 * x[0]) * x[1]);
      start.log_volume.back() += 0.2 * x[0];
    }
  // Shuffle, so that sorting really reorders.
  std::vector<std::size_t> perm(start.size());
  for (std::size_t k = 0; k < perm.size(); ++k) perm[k] = k;
  std::shuffle(perm.begin(), perm.end(), rng);
  ParticleStore<2> shuffled = start;
  for (std::size_t k = 0; k < perm.size(); ++k) {
    for (int a = 0; a < 2; ++a) shuffled.position[a][k] = start.position[a][perm[k]];
    shuffled.nominal_volume[k] = start.nominal_volume[perm[k]];
    shuffled.log_volume[k] = start.log_volume[perm[k]];
    shuffled.concentration[k] = start.concentration[perm[k]];
    shuffled.weight[k] = start.weight[perm[k]];
    shuffled.id[k] = start.id[perm[k]];
  }
  ParticleStore<2> sorted = shuffled;
  ParticleSorter<2>(unit_box<2>(), 1.0 / 40).sort(sorted);
  ASSERT_NE(sorted.id, shuffled.id);
  const Grid<2> g = Grid<2>::uniform(unit_box<2>(), {41, 41});
  for (Method m : {Method::plain, Method::rsf, Method::rsf_relax})
    for (VolumeSource v : {VolumeSource::particle, VolumeSource::kernel}) {
      ReconstructionOptions<2> o;
      o.method = m;
      o.volumes = v;
      o.epsilon = 1.5 / 60;
      const Reconstruction a = reconstruct<2>(shuffled, GridTargets<2>{g}, o);
      const Reconstruction b = reconstruct<2>(sorted, GridTargets<2>{g}, o);
      for (std::size_t i = 0; i < g.node_count(); ++i) {
        EXPECT_NEAR(a.concentration[i], b.concentration[i], 1e-13 * (1 + std::abs(a.concentration[i])));
        EXPECT_NEAR(a.density[i], b.density[i], 1e-13 * (1 + std::abs(a.density[i])));
      }
    }
}
