// Properties of the smoothing functions (kernels.hpp): normalisation in 1D, 2D and 3D,
// vanishing first moment, second moments checked against closed forms, compact support, and
// the interpolating properties of M4' on a lattice.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "partrans/core/kernels/kernels.hpp"

using namespace partrans;

namespace {

template <class K, int Dim>
struct Case {
  using Kernel = K;
  static constexpr int D = Dim;
};

// 5-point Gauss-Legendre on [-1, 1]: exact for polynomials of degree 9.
constexpr double gl_x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                            0.9061798459386640};
constexpr double gl_w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                            0.4786286704993665, 0.2369268850561891};

constexpr double sphere_area(int d) {
  return d == 1 ? 2.0 : d == 2 ? 2 * std::numbers::pi : 4 * std::numbers::pi;
}

/// Integral of |x|^power zeta_eps(x) over R^D for a radial kernel, by composite
/// Gauss-Legendre in r on pieces of 0.05 eps (the profiles' break points q = 1, 2, 3 are
/// piece ends, so each piece integrates a smooth function).
template <class K, int D>
double radial_moment(int power, double eps) {
  const double piece = 0.05 * eps;
  const int pieces = static_cast<int>(std::lround(K::support / 0.05));
  double sum = 0;
  for (int k = 0; k < pieces; ++k) {
    const double mid = (k + 0.5) * piece;
    for (int g = 0; g < 5; ++g) {
      const double r = mid + 0.5 * piece * gl_x[g];
      Vec<D> x{};
      x[0] = r;
      sum += 0.5 * piece * gl_w[g] * std::pow(r, D - 1 + power) * K::template value<D>(x, eps);
    }
  }
  return sphere_area(D) * sum;
}

/// Midpoint rule over a tensor grid of step `step` covering the support, shifted off the
/// origin by a fraction of a step so that the first moment is not zero by symmetry alone.
/// Returns the integrals of zeta, x_0 zeta and x_0^2 zeta.
template <class K, int D>
std::array<double, 3> tensor_moments(double eps, double step) {
  const double r = K::support * eps;
  const auto n = static_cast<long>(std::ceil(2 * r / step)) + 2;
  const double start = -r - step + 0.3 * step;
  std::array<double, 3> m{};
  long total = 1;
  for (int a = 0; a < D; ++a) total *= n;
  const double cell = std::pow(step, D);
  for (long k = 0; k < total; ++k) {
    long rest = k;
    Vec<D> x;
    for (int a = 0; a < D; ++a) {
      x[a] = start + (double(rest % n) + 0.5) * step;
      rest /= n;
    }
    const double w = K::template value<D>(x, eps) * cell;
    m[0] += w;
    m[1] += x[0] * w;
    m[2] += x[0] * x[0] * w;
  }
  return m;
}

}  // namespace

template <class C>
class RadialKernel : public ::testing::Test {};
using RadialCases =
    ::testing::Types<Case<M4Kernel, 1>, Case<M4Kernel, 2>, Case<M4Kernel, 3>, Case<WendlandC2Kernel, 1>,
                     Case<WendlandC2Kernel, 2>, Case<WendlandC2Kernel, 3>, Case<WendlandC4Kernel, 1>,
                     Case<WendlandC4Kernel, 2>, Case<WendlandC4Kernel, 3>, Case<GaussianKernel, 1>,
                     Case<GaussianKernel, 2>, Case<GaussianKernel, 3>>;
TYPED_TEST_SUITE(RadialKernel, RadialCases);

TYPED_TEST(RadialKernel, IntegratesToOneByRadialQuadrature) {
  using K = typename TypeParam::Kernel;
  constexpr int D = TypeParam::D;
  for (double eps : {0.7, 1.0, 2.5}) EXPECT_NEAR((radial_moment<K, D>(0, eps)), 1.0, 1e-12) << "eps " << eps;
}

