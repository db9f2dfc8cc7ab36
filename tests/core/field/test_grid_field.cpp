// Gridded velocity fields (grid_field.hpp): linear interpolation in time between snapshots,
// validation of the data with messages that say where, the divergence being the trace of the
// Jacobian actually interpolated, periodic wrapping, the fused linear path giving the bits of
// the pointwise one, and float32 node values.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/field/grid_field.hpp"

using namespace partrans;
using ::testing::HasSubstr;

namespace {

/// Snapshot of the linear field u = a + B x on the nodes of g.
Snapshot linear_snapshot(const Grid<2>& g, double t, Vec<2> a, std::array<double, 4> B) {
  Snapshot s{t, std::vector<double>(g.node_count() * 2)};
  for (std::size_t k = 0; k < g.node_count(); ++k) {
    const Vec<2> x = g.node(k);
    s.values[2 * k] = a[0] + B[0] * x[0] + B[1] * x[1];
    s.values[2 * k + 1] = a[1] + B[2] * x[0] + B[3] * x[1];
  }
  return s;
}

template <int D>
Vec<D> random_point(const Box<D>& b, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  Vec<D> x;
  for (int a = 0; a < D; ++a) x[a] = b.lower[a] + u(rng) * b.extent(a);
  return x;
}

template <int D>
Grid<D> rectilinear(const Box<D>& b, std::size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<double> gap(0.4, 1.6);
  std::array<Axis, D> axes;
  for (int a = 0; a < D; ++a) {
    std::vector<double> x{0};
    for (std::size_t i = 1; i < n; ++i) x.push_back(x.back() + gap(rng));
    for (double& v : x) v = b.lower[a] + b.extent(a) * v / x.back();
    x.back() = b.upper[a];
    axes[a] = Axis::from_nodes(x);
  }
  return Grid<D>(axes);
}

}  // namespace

TEST(GridVelocityField, LinearInTimeBetweenSnapshots) {
  const Grid<2> g = Grid<2>::uniform({{0, 0}, {1, 1}}, {5, 4});
  const std::array<double, 4> B0{1, 2, -1, 0.5}, B1{-3, 0, 2, 1}, B2{0, 1, 1, 0};
  const Vec<2> a0{1, 0}, a1{0, -2}, a2{4, 4};
  const GridVelocityField<2> f(g, {linear_snapshot(g, 0, a0, B0), linear_snapshot(g, 1, a1, B1),
                                   linear_snapshot(g, 3, a2, B2)},
                               Interpolation::linear);
  const Vec<2> x{0.37, 0.81};
  auto exact = [&](Vec<2> a, std::array<double, 4> B, Vec<2>& u, std::array<double, 4>& J) {
    u = {a[0] + B[0] * x[0] + B[1] * x[1], a[1] + B[2] * x[0] + B[3] * x[1]};
    J = B;
  };
  Vec<2> u0, u1, u2, u;
  std::array<double, 4> J0, J1, J2, J;
  exact(a0, B0, u0, J0);
  exact(a1, B1, u1, J1);
  exact(a2, B2, u2, J2);
  struct Expect {
    double t;
    double w0, w1, w2;
  };
  // Inside each interval linear, at the snapshot times that snapshot, outside the range the
  // nearest one.
  for (const Expect e : {Expect{0.25, 0.75, 0.25, 0}, Expect{0.5, 0.5, 0.5, 0}, Expect{2.5, 0, 0.25, 0.75},
                         Expect{0, 1, 0, 0}, Expect{1, 0, 1, 0}, Expect{3, 0, 0, 1}, Expect{-2, 1, 0, 0},
                         Expect{7, 0, 0, 1}}) {
    f.sample(e.t, x, u, J);
    for (int c = 0; c < 2; ++c)
      EXPECT_NEAR(u[c], e.w0 * u0[c] + e.w1 * u1[c] + e.w2 * u2[c], 1e-13) << "t = " << e.t;
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(J[k], e.w0 * J0[k] + e.w1 * J1[k] + e.w2 * J2[k], 1e-12) << "t = " << e.t;
  }
}

