// The vector lanes of lanes.hpp, the gridded RK4 step built on them (grid_field.hpp), the
// scatter's rows (grid_scatter.hpp) and the random walk (diffusion.hpp).
// This file is compiled three times (tests/core/CMakeLists.txt): for the build machine, for
// x86-64 with AVX2 and without AVX-512 (4 lanes), and for plain x86-64 (2 lanes). Each build
// checks it got the width it was compiled for, and that the step gives the bits of the
// batched stages, which do not use lanes: the same results at every width.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <type_traits>
#include <vector>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/diffusion/diffusion.hpp"
#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/reconstruct/grid_scatter.hpp"
#include "partrans/core/integrate/integrator.hpp"
#include "partrans/core/kernels/kernels.hpp"
#include "partrans/core/detail/lanes.hpp"

using namespace partrans;

namespace {

#ifdef PARTRANS_EXPECTED_LANES
TEST(Lanes, WidthIsTheOneTheBuildAskedFor) { EXPECT_EQ(lanes::width, PARTRANS_EXPECTED_LANES); }
#endif

TEST(Lanes, SplatKeepsTheSignOfZero) {
  const lanes::Real z = lanes::splat(-0.0);
  for (int q = 0; q < lanes::width; ++q) EXPECT_TRUE(std::signbit(z[q])) << "lane " << q;
}

TEST(Lanes, TruncatePositiveSendsZeroNegativeAndNaNToZero) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double in[] = {3.7, -1.5, nan, 0.0, 0.999, 126.0, -0.0, 1e-300};
  const std::int64_t expected[] = {3, 0, 0, 0, 0, 126, 0, 0};
  for (int start = 0; start < 8; start += lanes::width) {
    const lanes::Real x = lanes::from_lanes<lanes::Real>([&](int q) { return in[(start + q) % 8]; });
    const lanes::Index i = lanes::truncate_positive(x);
    for (int q = 0; q < lanes::width; ++q) EXPECT_EQ(i[q], expected[(start + q) % 8]) << "value " << x[q];
  }
}

TEST(Lanes, AllHoldsOnlyWhenEveryLaneHolds) {
  const lanes::Real x = lanes::from_lanes<lanes::Real>([](int q) { return double(q); });
  EXPECT_TRUE(lanes::all(x > -1.0));
  EXPECT_FALSE(lanes::all(x > 0.0));  // lane 0 fails
  EXPECT_FALSE(lanes::all(x < double(lanes::width - 1)));  // the last lane fails
}

TEST(Lanes, LoadAndStoreOfAPartialBlockTouchOnlyItsPoints) {
  std::vector<double> p(lanes::width + 1);
  std::iota(p.begin(), p.end(), 10.0);
  const lanes::Real v = lanes::load(p.data(), 1);
  for (int q = 0; q < lanes::width; ++q) EXPECT_EQ(v[q], 10.0);  // the first point repeated
  std::vector<double> out(lanes::width + 1, -1.0);
  lanes::store(out.data(), lanes::load(p.data(), lanes::width) * 2.0, lanes::width - 1);
  for (int q = 0; q + 1 < lanes::width; ++q) EXPECT_EQ(out[q], 2 * p[q]);
  EXPECT_EQ(out[lanes::width - 1], -1.0);
  EXPECT_EQ(out[lanes::width], -1.0);
}

TEST(Lanes, LoadOrZeroReadsOnlyThePartialBlock) {
  std::vector<double> p(lanes::width);
  std::iota(p.begin(), p.end(), 3.0);
  for (std::ptrdiff_t m = 1; m <= lanes::width; ++m) {
    // The block ends at the end of a vector of exactly m values (the sanitizer build sees a
    // read past it).
    const std::vector<double> exact(p.begin(), p.begin() + m);
    const lanes::Real v = lanes::load_or_zero(exact.data(), m);
    for (int q = 0; q < lanes::width; ++q) EXPECT_EQ(v[q], q < m ? p[std::size_t(q)] : 0.0) << m << " " << q;
  }
}

