// Projection onto discretely divergence-free fields (projection.hpp): the discrete divergence
// after projection is at round-off for any input, solenoidal data is changed only at the
// discretisation level, gradients are removed, the solenoidal part is recovered at second
// order, the projection is idempotent, the boundary normal velocity moves by the reported
// offset only, and the linear interpolant's divergence drops but does not vanish inside cells.
// Measured numbers are printed ("[measured]") for the record.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <random>

#include "partrans/core/correct/projection.hpp"

using namespace partrans;
using ::testing::HasSubstr;

namespace {

constexpr double pi = std::numbers::pi;

template <int D>
using VecFn = std::function<Vec<D>(const Vec<D>&)>;

template <int D>
std::vector<double> sample(const Grid<D>& g, const VecFn<D>& f) {
  std::vector<double> v(g.node_count() * D);
  for (std::size_t k = 0; k < g.node_count(); ++k) {
    const Vec<D> u = f(g.node(k));
    for (int c = 0; c < D; ++c) v[k * D + c] = u[c];
  }
  return v;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

double rms_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / double(a.size()));
}

template <int D>
double min_spacing(const Grid<D>& g) {
  double h = std::numeric_limits<double>::infinity();
  for (int a = 0; a < D; ++a) h = std::min(h, g.axis(a).spacing());
  return h;
}

/// Round-off bound on the discrete divergence of a field of size max|u| on grid g.
template <int D>
double roundoff(const Grid<D>& g, const std::vector<double>& u) {
  return 1e-10 * max_abs(u) / min_spacing(g);
}

std::vector<double> random_values(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  std::vector<double> v(n);
  for (double& x : v) x = d(rng);
  return v;
}

// Fields on a box b. Solenoidal ones are curls of stream functions (2D) or of ψ ẑ + χ x̂ (3D),
// with a net flow through the boundary; gradients are of Π cos(k_a π (x_a − lo_a) / L_a),
// whose normal derivative vanishes on the box faces.
Vec<2> solenoidal(const Vec<2>& x) {
  // ψ = sin(1.1x + 0.6y) + 0.5 cos(0.8x − 1.3y); u = (ψ_y, −ψ_x).
  const double c1 = std::cos(1.1 * x[0] + 0.6 * x[1]), s2 = std::sin(0.8 * x[0] - 1.3 * x[1]);
  return {0.6 * c1 + 0.5 * 1.3 * s2, -(1.1 * c1 - 0.5 * 0.8 * s2)};
}

Vec<3> solenoidal(const Vec<3>& x) {
  // ψ = sin(1.1x + 0.6y) cos(0.8z), χ = cos(0.7x) sin(0.9y − 1.2z); u = (ψ_y, −ψ_x + χ_z, −χ_y).
  const double a = std::cos(1.1 * x[0] + 0.6 * x[1]) * std::cos(0.8 * x[2]);
  const double b = std::cos(0.7 * x[0]) * std::cos(0.9 * x[1] - 1.2 * x[2]);
  return {0.6 * a, -1.1 * a - 1.2 * b, -0.9 * b};
}

template <int D>
VecFn<D> neumann_gradient(const Box<D>& b, std::array<int, D> k) {
  return [b, k](const Vec<D>& x) {
    Vec<D> g;
    for (int a = 0; a < D; ++a) {
      double p = 1;
      for (int c = 0; c < D; ++c) {
        const double w = k[c] * pi / b.extent(c), s = w * (x[c] - b.lower[c]);
        p *= (c == a) ? -w * std::sin(s) : std::cos(s);
      }
      g[a] = p;
    }
    return g;
  };
}

template <int D>
VecFn<D> plus(VecFn<D> f, double a, VecFn<D> g) {
  return [f, a, g](const Vec<D>& x) { return f(x) + a * g(x); };
}

/// Taylor-Green-like cell flow with u·n = 0 on the faces: curl of sin(πx'/Lx) sin(πy'/Ly).
VecFn<2> taylor_green(const Box<2>& b) {
  return [b](const Vec<2>& x) {
    const double kx = pi / b.extent(0), ky = pi / b.extent(1);
    const double sx = kx * (x[0] - b.lower[0]), sy = ky * (x[1] - b.lower[1]);
    return Vec<2>{ky * std::sin(sx) * std::cos(sy), -kx * std::cos(sx) * std::sin(sy)};
  };
}