TEST(GridVelocityField, NonFiniteValueRejectedNamingOriginAndNode) {
  const Grid<2> g = Grid<2>::uniform({{0, 0}, {2, 1}}, {5, 3});
  auto s0 = linear_snapshot(g, 0, {1, 1}, {0, 0, 0, 0});
  auto s1 = linear_snapshot(g, 1, {1, 1}, {0, 0, 0, 0});
  const std::size_t node = g.linear_index({3, 1});  // at (1.5, 0.5)
  s1.values[node * 2 + 1] = std::numeric_limits<double>::quiet_NaN();
  try {
    GridVelocityField<2> f(g, {s0, s1}, Interpolation::linear, {}, "wind_0042.vti");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_THAT(msg, ::testing::StartsWith("wind_0042.vti: "));
    EXPECT_THAT(msg, HasSubstr("node " + std::to_string(node)));
    EXPECT_THAT(msg, HasSubstr("(1.5, 0.5)"));
    EXPECT_THAT(msg, HasSubstr("component y"));
    EXPECT_THAT(msg, HasSubstr("snapshot 1"));
    EXPECT_THAT(msg, HasSubstr("finite"));
  }
  s1.values[node * 2 + 1] = -std::numeric_limits<double>::infinity();
  EXPECT_THROW(GridVelocityField<2>(g, {s0, s1}, Interpolation::cubic), InputError);
}

TEST(GridVelocityField, RejectsBadSnapshotsWithMessages) {
  const Grid<2> g = Grid<2>::uniform({{0, 0}, {1, 1}}, {3, 3});
  auto expect_message = [&](std::vector<Snapshot> snaps, const std::string& part) {
    try {
      GridVelocityField<2> f(g, std::move(snaps), Interpolation::linear, {}, "case.toml");
      ADD_FAILURE() << "expected InputError with: " << part;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("case.toml: "));
      EXPECT_THAT(e.what(), HasSubstr(part));
    }
  };
  expect_message({}, "no velocity snapshot");
  expect_message({Snapshot{0, std::vector<double>(17)}}, "snapshot 0 has 17 values, expected 18 (9 nodes x 2)");
  auto s = linear_snapshot(g, 1, {0, 0}, {1, 0, 0, 1});
  expect_message({s, s}, "snapshot times must increase (snapshot 1 at t = 1 follows t = 1)");
}

// The divergence evaluate() returns is the trace of the Jacobian sample() returns, which is
// the derivative of the interpolant the particles move in (central differences of the
// interpolated velocity agree with it).
template <int D>
void check_divergence_is_trace(const VelocityField<D>& analytic, const Box<D>& box, std::mt19937& rng) {
  std::array<std::size_t, D> shape;
  shape.fill(9);
  for (const Grid<D>& g : {Grid<D>::uniform(box, shape), rectilinear<D>(box, 9, rng)}) {
    for (auto order : {Interpolation::linear, Interpolation::cubic}) {
      const GridVelocityField<D> f(g, sample_on_grid<D>(analytic, g, {0.0, 0.5}), order);
      constexpr std::size_t n = 200;
      std::array<std::vector<double>, D> x, u;
      std::vector<double> div(n);
      std::vector<Vec<D>> pts(n);
      for (std::size_t p = 0; p < n; ++p) {
        pts[p] = random_point(box, rng);
        for (int a = 0; a < D; ++a) x[a].push_back(pts[p][a]);
      }
      for (int a = 0; a < D; ++a) u[a].resize(n);
      ConstPoints<D> cx;
      MutablePoints<D> mu;
      for (int a = 0; a < D; ++a) cx.axis[a] = x[a].data(), mu.axis[a] = u[a].data();
      cx.size = mu.size = n;
      const double t = 0.3;
      f.evaluate(t, cx, mu, div.data());
      for (std::size_t p = 0; p < n; ++p) {
        Vec<D> up;
        std::array<double, D * D> J;
        f.sample(t, pts[p], up, J);
        double trace = 0;
        for (int a = 0; a < D; ++a) trace += J[a * D + a];
        EXPECT_DOUBLE_EQ(div[p], trace);
        for (int a = 0; a < D; ++a) EXPECT_DOUBLE_EQ(u[a][p], up[a]);
        // Central differences of the interpolated velocity; for linear order only where the
        // step stays inside the cell (the interpolant has kinks on cell faces).
        const double h = 1e-6;
        for (int b = 0; b < D; ++b) {
          const Axis& ax = g.axis(b);
          const std::size_t i = ax.cell(pts[p][b]);
          if (order == Interpolation::linear &&
              (pts[p][b] - ax.node(i) < 2 * h || ax.node(i + 1) - pts[p][b] < 2 * h))
            continue;
          Vec<D> xp = pts[p], xm = pts[p], uplus, uminus;
          xp[b] += h, xm[b] -= h;
          std::array<double, D * D> Jdummy;
          f.sample(t, xp, uplus, Jdummy);
          f.sample(t, xm, uminus, Jdummy);
          for (int c = 0; c < D; ++c)
            EXPECT_NEAR(J[c * D + b], (uplus[c] - uminus[c]) / (2 * h), 1e-6 * (1 + std::abs(J[c * D + b])));
        }
      }
    }
  }
}

