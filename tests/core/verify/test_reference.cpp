// The exact reference by tracing back (reference.hpp): exact for a rotation at any time
// (checked against the closed form), fourth order in its step, and equal to the initial
// profile at the return time of a reversing flow.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/sources/profiles.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/verify/reference.hpp"

using namespace partrans;

namespace {

const Box<2> kBox{{-1, -1}, {1, 1}};
const Profile<2> kHill{ProfileShape::gaussian, {0.4, 0.1}, 0.12, 1.0};

/// The rotated hill: c0 at the point rotated back by omega t.
double rotated_hill(const Vec<2>& x, double omega, double t) {
  const double c = std::cos(-omega * t), s = std::sin(-omega * t);
  return kHill({c * x[0] - s * x[1], s * x[0] + c * x[1]});
}

}  // namespace

TEST(Reference, RotationMatchesTheClosedFormAtAnyTime) {
  const double omega = 2 * std::numbers::pi;
  const SolidBodyRotation<2> rot(kBox, {0, 0}, omega);
  const Grid<2> grid = Grid<2>::uniform(kBox, {41, 41});
  for (double t : {0.13, 0.5, 0.77}) {
    const auto c = trace_back_reference<2>(rot, kHill, GridTargets<2>{grid}, 0.0, t, 1.0 / 2000);
    double err = 0;
    for (std::size_t k = 0; k < grid.node_count(); ++k)
      // Nodes outside the inscribed circle leave the square while rotating back and are
      // clamped onto its boundary (a stated behaviour), so only the circle is compared.
      if (norm(grid.node(k)) <= 1.0) err = std::max(err, std::abs(c[k] - rotated_hill(grid.node(k), omega, t)));
    EXPECT_LT(err, 1e-10) << t;
  }
}

TEST(Reference, FourthOrderInItsStep) {
  const Swirl swirl(1.5);
  const Profile<2> bell{ProfileShape::gaussian, {0.5, 0.75}, 0.08, 1.0};
  const std::vector<Vec<2>> probes = {{0.3, 0.5}, {0.25, 0.42}, {0.35, 0.62}};
  const auto fine = trace_back_reference<2>(swirl, bell, PointTargets<2>{probes}, 0.0, 0.75, 1.0 / 4000);
  double e[2];
  for (int k = 0; k < 2; ++k) {
    const auto c = trace_back_reference<2>(swirl, bell, PointTargets<2>{probes}, 0.0, 0.75, 0.75 / (20 << k));
    e[k] = 0;
    for (std::size_t i = 0; i < probes.size(); ++i) e[k] = std::max(e[k], std::abs(c[i] - fine[i]));
  }
  EXPECT_GT(std::log2(e[0] / e[1]), 3.7);
  // The step verify uses (T / 2000) is far below what matters.
  const auto used = trace_back_reference<2>(swirl, bell, PointTargets<2>{probes}, 0.0, 0.75, 1.5 / 2000);
  for (std::size_t i = 0; i < probes.size(); ++i) EXPECT_NEAR(used[i], fine[i], 1e-10);
}

TEST(Reference, ReversingFlowReturnsTheInitialProfile) {
  const Swirl swirl(1.5);
  const Profile<2> bell{ProfileShape::cosine_bell, {0.5, 0.75}, 0.15, 1.0};
  const Grid<2> grid = Grid<2>::uniform({{0, 0}, {1, 1}}, {31, 31});
  const auto c = trace_back_reference<2>(swirl, bell, GridTargets<2>{grid}, 0.0, 1.5, 1.5 / 2000);
  for (std::size_t k = 0; k < grid.node_count(); ++k) EXPECT_NEAR(c[k], bell(grid.node(k)), 1e-9);
}
