// Time averaging and the steady criterion (time_average.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "partrans/core/reconstruct/time_average.hpp"

using namespace partrans;

TEST(TimeAverage, MeanOfTheSamples) {
  TimeAverage avg(2, 3);
  avg.add({1, 2});
  avg.add({3, 4});
  EXPECT_EQ(avg.samples(), 2u);
  EXPECT_EQ(avg.mean(), (std::vector<double>{2, 3}));
  EXPECT_TRUE(std::isnan(avg.window_change()));  // no complete pair of windows yet
}

TEST(TimeAverage, WindowChangeComparesSuccessiveWindowMeans) {
  TimeAverage avg(1, 2);
  for (double v : {1.0, 3.0}) avg.add({v});  // window 1: mean 2
  EXPECT_TRUE(std::isnan(avg.window_change()));
  for (double v : {2.0, 4.0}) avg.add({v});  // window 2: mean 3
  EXPECT_DOUBLE_EQ(avg.window_change(), 1.0 / 3.0);
  for (double v : {3.0, 3.0}) avg.add({v});  // window 3: mean 3
  EXPECT_DOUBLE_EQ(avg.window_change(), 0.0);
}

TEST(TimeAverage, AFluctuatingButSteadySignalBecomesSteadyAGrowingOneDoesNot) {
  TimeAverage steady(1, 10), growing(1, 10);
  for (int n = 0; n < 200; ++n) {
    steady.add({1.0 + 0.1 * std::sin(0.7 * n) * ((n % 10 == 9) ? 0 : 1)});
    growing.add({1.0 + 0.01 * n});
  }
  EXPECT_LT(steady.window_change(), 0.02);
  EXPECT_GT(growing.window_change(), 0.03);  // the window means keep moving
}