TEST(GridVelocityField, DivergenceIsTraceOfInterpolatedJacobian2D) {
  std::mt19937 rng(1);
  check_divergence_is_trace<2>(Swirl(1.5), {{0, 0}, {1, 1}}, rng);
}

TEST(GridVelocityField, DivergenceIsTraceOfInterpolatedJacobian3D) {
  std::mt19937 rng(2);
  check_divergence_is_trace<3>(Deformation3D(3), {{0, 0, 0}, {1, 1, 1}}, rng);
}

TEST(GridVelocityField, ReproducesLinearFieldAndItsDivergence) {
  // A linear field sampled on any grid is reproduced everywhere, divergence D alpha included.
  std::mt19937 rng(4);
  const Box<3> box{{-1, 0, 0}, {1, 2, 1}};
  const LinearExpansion<3> le(box, {0.1, 0.9, 0.4}, 0.35);
  const Grid<3> g = rectilinear<3>(box, 6, rng);
  for (auto order : {Interpolation::linear, Interpolation::cubic}) {
    const GridVelocityField<3> f(g, sample_on_grid<3>(le, g, {0}), order);
    for (int trial = 0; trial < 100; ++trial) {
      const Vec<3> x = random_point(box, rng);
      Vec<3> u, ue;
      std::array<double, 9> J, Je;
      f.sample(0, x, u, J);
      le.sample(0, x, ue, Je);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(u[a], ue[a], 1e-13);
      for (int k = 0; k < 9; ++k) EXPECT_NEAR(J[k], Je[k], 1e-12);
      EXPECT_NEAR(J[0] + J[4] + J[8], 3 * 0.35, 1e-12);
    }
  }
}

TEST(GridVelocityField, PeriodicAxesWrapQueries) {
  // Periodic in x only: a query a period away in x gives the same velocity; in y it clamps.
  const Box<2> box{{0, 0}, {1, 1}};
  const Grid<2> g = Grid<2>::uniform(box, {17, 9});
  Snapshot s{0, std::vector<double>(g.node_count() * 2)};
  for (std::size_t k = 0; k < g.node_count(); ++k) {
    const Vec<2> x = g.node(k);
    s.values[2 * k] = std::sin(2 * std::numbers::pi * x[0]) + x[1];
    s.values[2 * k + 1] = std::cos(2 * std::numbers::pi * x[0]);
  }
  const GridVelocityField<2> f(g, {s}, Interpolation::cubic, {true, false});
  EXPECT_EQ(f.periodic(), (std::array<bool, 2>{true, false}));
  std::mt19937 rng(8);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec<2> x = random_point(box, rng);
    Vec<2> u, uw;
    std::array<double, 4> J, Jw;
    f.sample(0, x, u, J);
    for (double shift : {1.0, -1.0, 3.0}) {
      f.sample(0, {x[0] + shift, x[1]}, uw, Jw);
      EXPECT_NEAR(uw[0], u[0], 1e-12);
      EXPECT_NEAR(uw[1], u[1], 1e-12);
      EXPECT_NEAR(Jw[0], J[0], 1e-9);
    }
    // Across the periodic boundary the interpolant is continuous with a continuous slope.
    Vec<2> ulo, uhi;
    f.sample(0, {1e-9, x[1]}, ulo, J);
    f.sample(0, {1 - 1e-9, x[1]}, uhi, Jw);
    EXPECT_NEAR(ulo[0], uhi[0], 1e-7);
    EXPECT_NEAR(J[0], Jw[0], 1e-6);
  }
}