TYPED_TEST(RadialKernel, TensorGridIntegralOneFirstMomentZeroSecondPositive) {
  using K = typename TypeParam::Kernel;
  constexpr int D = TypeParam::D;
  const double eps = 0.7;
  // The midpoint rule on the D-dimensional function itself, not only along a ray. Measured
  // quadrature errors: below 1e-10 for the compact kernels, up to 2e-7 for the Gaussian, whose
  // truncation at q = 3 is a jump the rule resolves only to first order in the step.
  const double step = (D == 1 ? 0.002 : D == 2 ? 0.01 : 0.04) * eps;
  const auto m = tensor_moments<K, D>(eps, step);
  EXPECT_NEAR(m[0], 1.0, 1e-6);
  EXPECT_NEAR(m[1], 0.0, 1e-6 * eps);
  // Per-axis second moment: positive, and equal to the radial one divided by D.
  EXPECT_GT(m[2], 0.0);
  EXPECT_NEAR(m[2], (radial_moment<K, D>(2, eps)) / D, 1e-6 * eps * eps);
}

TYPED_TEST(RadialKernel, VanishesBeyondSupportAndIsPositiveInside) {
  using K = typename TypeParam::Kernel;
  constexpr int D = TypeParam::D;
  const double eps = 0.3;
  const double r = K::support * eps;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 100; ++trial) {
    Vec<D> dir;
    for (auto& v : dir) v = normal(rng);
    dir = (1 / norm(dir)) * dir;
    EXPECT_EQ(K::template value<D>(1.0001 * r * dir, eps), 0.0);
    EXPECT_EQ(K::template value<D>(5 * r * dir, eps), 0.0);
    EXPECT_GT(K::template value<D>(0.999 * r * dir, eps), 0.0);
    EXPECT_GT(K::template value<D>(0.5 * r * dir, eps), 0.0);
  }
}

// Closed forms, in units of eps^2: the 1D M4 is the cubic B-spline, the convolution of four
// unit boxes, so its variance is 4 / 12; the truncated Gaussian's follow from integrating
// r^(D+1) exp(-r^2) over the ball of radius 3.
TEST(KernelSecondMoment, M4In1DIsOneThird) {
  const double eps = 0.7;
  EXPECT_NEAR((radial_moment<M4Kernel, 1>(2, eps)), eps * eps / 3, 1e-13);
}

TEST(KernelSecondMoment, TruncatedGaussianMatchesClosedForm) {
  using std::numbers::pi;
  const double R = GaussianKernel::support, tail = std::exp(-R * R), erf = std::erf(R);
  const double eps = 0.7;
  // Per-axis second moment = (integral of r^2 exp(-r^2)) / (D * integral of exp(-r^2)).
  const double m1 = (std::sqrt(pi) / 2 * erf - R * tail) / (std::sqrt(pi) * erf);
  const double m2 = pi * (1 - tail * (1 + R * R)) / (2 * pi * (1 - tail));
  const double ball3 = std::pow(pi, 1.5) * erf - 2 * pi * R * tail;
  const double r4 = 3 * std::sqrt(pi) / 8 * erf - tail * (R * R * R / 2 + 3 * R / 4);
  const double m3 = 4 * pi * r4 / (3 * ball3);
  EXPECT_NEAR((radial_moment<GaussianKernel, 1>(2, eps)) / 1, m1 * eps * eps, 1e-12);
  EXPECT_NEAR((radial_moment<GaussianKernel, 2>(2, eps)) / 2, m2 * eps * eps, 1e-12);
  EXPECT_NEAR((radial_moment<GaussianKernel, 3>(2, eps)) / 3, m3 * eps * eps, 1e-12);
  // Untruncated, each would be 1/2: truncation at 3 removes only a little.
  EXPECT_NEAR(m1, 0.5, 1e-3);
  EXPECT_NEAR(m3, 0.5, 1e-2);
}

// M4' is a tensor product: integrate it with tensor Gauss-Legendre on unit pieces, exact
// for its piecewise-cubic profile.
template <int D>
std::array<double, 3> m4prime_moments(double eps) {
  constexpr int pts = 4 * 5;  // four unit pieces of [-2, 2], five points each
  double x1[pts], w1[pts];
  for (int piece = 0; piece < 4; ++piece)
    for (int g = 0; g < 5; ++g) {
      x1[piece * 5 + g] = eps * (-2 + piece + 0.5 + 0.5 * gl_x[g]);
      w1[piece * 5 + g] = eps * 0.5 * gl_w[g];
    }
  std::array<double, 3> m{};
  int total = 1;
  for (int a = 0; a < D; ++a) total *= pts;
  for (int k = 0; k < total; ++k) {
    int rest = k;
    Vec<D> x;
    double w = 1;
    for (int a = 0; a < D; ++a) {
      x[a] = x1[rest % pts];
      w *= w1[rest % pts];
      rest /= pts;
    }
    w *= M4PrimeKernel::value<D>(x, eps);
    m[0] += w;
    m[1] += x[0] * w;
    m[2] += x[0] * x[0] * w;
  }
  return m;
}

