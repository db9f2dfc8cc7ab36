// The consistent reconstruction (moving_least_squares.hpp, methods mls1 and mls2 of
// reconstruction.hpp): polynomials up to the order reproduced to round-off on random and on
// sheared particle sets, in 2D and 3D, for every kernel, at grid nodes and probes; the
// measured order of convergence on a distorted set; the fall back to lower orders where the
// particles cannot support the order; current volumes with +relax; periodic images; the
// same bits for any thread count.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>

#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/sources/seeding.hpp"

using namespace partrans;

namespace {

// The kernels without negative values (m4prime is refused: a least-squares weight must not be
// negative).
constexpr KernelType all_kernels[] = {KernelType::m4, KernelType::wendland_c2, KernelType::wendland_c4,
                                      KernelType::gaussian};

template <int D>
ReconstructionOptions<D> options(Method m, KernelType k, double eps) {
  ReconstructionOptions<D> o;
  o.method = m;
  o.kernel = k;
  o.epsilon = eps;
  return o;
}

/// Particles at uniformly random positions over `box`, as many as a lattice of spacing h
/// would have, with random volumes in [0.5, 1.5] h^D (volumes and weights need not agree
/// with the positions: consistency holds for any weights), carrying c.
template <int D, class C>
ParticleStore<D> random_cloud(const Box<D>& box, double h, C&& c, std::mt19937& rng) {
  std::size_t n = 1;
  std::array<std::uniform_real_distribution<double>, D> at;
  for (int d = 0; d < D; ++d) {
    n *= static_cast<std::size_t>(std::lround((box.upper[d] - box.lower[d]) / h));
    at[d] = std::uniform_real_distribution<double>(box.lower[d], box.upper[d]);
  }
  std::uniform_real_distribution<double> vol(0.5, 1.5);
  ParticleStore<D> ps;
  for (std::size_t p = 0; p < n; ++p) {
    Vec<D> x;
    for (int d = 0; d < D; ++d) x[d] = at[d](rng);
    ps.add(x, std::pow(h, D) * vol(rng), c(x));
  }
  return ps;
}

/// A lattice of spacing h over `box` sheared by x_0 += shear x_1 and compressed along axis
/// 1 by `squeeze` (a stretched set: spacing h / squeeze across, h sqrt(1 + shear^2) along),
/// jittered by up to 0.2 h, volumes h^D / squeeze, carrying c at the moved positions.
template <int D, class C>
ParticleStore<D> sheared_cloud(const Box<D>& box, double h, double shear, double squeeze, C&& c, std::mt19937& rng) {
  ParticleStore<D> lattice;
  Box<D> big = box;
  big.lower[0] -= std::abs(shear) * (box.upper[1] - box.lower[1]) + 4 * h;  // cover box after shearing
  big.upper[0] += std::abs(shear) * (box.upper[1] - box.lower[1]) + 4 * h;
  big.lower[1] -= 4 * h * squeeze;  // and along axis 1 before squeezing
  big.upper[1] = box.lower[1] + squeeze * (box.upper[1] - box.lower[1]) + 4 * h * squeeze;
  seed_lattice<D>(lattice, big, h, [](const Vec<D>&) { return 0.0; });
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  ParticleStore<D> ps;
  const double y0 = box.lower[1];
  for (std::size_t p = 0; p < lattice.size(); ++p) {
    Vec<D> x = lattice.point(p);
    for (auto& v : x) v += h * jitter(rng);
    x[1] = y0 + (x[1] - y0) / squeeze;
    x[0] += shear * (x[1] - y0);
    bool inside = true;
    for (int d = 0; d < D; ++d) inside = inside && x[d] >= box.lower[d] - 4 * h && x[d] <= box.upper[d] + 4 * h;
    if (inside) ps.add(x, std::pow(h, D) / squeeze, c(x));
  }
  return ps;
}

template <int D>
double quadratic(const Vec<D>& x) {
  double v = 0.7;
  for (int d = 0; d < D; ++d) v += (0.3 + d) * x[d] - 1.1 * x[d] * x[d] + 0.5 * x[d] * x[(d + 1) % D];
  return v;
}

template <int D>
double linear(const Vec<D>& x) {
  double v = 0.7;
  for (int d = 0; d < D; ++d) v += (0.3 + d) * x[d];
  return v;
}

template <int D>
std::vector<Vec<D>> random_points(const Box<D>& box, int n, std::mt19937& rng) {
  std::vector<Vec<D>> pts(static_cast<std::size_t>(n));
  for (auto& x : pts)
    for (int d = 0; d < D; ++d) x[d] = std::uniform_real_distribution<double>(box.lower[d], box.upper[d])(rng);
  return pts;
}

/// The largest error against f, and checks that every target used `order`.
template <int D, class F>
double worst_error(const Reconstruction& r, const std::vector<Vec<D>>& pts, F&& f, int order) {
  double worst = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(r.order[i], order) << "target " << i;
    worst = std::max(worst, std::abs(r.concentration[i] - f(pts[i])));
  }
  return worst;
}

}  // namespace

