// Tensor-product interpolation (interpolation.hpp): exactness on the polynomials each order
// must reproduce, on uniform and rectilinear grids, with the analytic gradient; measured
// orders of convergence; periodic axes; clamping outside the grid; the value-and-diagonal
// linear kernel giving the bits of the general one, with double and float values.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "partrans/core/grid/interpolation.hpp"

using namespace partrans;
using std::numbers::pi;

namespace {

template <int D>
using Scalar = std::function<double(const Vec<D>&)>;

template <int D>
std::vector<double> sample(const Grid<D>& g, const Scalar<D>& f) {
  std::vector<double> v(g.node_count());
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = f(g.node(k));
  return v;
}

/// Interpolated value at x, and its gradient into `grad`.
template <int D>
double interp(const Grid<D>& g, const std::vector<double>& v, Interpolation order, const Vec<D>& x,
              Vec<D>& grad, std::array<bool, D> periodic = {}) {
  double value;
  if (order == Interpolation::linear) {
    std::array<Stencil<2>, D> st;
    for (int a = 0; a < D; ++a) st[a] = linear_stencil(g.axis(a), x[a]);
    interpolate<D, 2, 1>(g, v.data(), st, &value, grad.data());
  } else {
    std::array<Stencil<4>, D> st;
    for (int a = 0; a < D; ++a) st[a] = cubic_stencil(g.axis(a), x[a], periodic[a]);
    interpolate<D, 4, 1>(g, v.data(), st, &value, grad.data());
  }
  return value;
}

/// Axis of n nodes on [lo, hi] with random gaps between 0.3 and 1.7 times the mean.
Axis random_axis(double lo, double hi, std::size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<double> gap(0.3, 1.7);
  std::vector<double> x{0};
  for (std::size_t i = 1; i < n; ++i) x.push_back(x.back() + gap(rng));
  for (double& v : x) v = lo + (hi - lo) * v / x.back();
  x.back() = hi;
  return Axis::from_nodes(x);
}

/// Smoothly stretched axis x = xi + 0.08 sin(2 pi xi) over [0, 1] (spacings vary by a factor
/// of about 3), refined by halving the xi spacing; its spacing is periodic too.
Axis stretched_axis(std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = double(i) / double(n - 1);
    x[i] = xi + 0.08 * std::sin(2 * pi * xi);
  }
  x.back() = 1;
  return Axis::from_nodes(x);
}

template <int D>
Grid<D> uniform_grid(std::size_t n) {
  Box<D> b;
  for (int a = 0; a < D; ++a) b.lower[a] = -0.5, b.upper[a] = 1.0 + 0.25 * a;
  std::array<std::size_t, D> s;
  for (int a = 0; a < D; ++a) s[a] = n + std::size_t(a);
  return Grid<D>::uniform(b, s);
}

template <int D>
Grid<D> rectilinear_grid(std::size_t n, std::mt19937& rng) {
  std::array<Axis, D> axes;
  for (int a = 0; a < D; ++a) axes[a] = random_axis(-0.5, 1.0 + 0.25 * a, n + std::size_t(a), rng);
  return Grid<D>(axes);
}

template <int D>
Vec<D> random_point(const Box<D>& b, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  Vec<D> x;
  for (int a = 0; a < D; ++a) x[a] = b.lower[a] + u(rng) * b.extent(a);
  return x;
}

/// Multilinear field (every product of distinct coordinates) and its gradient.
template <int D>
double multilinear(const Vec<D>& x, Vec<D>* grad) {
  // f = 1.5 + sum (a+1) x_a - 2 x0 x1 + 0.7 x0 x2 - 1.1 x1 x2 + 3 x0 x1 x2 (terms for D present)
  const double x0 = x[0], x1 = D > 1 ? x[D > 1 ? 1 : 0] : 0, x2 = D > 2 ? x[D > 2 ? 2 : 0] : 0;
  const double f = 1.5 + x0 + 2 * x1 + 3 * x2 - 2 * x0 * x1 + 0.7 * x0 * x2 - 1.1 * x1 * x2 + 3 * x0 * x1 * x2;
  if (grad) {
    Vec<3> g{1 - 2 * x1 + 0.7 * x2 + 3 * x1 * x2, 2 - 2 * x0 - 1.1 * x2 + 3 * x0 * x2,
             3 + 0.7 * x0 - 1.1 * x1 + 3 * x0 * x1};
    for (int a = 0; a < D; ++a) (*grad)[a] = g[a];
  }
  return f;
}

