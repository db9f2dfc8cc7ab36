// Kernel sums scattered onto grid nodes (grid_scatter.hpp) against the plain double loop over
// every node and every particle (and periodic image): all kernels, 1D to 3D, uniform and
// rectilinear axes, particles inside, near and far outside the grid, grids of many tiles;
// the same bits for any thread count; a weight that is not finite reaches only the nodes
// inside its support.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "partrans/core/reconstruct/grid_scatter.hpp"
#include "partrans/core/kernels/kernels.hpp"

using namespace partrans;

namespace {

template <int D>
struct Sums {
  std::vector<double> num, den;
};

/// Random particles over `box` widened by `margin` on every side, weights a in [-1, 2], b in [0.5, 1.5].
template <int D>
ParticleStore<D> cloud(const Box<D>& box, double margin, std::size_t n, std::mt19937& rng) {
  ParticleStore<D> ps;
  std::uniform_real_distribution<double> u(0, 1), wa(-1, 2), wb(0.5, 1.5);
  for (std::size_t p = 0; p < n; ++p) {
    Vec<D> x;
    for (int d = 0; d < D; ++d) x[d] = box.lower[d] - margin + u(rng) * (box.extent(d) + 2 * margin);
    ps.add(x, wb(rng), 0.0);
    ps.weight.back() = wa(rng);
  }
  return ps;
}

template <int D, class K>
Sums<D> scatter(const ParticleStore<D>& ps, const Grid<D>& g, double eps, std::array<bool, D> periodic = {},
                std::array<double, D> period = {}) {
  Sums<D> s;
  scatter_to_grid<D, K>(
      ps, g, eps, periodic, period, [&](std::size_t p) { return ps.weight[p]; },
      [&](std::size_t p) { return ps.nominal_volume[p]; }, s.num, s.den);
  return s;
}

template <int D, class K>
Sums<D> all_pairs(const ParticleStore<D>& ps, const Grid<D>& g, double eps, std::array<bool, D> periodic = {},
                  std::array<double, D> period = {}) {
  Sums<D> s{std::vector<double>(g.node_count(), 0.0), std::vector<double>(g.node_count(), 0.0)};
  for (std::size_t i = 0; i < g.node_count(); ++i) {
    const Vec<D> x = g.node(i);
    for (std::size_t p = 0; p < ps.size(); ++p) {
      std::array<int, D> shift{};
      for (int d = 0; d < D; ++d) shift[d] = periodic[d] ? -1 : 0;
      for (;;) {
        Vec<D> dx;
        for (int d = 0; d < D; ++d) dx[d] = x[d] - (ps.position[d][p] - shift[d] * period[d]);
        const double w = K::template value<D>(dx, eps);
        s.num[i] += ps.weight[p] * w;
        s.den[i] += ps.nominal_volume[p] * w;
        int d = 0;
        for (; d < D; ++d) {
          if (periodic[d] && ++shift[d] <= 1) break;
          shift[d] = periodic[d] ? -1 : 0;
        }
        if (d == D) break;
      }
    }
  }
  return s;
}

template <int D>
void expect_close(const Sums<D>& got, const Sums<D>& want, const char* what) {
  double scale = 0;
  for (double v : want.den) scale = std::max(scale, std::abs(v));
  ASSERT_GT(scale, 0) << what;
  for (std::size_t i = 0; i < want.num.size(); ++i) {
    ASSERT_NEAR(got.num[i], want.num[i], 1e-13 * scale) << what << ", node " << i;
    ASSERT_NEAR(got.den[i], want.den[i], 1e-13 * scale) << what << ", node " << i;
  }
}

template <int D, class K>
void check_uniform_and_rectilinear(std::mt19937& rng, std::size_t nodes, std::size_t n, double eps) {
  Box<D> box;
  for (int d = 0; d < D; ++d) box.lower[d] = -0.5, box.upper[d] = 0.5 + 0.25 * d;
  // Particles up to three supports outside the grid: some reach it, some do not.
  const auto ps = cloud<D>(box, 3 * K::support * eps, n, rng);
  std::array<std::size_t, D> shape;
  shape.fill(nodes);
  const Grid<D> uniform = Grid<D>::uniform(box, shape);
  expect_close<D>(scatter<D, K>(ps, uniform, eps), all_pairs<D, K>(ps, uniform, eps), K::name);
  // Rectilinear: stretched node coordinates along every axis.
  std::array<Axis, D> axes;
  for (int d = 0; d < D; ++d) {
    std::vector<double> x(nodes);
    for (std::size_t i = 0; i < nodes; ++i) {
      const double s = double(i) / double(nodes - 1);
      x[i] = box.lower[d] + box.extent(d) * s * s * (3 - 2 * s);  // clustered at both ends
    }
    axes[d] = Axis::from_nodes(x);
  }
  const Grid<D> stretched(axes);
  expect_close<D>(scatter<D, K>(ps, stretched, eps), all_pairs<D, K>(ps, stretched, eps), K::name);
}

template <class K>
void check_kernel(std::mt19937& rng) {
  check_uniform_and_rectilinear<1, K>(rng, 200, 300, 0.02);
  check_uniform_and_rectilinear<2, K>(rng, 60, 800, 0.03);
  check_uniform_and_rectilinear<3, K>(rng, 28, 1500, 0.06);  // several tiles per axis
}

}  // namespace