TEST(M4PrimeKernel, MomentsInOneTwoThreeDimensions) {
  // Integral 1, first moment 0, and second moment 0 too: M4' is interpolating (third
  // order), which is what makes remeshing with it conserve the second moment. The "finite and
  // positive" second moment of the smoothing kernels does not apply to it.
  const double eps = 0.6;
  auto check = [&](const std::array<double, 3>& m) {
    EXPECT_NEAR(m[0], 1.0, 1e-13);
    EXPECT_NEAR(m[1], 0.0, 1e-14);
    EXPECT_NEAR(m[2], 0.0, 1e-14);
  };
  check(m4prime_moments<1>(eps));
  check(m4prime_moments<2>(eps));
  check(m4prime_moments<3>(eps));
}

TEST(M4PrimeKernel, VanishesOutsideItsCube) {
  const double eps = 0.4;
  EXPECT_EQ(M4PrimeKernel::value<1>({2 * eps}, eps), 0.0);
  EXPECT_EQ(M4PrimeKernel::value<1>({-2.001 * eps}, eps), 0.0);
  EXPECT_EQ(M4PrimeKernel::value<2>({0.1, 2 * eps}, eps), 0.0);
  EXPECT_EQ(M4PrimeKernel::value<3>({0.1, -0.2, 2.5 * eps}, eps), 0.0);
  EXPECT_NE(M4PrimeKernel::value<3>({1.9 * eps, 1.9 * eps, 1.9 * eps}, eps), 0.0);
}

/// Sums over the lattice of spacing h: sum h^D W(x - x_j), sum h^D x_j,a W, sum h^D x_j,a^2 W.
template <int D>
std::array<double, 3> lattice_sums(const Vec<D>& x, double h) {
  std::array<double, 3> s{};
  std::array<long, D> base;
  for (int a = 0; a < D; ++a) base[a] = static_cast<long>(std::floor(x[a] / h)) - 2;
  int total = 1;
  for (int a = 0; a < D; ++a) total *= 6;
  const double cell = std::pow(h, D);
  for (int k = 0; k < total; ++k) {
    int rest = k;
    Vec<D> xj;
    for (int a = 0; a < D; ++a) {
      xj[a] = double(base[a] + rest % 6) * h;
      rest /= 6;
    }
    const double w = cell * M4PrimeKernel::value<D>(x - xj, h);
    s[0] += w;
    s[1] += xj[D - 1] * w;
    s[2] += xj[D - 1] * xj[D - 1] * w;
  }
  return s;
}

template <int D>
void check_lattice_reproduction() {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-3, 3);
  for (double h : {1.0, 0.25}) {
    for (int trial = 0; trial < 200; ++trial) {
      Vec<D> x;
      for (auto& v : x) v = h * u(rng);
      const auto s = lattice_sums<D>(x, h);
      const double y = x[D - 1];
      EXPECT_NEAR(s[0], 1.0, 1e-13);           // partition of unity
      EXPECT_NEAR(s[1], y, 1e-13 * (1 + h));   // linear functions
      EXPECT_NEAR(s[2], y * y, 1e-12 * (1 + h));  // and quadratics
    }
  }
}

TEST(M4PrimeKernel, ReproducesConstantsLinearAndQuadraticOnLattice1D) { check_lattice_reproduction<1>(); }
TEST(M4PrimeKernel, ReproducesConstantsLinearAndQuadraticOnLattice2D) { check_lattice_reproduction<2>(); }
TEST(M4PrimeKernel, ReproducesConstantsLinearAndQuadraticOnLattice3D) { check_lattice_reproduction<3>(); }

TEST(WithKernel, DispatchesEveryType) {
  auto name = [](KernelType t) { return with_kernel(t, [](auto k) { return std::string(decltype(k)::name); }); };
  EXPECT_EQ(name(KernelType::m4), "m4");
  EXPECT_EQ(name(KernelType::wendland_c2), "wendland_c2");
  EXPECT_EQ(name(KernelType::wendland_c4), "wendland_c4");
  EXPECT_EQ(name(KernelType::gaussian), "gaussian");
  EXPECT_EQ(name(KernelType::m4prime), "m4prime");
}