TEST(MovingLeastSquares, ReproducesPolynomialsOnRandomCloud2D) {
  std::mt19937 rng(51);
  const double h = 0.04;
  const Box<2> box{{0, 0}, {1, 1}}, inner{{0.2, 0.2}, {0.8, 0.8}};
  const auto pts = random_points<2>(inner, 300, rng);
  for (KernelType k : all_kernels) {
    // A random set needs a wider support than a lattice for enough neighbours everywhere.
    const double eps = 2.5 * h;
    SCOPED_TRACE(kernel_choices[int(k)].name);
    const auto lin = random_cloud<2>(box, h, linear<2>, rng);
    const auto quad = random_cloud<2>(box, h, quadratic<2>, rng);
    auto o1 = options<2>(Method::mls1, k, eps), o2 = options<2>(Method::mls2, k, eps);
    EXPECT_LT(worst_error<2>(reconstruct<2>(lin, PointTargets<2>{pts}, o1), pts, linear<2>, 1), 1e-12);
    EXPECT_LT(worst_error<2>(reconstruct<2>(quad, PointTargets<2>{pts}, o2), pts, quadratic<2>, 2), 1e-11);
    // One order less is not exact: the test can tell.
    EXPECT_GT(worst_error<2>(reconstruct<2>(quad, PointTargets<2>{pts}, o1), pts, quadratic<2>, 1), 1e-5);
    const auto rsf = reconstruct<2>(lin, PointTargets<2>{pts}, options<2>(Method::rsf, k, eps));
    EXPECT_TRUE(rsf.order.empty());
    double rsf_worst = 0;
    for (std::size_t t = 0; t < pts.size(); ++t)
      rsf_worst = std::max(rsf_worst, std::abs(rsf.concentration[t] - linear<2>(pts[t])));
    EXPECT_GT(rsf_worst, 1e-4);
  }
}

TEST(MovingLeastSquares, ReproducesPolynomialsOnShearedCloud2DAtGridNodes) {
  std::mt19937 rng(52);
  const double h = 0.02;
  const Box<2> box{{0, 0}, {1, 1}};
  // Squeezed 3x across and sheared 2:1: spacing h/3 across, over 2h along the lines.
  const auto quad = sheared_cloud<2>(box, h, 2.0, 3.0, quadratic<2>, rng);
  const Grid<2> g = Grid<2>::uniform({{0.1, 0.1}, {0.9, 0.9}}, {23, 19});
  std::vector<Vec<2>> nodes;
  for (std::size_t i = 0; i < g.node_count(); ++i) nodes.push_back(g.node(i));
  for (KernelType k : all_kernels) {
    const auto r = reconstruct<2>(quad, GridTargets<2>{g}, options<2>(Method::mls2, k, 2.0 * h));
    EXPECT_LT(worst_error<2>(r, nodes, quadratic<2>, 2), 1e-11) << kernel_choices[int(k)].name;
    // The nodes and the probes are the same computation.
    const auto at_probes = reconstruct<2>(quad, PointTargets<2>{nodes}, options<2>(Method::mls2, k, 2.0 * h));
    EXPECT_EQ(at_probes.concentration, r.concentration);
  }
}

TEST(MovingLeastSquares, ReproducesPolynomialsOnRandomCloud3D) {
  std::mt19937 rng(53);
  const double h = 0.1;
  const Box<3> box{{0, 0, 0}, {1, 1, 1}}, inner{{0.3, 0.3, 0.3}, {0.7, 0.7, 0.7}};
  const auto pts = random_points<3>(inner, 100, rng);
  const auto lin = random_cloud<3>(box, h, linear<3>, rng);
  const auto quad = random_cloud<3>(box, h, quadratic<3>, rng);
  for (KernelType k : {KernelType::m4, KernelType::wendland_c4, KernelType::gaussian}) {
    const double eps = 2.5 * h;
    EXPECT_LT(worst_error<3>(reconstruct<3>(lin, PointTargets<3>{pts}, options<3>(Method::mls1, k, eps)), pts,
                             linear<3>, 1),
              1e-12);
    EXPECT_LT(worst_error<3>(reconstruct<3>(quad, PointTargets<3>{pts}, options<3>(Method::mls2, k, eps)), pts,
                             quadratic<3>, 2),
              1e-11);
  }
}