void note(const char* format, auto... args) {
  std::printf("[measured] ");
  std::printf(format, args...);
  std::printf("\n");
}

const Box<2> box2{{0, -1}, {2, 0.5}};
const Box<3> box3{{-0.5, 0, 1}, {1, 2, 1.75}};

}  // namespace

// The operator: Div is the divergence of the linear interpolant at the cell centres.
TEST(Projection, DiscreteDivergenceIsInterpolantDivergenceAtCellCentres) {
  const Grid<3> g = Grid<3>::uniform(box3, {7, 5, 6});
  const auto v = random_values(g.node_count() * 3, 11);
  const auto div = discrete_divergence(g, v);
  ASSERT_EQ(div.size(), std::size_t(6 * 4 * 5));
  const GridVelocityField<3> f(g, {Snapshot{0, v}}, Interpolation::linear);
  for (std::size_t c = 0; c < div.size(); ++c) {
    const std::array<std::size_t, 3> ijk{c % 6, (c / 6) % 4, c / 24};
    Vec<3> x, u;
    for (int a = 0; a < 3; ++a) x[a] = g.axis(a).node(ijk[a]) + 0.5 * g.axis(a).spacing();
    std::array<double, 9> J;
    f.sample(0, x, u, J);
    EXPECT_NEAR(div[c], J[0] + J[4] + J[8], 1e-12 * (1 + std::abs(div[c])));
  }
}

// (a) Divergence-free fields move only by the discretisation error.
TEST(Projection, SolenoidalFieldChangedOnlyAtDiscretisationLevel) {
  const Grid<2> g2 = Grid<2>::uniform(box2, {65, 41});
  for (const auto& [name, f] : {std::pair<const char*, VecFn<2>>{"Taylor-Green (walls)", taylor_green(box2)},
                                std::pair<const char*, VecFn<2>>{"solenoidal, through-flow", VecFn<2>(
                                    [](const Vec<2>& x) { return solenoidal(x); })}}) {
    const auto u = sample<2>(g2, f);
    auto p = u;
    const auto r = project_divergence_free(g2, p);
    const double rel = max_diff(p, u) / max_abs(u);
    note("2D 65x41 %s: max|change|/max|u| = %.3e, Div rms %.3e -> %.3e, offset %.3e", name, rel,
         r.divergence_rms_before, r.divergence_rms_after, r.boundary_offset);
    EXPECT_LT(rel, 2e-3) << name;
    EXPECT_LE(r.divergence_max_after, roundoff(g2, u)) << name;
  }
  const Grid<3> g3 = Grid<3>::uniform(box3, {25, 33, 13});
  const auto u = sample<3>(g3, [](const Vec<3>& x) { return solenoidal(x); });
  auto p = u;
  const auto r = project_divergence_free(g3, p);
  const double rel = max_diff(p, u) / max_abs(u);
  note("3D 25x33x13 solenoidal: max|change|/max|u| = %.3e, Div rms %.3e -> %.3e", rel,
       r.divergence_rms_before, r.divergence_rms_after);
  EXPECT_LT(rel, 2e-3);
  EXPECT_LE(r.divergence_max_after, roundoff(g3, u));
}

