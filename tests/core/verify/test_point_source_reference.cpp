// The steady point source in a uniform flow (point_source_reference.hpp): it solves the
// advection-diffusion equation away from the source, carries the source's rate through every
// downstream plane and nothing upstream, and is symmetric, positive and finite everywhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/verify/point_source_reference.hpp"

using namespace partrans;

namespace {

struct Plume {
  double rate = 2.5;
  double speed = 1.0;
  double diffusivity = 0.25;  // D / U = 0.25: e-folding length upstream
};

template <int D>
Vec<D> source_point() {
  Vec<D> s{};
  s[0] = 0.3;
  s[1] = -0.2;
  if constexpr (D == 3) s[2] = 0.1;
  return s;
}

template <int D>
double conc(const Vec<D>& x, const Plume& p, const Vec<D>& s = source_point<D>()) {
  return point_source_concentration<D>(x, s, p.rate, p.speed, p.diffusivity);
}

template <int D>
Vec<D> shifted(Vec<D> x, int axis, double by) {
  x[axis] += by;
  return x;
}

// |U dc/dx_0 - D lap c| over |U dc/dx_0| + D sum |d2c/dx_a2|, centred differences of step h.
template <int D>
double relative_residual(const Vec<D>& x, const Plume& p, double h) {
  const double c0 = conc<D>(x, p);
  const double dcdx = (conc<D>(shifted<D>(x, 0, h), p) - conc<D>(shifted<D>(x, 0, -h), p)) / (2 * h);
  double lap = 0, lap_scale = 0;
  for (int a = 0; a < D; ++a) {
    const double d2 = (conc<D>(shifted<D>(x, a, h), p) - 2 * c0 + conc<D>(shifted<D>(x, a, -h), p)) / (h * h);
    lap += d2;
    lap_scale += std::abs(d2);
  }
  return std::abs(p.speed * dcdx - p.diffusivity * lap) / (std::abs(p.speed * dcdx) + p.diffusivity * lap_scale);
}

// Advective-diffusive flux through the plane x_0 = plane in +x_0: the integral of
// U c - D dc/dx_0 over the cross-stream coordinates, each in [-half_width, half_width]
// (trapezoidal rule, spectrally accurate for the smooth, decaying integrand).
template <int D>
double plane_flux(const Plume& p, double plane, double half_width, int n) {
  const Vec<D> s = source_point<D>();
  const double dy = 2 * half_width / n, h = 1e-3;
  auto flux_density = [&](Vec<D> x) {
    x[0] = plane;
    const double c = conc<D>(x, p);
    const double dcdx = (conc<D>(shifted<D>(x, 0, h), p) - conc<D>(shifted<D>(x, 0, -h), p)) / (2 * h);
    return p.speed * c - p.diffusivity * dcdx;
  };
  auto weight = [&](int i) { return (i == 0 || i == n) ? 0.5 * dy : dy; };
  double total = 0;
  for (int i = 0; i <= n; ++i) {
    Vec<D> x = s;
    x[1] = s[1] - half_width + i * dy;
    if constexpr (D == 2) {
      total += weight(i) * flux_density(x);
    } else {
      for (int j = 0; j <= n; ++j) {
        x[2] = s[2] - half_width + j * dy;
        total += weight(i) * weight(j) * flux_density(x);
      }
    }
  }
  return total;
}

template <int D>
std::vector<Vec<D>> residual_points() {
  if constexpr (D == 2)
    return {{1.3, 0.1}, {2.5, -0.9}, {-0.4, 0.3}, {0.5, 1.1}, {4.0, 0.4}};
  else
    return {{1.3, 0.1, 0.3}, {2.5, -0.9, 0.2}, {-0.4, 0.3, -0.2}, {0.5, 1.1, 0.6}, {4.0, 0.4, -0.5}};
}

template <int D>
void expect_second_order_residual(const Plume& p, const std::vector<Vec<D>>& points, double h0, double finest) {
  for (const auto& x : points) {
    double e[3];
    for (int level = 0; level < 3; ++level) e[level] = relative_residual<D>(x, p, h0 / double(1 << level));
    for (int level = 0; level < 2; ++level) {
      const double order = std::log2(e[level] / e[level + 1]);
      EXPECT_NEAR(order, 2.0, 0.02) << "D = " << D << " at x0 = " << x[0] << ", level " << level;
    }
    EXPECT_LT(e[2], finest) << "D = " << D << " at x0 = " << x[0];
  }
}

template <class F>
void expect_config_error(F&& f, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no ConfigError for " << what;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("point_source_concentration: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

}  // namespace

TEST(PointSourceReference, SolvesAdvectionDiffusionAwayFromTheSource) {
  // Residual of U dc/dx - D lap c by centred differences: it vanishes as h^2.
  const Plume p;
  expect_second_order_residual<2>(p, residual_points<2>(), 0.04, 2e-4);
  expect_second_order_residual<3>(p, residual_points<3>(), 0.04, 2e-4);
}

TEST(PointSourceReference, SolvesAdvectionDiffusionOnTheAsymptoticBranch) {
  // U / (2D) = 20: k r = 50..90 in 2D, where exp(z) K0(z) comes from the large-z series.
  Plume p;
  p.diffusivity = 0.025;
  const std::vector<Vec<2>> points{{2.8, 0.1}, {3.5, -0.3}, {4.3, 0.2}};
  for (const auto& x : points) ASSERT_GT(p.speed / (2 * p.diffusivity) * norm(x - source_point<2>()), 50.0);
  expect_second_order_residual<2>(p, points, 0.01, 2e-4);
}

TEST(PointSourceReference, CarriesTheRateThroughEveryDownstreamPlane) {
  // Steady: whatever the source releases crosses each plane downstream, and no net tracer
  // crosses a plane upstream (advection up the axis balances diffusion down it there).
  const Plume p;
  const double s0 = source_point<2>()[0];
  for (double offset : {0.5, 2.0}) {
    EXPECT_NEAR(plane_flux<2>(p, s0 + offset, 40.0, 8000) / p.rate, 1.0, 1e-6) << "2D, x - x_s = " << offset;
    EXPECT_NEAR(plane_flux<3>(p, s0 + offset, 15.0, 600) / p.rate, 1.0, 1e-6) << "3D, x - x_s = " << offset;
  }
  EXPECT_NEAR(plane_flux<2>(p, s0 - 0.5, 40.0, 8000) / p.rate, 0.0, 1e-6);
  EXPECT_NEAR(plane_flux<3>(p, s0 - 0.5, 15.0, 600) / p.rate, 0.0, 1e-6);
}

TEST(PointSourceReference, IsSymmetricAboutTheFlowAxis) {
  const Plume p;
  const Vec<2> s2 = source_point<2>();
  const Vec<3> s3 = source_point<3>();
  for (double along : {-0.7, 0.2, 1.5, 6.0})
    for (double y : {0.05, 0.4, 1.3}) {
      const double up = conc<2>({s2[0] + along, s2[1] + y}, p);
      EXPECT_NEAR(conc<2>({s2[0] + along, s2[1] - y}, p), up, 1e-13 * up);
      // 3D: the same at any angle about the axis.
      const double ref = conc<3>({s3[0] + along, s3[1] + y, s3[2]}, p);
      for (int k = 1; k < 12; ++k) {
        const double angle = k * std::numbers::pi / 6;
        const Vec<3> x{s3[0] + along, s3[1] + y * std::cos(angle), s3[2] + y * std::sin(angle)};
        EXPECT_NEAR(conc<3>(x, p), ref, 1e-13 * ref) << along << ", " << y << ", angle " << angle;
      }
    }
}

TEST(PointSourceReference, IsPositiveAndFiniteAwayFromTheSource) {
  const Plume p;
  const Vec<3> s = source_point<3>();
  for (double dx = -3; dx <= 8; dx += 0.25)
    for (double dy = -3; dy <= 3; dy += 0.25) {
      if (dx != 0 || dy != 0) {
        const double c2 = conc<2>({s[0] + dx, s[1] + dy}, p);
        EXPECT_TRUE(std::isfinite(c2) && c2 > 0) << dx << ", " << dy;
      }
      for (double dz = -3; dz <= 3; dz += 0.5) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const double c3 = conc<3>({s[0] + dx, s[1] + dy, s[2] + dz}, p);
        EXPECT_TRUE(std::isfinite(c3) && c3 > 0) << dx << ", " << dy << ", " << dz;
      }
    }
  // At the source itself: +infinity.
  EXPECT_EQ(conc<2>(source_point<2>(), p), std::numeric_limits<double>::infinity());
  EXPECT_EQ(conc<3>(s, p), std::numeric_limits<double>::infinity());
  // Far off in any direction: finite and never negative (0 by underflow far upstream).
  for (double far : {-1e6, -1e3, 1e3, 1e6}) {
    for (const Vec<2>& x : {Vec<2>{far, 0}, Vec<2>{0, far}, Vec<2>{far, far}}) {
      const double c = conc<2>(x, p);
      EXPECT_TRUE(std::isfinite(c) && c >= 0) << x[0] << ", " << x[1];
    }
    const double c = conc<3>({far, far, far}, p);
    EXPECT_TRUE(std::isfinite(c) && c >= 0) << far;
  }
}

