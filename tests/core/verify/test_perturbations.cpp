// Divergence errors added on purpose (perturbations.hpp): the gradient perturbation's
// velocity, Jacobian and divergence agree with each other and with their formulas, it has no
// flux through the walls, and the noise is reproducible, of the stated size, and smoothed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/field/diagnostics.hpp"
#include "partrans/core/verify/perturbations.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"

using namespace partrans;

TEST(GradientPerturbation, JacobianMatchesFiniteDifferencesAndDivergenceIsTheLaplacian) {
  const Swirl swirl(1.5);
  for (int mode : {1, 4}) {
    const GradientPerturbation<2> f(swirl, 0.3, mode, [](double t) { return std::cos(t); });
    const double t = 0.4;
    for (const Vec<2> x : {Vec<2>{0.3, 0.6}, Vec<2>{0.71, 0.13}, Vec<2>{0.05, 0.95}}) {
      Vec<2> u;
      std::array<double, 4> g;
      f.sample(t, x, u, g);
      const double h = 1e-6;
      for (int b = 0; b < 2; ++b) {
        Vec<2> xp = x, xm = x, up, um;
        xp[b] += h, xm[b] -= h;
        std::array<double, 4> gp, gm;
        f.sample(t, xp, up, gp);
        f.sample(t, xm, um, gm);
        for (int a = 0; a < 2; ++a) EXPECT_NEAR(g[a * 2 + b], (up[a] - um[a]) / (2 * h), 1e-6) << mode;
      }
      // Batched evaluation gives the trace of that Jacobian as divergence, which is the
      // perturbation's a g lap(phi) (the swirl is divergence-free).
      double xs[2] = {x[0], x[1]}, us[2], div;
      f.evaluate(t, ConstPoints<2>{{&xs[0], &xs[1]}, 1}, MutablePoints<2>{{&us[0], &us[1]}, 1}, &div);
      EXPECT_NEAR(div, g[0] + g[3], 1e-12);
      const double k = mode * std::numbers::pi;
      EXPECT_NEAR(div, -0.3 * std::cos(t) * 2 * k * k * f.potential(x), 1e-10);
      EXPECT_NEAR(us[0], u[0], 1e-14);
    }
  }
}

TEST(GradientPerturbation, NoFluxThroughTheWallsAndPeakSpeedIsTheAmplitude) {
  const Box<3> box{{0, 0, 0}, {2, 1, 1}};
  const UniformFlow<3> still(box, {0, 0, 0});
  const GradientPerturbation<3> f(still, 0.25, 3);
  double peak = 0;
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 20; ++j) {
      const double x = 2.0 * i / 40, y = 1.0 * j / 20;
      Vec<3> u;
      std::array<double, 9> g;
      f.sample(0, {x, y, 0.0}, u, g);  // on the z = 0 wall
      EXPECT_NEAR(u[2], 0, 1e-15);
      f.sample(0, {0.0, y, x / 2}, u, g);  // on the x = 0 wall
      EXPECT_NEAR(u[0], 0, 1e-15);
      f.sample(0, {x, y, 0.37}, u, g);
      peak = std::max(peak, norm(u));
    }
  // On this 2 x 1 x 1 box |grad phi| is about 1 (the geometric mean of the extents sets its
  // scale): within 30 % in this plane.
  EXPECT_GT(peak, 0.25 * 0.7);
  EXPECT_LT(peak, 0.25 * 1.3);
  // On a cube, mode 1, |grad phi|^2 = sum_a sin^2 prod_{b != a} cos^2 <= 1, with 1 at the
  // middle of an edge: there the speed is the amplitude, and nowhere more.
  const Box<3> cube{{0, 0, 0}, {1, 1, 1}};
  const UniformFlow<3> at_rest(cube, {0, 0, 0});
  const GradientPerturbation<3> g(at_rest, 0.25, 1);
  Vec<3> u;
  std::array<double, 9> jac;
  g.sample(0, {0.5, 0.0, 1.0}, u, jac);
  EXPECT_NEAR(norm(u), 0.25, 1e-15);
  double cube_peak = 0;
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 20; ++j)
      for (int k = 0; k <= 20; ++k) {
        g.sample(0, {0.05 * i, 0.05 * j, 0.05 * k}, u, jac);
        cube_peak = std::max(cube_peak, norm(u));
      }
  EXPECT_NEAR(cube_peak, 0.25, 1e-15);
}