// (b) A gradient with ∂ψ/∂n = 0 is removed, to second order in h. On equal spacings a single
// cosine mode is removed exactly: its nodal gradient is a multiple of Grad of the mode
// sampled at the cell centres, the same multiple for every component.
TEST(Projection, NeumannGradientRemoved) {
  const Box<2> unit{{0, 0}, {1, 1}};
  const Grid<2> square = Grid<2>::uniform(unit, {33, 33});
  const auto mode = sample<2>(square, neumann_gradient<2>(unit, {1, 1}));  // ψ = cos(πx) cos(πy)
  auto projected = mode;
  project_divergence_free(square, projected);
  note("2D grad(cos(pi x) cos(pi y)), 33x33: max|P u|/max|u| = %.3e", max_abs(projected) / max_abs(mode));
  EXPECT_LE(max_abs(projected), 1e-13 * max_abs(mode));

  // Two modes, unequal spacings: removed up to O(h^2).
  const VecFn<2> two_modes = plus<2>(neumann_gradient<2>(box2, {1, 2}), 0.5, neumann_gradient<2>(box2, {3, 1}));
  double previous = 0;
  for (std::size_t n : {17, 33, 65, 129}) {
    const Grid<2> g = Grid<2>::uniform(box2, {n, (n - 1) / 2 + 1});
    const auto u = sample<2>(g, two_modes);
    auto p = u;
    project_divergence_free(g, p);
    const double left = max_abs(p) / max_abs(u);
    if (previous > 0) {
      note("2D two gradient modes, %zux%zu: max|P u|/max|u| = %.3e, order %.2f", n, g.shape(1), left,
           std::log2(previous / left));
      EXPECT_GT(std::log2(previous / left), 1.9);
    } else {
      note("2D two gradient modes, %zux%zu: max|P u|/max|u| = %.3e", n, g.shape(1), left);
    }
    EXPECT_LT(left, 40.0 / double((n - 1) * (n - 1)));
    previous = left;
  }
  previous = 0;
  for (std::size_t n : {9, 17, 33}) {
    const Grid<3> g = Grid<3>::uniform(box3, {n, 3 * (n - 1) / 4 + 1, (n - 1) / 2 + 1});
    const auto u = sample<3>(g, neumann_gradient<3>(box3, {1, 2, 1}));
    auto p = u;
    project_divergence_free(g, p);
    const double left = max_abs(p) / max_abs(u);
    if (previous > 0) {
      note("3D grad, %zux%zux%zu: max|P u|/max|u| = %.3e, order %.2f", n, g.shape(1), g.shape(2), left,
           std::log2(previous / left));
      EXPECT_GT(std::log2(previous / left), 1.9);
    } else {
      note("3D grad, %zux%zux%zu: max|P u|/max|u| = %.3e", n, g.shape(1), g.shape(2), left);
    }
    previous = left;
  }
}

// (c) Whatever the input, the discrete divergence after projection is at round-off.
template <int D>
void check_roundoff(const Grid<D>& g, const std::vector<double>& u, const char* name) {
  auto p = u;
  const auto r = project_divergence_free(g, p);
  const auto div = discrete_divergence(g, p);
  const double bound = roundoff(g, u);
  note("%dD %s: max|Div| %.3e -> %.3e (bound %.1e), net outflow %.3e", D, name, r.divergence_max_before,
       max_abs(div), bound, r.net_outflow);
  EXPECT_LE(max_abs(div), bound) << name;
  EXPECT_DOUBLE_EQ(r.divergence_max_after, max_abs(div)) << name;
  EXPECT_GT(r.divergence_max_before, 1e6 * bound) << name;  // there was something to remove
}

TEST(Projection, DivergenceAtRoundOffForRandomAndMixedFields2D) {
  const Grid<2> g = Grid<2>::uniform(box2, {41, 23});
  check_roundoff(g, random_values(g.node_count() * 2, 5), "random 41x23");
  check_roundoff(g, sample<2>(g, plus<2>([](const Vec<2>& x) { return solenoidal(x); }, 0.7,
                                         neumann_gradient<2>(box2, {2, 3}))),
                 "solenoidal + 0.7 grad 41x23");
  // Random data with a large net outflow: all through the constant mode.
  auto u = random_values(g.node_count() * 2, 6);
  for (std::size_t k = 0; k < g.node_count(); ++k) u[2 * k] += 3 * g.node(k)[0];
  check_roundoff(g, u, "random + 3x e_x 41x23");
}

TEST(Projection, DivergenceAtRoundOffForRandomAndMixedFields3D) {
  const Grid<3> g = Grid<3>::uniform(box3, {13, 9, 11});
  check_roundoff(g, random_values(g.node_count() * 3, 7), "random 13x9x11");
  check_roundoff(g, sample<3>(g, plus<3>([](const Vec<3>& x) { return solenoidal(x); }, 0.7,
                                         neumann_gradient<3>(box3, {1, 2, 3}))),
                 "solenoidal + 0.7 grad 13x9x11");
  const Grid<3> smallest = Grid<3>::uniform(box3, {3, 4, 3});
  check_roundoff(smallest, random_values(smallest.node_count() * 3, 8), "random 3x4x3");
}

