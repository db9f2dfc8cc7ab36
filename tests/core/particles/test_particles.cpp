// The particle store (particles.hpp): structure of arrays kept in step, weights and volumes
// at creation, stable ids, and compaction that keeps order.
#include <gtest/gtest.h>

#include <cmath>

#include "partrans/core/particles/particles.hpp"

using namespace partrans;

TEST(ParticleStore, AddSetsWeightVolumeAndIds) {
  ParticleStore<3> ps;
  EXPECT_TRUE(ps.empty());
  ps.add({1, 2, 3}, 0.008, 2.5);
  ps.add({4, 5, 6}, 0.001, 0);
  ASSERT_EQ(ps.size(), 2u);
  EXPECT_EQ(ps.point(1), (Vec<3>{4, 5, 6}));
  EXPECT_EQ(ps.weight[0], 2.5 * 0.008);
  EXPECT_EQ(ps.log_volume[0], std::log(0.008));
  EXPECT_NEAR(ps.volume(0), 0.008, 1e-17);  // exp(log v), to round-off
  EXPECT_EQ(ps.id, (std::vector<std::uint64_t>{0, 1}));
  EXPECT_EQ(ps.next_id, 2u);
  const ConstPoints<3> v = ps.positions();
  EXPECT_EQ(v.size, 2u);
  EXPECT_EQ(v.axis[2][1], 6.0);
}

TEST(ParticleStore, CompactKeepsOrderAndEveryArrayInStep) {
  ParticleStore<2> ps;
  for (int k = 0; k < 10; ++k) ps.add({double(k), -double(k)}, 0.1 * (k + 1), double(k));
  std::vector<char> keep(10, 0);
  for (int k : {1, 4, 5, 9}) keep[std::size_t(k)] = 1;
  ps.compact(keep);
  ASSERT_EQ(ps.size(), 4u);
  const std::uint64_t kept[] = {1, 4, 5, 9};
  for (std::size_t p = 0; p < 4; ++p) {
    const double k = double(kept[p]);
    EXPECT_EQ(ps.id[p], kept[p]);
    EXPECT_EQ(ps.point(p), (Vec<2>{k, -k}));
    EXPECT_EQ(ps.nominal_volume[p], 0.1 * (k + 1));
    EXPECT_EQ(ps.concentration[p], k);
    EXPECT_EQ(ps.weight[p], k * (0.1 * (k + 1)));
    EXPECT_EQ(ps.log_volume[p], std::log(0.1 * (k + 1)));
  }
  EXPECT_EQ(ps.position[1].size(), 4u);
  ps.add({0, 0}, 1, 1);
  EXPECT_EQ(ps.id.back(), 10u);  // ids are never reused
  ps.compact(std::vector<char>(5, 0));
  EXPECT_TRUE(ps.empty());
}