TEST(GridVelocityField, DescribeNamesOriginShapeAndOrder) {
  const Grid<2> g = Grid<2>::uniform({{0, 0}, {1, 1}}, {4, 3});
  const GridVelocityField<2> f(g, {linear_snapshot(g, 0, {0, 0}, {0, 0, 0, 0})}, Interpolation::cubic, {}, "piv.vti");
  EXPECT_EQ(f.describe(), "piv.vti: 4x3 uniform grid, 1 snapshot(s), cubic interpolation");
  EXPECT_EQ(f.domain().upper, (Vec<2>{1, 1}));
}

namespace {

/// Points that exercise every branch of the fused linear path: random ones inside, nodes and
/// cell faces, the domain's faces, a period away and beyond the non-periodic faces, and NaN.
template <int D>
std::vector<Vec<D>> awkward_points(const Grid<D>& g, std::mt19937& rng) {
  const Box<D> box = g.bounds();
  std::vector<Vec<D>> pts;
  for (int k = 0; k < 300; ++k) pts.push_back(random_point(box, rng));
  std::uniform_int_distribution<std::size_t> node(0, g.node_count() - 1);
  for (int k = 0; k < 50; ++k) pts.push_back(g.node(node(rng)));
  std::uniform_real_distribution<double> u(-1.5, 2.5);
  for (int k = 0; k < 200; ++k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a) x[a] = box.lower[a] + u(rng) * box.extent(a);
    pts.push_back(x);
  }
  for (int a = 0; a < D; ++a)
    for (double edge : {box.lower[a], box.upper[a], std::nextafter(box.upper[a], -INFINITY),
                        std::nextafter(box.lower[a], -INFINITY), std::nextafter(box.lower[a], INFINITY)}) {
      Vec<D> x = random_point(box, rng);
      x[a] = edge;
      pts.push_back(x);
    }
  Vec<D> nan = random_point(box, rng);
  nan[0] = std::numeric_limits<double>::quiet_NaN();
  pts.push_back(nan);
  return pts;
}

/// evaluate() (the fused linear path) against sample() and the trace (the pointwise path):
/// the same bits, NaN where NaN, at times before, between and after the snapshots.
template <int D, class T>
void check_fused_linear_matches_pointwise(const VelocityField<D>& analytic, const Grid<D>& g,
                                          std::array<bool, D> periodic, std::mt19937& rng) {
  const GridVelocityField<D, T> f(g, sample_on_grid<D>(analytic, g, {0.0, 0.5, 1.25}), Interpolation::linear,
                                  periodic);
  const auto pts = awkward_points<D>(g, rng);
  const std::size_t n = pts.size();
  std::array<std::vector<double>, D> x, u;
  for (int a = 0; a < D; ++a) {
    u[a].assign(n, 0);
    for (const auto& p : pts) x[a].push_back(p[a]);
  }
  std::vector<double> div(n);
  ConstPoints<D> cx;
  MutablePoints<D> mu;
  for (int a = 0; a < D; ++a) cx.axis[a] = x[a].data(), mu.axis[a] = u[a].data();
  cx.size = mu.size = n;
  auto same = [](double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; };
  for (double t : {-1.0, 0.0, 0.3, 0.5, 0.9, 1.25, 7.0}) {
    f.evaluate(t, cx, mu, div.data());
    for (std::size_t p = 0; p < n; ++p) {
      Vec<D> up;
      std::array<double, D * D> J;
      f.sample(t, pts[p], up, J);
      double trace = 0;
      for (int a = 0; a < D; ++a) trace += J[a * D + a];
      ASSERT_TRUE(same(div[p], trace)) << "t = " << t << ", point " << p << ": " << div[p] << " vs " << trace;
      for (int a = 0; a < D; ++a) ASSERT_TRUE(same(u[a][p], up[a])) << "t = " << t << ", point " << p;
    }
  }
}

}  // namespace