TEST(Lanes, SquareRootIsTheCorrectlyRoundedOne) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> x{0.0, -0.0, 2.0, 1e-310, 3.0, 1e300, 0.1, 7.0};
  for (std::size_t first = 0; first < x.size(); first += std::size_t(lanes::width)) {
    const auto m = std::min<std::ptrdiff_t>(lanes::width, std::ptrdiff_t(x.size() - first));
    const lanes::Real r = lanes::sqrt(lanes::load(x.data() + first, m));
    for (std::ptrdiff_t q = 0; q < m; ++q) {
      const double xq = x[first + std::size_t(q)];
      EXPECT_EQ(std::bit_cast<std::uint64_t>(r[q]), std::bit_cast<std::uint64_t>(std::sqrt(xq))) << xq;
    }
  }
  EXPECT_TRUE(std::isnan(lanes::sqrt(lanes::splat(-1.0))[0]));
  EXPECT_TRUE(std::isnan(lanes::sqrt(lanes::splat(nan))[0]));
}

/// One particle scattered onto a grid: every node holds exactly a * K::value and b * K::value
/// (rows in lanes, partial last blocks, several row lengths).
template <int D, class K>
void expect_scatter_terms_of_the_kernel(const Grid<D>& g, const Vec<D>& x, double eps) {
  ParticleStore<D> one;
  one.add(x, 1.0, 1.0);
  std::vector<double> num, den;
  const double a = 0.7310585786300049, b = -1.3;
  scatter_to_grid<D, K>(one, g, eps, {}, {}, [&](std::size_t) { return a; }, [&](std::size_t) { return b; }, num, den);
  std::size_t inside = 0;
  for (std::size_t i = 0; i < g.node_count(); ++i) {
    const Vec<D> node = g.node(i);
    Vec<D> dx;
    for (int d = 0; d < D; ++d) dx[d] = node[d] - x[d];
    const double w = K::template value<D>(dx, eps);
    inside += w != 0;
    ASSERT_EQ(num[i], w == 0 ? 0.0 : a * w) << K::name << " node " << i;
    ASSERT_EQ(den[i], w == 0 ? 0.0 : b * w) << K::name << " node " << i;
  }
  EXPECT_GT(inside, 10u) << K::name;
}

template <class K>
void expect_scatter_terms_of_the_kernel_in_1d_2d_3d() {
  expect_scatter_terms_of_the_kernel<1, K>(Grid<1>::uniform(Box<1>{{0}, {1}}, {41}), {0.4131}, 0.12);
  expect_scatter_terms_of_the_kernel<2, K>(Grid<2>::uniform(Box<2>{{0, 0}, {1, 1}}, {31, 27}), {0.52, 0.4713}, 0.07);
  expect_scatter_terms_of_the_kernel<3, K>(Grid<3>::uniform(Box<3>{{0, 0, 0}, {1, 1, 1}}, {23, 19, 21}),
                                           {0.3817, 0.5, 0.61}, 0.09);
}

TEST(Lanes, ScatteredTermsAreTheKernelsValues) {
  expect_scatter_terms_of_the_kernel_in_1d_2d_3d<M4Kernel>();
  expect_scatter_terms_of_the_kernel_in_1d_2d_3d<WendlandC2Kernel>();
  expect_scatter_terms_of_the_kernel_in_1d_2d_3d<WendlandC4Kernel>();
  expect_scatter_terms_of_the_kernel_in_1d_2d_3d<GaussianKernel>();  // a profile lane by lane
}

template <int E, class T>
void expect_rows_of_are_gathers() {
  // Values 0, 1, 2, ... (exact in float), in an array of their own size so that the
  // sanitizer build sees any read past the end; rows starting anywhere, the last possible
  // start among them, and lanes sharing a start.
  std::vector<T> values(50);
  std::iota(values.begin(), values.end(), T(0));
  const std::int64_t last = static_cast<std::int64_t>(values.size()) - E;
  const std::int64_t starts[] = {0, last, 7, 13, 21, 1, last, 30};
  for (int start = 0; start < 8; start += lanes::width) {
    const lanes::Index at = lanes::from_lanes<lanes::Index>([&](int q) { return starts[(start + q) % 8]; });
    const auto rows = lanes::gather_rows<E>(values.data(), at);
    for (int e = 0; e < E; ++e)
      for (int q = 0; q < lanes::width; ++q)
        EXPECT_EQ(rows[e][q], double(at[q] + e)) << E << " values, lane " << q << ", value " << e;
  }
}

template <class T>
void expect_rows_are_gathers() {
  // Odd lengths take the gathers, even ones fours and pairs (with AVX-512).
  expect_rows_of_are_gathers<1, T>();
  expect_rows_of_are_gathers<2, T>();
  expect_rows_of_are_gathers<3, T>();
  expect_rows_of_are_gathers<4, T>();
  expect_rows_of_are_gathers<6, T>();
  expect_rows_of_are_gathers<8, T>();
}