/// Full quadratic in each coordinate (degree 2 per variable, cross terms included).
template <int D>
double quadratic(const Vec<D>& x, Vec<D>* grad) {
  const double x0 = x[0], x1 = D > 1 ? x[D > 1 ? 1 : 0] : 0, x2 = D > 2 ? x[D > 2 ? 2 : 0] : 0;
  const double f = 0.3 - x0 + 2 * x0 * x0 + 1.5 * x1 - 0.8 * x1 * x1 + x0 * x1 + 0.5 * x0 * x0 * x1 +
                   0.25 * x2 * x2 - 2 * x0 * x2 + 0.6 * x1 * x1 * x2;
  if (grad) {
    Vec<3> g{-1 + 4 * x0 + x1 + x0 * x1 - 2 * x2, 1.5 - 1.6 * x1 + x0 + 0.5 * x0 * x0 + 1.2 * x1 * x2,
             0.5 * x2 - 2 * x0 + 0.6 * x1 * x1};
    for (int a = 0; a < D; ++a) (*grad)[a] = g[a];
  }
  return f;
}

template <int D>
void check_exact(const Grid<D>& g, Interpolation order, double (*f)(const Vec<D>&, Vec<D>*),
                 std::mt19937& rng) {
  const auto v = sample<D>(g, [&](const Vec<D>& x) { return f(x, nullptr); });
  for (int trial = 0; trial < 300; ++trial) {
    const Vec<D> x = random_point(g.bounds(), rng);
    Vec<D> grad, exact_grad;
    const double value = interp<D>(g, v, order, x, grad);
    EXPECT_NEAR(value, f(x, &exact_grad), 1e-12);
    for (int a = 0; a < D; ++a) EXPECT_NEAR(grad[a], exact_grad[a], 1e-11) << "axis " << a;
  }
  // At the nodes themselves too (cell boundaries, the ends).
  for (std::size_t k = 0; k < g.node_count(); k += 7) {
    Vec<D> grad;
    EXPECT_NEAR(interp<D>(g, v, order, g.node(k), grad), v[k], 1e-12);
  }
}

}  // namespace

template <class T>
class InterpolationExactness : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 1>, std::integral_constant<int, 2>,
                              std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(InterpolationExactness, Dims);

TYPED_TEST(InterpolationExactness, LinearIsExactOnMultilinearFields) {
  constexpr int D = TypeParam::value;
  std::mt19937 rng(11);
  check_exact<D>(uniform_grid<D>(6), Interpolation::linear, multilinear<D>, rng);
  check_exact<D>(rectilinear_grid<D>(6, rng), Interpolation::linear, multilinear<D>, rng);
}

TYPED_TEST(InterpolationExactness, CubicIsExactOnQuadratics) {
  constexpr int D = TypeParam::value;
  std::mt19937 rng(12);
  // 3 nodes: one cell pair, every slope one-sided or central; 6: interior cells too.
  for (std::size_t n : {3u, 6u}) {
    check_exact<D>(uniform_grid<D>(n), Interpolation::cubic, quadratic<D>, rng);
    check_exact<D>(rectilinear_grid<D>(n, rng), Interpolation::cubic, quadratic<D>, rng);
  }
  // Cubic is exact on multilinear fields as well.
  check_exact<D>(rectilinear_grid<D>(5, rng), Interpolation::cubic, multilinear<D>, rng);
}

TEST(Interpolation, LinearIsNotExactOnQuadratics) {
  // The exactness tests can fail: the same check sees the error of linear on x^2.
  const Grid<1> g = Grid<1>::uniform({{0}, {1}}, {5});
  const auto v = sample<1>(g, [](const Vec<1>& x) { return x[0] * x[0]; });
  Vec<1> grad;
  // Mid-cell error of linear interpolation of x^2 is h^2 / 4, h = 0.25.
  EXPECT_NEAR(interp<1>(g, v, Interpolation::linear, {0.125}, grad) - 0.125 * 0.125, 0.25 * 0.25 / 4, 1e-15);
}

