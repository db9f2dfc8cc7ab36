// Named concentration profiles (profiles.hpp): values at the defining radii, support and
// continuity of the cosine bell, and the same shapes in 1D, 2D and 3D.
#include <gtest/gtest.h>

#include <cmath>

#include "partrans/core/sources/profiles.hpp"

using namespace partrans;

TEST(Profile, GaussianHill) {
  const Profile<2> g{ProfileShape::gaussian, {0.5, 0.75}, 0.1, 2.0};
  EXPECT_DOUBLE_EQ(g({0.5, 0.75}), 2.0);
  EXPECT_NEAR(g({0.6, 0.75}), 2.0 * std::exp(-0.5), 1e-15);  // r = sigma
  EXPECT_NEAR(g({0.5, 0.55}), 2.0 * std::exp(-2.0), 1e-15);  // r = 2 sigma
  EXPECT_NEAR(g({0.9, 0.75}), 2.0 * std::exp(-8.0), 1e-17);  // not truncated
}

TEST(Profile, CosineBellIsC1WithCompactSupport) {
  const Profile<3> b{ProfileShape::cosine_bell, {0, 0, 0}, 0.2, 1.0};
  EXPECT_DOUBLE_EQ(b({0, 0, 0}), 1.0);
  EXPECT_NEAR(b({0.1, 0, 0}), 0.5, 1e-15);  // r = R / 2
  EXPECT_EQ(b({0.2, 0, 0}), 0.0);
  EXPECT_EQ(b({0.15, 0.15, 0.15}), 0.0);
  // Value and slope vanish at r = R from inside: (1 + cos(pi (1 - d))) / 2 = O(d^2).
  const double d = 1e-4;
  EXPECT_LT(b({0.2 * (1 - d), 0, 0}), 3 * d * d);
}

TEST(Profile, SphereIsAnIndicator) {
  const Profile<1> s{ProfileShape::sphere, {1}, 0.25, 3.0};
  EXPECT_EQ(s({1.25}), 3.0);  // closed
  EXPECT_EQ(s({0.8}), 3.0);
  EXPECT_EQ(s({1.2500001}), 0.0);
  const Profile<2> disc{ProfileShape::sphere, {0, 0}, 1, 1};
  EXPECT_EQ(disc({0.7, 0.7}), 1.0);
  EXPECT_EQ(disc({0.71, 0.71}), 0.0);
}