TEST(MovingLeastSquares, RelaxUsesCurrentVolumes) {
  // Volumes that have changed since seeding, weights relaxed to c V: mls2+relax is exact,
  // mls2 (with the nominal volumes) is not.
  std::mt19937 rng(54);
  const double h = 0.04;
  auto ps = random_cloud<2>({{0, 0}, {1, 1}}, h, quadratic<2>, rng);
  std::uniform_real_distribution<double> change(-0.5, 0.5);
  for (std::size_t p = 0; p < ps.size(); ++p) {
    ps.log_volume[p] += change(rng);
    ps.weight[p] = quadratic<2>(ps.point(p)) * ps.volume(p);
  }
  const auto pts = random_points<2>({{0.2, 0.2}, {0.8, 0.8}}, 200, rng);
  EXPECT_LT(worst_error<2>(reconstruct<2>(ps, PointTargets<2>{pts},
                                          options<2>(Method::mls2_relax, KernelType::m4, 2.5 * h)),
                           pts, quadratic<2>, 2),
            1e-11);
  EXPECT_GT(worst_error<2>(reconstruct<2>(ps, PointTargets<2>{pts}, options<2>(Method::mls2, KernelType::m4, 2.5 * h)),
                           pts, quadratic<2>, 2),
            1e-3);
}

TEST(MovingLeastSquares, PeriodicImagesAcrossTheBoundary) {
  // Periodic along x: a field linear in y and constant along x, at nodes on the x boundaries.
  std::mt19937 rng(55);
  const double h = 0.05;
  auto f = [](const Vec<2>& x) { return 0.4 + 2 * x[1] - x[1] * x[1]; };
  const auto ps = random_cloud<2>({{0, 0}, {1, 1}}, h, f, rng);
  auto o = options<2>(Method::mls2, KernelType::wendland_c2, 2.5 * h);
  o.periodic = {true, false};
  o.period = {1.0, 0.0};
  std::vector<Vec<2>> pts;
  for (double y = 0.3; y < 0.71; y += 0.1) pts.insert(pts.end(), {{0.0, y}, {1.0, y}, {0.01, y}, {0.99, y}});
  EXPECT_LT(worst_error<2>(reconstruct<2>(ps, PointTargets<2>{pts}, o), pts, f, 2), 1e-11);
  o.periodic = {false, false};  // without the images the boundary nodes see half a support
  const auto half = reconstruct<2>(ps, PointTargets<2>{pts}, o);
  EXPECT_LT(half.density[0], 0.75);
}

TEST(MovingLeastSquares, FallsBackWhereTheParticlesCannotSupportTheOrder) {
  // Particles on one line y = 0.5 in 2D: the linear and quadratic moment matrices are
  // singular, order 0 (rsf) is used and gives rsf's value; off the line, beyond the support,
  // the density is 0 and so is the concentration (order -1).
  ParticleStore<2> line;
  const double h = 0.02;
  for (double x = 0; x <= 1.0001; x += h) line.add({x, 0.5}, h * h, 1 + x);
  const std::vector<Vec<2>> pts = {{0.3, 0.5}, {0.5, 0.51}, {0.7, 0.49}, {0.5, 0.9}};
  const auto o2 = options<2>(Method::mls2, KernelType::m4, 1.5 * h);
  const auto r = reconstruct<2>(line, PointTargets<2>{pts}, o2);
  const auto rsf = reconstruct<2>(line, PointTargets<2>{pts}, options<2>(Method::rsf, KernelType::m4, 1.5 * h));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(r.order[i], 0) << i;
    EXPECT_DOUBLE_EQ(r.concentration[i], rsf.concentration[i]) << i;
  }
  EXPECT_EQ(r.order[3], -1);
  EXPECT_EQ(r.concentration[3], 0.0);

  // Two parallel lines: order 1 is supported (a plane through them), order 2 is not (no
  // curvature across with two rows): exact on linear data, order 1 recorded.
  ParticleStore<2> rows;
  for (double x = 0; x <= 1.0001; x += h)
    for (double y : {0.5, 0.5 + h}) rows.add({x, y}, h * h, linear<2>({x, y}));
  const std::vector<Vec<2>> mid = {{0.4, 0.5 + 0.5 * h}, {0.6, 0.5 + 0.3 * h}};
  const auto two = reconstruct<2>(rows, PointTargets<2>{mid}, o2);
  EXPECT_LT(worst_error<2>(two, mid, linear<2>, 1), 1e-12);
}