TEST(Interpolation, StencilWeightsArePartitionOfUnity) {
  std::mt19937 rng(5);
  const Axis axes[] = {Axis::uniform(0, 1, 9), random_axis(0, 1, 9, rng), random_axis(0, 1, 3, rng)};
  std::uniform_real_distribution<double> u(0, 1);
  for (const Axis& a : axes)
    for (int trial = 0; trial < 200; ++trial) {
      const double x = u(rng);
      const Stencil<2> l = linear_stencil(a, x);
      EXPECT_NEAR(l.w[0] + l.w[1], 1, 1e-15);
      EXPECT_NEAR(l.dw[0] + l.dw[1], 0, 1e-12);
      for (bool periodic : {false, true}) {
        const Stencil<4> c = cubic_stencil(a, x, periodic);
        EXPECT_NEAR(c.w[0] + c.w[1] + c.w[2] + c.w[3], 1, 1e-14);
        EXPECT_NEAR(c.dw[0] + c.dw[1] + c.dw[2] + c.dw[3], 0, 1e-11);
        for (std::size_t k : c.node) EXPECT_LT(k, a.size());
      }
    }
}

namespace {

/// Max error of the interpolant of `f` on `g`, value and x-derivative, over 4000 fixed random
/// points of [0,1]^2 and points in the first and last cells of each axis.
std::pair<double, double> max_error_2d(const Grid<2>& g, Interpolation order, std::array<bool, 2> periodic = {}) {
  // Periodic in x and y on [0,1]^2 when `periodic` asks for it, not otherwise.
  const bool per = periodic[0];
  auto f = [per](const Vec<2>& x) {
    return per ? std::sin(2 * pi * x[0]) * std::cos(2 * pi * x[1])
               : std::sin(2 * pi * x[0]) * std::cos(pi * x[1]) + 0.5 * std::sin(3 * x[1]);
  };
  auto fx = [per](const Vec<2>& x) {
    return 2 * pi * std::cos(2 * pi * x[0]) * (per ? std::cos(2 * pi * x[1]) : std::cos(pi * x[1]));
  };
  const auto v = sample<2>(g, f);
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(0, 1), edge(0, 1e-3);
  double ev = 0, eg = 0;
  for (int trial = 0; trial < 4400; ++trial) {
    Vec<2> x{u(rng), u(rng)};
    if (trial >= 4000) x = {trial % 2 ? edge(rng) : 1 - edge(rng), trial % 4 < 2 ? edge(rng) : 1 - edge(rng)};
    Vec<2> grad;
    ev = std::max(ev, std::abs(interp<2>(g, v, order, x, grad, periodic) - f(x)));
    eg = std::max(eg, std::abs(grad[0] - fx(x)));
  }
  return {ev, eg};
}

struct Orders {
  double value, gradient;
};

Orders measured_order(const Grid<2>& coarse, const Grid<2>& fine, Interpolation order,
                      std::array<bool, 2> periodic = {}) {
  const auto [v1, g1] = max_error_2d(coarse, order, periodic);
  const auto [v2, g2] = max_error_2d(fine, order, periodic);
  return {std::log2(v1 / v2), std::log2(g1 / g2)};
}

}  // namespace

// Orders log2(e_h / e_{h/2}) of the max error on a sin/cos field over [0,1]^2, h = 1/32 and
// 1/64. Measured (uniform / stretched rectilinear): linear value 1.93 / 1.96, x-derivative
// 1.00 / 0.98; cubic value 3.04 / 2.98, x-derivative 1.99 / 1.96.
TEST(InterpolationOrder, LinearIsSecondOrder) {
  const Box<2> b{{0, 0}, {1, 1}};
  const Orders o = measured_order(Grid<2>::uniform(b, {33, 33}), Grid<2>::uniform(b, {65, 65}), Interpolation::linear);
  EXPECT_GT(o.value, 1.8);
  EXPECT_LT(o.value, 2.3);
  EXPECT_GT(o.gradient, 0.9);
}

