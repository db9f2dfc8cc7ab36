// Error norms (error_norms.hpp) on hand-computed examples.
#include <gtest/gtest.h>

#include <cmath>

#include "partrans/core/verify/error_norms.hpp"

using namespace partrans;

TEST(ErrorNorms, HandComputedValues) {
  const std::vector<double> exact = {0, 1, 2, 1};
  const std::vector<double> c = {0.1, 1, 1.5, 1};
  const auto n = error_norms(c, exact);
  EXPECT_DOUBLE_EQ(n.l1, 0.6 / 4);
  EXPECT_DOUBLE_EQ(n.l2, std::sqrt((0.01 + 0.25) / 6));
  EXPECT_DOUBLE_EQ(n.linf, 0.5 / 2);
  EXPECT_DOUBLE_EQ(n.mass_error, (3.6 - 4) / 4);
  EXPECT_DOUBLE_EQ(n.peak_ratio, 1.5 / 2);
}

TEST(ErrorNorms, ExactAnswerHasZeroErrors) {
  const std::vector<double> e = {0.2, 0.5, 0.1};
  const auto n = error_norms(e, e);
  EXPECT_EQ(n.l1, 0);
  EXPECT_EQ(n.l2, 0);
  EXPECT_EQ(n.linf, 0);
  EXPECT_EQ(n.mass_error, 0);
  EXPECT_EQ(n.peak_ratio, 1);
}

TEST(ErrorNorms, RejectsMismatchedOrZeroReference) {
  EXPECT_THROW(error_norms({1, 2}, {1}), InputError);
  EXPECT_THROW(error_norms({1, 2}, {0, 0}), InputError);
}