TEST(GridScatter, MatchesTheSumOverAllPairsForEveryKernel) {
  std::mt19937 rng(81);
  check_kernel<M4Kernel>(rng);
  check_kernel<WendlandC2Kernel>(rng);
  check_kernel<WendlandC4Kernel>(rng);
  check_kernel<GaussianKernel>(rng);
  check_kernel<M4PrimeKernel>(rng);
}

TEST(GridScatter, PeriodicImagesMatchTheSumOverAllPairs) {
  std::mt19937 rng(82);
  const Box<3> box{{0, 0, 0}, {1, 1, 0.5}};
  const auto ps = cloud<3>(box, 0.0, 1200, rng);
  const Grid<3> g = Grid<3>::uniform(box, {25, 21, 13});
  for (std::array<bool, 3> periodic : {std::array<bool, 3>{true, false, false}, std::array<bool, 3>{true, true, true}}) {
    const std::array<double, 3> period{1, 1, 0.5};
    expect_close<3>(scatter<3, WendlandC2Kernel>(ps, g, 0.07, periodic, period),
                    all_pairs<3, WendlandC2Kernel>(ps, g, 0.07, periodic, period), "periodic");
  }
}

TEST(GridScatter, SameBitsForAnyThreadCount) {
  std::mt19937 rng(83);
  const Box<3> box{{0, 0, 0}, {1, 1, 1}};
  const auto ps = cloud<3>(box, 0.1, 20000, rng);
  const Grid<3> g = Grid<3>::uniform(box, {41, 37, 33});
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = scatter<3, M4Kernel>(ps, g, 0.04, {false, true, false}, {0, 1, 0});
  for (int threads : {2, 3, 5}) {
    omp_set_num_threads(threads);
    const auto many = scatter<3, M4Kernel>(ps, g, 0.04, {false, true, false}, {0, 1, 0});
    for (std::size_t i = 0; i < g.node_count(); ++i) {
      ASSERT_EQ(one.num[i], many.num[i]) << threads << " threads, node " << i;
      ASSERT_EQ(one.den[i], many.den[i]) << threads << " threads, node " << i;
    }
  }
  omp_set_num_threads(saved);
}

// The numerator alone skips the particles of zero weight: the same bits as the numerator of
// the full scatter, with weights of +0 and -0 among the others (which start from a +0 sum
// and cannot change it), periodic images and several threads.
TEST(GridScatter, NumeratorAloneHasTheBitsOfTheFullScatter) {
  std::mt19937 rng(84);
  const Box<3> box{{0, 0, 0}, {1, 1, 1}};
  auto ps = cloud<3>(box, 0.1, 6000, rng);
  for (std::size_t p = 0; p < ps.size(); ++p)
    if (p % 3 != 0) ps.weight[p] = p % 2 ? 0.0 : -0.0;  // two thirds carry no tracer
  const Grid<3> g = Grid<3>::uniform(box, {29, 23, 19});
  const int saved = omp_get_max_threads();
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    for (std::array<bool, 3> periodic : {std::array<bool, 3>{}, std::array<bool, 3>{true, false, true}}) {
      const std::array<double, 3> period{1, 1, 1};
      const auto full = scatter<3, M4Kernel>(ps, g, 0.05, periodic, period);
      std::vector<double> num(5, 3.0);  // stale, of another size
      scatter_numerator_to_grid<3, M4Kernel>(ps, g, 0.05, periodic, period,
                                             [&](std::size_t p) { return ps.weight[p]; }, num);
      ASSERT_EQ(num.size(), full.num.size());
      for (std::size_t i = 0; i < num.size(); ++i) {
        ASSERT_EQ(std::signbit(num[i]), std::signbit(full.num[i])) << threads << " threads, node " << i;
        ASSERT_EQ(num[i], full.num[i]) << threads << " threads, node " << i;
      }
    }
  }
  omp_set_num_threads(saved);
}