TEST(PointSourceReference, CentrelineFarDownstreamDecaysAsTheSpreadingPlume) {
  // The plume widens as sqrt(x), so on the axis c ~ x^(-1/2) for the line source (to a relative
  // 1 / (16 z), z = U x / 2D), x^-1 in 3D, out to distances where exp(U x / 2D) and
  // K0(U x / 2D) alone over- and underflow.
  const Plume p;
  const double k = p.speed / (2 * p.diffusivity);
  for (double x : {1e2, 1e4, 1e6}) {
    const Vec<2> s2 = source_point<2>();
    const double ratio2 = conc<2>({s2[0] + 2 * x, s2[1]}, p) / conc<2>({s2[0] + x, s2[1]}, p);
    EXPECT_NEAR(ratio2, 1 / std::sqrt(2.0), 0.1 / (k * x)) << x;
    const Vec<3> s = source_point<3>();
    const double ratio3 = conc<3>({s[0] + 2 * x, s[1], s[2]}, p) / conc<3>({s[0] + x, s[1], s[2]}, p);
    EXPECT_NEAR(ratio3, 0.5, 1e-12) << x;
  }
}

TEST(PointSourceReference, DecaysUpstreamOverTheDiffusionLength) {
  // At equal distance s, upstream over downstream is exp(-U s / D); along the upstream axis
  // the e-folding length tends to D / U (faster by a 1/s geometric spreading term).
  const Plume p;
  const double k_up = p.speed / p.diffusivity;
  const Vec<2> s2 = source_point<2>();
  const Vec<3> s3 = source_point<3>();
  for (double s : {0.5, 2.0, 5.0}) {
    EXPECT_NEAR(conc<2>({s2[0] - s, s2[1]}, p) / conc<2>({s2[0] + s, s2[1]}, p), std::exp(-k_up * s),
                1e-13 * std::exp(-k_up * s));
    EXPECT_NEAR(conc<3>({s3[0] - s, s3[1], s3[2]}, p) / conc<3>({s3[0] + s, s3[1], s3[2]}, p), std::exp(-k_up * s),
                1e-13 * std::exp(-k_up * s));
  }
  for (double s : {5.0, 10.0, 20.0}) {
    const double rate2 = std::log(conc<2>({s2[0] - s, s2[1]}, p) / conc<2>({s2[0] - s - 1, s2[1]}, p));
    const double rate3 = std::log(conc<3>({s3[0] - s, s3[1], s3[2]}, p) / conc<3>({s3[0] - s - 1, s3[1], s3[2]}, p));
    EXPECT_GT(rate2, k_up);
    EXPECT_LT(rate2, k_up + 1 / s);
    EXPECT_GT(rate3, k_up);
    EXPECT_LT(rate3, k_up + 1 / s);
  }
}