TEST(Noise, ReproducibleOfTheStatedSizeAndSmoothedByTheWindow) {
  const Grid<2> grid = Grid<2>::uniform({{0, 0}, {1, 1}}, {65, 65});
  const UniformFlow<2> flow({{0, 0}, {1, 1}}, {1.0, 0.0});
  auto a = sample_on_grid<2>(flow, grid, {0.0, 1.0});
  auto b = a;
  const auto clean = a;
  add_noise<2>(grid, a, 0.1, 7);
  add_noise<2>(grid, b, 0.1, 7);
  EXPECT_EQ(a[0].values, b[0].values);      // same seed, same noise
  EXPECT_NE(a[0].values, a[1].values);      // each snapshot its own noise
  double d2 = 0;
  for (std::size_t k = 0; k < a[0].values.size(); ++k) d2 += std::pow(a[0].values[k] - clean[0].values[k], 2);
  const double rms_per_component = std::sqrt(d2 / double(a[0].values.size()));
  EXPECT_NEAR(rms_per_component, 0.1, 0.005);  // 8450 samples: about 1 % statistical spread
  // A 3-node moving average in each of 2 axes divides the variance of white noise by 9
  // (away from the faces).
  auto c = clean;
  add_noise<2>(grid, c, 0.1, 7, 3);
  double s2 = 0;
  std::size_t count = 0;
  for (std::size_t j = 2; j < 63; ++j)
    for (std::size_t i = 2; i < 63; ++i) {
      const std::size_t n = grid.linear_index({i, j});
      s2 += std::pow(c[0].values[2 * n + 1] - clean[0].values[2 * n + 1], 2);
      ++count;
    }
  EXPECT_NEAR(std::sqrt(s2 / double(count)), 0.1 / 3, 0.004);
}

TEST(Diagnostics, RelativeDivergenceOfALinearExpansion) {
  // u = alpha x: div = 2 alpha everywhere, rms |u| known on a grid.
  const Box<2> box{{-1, -1}, {1, 1}};
  const LinearExpansion<2> f(box, {0, 0}, 0.5);
  const Grid<2> grid = Grid<2>::uniform(box, {41, 41});
  const auto s = divergence_stats<2>(f, GridTargets<2>{grid}, 0.0, 0.05);
  EXPECT_NEAR(s.rms_divergence, 1.0, 1e-14);
  EXPECT_NEAR(s.max_divergence, 1.0, 1e-14);
  double u2 = 0;
  for (std::size_t k = 0; k < grid.node_count(); ++k) u2 += 0.25 * dot(grid.node(k), grid.node(k));
  const double rms_speed = std::sqrt(u2 / double(grid.node_count()));
  EXPECT_NEAR(s.rms_speed, rms_speed, 1e-14);
  EXPECT_NEAR(s.relative_rms, 0.05 * 1.0 / rms_speed, 1e-14);
}

TEST(Diagnostics, CellDiagnosticsOfAFieldWithKnownDivergenceAndVorticity) {
  // u = (a x - w y, w x + b y): div = a + b, vorticity = 2 w, exact for the bilinear
  // interpolant of the sampled field (it is linear).
  const Box<2> box{{0, 0}, {2, 1}};
  const Grid<2> grid = Grid<2>::uniform(box, {21, 11});
  Snapshot s{0.0, std::vector<double>(grid.node_count() * 2)};
  const double a = 0.3, b = -0.1, w = 0.7;
  for (std::size_t k = 0; k < grid.node_count(); ++k) {
    const auto x = grid.node(k);
    s.values[2 * k] = 1 + a * x[0] - w * x[1];
    s.values[2 * k + 1] = w * x[0] + b * x[1];
  }
  ValidityMask valid(grid.node_count(), 1);
  valid[grid.linear_index({4, 4})] = 0;
  const GridVelocityField<2> f(grid, {s}, Interpolation::linear, {}, "linear", valid);
  const auto d = cell_diagnostics<2>(f, 0.0);
  EXPECT_EQ(d.centres.node_count(), 20u * 10u);
  const auto sum = summarise(d, 0.1);
  EXPECT_EQ(sum.valid_cells, 200u - 4u);  // the four cells around the invalid node
  EXPECT_NEAR(sum.rms_divergence, a + b, 1e-13);
  EXPECT_NEAR(sum.max_divergence, a + b, 1e-13);
  EXPECT_NEAR(sum.rms_vorticity, 2 * w, 1e-13);
  EXPECT_NEAR(sum.vorticity_rms_ratio, (a + b) / (2 * w), 1e-13);
  EXPECT_NEAR(sum.relative_rms, 0.1 * (a + b) / sum.rms_speed, 1e-13);
}