TEST(InterpolationOrder, CubicIsThirdOrder) {
  const Box<2> b{{0, 0}, {1, 1}};
  const Orders o = measured_order(Grid<2>::uniform(b, {33, 33}), Grid<2>::uniform(b, {65, 65}), Interpolation::cubic);
  EXPECT_GT(o.value, 2.7);
  EXPECT_LT(o.value, 3.5);
  EXPECT_GT(o.gradient, 1.8);
}

TEST(InterpolationOrder, OrdersHoldOnRectilinearGrid) {
  const Grid<2> coarse({stretched_axis(33), stretched_axis(33)});
  const Grid<2> fine({stretched_axis(65), stretched_axis(65)});
  ASSERT_FALSE(coarse.is_uniform());
  const Orders lin = measured_order(coarse, fine, Interpolation::linear);
  EXPECT_GT(lin.value, 1.8);
  const Orders cub = measured_order(coarse, fine, Interpolation::cubic);
  EXPECT_GT(cub.value, 2.7);
  EXPECT_GT(cub.gradient, 1.8);
}

// Periodic axes: sin(2 pi x) cos(2 pi y) on [0,1]^2 is periodic; the error must keep the
// third order everywhere, the cells next to the periodic boundary included (they use the
// nodes across it for their slopes). Measured (uniform / stretched): value order 3.10 / 3.16,
// x-derivative 2.00 / 1.99; before the fix of AxisView::coord, 1.0 and 0.
TEST(InterpolationPeriodic, CubicIsThirdOrderUpToTheBoundary) {
  const Box<2> b{{0, 0}, {1, 1}};
  const Orders uni = measured_order(Grid<2>::uniform(b, {33, 33}), Grid<2>::uniform(b, {65, 65}),
                                    Interpolation::cubic, {true, true});
  EXPECT_GT(uni.value, 2.7);
  EXPECT_GT(uni.gradient, 1.8);
  const Orders str = measured_order(Grid<2>({stretched_axis(33), stretched_axis(33)}),
                                    Grid<2>({stretched_axis(65), stretched_axis(65)}), Interpolation::cubic,
                                    {true, true});
  EXPECT_GT(str.value, 2.7);
  EXPECT_GT(str.gradient, 1.8);
}

TEST(InterpolationPeriodic, MatchesNonPeriodicInterpolationOnGhostExtendedAxis) {
  // A periodic axis is the same as a longer non-periodic one carrying copies of the nodes
  // across the boundary: away from the long axis's ends the two interpolants are equal.
  std::mt19937 rng(17);
  const Axis a = random_axis(0, 1, 12, rng);
  const double period = 1;
  std::vector<double> ext;
  const std::size_t p = a.size() - 1;  // period in nodes
  for (std::size_t i = p - 3; i < p; ++i) ext.push_back(a.node(i) - period);
  for (std::size_t i = 0; i < a.size(); ++i) ext.push_back(a.node(i));
  for (std::size_t i = 1; i <= 3; ++i) ext.push_back(a.node(i) + period);
  const Grid<1> gp({a}), ge({Axis::from_nodes(ext)});
  auto f = [](const Vec<1>& x) { return std::cos(2 * pi * x[0]) + 0.3 * std::sin(4 * pi * x[0]); };
  const auto vp = sample<1>(gp, f), ve = sample<1>(ge, f);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 500; ++trial) {
    const double x = trial == 0 ? 0.0 : trial == 1 ? 1.0 : u(rng);
    Vec<1> gper, gext;
    const double yp = interp<1>(gp, vp, Interpolation::cubic, {x}, gper, {true});
    const double ye = interp<1>(ge, ve, Interpolation::cubic, {x}, gext);
    EXPECT_NEAR(yp, ye, 1e-13) << "x = " << x;
    EXPECT_NEAR(gper[0], gext[0], 1e-11) << "x = " << x;
  }
}

TEST(Interpolation, ClampsOutsideTheGrid) {
  const Grid<2> g = Grid<2>::uniform({{0, 0}, {1, 1}}, {5, 5});
  const auto v = sample<2>(g, [](const Vec<2>& x) { return x[0] * x[0] + 3 * x[1]; });
  for (auto order : {Interpolation::linear, Interpolation::cubic}) {
    Vec<2> g_out, g_in;
    const double out = interp<2>(g, v, order, {1.7, -0.4}, g_out);
    const double in = interp<2>(g, v, order, {1.0, 0.0}, g_in);
    EXPECT_EQ(out, in);
    EXPECT_EQ(g_out, g_in);
  }
}