TEST(GridScatter, AWeightThatIsNotFiniteStaysInsideItsSupport) {
  ParticleStore<2> ps;
  ps.add({0.5, 0.5}, 1.0, 0.0);
  ps.weight.back() = std::numeric_limits<double>::quiet_NaN();
  ps.add({0.2, 0.3}, 1.0, 0.0);
  ps.weight.back() = 1.0;
  const Grid<2> g = Grid<2>::uniform({{0, 0}, {1, 1}}, {21, 21});
  const double eps = 0.05;  // support radius 0.1: two node spacings
  const auto s = scatter<2, M4Kernel>(ps, g, eps);
  std::size_t nan_nodes = 0;
  for (std::size_t i = 0; i < g.node_count(); ++i) {
    const Vec<2> x = g.node(i);
    const bool inside = std::hypot(x[0] - 0.5, x[1] - 0.5) < 2 * eps;
    EXPECT_EQ(std::isnan(s.num[i]), inside) << "node " << i;
    nan_nodes += std::isnan(s.num[i]);
    EXPECT_FALSE(std::isnan(s.den[i]));
  }
  EXPECT_GT(nan_nodes, 0u);
}

TEST(GridScatter, EmptyStoreAndParticlesOutOfReachGiveZeros) {
  const Grid<2> g = Grid<2>::uniform({{0, 0}, {1, 1}}, {11, 11});
  ParticleStore<2> none;
  const auto a = scatter<2, WendlandC2Kernel>(none, g, 0.1);
  ParticleStore<2> far;
  far.add({1.3, 0.5}, 1.0, 1.0);  // support radius 0.2 ends 0.1 beyond the face
  far.add({0.5, -0.21}, 1.0, 1.0);
  const auto b = scatter<2, WendlandC2Kernel>(far, g, 0.1);
  for (std::size_t i = 0; i < g.node_count(); ++i) {
    EXPECT_EQ(a.num[i], 0.0);
    EXPECT_EQ(b.num[i], 0.0);
    EXPECT_EQ(b.den[i], 0.0);
  }
}

TEST(GridScatter, NodeRangesAreExact) {
  // The nodes in [lo, hi] (a particle's box along one axis) against a search over every
  // node, on uniform axes (one on the formula, one from node coordinates that are uniform
  // only to round-off, where the spacing's estimate can be a node off) and a stretched one
  // (searched), for intervals that end exactly on nodes, one unit in the last place either
  // side of them, and anywhere.
  std::vector<double> off_formula(41);
  for (std::size_t i = 0; i < off_formula.size(); ++i) off_formula[i] = 0.1 * double(i) - 1.3;
  std::vector<double> stretched(29);
  for (std::size_t i = 0; i < stretched.size(); ++i) stretched[i] = -1.0 + 3.0 * std::pow(double(i) / 28.0, 1.7);
  const Axis axes[] = {Axis::uniform(-1.0, 2.0, 31), Axis::from_nodes(off_formula), Axis::from_nodes(stretched)};
  const bool uniform[] = {true, true, false};
  std::mt19937 rng(11);
  for (std::size_t k = 0; k < std::size(axes); ++k) {
    const Axis& axis = axes[k];
    ASSERT_EQ(axis.is_uniform(), uniform[k]);
    const auto& x = axis.nodes();
    std::uniform_real_distribution<double> anywhere(x.front() - 0.5, x.back() + 0.5), width(0, 0.7);
    std::uniform_int_distribution<std::size_t> node(0, x.size() - 1);
    for (int trial = 0; trial < 3000; ++trial) {
      double lo = anywhere(rng), hi = lo + width(rng);
      if (trial % 3 == 1) lo = x[node(rng)], hi = std::max(lo, x[node(rng)]);
      if (trial % 3 == 2) {
        lo = std::nextafter(x[node(rng)], trial % 2 ? -1e9 : 1e9);
        hi = std::nextafter(std::max(lo, x[node(rng)]), trial % 4 ? 1e9 : -1e9);
      }
      std::ptrdiff_t first = 1, last = 0;  // none
      for (std::size_t i = 0; i < x.size(); ++i)
        if (x[i] >= lo && x[i] <= hi) {
          if (first > last) first = static_cast<std::ptrdiff_t>(i);
          last = static_cast<std::ptrdiff_t>(i);
        }
      const auto [f, l] = detail::nodes_between(axis, lo, hi);
      if (first > last) {
        EXPECT_GT(f, l) << "[" << lo << ", " << hi << "]";
      } else {
        EXPECT_EQ(f, first) << "[" << lo << ", " << hi << "]";
        EXPECT_EQ(l, last) << "[" << lo << ", " << hi << "]";
      }
    }
  }
}