TEST(PointSourceReference, AsymptoticBesselBranchAgreesWithCmath) {
  // exp(z) K0(z) from the large-z series against <cmath> where both are finite.
  double worst = 0;
  for (double z = 50; z <= 100; z += 0.25) {
    const double exact = std::exp(z) * std::cyl_bessel_k(0.0, z);
    worst = std::max(worst, std::abs(detail::scaled_bessel_k0(z) / exact - 1));
  }
  EXPECT_LT(worst, 1e-12);
  // No step where the branch changes.
  EXPECT_NEAR(detail::scaled_bessel_k0(50.0) / detail::scaled_bessel_k0(std::nextafter(50.0, 0.0)), 1.0, 1e-12);
  // Finite where the <cmath> product is not (K0 underflows past z ~ 700).
  for (double z : {750.0, 1e4, 1e8}) {
    const double g = detail::scaled_bessel_k0(z);
    EXPECT_TRUE(std::isfinite(g) && g > 0) << z;
    EXPECT_NEAR(g * std::sqrt(z), std::sqrt(std::numbers::pi / 2), 1e-3) << z;  // the leading term
  }
}

TEST(PointSourceReference, EvaluatesAtTargets) {
  const Plume p;
  const std::vector<Vec<3>> points{{1, 0, 0}, {2, 0.5, -0.5}, {-1, 0.2, 0.3}};
  const auto c = point_source_reference<3>(PointTargets<3>{points}, source_point<3>(), p.rate, p.speed, p.diffusivity);
  ASSERT_EQ(c.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(c[i], conc<3>(points[i], p));
}

TEST(PointSourceReference, RejectsBadArguments) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const Vec<2> x2{1, 0}, s2{0, 0};
  const Vec<3> x3{1, 0, 0}, s3{0, 0, 0};
  auto both = [&](double rate, double speed, double diffusivity, const std::string& what) {
    expect_config_error([&] { point_source_concentration<2>(x2, s2, rate, speed, diffusivity); }, what);
    expect_config_error([&] { point_source_concentration<3>(x3, s3, rate, speed, diffusivity); }, what);
    const std::vector<Vec<3>> none;  // checked even with no targets
    expect_config_error([&] { point_source_reference<3>(PointTargets<3>{none}, s3, rate, speed, diffusivity); }, what);
  };
  for (double bad : {inf, -inf, nan}) both(bad, 1, 1, "rate");
  for (double bad : {0.0, -1.0, inf, nan}) {
    both(1, bad, 1, "speed");
    both(1, 1, bad, "diffusivity");
  }
  // A zero or negative rate (a sink) is allowed.
  EXPECT_EQ(point_source_concentration<3>(x3, s3, 0.0, 1, 1), 0.0);
  EXPECT_LT(point_source_concentration<2>(x2, s2, -1.0, 1, 1), 0.0);
}