TEST(Lanes, RowsOfConsecutiveValuesAreTheirGathers) {
  expect_rows_are_gathers<double>();
  expect_rows_are_gathers<float>();
}

template <int D, class Field>
void expect_bits_of_batched_stages(const Field& field, const ParticleStore<D>& start, double dt) {
  auto fused = start, staged = start;
  Integrator<D> a(TimeScheme::rk4), b(TimeScheme::rk4);
  for (int n = 0; n < 5; ++n) {
    a.step(field, fused, n * dt, dt);
    b.step_staged(field, staged, n * dt, dt);
  }
  for (int d = 0; d < D; ++d) EXPECT_EQ(fused.position[d], staged.position[d]) << field.describe();
  EXPECT_EQ(fused.log_volume, staged.log_volume) << field.describe();
}

TEST(Lanes, UniformGridStepGivesTheBitsOfTheBatchedStages) {
  // 3D: periodic in x only, two snapshots (time blending), points that leave the grid, a
  // count that leaves a partial block; double and float values.
  const Deformation3D deformation(3);
  const Grid<3> g3 = Grid<3>::uniform(deformation.domain(), {12, 10, 11});
  const auto snaps = sample_on_grid<3>(deformation, g3, {0.0, 0.2, 0.45});
  ParticleStore<3> start3;
  for (int k = 0; k < 203; ++k)
    start3.add({-0.05 + 1.1 * std::fmod(k * 0.618034, 1.0), -0.05 + 1.1 * std::fmod(k * 0.41421, 1.0),
                std::fmod(k * 0.7320508, 1.0)},
               1e-4, 1);
  expect_bits_of_batched_stages<3>(
      GridVelocityField<3>(g3, snaps, Interpolation::linear, {true, false, false}), start3, 0.1);
  expect_bits_of_batched_stages<3>(
      GridVelocityField<3, float>(g3, snaps, Interpolation::linear, {true, true, true}), start3, 0.1);
  // 2D and 1D.
  const Swirl swirl(2);
  const Grid<2> g2 = Grid<2>::uniform(swirl.domain(), {17, 13});
  ParticleStore<2> start2;
  for (int k = 0; k < 37; ++k)
    start2.add({-0.1 + 1.2 * std::fmod(k * 0.618034, 1.0), -0.1 + 1.2 * std::fmod(k * 0.41421, 1.0)}, 1e-3, 1);
  expect_bits_of_batched_stages<2>(
      GridVelocityField<2, float>(g2, sample_on_grid<2>(swirl, g2, {0.0, 0.3}), Interpolation::linear, {true, true}),
      start2, 0.07);
  const LinearExpansion<1> expansion(Box<1>{{-1}, {2}}, {0.3}, 0.7);
  const Grid<1> g1 = Grid<1>::uniform(expansion.domain(), {23});
  ParticleStore<1> start1;
  for (int k = 0; k < 13; ++k) start1.add({-1.2 + 3.4 * std::fmod(k * 0.618034, 1.0)}, 1e-2, 1);
  expect_bits_of_batched_stages<1>(
      GridVelocityField<1>(g1, sample_on_grid<1>(expansion, g1, {0.0}), Interpolation::linear), start1, 0.07);
}

TEST(Lanes, UniformAxesGiveTheBitsOfTheirNodes) {
  // On an axis made by Axis::uniform (equispaced) the step computes a cell's lower node,
  // fma(i, spacing, first), and uses 1 / spacing for every cell, the last one included
  // (whose upper node is `last`, here 0.9, one unit in the last place away from the
  // formula's). Nodes read from a file are uniform to round-off without being the formula's
  // exactly: the step then loads the cell's lower node and inverse width.
  const Deformation3D deformation(3);
  const Box<3> box = deformation.domain();
  std::vector<double> nodes(11);
  for (std::size_t i = 0; i < nodes.size(); ++i)
    nodes[i] = box.lower[1] + (box.upper[1] - box.lower[1]) * double(i) / double(nodes.size() - 1);
  const Axis read = Axis::from_nodes(nodes);
  ASSERT_TRUE(read.is_uniform());
  bool off = false;
  for (std::size_t i = 0; i + 1 < read.size(); ++i)
    off = off || read.node(i) != read.first() + double(i) * read.spacing();
  ASSERT_TRUE(off) << "the test needs nodes that are not the spacing formula's";
  EXPECT_FALSE(read.equispaced());
  const Axis made = Axis::uniform(0.1, 0.9, 12);
  EXPECT_TRUE(made.equispaced());
  EXPECT_TRUE(Axis::from_nodes(made.nodes()).equispaced());
  ASSERT_NE(made.last(), made.first() + 11 * made.spacing()) << "the test needs a last node off the formula";
  const Grid<3> g(std::array<Axis, 3>{made, read, Axis::uniform(box.lower[2], box.upper[2], 9)});
  ParticleStore<3> start;
  for (int k = 0; k < 77; ++k)
    start.add({-0.05 + 1.1 * std::fmod(k * 0.618034, 1.0), -0.05 + 1.1 * std::fmod(k * 0.41421, 1.0),
               std::fmod(k * 0.7320508, 1.0)},
              1e-4, 1);
  expect_bits_of_batched_stages<3>(GridVelocityField<3>(g, sample_on_grid<3>(deformation, g, {0.0}),
                                                        Interpolation::linear, {false, true, true}),
                                   start, 0.1);
}