// The boundary: the normal velocity moves by the reported offset only (outward component
// reduced by it), which is zero when there is no net outflow.
template <int D>
void check_boundary(const Grid<D>& g, const std::vector<double>& u, const char* name) {
  auto p = u;
  const auto r = project_divergence_free(g, p);
  double worst = 0, area = 0, volume = 1;
  for (int a = 0; a < D; ++a) {
    volume *= g.bounds().extent(a);
    double face = 1;
    for (int b = 0; b < D; ++b)
      if (b != a) face *= g.bounds().extent(b);
    area += 2 * face;
  }
  for (std::size_t k = 0; k < g.node_count(); ++k) {
    const auto ijk = g.multi_index(k);
    for (int a = 0; a < D; ++a) {
      if (ijk[a] == 0) worst = std::max(worst, std::abs(p[k * D + a] - u[k * D + a] - r.boundary_offset));
      if (ijk[a] + 1 == g.shape(a))
        worst = std::max(worst, std::abs(p[k * D + a] - u[k * D + a] + r.boundary_offset));
    }
  }
  note("%dD %s: boundary offset %.3e, normal velocity change beyond it %.1e", D, name, r.boundary_offset, worst);
  EXPECT_LE(worst, 1e-14 * max_abs(u)) << name;
  EXPECT_NEAR(r.boundary_offset * area, r.net_outflow, 1e-12 * std::abs(r.net_outflow) + 1e-300);
  // net outflow = mean Div × volume
  const auto div = discrete_divergence(g, u);
  double mean = 0;
  for (double d : div) mean += d;
  EXPECT_NEAR(r.net_outflow, mean / double(div.size()) * volume, 1e-12 * (1 + std::abs(r.net_outflow)));
}

TEST(Projection, BoundaryNormalVelocityMovesByTheOffsetOnly) {
  const Grid<2> g2 = Grid<2>::uniform(box2, {21, 17});
  check_boundary(g2, sample<2>(g2, taylor_green(box2)), "Taylor-Green (walls)");
  check_boundary(g2, random_values(g2.node_count() * 2, 9), "random");
  const Grid<3> g3 = Grid<3>::uniform(box3, {9, 7, 8});
  check_boundary(g3, random_values(g3.node_count() * 3, 10), "random");
  // Walls: no net outflow, the normal velocity is kept to round-off.
  auto u = sample<2>(g2, taylor_green(box2));
  const auto r = project_divergence_free(g2, u);
  EXPECT_LT(std::abs(r.boundary_offset), 1e-15);
}

// (d) Projecting twice changes nothing beyond round-off.
TEST(Projection, Idempotent) {
  const Grid<2> g2 = Grid<2>::uniform(box2, {33, 26});
  auto p2 = random_values(g2.node_count() * 2, 12);
  project_divergence_free(g2, p2);
  auto q2 = p2;
  const auto r2 = project_divergence_free(g2, q2);
  note("2D random, second projection: max change %.2e (max|u| %.2e)", max_diff(p2, q2), max_abs(p2));
  EXPECT_LE(max_diff(p2, q2), 1e-13 * max_abs(p2));
  EXPECT_LE(r2.correction_rms, 1e-13 * max_abs(p2));

  const Grid<3> g3 = Grid<3>::uniform(box3, {11, 8, 9});
  auto p3 = random_values(g3.node_count() * 3, 13);
  project_divergence_free(g3, p3);
  auto q3 = p3;
  project_divergence_free(g3, q3);
  note("3D random, second projection: max change %.2e (max|u| %.2e)", max_diff(p3, q3), max_abs(p3));
  EXPECT_LE(max_diff(p3, q3), 1e-13 * max_abs(p3));
}