TEST(MovingLeastSquares, FallsBackAtTheEdgeOfTheCloud) {
  // A disc of particles: the order-2 result is exact on a quadratic wherever order 2 is used;
  // nodes far outside have order -1; every node's order is between -1 and 2, and order 2 is
  // used in the whole interior.
  std::mt19937 rng(56);
  const double h = 0.02;
  ParticleStore<2> disc;
  seed_lattice<2>(disc, {{0, 0}, {1, 1}}, h, quadratic<2>);
  ParticleStore<2> ps;
  for (std::size_t p = 0; p < disc.size(); ++p) {
    const Vec<2> x = disc.point(p);
    if (std::hypot(x[0] - 0.5, x[1] - 0.5) < 0.3) ps.add(x, disc.nominal_volume[p], disc.concentration[p]);
  }
  const Grid<2> g = Grid<2>::uniform({{0, 0}, {1, 1}}, {51, 51});
  const auto r = reconstruct<2>(ps, GridTargets<2>{g}, options<2>(Method::mls2, KernelType::m4, 1.5 * h));
  int lowered = 0;
  for (std::size_t i = 0; i < g.node_count(); ++i) {
    const Vec<2> x = g.node(i);
    const double radius = std::hypot(x[0] - 0.5, x[1] - 0.5);
    ASSERT_GE(r.order[i], -1);
    ASSERT_LE(r.order[i], 2);
    if (r.order[i] == 2) {
      EXPECT_NEAR(r.concentration[i], quadratic<2>(x), 1e-11);
    }
    if (radius < 0.3 - 3 * h) {
      EXPECT_EQ(r.order[i], 2) << radius;
    }
    if (radius > 0.3 + 3 * h) {
      EXPECT_EQ(r.order[i], -1) << radius;
    }
    if (r.order[i] == 0 || r.order[i] == 1) ++lowered;
  }
  EXPECT_GT(lowered, 0);  // the rim, where too few particles are in the support
}

TEST(MovingLeastSquares, MeasuredOrderOnADistortedSet) {
  // A smooth field on a sheared, squeezed and jittered set, eps = 2 h as h halves twice: the
  // error of mls_m falls as h^(m+1) (the first term the basis misses); rsf's only as h.
  auto f = [](const Vec<2>& x) { return std::sin(3 * x[0] + 1) * std::cos(2 * x[1]); };
  const Box<2> box{{0, 0}, {1, 1}};
  const std::vector<Vec<2>> pts = [] {
    std::mt19937 rng(57);
    return random_points<2>({{0.25, 0.25}, {0.75, 0.75}}, 400, rng);
  }();
  auto error = [&](Method m, double h) {
    std::mt19937 rng(58);
    const auto ps = sheared_cloud<2>(box, h, 1.0, 2.0, f, rng);
    const auto r = reconstruct<2>(ps, PointTargets<2>{pts}, options<2>(m, KernelType::wendland_c4, 2.0 * h));
    double sum = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) sum += std::pow(r.concentration[i] - f(pts[i]), 2);
    return std::sqrt(sum / double(pts.size()));
  };
  for (auto [m, expected] : {std::pair{Method::rsf, 1.0}, std::pair{Method::mls1, 2.0}, std::pair{Method::mls2, 3.0}}) {
    const double e1 = error(m, 0.04), e2 = error(m, 0.02), e3 = error(m, 0.01);
    const double order = std::log2(e2 / e3), first = std::log2(e1 / e2);
    EXPECT_GT(order, expected - 0.3) << "method " << method_choices[int(m)].name << " errors " << e1 << " " << e2 << " "
                                     << e3 << " (first " << first << ")";
  }
}

TEST(MovingLeastSquares, RefusesKernelsWithNegativeValues) {
  ParticleStore<2> ps;
  ps.add({0.5, 0.5}, 0.01, 1);
  const std::vector<Vec<2>> probe{{0.5, 0.5}};
  EXPECT_THROW(reconstruct<2>(ps, PointTargets<2>{probe}, options<2>(Method::mls1, KernelType::m4prime, 0.1)),
               ConfigError);
  EXPECT_NO_THROW(reconstruct<2>(ps, PointTargets<2>{probe}, options<2>(Method::rsf, KernelType::m4prime, 0.1)));
}

TEST(MovingLeastSquares, SameBitsForAnyThreadCount) {
  std::mt19937 rng(59);
  const auto ps = random_cloud<2>({{0, 0}, {1, 1}}, 0.02, quadratic<2>, rng);
  const Grid<2> g = Grid<2>::uniform({{0, 0}, {1, 1}}, {64, 48});
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = reconstruct<2>(ps, GridTargets<2>{g}, options<2>(Method::mls2, KernelType::m4, 0.05));
  omp_set_num_threads(3);
  const auto three = reconstruct<2>(ps, GridTargets<2>{g}, options<2>(Method::mls2, KernelType::m4, 0.05));
  omp_set_num_threads(threads);
  EXPECT_EQ(one.concentration, three.concentration);
  EXPECT_EQ(one.order, three.order);
}