/// Nodes from lo to hi, stretched towards hi (spacing growing by a power law): rectilinear.
Axis stretched(double lo, double hi, std::size_t n) {
  std::vector<double> nodes(n);
  for (std::size_t i = 0; i < n; ++i) nodes[i] = lo + (hi - lo) * std::pow(double(i) / double(n - 1), 1.4);
  return Axis::from_nodes(nodes);
}

TEST(Lanes, RectilinearGridStepGivesTheBitsOfTheBatchedStages) {
  // One stretched axis among uniform ones, and all stretched; periodic and not; the cell of
  // a point on a stretched axis is found by a search in each lane.
  const Deformation3D deformation(3);
  const Box<3> box = deformation.domain();
  const Grid<3> one(std::array<Axis, 3>{Axis::uniform(box.lower[0], box.upper[0], 12),
                                        stretched(box.lower[1], box.upper[1], 10),
                                        Axis::uniform(box.lower[2], box.upper[2], 11)});
  const Grid<3> all(std::array<Axis, 3>{stretched(box.lower[0], box.upper[0], 12),
                                        stretched(box.lower[1], box.upper[1], 10),
                                        stretched(box.lower[2], box.upper[2], 11)});
  ASSERT_FALSE(one.is_uniform());
  ParticleStore<3> start;
  for (int k = 0; k < 101; ++k)
    start.add({-0.05 + 1.1 * std::fmod(k * 0.618034, 1.0), -0.05 + 1.1 * std::fmod(k * 0.41421, 1.0),
               std::fmod(k * 0.7320508, 1.0)},
              1e-4, 1);
  expect_bits_of_batched_stages<3>(GridVelocityField<3>(one, sample_on_grid<3>(deformation, one, {0.0, 0.3}),
                                                        Interpolation::linear, {false, true, false}),
                                   start, 0.1);
  expect_bits_of_batched_stages<3>(GridVelocityField<3, float>(all, sample_on_grid<3>(deformation, all, {0.0}),
                                                               Interpolation::linear, {true, true, true}),
                                   start, 0.1);
  const Swirl swirl(2);
  const Grid<2> g2(std::array<Axis, 2>{stretched(swirl.domain().lower[0], swirl.domain().upper[0], 17),
                                       stretched(swirl.domain().lower[1], swirl.domain().upper[1], 13)});
  ParticleStore<2> start2;
  for (int k = 0; k < 37; ++k)
    start2.add({-0.1 + 1.2 * std::fmod(k * 0.618034, 1.0), -0.1 + 1.2 * std::fmod(k * 0.41421, 1.0)}, 1e-3, 1);
  expect_bits_of_batched_stages<2>(
      GridVelocityField<2>(g2, sample_on_grid<2>(swirl, g2, {0.0}), Interpolation::linear), start2, 0.07);
}