// (e) The linear interpolant's divergence: zero at the cell centres after projection, smaller
// but not zero inside the cells. Its L2 norm over the domain is computed exactly with 2^D
// Gauss points per cell (the interpolant's divergence has degree <= 1 per axis).
template <int D>
struct InterpolantDivergence {
  double centre_rms = 0, cell_rms = 0;
};

template <int D>
InterpolantDivergence<D> interpolant_divergence(const Grid<D>& g, const std::vector<double>& v,
                                                Interpolation order = Interpolation::linear) {
  const GridVelocityField<D> f(g, {Snapshot{0, v}}, order);
  std::array<std::size_t, D> cells;
  std::size_t count = 1;
  for (int a = 0; a < D; ++a) count *= (cells[a] = g.shape(a) - 1);
  const double gauss = 0.5 / std::sqrt(3.0);
  double centre2 = 0, cell2 = 0;
  for (std::size_t c = 0; c < count; ++c) {
    std::array<std::size_t, D> ijk;
    std::size_t rest = c;
    for (int a = 0; a < D; ++a) ijk[a] = rest % cells[a], rest /= cells[a];
    for (int q = -1; q < (1 << D); ++q) {  // q = -1: the centre
      Vec<D> x, u;
      for (int a = 0; a < D; ++a) {
        const double s = q < 0 ? 0.5 : (((q >> a) & 1) ? 0.5 + gauss : 0.5 - gauss);
        x[a] = g.axis(a).node(ijk[a]) + s * g.axis(a).spacing();
      }
      std::array<double, D * D> J;
      f.sample(0, x, u, J);
      double div = 0;
      for (int a = 0; a < D; ++a) div += J[a * D + a];
      (q < 0 ? centre2 : cell2) += div * div;
    }
  }
  return {std::sqrt(centre2 / double(count)), std::sqrt(cell2 / double(count << D))};
}

template <int D>
void check_interpolant(const Grid<D>& g, const std::vector<double>& u, const std::vector<double>& exact,
                       const char* name, double min_factor) {
  auto p = u;
  project_divergence_free(g, p);
  const auto before = interpolant_divergence(g, u), after = interpolant_divergence(g, p);
  const double factor = before.cell_rms / after.cell_rms;
  note("%dD %s: linear interpolant div rms at centres %.3e -> %.3e, over the cells %.3e -> %.3e (factor %.1f; "
       "%.3e for the sampled solenoidal part)",
       D, name, before.centre_rms, after.centre_rms, before.cell_rms, after.cell_rms, factor,
       interpolant_divergence(g, exact).cell_rms);
  EXPECT_LE(after.centre_rms, roundoff(g, u)) << name;
  EXPECT_GT(factor, min_factor) << name;
  EXPECT_GT(after.cell_rms, 1e-4 * before.cell_rms) << name;  // not divergence-free inside cells
  const auto cubic_before = interpolant_divergence(g, u, Interpolation::cubic),
             cubic_after = interpolant_divergence(g, p, Interpolation::cubic);
  note("%dD %s: cubic interpolant div rms at centres %.3e -> %.3e, at the Gauss points %.3e -> %.3e", D, name,
       cubic_before.centre_rms, cubic_after.centre_rms, cubic_before.cell_rms, cubic_after.cell_rms);
  EXPECT_GT(cubic_before.cell_rms / cubic_after.cell_rms, min_factor) << name;
}

TEST(Projection, InterpolantDivergenceDropsButDoesNotVanish) {
  const Grid<2> g2 = Grid<2>::uniform(box2, {49, 31});
  const auto tg = sample<2>(g2, taylor_green(box2));
  const auto perturbed2 = sample<2>(g2, plus<2>(taylor_green(box2), 0.3, neumann_gradient<2>(box2, {2, 1})));
  check_interpolant(g2, perturbed2, tg, "Taylor-Green + 0.3 grad", 10);
  auto noisy2 = perturbed2;
  const auto noise2 = random_values(noisy2.size(), 14);
  for (std::size_t k = 0; k < noisy2.size(); ++k) noisy2[k] += 0.01 * noise2[k];
  check_interpolant(g2, noisy2, tg, "Taylor-Green + 0.3 grad + 1% noise", 2);
  const Grid<3> g3 = Grid<3>::uniform(box3, {17, 21, 13});
  const auto s3 = sample<3>(g3, [](const Vec<3>& x) { return solenoidal(x); });
  const auto perturbed3 = sample<3>(g3, plus<3>([](const Vec<3>& x) { return solenoidal(x); }, 0.3,
                                                neumann_gradient<3>(box3, {1, 1, 2})));
  check_interpolant(g3, perturbed3, s3, "solenoidal + 0.3 grad", 10);
}