TEST(Interpolation, CubicFallsBackToLinearOnTwoNodeAxis) {
  const Grid<2> g({Axis::uniform(0, 1, 2), Axis::uniform(0, 1, 5)});
  const auto v = sample<2>(g, [](const Vec<2>& x) { return 2 * x[0] + x[1] * x[1]; });
  Vec<2> grad;
  EXPECT_NEAR(interp<2>(g, v, Interpolation::cubic, {0.3, 0.6}, grad), 0.6 + 0.36, 1e-14);
  EXPECT_NEAR(grad[0], 2, 1e-13);
  EXPECT_NEAR(grad[1], 1.2, 1e-13);
}

TEST(Interpolation, InterleavedComponents) {
  // C components interleaved per node are interpolated independently.
  const Grid<2> g = Grid<2>::uniform({{0, 0}, {2, 1}}, {4, 3});
  std::vector<double> v(g.node_count() * 2);
  for (std::size_t k = 0; k < g.node_count(); ++k) {
    const Vec<2> x = g.node(k);
    v[2 * k] = 1 + x[0] * x[1];
    v[2 * k + 1] = 2 * x[0] - x[1];
  }
  std::array<Stencil<2>, 2> st{linear_stencil(g.axis(0), 0.9), linear_stencil(g.axis(1), 0.35)};
  double value[2], grad[4];
  interpolate<2, 2, 2>(g, v.data(), st, value, grad);
  EXPECT_NEAR(value[0], 1 + 0.9 * 0.35, 1e-14);
  EXPECT_NEAR(value[1], 1.8 - 0.35, 1e-14);
  EXPECT_NEAR(grad[0], 0.35, 1e-13);  // d v0 / dx
  EXPECT_NEAR(grad[1], 0.9, 1e-13);   // d v0 / dy
  EXPECT_NEAR(grad[2], 2, 1e-13);
  EXPECT_NEAR(grad[3], -1, 1e-13);
}

// linear_value_and_diagonal gives, bit for bit, the value and the diagonal of the Jacobian
// that interpolate<D, 2, D> gives, for double values and for float ones (converted exactly to
// double in both), on uniform and rectilinear grids, inside and clamped outside.
template <class T>
class LinearValueAndDiagonal : public ::testing::Test {};
TYPED_TEST_SUITE(LinearValueAndDiagonal, Dims);

TYPED_TEST(LinearValueAndDiagonal, GivesTheBitsOfTheGeneralKernel) {
  constexpr int D = TypeParam::value;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> value(-2, 2), beyond(-0.5, 1.5);
  for (const Grid<D>& g : {uniform_grid<D>(7), rectilinear_grid<D>(6, rng)}) {
    std::vector<double> v(g.node_count() * D);
    for (double& x : v) x = value(rng);
    const std::vector<float> vf(v.begin(), v.end());
    const std::vector<double> vfd(vf.begin(), vf.end());
    const Box<D> box = g.bounds();
    for (int trial = 0; trial < 300; ++trial) {
      Vec<D> x = random_point(box, rng);
      if (trial % 3 == 0)
        for (int a = 0; a < D; ++a) x[a] = box.lower[a] + beyond(rng) * box.extent(a);
      std::array<Stencil<2>, D> st;
      for (int a = 0; a < D; ++a) st[a] = linear_stencil(g.axis(a), x[a]);
      double u[D], grad[D * D], u2[D], diag[D];
      interpolate<D, 2, D>(g, v.data(), st, u, grad);
      linear_value_and_diagonal<D>(g, v.data(), st, u2, diag);
      for (int a = 0; a < D; ++a) {
        ASSERT_EQ(u2[a], u[a]);
        ASSERT_EQ(diag[a], grad[a * D + a]);
      }
      interpolate<D, 2, D>(g, vfd.data(), st, u, grad);
      linear_value_and_diagonal<D>(g, vf.data(), st, u2, diag);
      for (int a = 0; a < D; ++a) {
        ASSERT_EQ(u2[a], u[a]);
        ASSERT_EQ(diag[a], grad[a * D + a]);
      }
    }
  }
}