TEST(GridVelocityField, FusedLinearPathGivesTheBitsOfThePointwisePath) {
  std::mt19937 rng(11);
  const Box<2> box2{{-0.3, 0.1}, {1.1, 0.9}};
  const Swirl swirl(1.5);
  for (const Grid<2>& g : {Grid<2>::uniform(box2, {13, 9}), rectilinear<2>(box2, 11, rng)})
    for (auto periodic : {std::array<bool, 2>{}, std::array<bool, 2>{true, false}, std::array<bool, 2>{true, true}}) {
      check_fused_linear_matches_pointwise<2, double>(swirl, g, periodic, rng);
      check_fused_linear_matches_pointwise<2, float>(swirl, g, periodic, rng);
    }
  const Box<3> box3{{0, 0, 0}, {1, 1, 1}};
  const Deformation3D deformation(3);
  for (const Grid<3>& g : {Grid<3>::uniform(box3, {9, 7, 8}), rectilinear<3>(box3, 7, rng)})
    for (auto periodic : {std::array<bool, 3>{}, std::array<bool, 3>{false, true, true}}) {
      check_fused_linear_matches_pointwise<3, double>(deformation, g, periodic, rng);
      check_fused_linear_matches_pointwise<3, float>(deformation, g, periodic, rng);
    }
}

// Node values rounded to float (relative error at most 2^-24) move the interpolated velocity
// by at most 2^-24 max |u| (the weights are a partition of unity, all >= 0) and each
// derivative by at most 2 / h times that.
TEST(GridVelocityField, Float32ValuesGiveVelocitiesWithinFloatRounding) {
  const ABCFlow abc(1, std::sqrt(2.0 / 3.0), std::sqrt(1.0 / 3.0));
  const Grid<3> g = Grid<3>::uniform(abc.domain(), {33, 33, 33});
  const auto snaps = sample_on_grid<3>(abc, g, {0.0});
  const GridVelocityField<3> f64(g, snaps, Interpolation::linear, {true, true, true});
  const GridVelocityField<3, float> f32(g, snaps, Interpolation::linear, {true, true, true});
  double umax = 0;
  for (double v : snaps[0].values) umax = std::max(umax, std::abs(v));
  for (std::size_t k = 0; k < snaps[0].values.size(); ++k)
    ASSERT_EQ(f32.snapshots()[0].values[k], static_cast<float>(snaps[0].values[k]));
  const double du = 0x1p-24 * umax * (1 + 1e-12), ddiv = 3 * 2 / g.axis(0).spacing() * du;
  std::mt19937 rng(5);
  const std::size_t n = 2000;
  std::array<std::vector<double>, 3> x, u64, u32;
  for (std::size_t p = 0; p < n; ++p) {
    const Vec<3> xp = random_point(abc.domain(), rng);
    for (int a = 0; a < 3; ++a) x[a].push_back(xp[a]);
  }
  std::vector<double> d64(n), d32(n);
  ConstPoints<3> cx;
  MutablePoints<3> m64, m32;
  for (int a = 0; a < 3; ++a) {
    u64[a].resize(n), u32[a].resize(n);
    cx.axis[a] = x[a].data(), m64.axis[a] = u64[a].data(), m32.axis[a] = u32[a].data();
  }
  cx.size = m64.size = m32.size = n;
  f64.evaluate(0, cx, m64, d64.data());
  f32.evaluate(0, cx, m32, d32.data());
  double worst_u = 0, worst_div = 0;
  for (std::size_t p = 0; p < n; ++p) {
    for (int a = 0; a < 3; ++a) worst_u = std::max(worst_u, std::abs(u32[a][p] - u64[a][p]));
    worst_div = std::max(worst_div, std::abs(d32[p] - d64[p]));
  }
  EXPECT_LE(worst_u, du);
  EXPECT_LE(worst_div, ddiv);
  EXPECT_GT(worst_u, 0.0);  // the values did change: the field is really float
  EXPECT_THAT(f32.describe(), HasSubstr("linear interpolation, float32 values"));
}

TEST(GridVelocityField, Float32RejectsValuesBeyondItsRange) {
  const Grid<2> g = Grid<2>::uniform({{0, 0}, {1, 1}}, {3, 3});
  Snapshot s = linear_snapshot(g, 0, {0, 0}, {0, 0, 0, 0});
  s.values[7] = 1e39;
  EXPECT_NO_THROW(GridVelocityField<2>(g, {s}, Interpolation::linear));
  try {
    GridVelocityField<2, float> f(g, {s}, Interpolation::linear, {}, "big.vti");
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("big.vti: velocity 1e+39 (component y) in snapshot 0 at node 3 is beyond the "
                                    "range of float32 values"));
  }
}
