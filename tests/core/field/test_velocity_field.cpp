// The velocity-field interface (velocity_field.hpp): the batched evaluate() of a pointwise
// field gives, point by point, what sample() gives, with the trace as divergence, at any
// thread count.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "partrans/core/field/velocity_field.hpp"

using namespace partrans;

namespace {
/// A non-trivial field with a known Jacobian: u = (sin y + x^2, x y, cos x z)...
class Probe : public PointwiseField<3, Probe> {
public:
  Box<3> domain() const override { return {{0, 0, 0}, {1, 1, 1}}; }
  std::string describe() const override { return "probe"; }
  void at(double t, const Vec<3>& x, Vec<3>& u, double* g) const {
    u = {std::sin(x[1]) + x[0] * x[0] * t, x[0] * x[1], std::cos(x[0] * x[2])};
    if (g) {
      const double s = -std::sin(x[0] * x[2]);
      const double J[9] = {2 * x[0] * t, std::cos(x[1]), 0, x[1], x[0], 0, x[2] * s, 0, x[0] * s};
      for (int k = 0; k < 9; ++k) g[k] = J[k];
    }
  }
};
}  // namespace

TEST(PointwiseField, BatchedEvaluateMatchesSampleAtAnyThreadCount) {
  const Probe f;
  const std::size_t n = 5000;
  std::array<std::vector<double>, 3> x;
  for (std::size_t p = 0; p < n; ++p)
    for (int a = 0; a < 3; ++a) x[a].push_back(std::fmod(0.618034 * double(p * (a + 1)), 1.0));
  auto run = [&](int threads, std::array<std::vector<double>, 3>& u, std::vector<double>& div) {
    omp_set_num_threads(threads);
    ConstPoints<3> cx;
    MutablePoints<3> mu;
    for (int a = 0; a < 3; ++a) {
      u[a].assign(n, 0);
      cx.axis[a] = x[a].data();
      mu.axis[a] = u[a].data();
    }
    cx.size = mu.size = n;
    div.assign(n, 0);
    f.evaluate(0.7, cx, mu, div.data());
  };
  const int saved = omp_get_max_threads();
  std::array<std::vector<double>, 3> u1, u2;
  std::vector<double> d1, d2;
  run(1, u1, d1);
  run(2, u2, d2);
  omp_set_num_threads(saved);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(u1[a], u2[a]);
  EXPECT_EQ(d1, d2);
  for (std::size_t p = 0; p < n; p += 17) {
    Vec<3> u;
    std::array<double, 9> J;
    f.sample(0.7, {x[0][p], x[1][p], x[2][p]}, u, J);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(u1[a][p], u[a]);
    EXPECT_EQ(d1[p], J[0] + J[4] + J[8]);
  }
}