template <int D>
void expect_normals_in_lanes_are_the_scalar_ones() {
  // Ids across the whole 64-bit range, the last lanes of a block included.
  std::vector<std::uint64_t> ids(5 * lanes::width);
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = i * 0x9e3779b97f4a7c15ULL + (i % 3 == 0 ? ~0ULL - i : i);
  for (const auto& [seed, step] : {std::pair<std::uint64_t, std::uint64_t>{1, 1}, {7, 3}, {~0ULL, 123456789}})
    for (std::size_t start = 0; start < ids.size(); start += lanes::width) {
      const auto id = lanes::from_lanes<lanes::Bits>([&](int q) { return ids[start + std::size_t(q)]; });
      const auto xi = detail::standard_normals_in_lanes<D>(seed, id, step);
      for (int q = 0; q < lanes::width; ++q) {
        const Vec<D> scalar = detail::standard_normals<D>(seed, id[q], step);
        for (int a = 0; a < D; ++a)
          EXPECT_EQ(std::bit_cast<std::uint64_t>(xi[a][q]), std::bit_cast<std::uint64_t>(scalar[a]))
              << "D " << D << " seed " << seed << " id " << id[q] << " axis " << a;
      }
    }
}

TEST(Lanes, RandomWalkNormalsAreTheScalarNormals) {
  expect_normals_in_lanes_are_the_scalar_ones<1>();
  expect_normals_in_lanes_are_the_scalar_ones<2>();
  expect_normals_in_lanes_are_the_scalar_ones<3>();
}

/// The random walk one particle at a time, as it was written before it went into lanes.
/// Returns how many coordinates were wrapped or reflected.
template <int D>
std::size_t scalar_random_walk(ParticleStore<D>& particles, const Box<D>& domain, const std::array<bool, D>& periodic,
                        double sigma, std::uint64_t seed, std::uint64_t step) {
  std::size_t at_faces = 0;
  for (std::size_t p = 0; p < particles.size(); ++p) {
    const Vec<D> xi = detail::standard_normals<D>(seed, particles.id[p], step);
    for (int a = 0; a < D; ++a) {
      double& x = particles.position[a][p];
      x += sigma * xi[a];
      at_faces += !(x >= domain.lower[a] && x < domain.upper[a]);
      if (periodic[a]) {
        const double period = domain.extent(a);
        if (x < domain.lower[a] || x >= domain.upper[a]) x -= period * std::floor((x - domain.lower[a]) / period);
      } else {
        x = detail::reflect_into(x, domain.lower[a], domain.upper[a]);
      }
    }
  }
  return at_faces;
}

template <int D>
void expect_random_walk_bits_of_the_scalar_walk(std::size_t n) {
  Box<D> box;
  for (int a = 0; a < D; ++a) box.lower[a] = -0.5 + 0.25 * a, box.upper[a] = 1.0 + 0.5 * a;
  std::array<bool, D> periodic{};
  periodic[0] = true;  // the other axes have walls
  ParticleStore<D> particles;
  for (std::size_t k = 0; k < n; ++k) {
    Vec<D> x;
    // Many points near the faces, so that steps of about 0.2 wrap and reflect some of them.
    for (int a = 0; a < D; ++a)
      x[a] = box.lower[a] + box.extent(a) * std::fmod(double(k) * (0.618034 + 0.1 * a), 1.0) * (k % 2 ? 1.0 : 0.05);
    particles.add(x, 1e-3, 1);
  }
  particles.id[n / 2] = ~0ULL;  // an id beyond the double range
  ParticleStore<D> expected = particles;
  const double diffusivity = 0.02, dt = 1.0, sigma = std::sqrt(2 * diffusivity * dt);
  std::size_t at_faces = 0;
  for (std::uint64_t step = 1; step <= 3; ++step) {
    random_walk<D>(particles, box, periodic, diffusivity, dt, 42, step);
    at_faces += scalar_random_walk<D>(expected, box, periodic, sigma, 42, step);
  }
  for (int a = 0; a < D; ++a)
    for (std::size_t p = 0; p < n; ++p) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(particles.position[a][p]),
                std::bit_cast<std::uint64_t>(expected.position[a][p]))
          << "D " << D << " n " << n << " particle " << p << " axis " << a;
      EXPECT_TRUE(particles.position[a][p] >= box.lower[a] && particles.position[a][p] <= box.upper[a]);
    }
  if (n > 8) {
    EXPECT_GT(at_faces, 0u) << "D " << D;  // the case wraps and reflects some points
  }
}

TEST(Lanes, RandomWalkGivesTheBitsOfTheScalarWalk) {
  for (std::size_t n : {std::size_t(1), std::size_t(lanes::width), std::size_t(7 * lanes::width + 3)}) {
    expect_random_walk_bits_of_the_scalar_walk<1>(n);
    expect_random_walk_bits_of_the_scalar_walk<2>(n);
    expect_random_walk_bits_of_the_scalar_walk<3>(n);
  }
}

}  // namespace