// The hourglass mode u_x = (−1)^(i+j) is invisible to Div: kept, though its interpolant is
// not divergence-free.
TEST(Projection, HourglassModeIsKept) {
  const Grid<2> g = Grid<2>::uniform(box2, {9, 8});
  std::vector<double> u(g.node_count() * 2, 0.0);
  for (std::size_t k = 0; k < g.node_count(); ++k) {
    const auto ij = g.multi_index(k);
    u[2 * k] = ((ij[0] + ij[1]) % 2) ? -1.0 : 1.0;
  }
  EXPECT_EQ(max_abs(discrete_divergence(g, u)), 0.0);
  auto p = u;
  project_divergence_free(g, p);
  EXPECT_LE(max_diff(p, u), 1e-15);
  EXPECT_GT(interpolant_divergence(g, u).cell_rms, 1.0);
}

// (f) Preconditions, with messages.
TEST(Projection, RejectsRectilinearSmallAndBadInputWithMessages) {
  const Grid<2> rect(std::array<Axis, 2>{Axis::uniform(0, 1, 5), Axis::from_nodes({0, 0.1, 0.3, 0.6, 1})});
  std::vector<double> v(rect.node_count() * 2, 1.0);
  try {
    project_divergence_free(rect, v);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("projection: the grid is rectilinear (axis y not uniform); the "
                                    "cosine-transform solver needs uniform spacing; resample the field "
                                    "onto a uniform grid first"));
  }
  auto expect_error = [](auto call, const std::string& part, bool config) {
    try {
      call();
      ADD_FAILURE() << "expected an error with: " << part;
    } catch (const ConfigError& e) {
      EXPECT_TRUE(config) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(part));
    } catch (const InputError& e) {
      EXPECT_FALSE(config) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(part));
    }
  };
  const Grid<3> thin = Grid<3>::uniform(box3, {4, 2, 5});
  std::vector<double> w(thin.node_count() * 3, 0.0);
  expect_error([&] { project_divergence_free(thin, w); }, "projection: axis y has 2 nodes; expected at least 3", true);
  expect_error([&] { discrete_divergence(thin, w); }, "axis y has 2 nodes", true);

  const Grid<2> g = Grid<2>::uniform({{0, 0}, {2, 1}}, {5, 3});
  std::vector<double> u(g.node_count() * 2, 0.0);
  u[g.linear_index({3, 1}) * 2 + 1] = std::numeric_limits<double>::quiet_NaN();
  expect_error([&] { project_divergence_free(g, u); },
               "projection: non-finite velocity (component y) at node 8 = (1.5, 0.5)", false);
  std::vector<double> short_values(7, 0.0);
  expect_error([&] { project_divergence_free(g, short_values); }, "7 values given, expected 30 (15 nodes x 2)", false);

  const GridVelocityField<2> periodic(g, {Snapshot{0, std::vector<double>(30, 0.0)}}, Interpolation::linear,
                                      {false, true});
  expect_error([&] { project(periodic); }, "projection: axis y is periodic", true);
}

// (g) The solenoidal part of s + a ∇φ is recovered; the error converges at second order.
TEST(Projection, RecoversSolenoidalPartAtSecondOrder) {
  double prev_max = 0, prev_rms = 0;
  for (std::size_t n : {17, 33, 65, 129, 257}) {
    const Grid<2> g = Grid<2>::uniform(box2, {n, (n - 1) / 2 + 1});
    const auto s = sample<2>(g, [](const Vec<2>& x) { return solenoidal(x); });
    auto p = sample<2>(g, plus<2>([](const Vec<2>& x) { return solenoidal(x); }, 0.5,
                                  neumann_gradient<2>(box2, {1, 2})));
    project_divergence_free(g, p);
    const double e_max = max_diff(p, s) / max_abs(s), e_rms = rms_diff(p, s) / max_abs(s);
    if (prev_max > 0) {
      note("2D %zux%zu: error max %.3e rms %.3e, order max %.2f rms %.2f", n, g.shape(1), e_max, e_rms,
           std::log2(prev_max / e_max), std::log2(prev_rms / e_rms));
      EXPECT_GT(std::log2(prev_max / e_max), 1.8);
      EXPECT_GT(std::log2(prev_rms / e_rms), 1.8);
    } else {
      note("2D %zux%zu: error max %.3e rms %.3e", n, g.shape(1), e_max, e_rms);
    }
    prev_max = e_max, prev_rms = e_rms;
  }
  prev_max = prev_rms = 0;
  for (std::size_t n : {9, 17, 33}) {
    const Grid<3> g = Grid<3>::uniform(box3, {n, 3 * (n - 1) / 4 + 1, (n - 1) / 2 + 1});
    const auto s = sample<3>(g, [](const Vec<3>& x) { return solenoidal(x); });
    auto p = sample<3>(g, plus<3>([](const Vec<3>& x) { return solenoidal(x); }, 0.5,
                                  neumann_gradient<3>(box3, {1, 1, 1})));
    project_divergence_free(g, p);
    const double e_max = max_diff(p, s) / max_abs(s), e_rms = rms_diff(p, s) / max_abs(s);
    if (prev_max > 0) {
      note("3D %zux%zux%zu: error max %.3e rms %.3e, order max %.2f rms %.2f", n, g.shape(1), g.shape(2), e_max,
           e_rms, std::log2(prev_max / e_max), std::log2(prev_rms / e_rms));
      EXPECT_GT(std::log2(prev_max / e_max), 1.8);
      EXPECT_GT(std::log2(prev_rms / e_rms), 1.8);
    } else {
      note("3D %zux%zux%zu: error max %.3e rms %.3e", n, g.shape(1), g.shape(2), e_max, e_rms);
    }
    prev_max = e_max, prev_rms = e_rms;
  }
}

// project(): every snapshot, same grid, times, order and origin; one report each.
TEST(Projection, ProjectsEverySnapshotOfAField) {
  const Grid<2> g = Grid<2>::uniform(box2, {17, 13});
  std::vector<Snapshot> snaps{{0.0, random_values(g.node_count() * 2, 20)},
                              {0.5, random_values(g.node_count() * 2, 21)}};
  const GridVelocityField<2> field(g, snaps, Interpolation::cubic, {}, "piv: run 3.vti");
  std::vector<ProjectionReport<2>> reports;
  const GridVelocityField<2> projected = project(field, &reports);
  EXPECT_EQ(projected.describe(), field.describe());
  ASSERT_EQ(reports.size(), 2u);
  ASSERT_EQ(projected.snapshots().size(), 2u);
  for (std::size_t s = 0; s < 2; ++s) {
    EXPECT_EQ(projected.snapshots()[s].time, snaps[s].time);
    auto expected = snaps[s].values;
    project_divergence_free(g, expected);
    EXPECT_EQ(projected.snapshots()[s].values, expected);
    EXPECT_LE(reports[s].divergence_max_after, roundoff(g, snaps[s].values));
    EXPECT_GT(reports[s].potential_rms, 0);
  }
}

// The parallel loops give the same bits at 1 and 2 threads.
TEST(Projection, SameResultAtOneAndTwoThreads) {
  const Grid<3> g = Grid<3>::uniform(box3, {15, 12, 10});
  const auto u = random_values(g.node_count() * 3, 30);
  const int threads = omp_get_max_threads();
  auto one = u, two = u;
  omp_set_num_threads(1);
  const auto r1 = project_divergence_free(g, one);
  omp_set_num_threads(2);
  const auto r2 = project_divergence_free(g, two);
  omp_set_num_threads(threads);
  EXPECT_EQ(one, two);
  EXPECT_EQ(r1.divergence_max_after, r2.divergence_max_after);
}
