// Remeshing (remesh.hpp): mass, centre of mass and second moments kept to round-off in 2D and
// 3D; particles on the lattice come back unchanged; zero-weight particles leave zero-weight
// nodes; nodes beyond a wall are dropped and their mass returned, so the transport ledger
// closes; periodic axes wrap; the same bits at 1 and 2 threads, and with a reused workspace;
// remeshed transport in a divergent field keeps the ledger closed; a remeshed solid-body
// rotation brings the hill back.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <tuple>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/grid/grid.hpp"
#include "partrans/core/sources/profiles.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/correct/remesh.hpp"
#include "partrans/core/sources/seeding.hpp"
#include "partrans/core/integrate/transport.hpp"

using namespace partrans;

namespace {

template <int D>
Box<D> unit_box() {
  Box<D> b;
  for (int a = 0; a < D; ++a) b.lower[a] = 0, b.upper[a] = 1;
  return b;
}

/// `count` particles uniformly in [lo, hi]^D with weights in [0.5, 1.5] (and, like transported
/// particles, volumes unrelated to the lattice).
template <int D>
ParticleStore<D> random_cloud(std::size_t count, double lo, double hi, std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(lo, hi), w(0.5, 1.5), vol(0.001, 0.002);
  ParticleStore<D> ps;
  for (std::size_t p = 0; p < count; ++p) {
    Vec<D> x;
    for (auto& v : x) v = pos(rng);
    const double volume = vol(rng);
    ps.add(x, volume, w(rng) / volume);
  }
  return ps;
}

/// Moments sum_p Gamma_p, sum_p Gamma_p x_a, sum_p Gamma_p x_a x_b, compensated, and the scale
/// sum_p |Gamma_p| (1 + |x|^2) for judging their round-off.
template <int D>
struct Moments {
  double mass = 0;
  Vec<D> first{};
  std::array<double, D * D> second{};
  double scale = 0;
};

template <int D>
Moments<D> moments(const ParticleStore<D>& ps) {
  CompensatedSum m, s;
  std::array<CompensatedSum, D> f;
  std::array<CompensatedSum, D * D> q;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    const double g = ps.weight[p];
    const Vec<D> x = ps.point(p);
    m.add(g);
    s.add(std::abs(g) * (1 + dot(x, x)));
    for (int a = 0; a < D; ++a) {
      f[a].add(g * x[a]);
      for (int b = 0; b < D; ++b) q[a * D + b].add(g * x[a] * x[b]);
    }
  }
  Moments<D> r;
  r.mass = m.value();
  r.scale = s.value();
  for (int a = 0; a < D; ++a) r.first[a] = f[a].value();
  for (int k = 0; k < D * D; ++k) r.second[k] = q[k].value();
  return r;
}

template <int D>
void check_ledger(const Transport<D>& tr, int step) {
  const MassLedger& l = tr.ledger();
  ASSERT_LE(std::abs(l.residual()), 1e-12 * l.scale()) << "step " << step;
  ASSERT_EQ(l.in_domain, compensated_total(tr.particles().weight)) << "step " << step;
}

}  // namespace

template <class T>
class Remesh : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(Remesh, Dims);

// Random particles more than 2 h inside the walls: mass, centre of mass and all second
// moments x_a x_b are kept (M4' is a partition of unity and reproduces quadratics). Measured:
// returned change 3.6e-18 (2D) and -5.0e-18 (3D) of the mass, first moments unchanged to the
// last bit, second moments within 2.0e-17 of sum |Gamma| (1 + |x|^2). Asserted: 1e-13.
TYPED_TEST(Remesh, KeepsMassAndMomentsInside) {
  constexpr int D = TypeParam::value;
  std::mt19937 rng(41 + D);
  const Lattice<D> lattice = make_lattice<D>(unit_box<D>(), D == 2 ? 0.02 : 0.05);
  auto ps = random_cloud<D>(D == 2 ? 4000 : 6000, 0.15, 0.85, rng);
  const Moments<D> before = moments(ps);
  const double change = remesh(ps, lattice);
  const Moments<D> after = moments(ps);
  EXPECT_LE(std::abs(change), 1e-13 * before.mass);
  EXPECT_LE(std::abs(after.mass - before.mass), 1e-13 * before.mass);
  EXPECT_NEAR(change, after.mass - before.mass, 1e-14 * before.mass);
  for (int a = 0; a < D; ++a) EXPECT_NEAR(after.first[a], before.first[a], 1e-13 * before.scale) << "axis " << a;
  for (int k = 0; k < D * D; ++k) EXPECT_NEAR(after.second[k], before.second[k], 1e-13 * before.scale) << "x_a x_b " << k;
  // and the particles now sit on the lattice with V = v = h^D, c = Gamma / h^D
  const double v = lattice.cell_volume();
  for (std::size_t p = 0; p < ps.size(); ++p) {
    ASSERT_EQ(ps.nominal_volume[p], v);
    ASSERT_EQ(ps.log_volume[p], std::log(v));
    ASSERT_EQ(ps.concentration[p], ps.weight[p] / v);
  }
}

// Particles seeded on the lattice (a Gaussian over the whole domain, and a cosine bell with
// its c = 0 cells skipped) are reproduced exactly: M4'(0) = 1, M4'(+-1) = M4'(+-2) = 0.
TYPED_TEST(Remesh, LatticeParticlesComeBackUnchanged) {
  constexpr int D = TypeParam::value;
  const Box<D> box = unit_box<D>();
  const double h = D == 2 ? 0.025 : 0.1;
  const Lattice<D> lattice = make_lattice<D>(box, h);
  Vec<D> c;
  for (int a = 0; a < D; ++a) c[a] = 0.4 + 0.05 * a;
  for (bool bell : {false, true}) {
    const Profile<D> hill{bell ? ProfileShape::cosine_bell : ProfileShape::gaussian, c, bell ? 0.3 : 0.1, 2.0};
    ParticleStore<D> ps;
    seed_lattice<D>(ps, box, h, hill, bell);
    const ParticleStore<D> start = ps;
    const double change = remesh(ps, lattice);
    EXPECT_LE(std::abs(change), 1e-15 * compensated_total(start.weight));
    ASSERT_EQ(ps.size(), start.size());
    for (int a = 0; a < D; ++a) EXPECT_EQ(ps.position[a], start.position[a]);
    EXPECT_EQ(ps.weight, start.weight);
    EXPECT_EQ(ps.nominal_volume, start.nominal_volume);
    EXPECT_EQ(ps.log_volume, start.log_volume);
    for (std::size_t p = 0; p < ps.size(); ++p) ASSERT_NEAR(ps.concentration[p], start.concentration[p], 1e-15);
    // new ids continue the old ones
    EXPECT_EQ(ps.id.front(), start.next_id);
    EXPECT_EQ(ps.next_id, start.next_id + start.size());
  }
}

// A particle off the lattice spreads to the 4^D nodes around it (ordered x fastest), a
// particle on a node to that node only; zero weights give zero-weight nodes, which rsf needs.
TYPED_TEST(Remesh, ZeroWeightParticlesLeaveZeroWeightNodes) {
  constexpr int D = TypeParam::value;
  const Lattice<D> lattice = make_lattice<D>(unit_box<D>(), 0.1);
  ParticleStore<D> ps;
  Vec<D> off, on;
  for (int a = 0; a < D; ++a) off[a] = 0.33 + 0.013 * a, on[a] = 0.75;
  ps.add(off, 0.01, 0.0);
  ParticleStore<D> single = ps;
  remesh(single, lattice);
  ASSERT_EQ(single.size(), std::size_t(1) << (2 * D));
  for (double w : single.weight) EXPECT_EQ(w, 0.0);
  for (std::size_t p = 1; p < single.size(); ++p) {  // x fastest: linear index increases
    std::size_t prev = 0, cur = 0;
    for (int a = D - 1; a >= 0; --a) {
      prev = prev * 10 + static_cast<std::size_t>(single.position[a][p - 1] * 10);
      cur = cur * 10 + static_cast<std::size_t>(single.position[a][p] * 10);
    }
    EXPECT_LT(prev, cur);
  }
  ps.add(on, 0.01, 0.0);
  remesh(ps, lattice);
  EXPECT_EQ(ps.size(), (std::size_t(1) << (2 * D)) + 1);
  for (double w : ps.weight) EXPECT_EQ(w, 0.0);
}

// Periodic axes wrap: particles within a cell of the faces spread across them, the nodes on
// both sides receive weight and the mass is kept to round-off (measured change -2.4e-16 (2D)
// and -1.0e-16 (3D) of the mass; asserted 1e-13).
TYPED_TEST(Remesh, PeriodicAxesWrapAndKeepMass) {
  constexpr int D = TypeParam::value;
  std::mt19937 rng(47);
  std::array<bool, D> periodic{};
  periodic.fill(true);
  const Lattice<D> lattice = make_lattice<D>(unit_box<D>(), 0.05, periodic);
  ParticleStore<D> ps;
  std::uniform_real_distribution<double> near_face(-0.04, 0.04), w(0.5, 1.5);
  for (int k = 0; k < 500; ++k) {
    Vec<D> x;
    for (auto& v : x) {  // wrapped into [0, 1) as apply_boundaries leaves them
      v = near_face(rng);
      if (v < 0) v += 1;
    }
    ps.add(x, 1e-3, w(rng));
  }
  const double mass = compensated_total(ps.weight);
  const double change = remesh(ps, lattice);
  EXPECT_LE(std::abs(change), 1e-13 * mass);
  EXPECT_LE(std::abs(compensated_total(ps.weight) - mass), 1e-13 * mass);
  double lo = 1, hi = 0;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    lo = std::min(lo, ps.position[0][p]);
    hi = std::max(hi, ps.position[0][p]);
  }
  EXPECT_DOUBLE_EQ(lo, 0.025);  // node 0
  EXPECT_DOUBLE_EQ(hi, 0.975);  // node 19
  // The same cloud shifted by whole periods gives the same nodes and weights.
  ParticleStore<D> shifted;
  std::mt19937 rng2(47);
  std::uniform_real_distribution<double> near2(-0.04, 0.04), w2(0.5, 1.5);
  for (int k = 0; k < 500; ++k) {
    Vec<D> x;
    for (auto& v : x) v = near2(rng2);  // unwrapped: some coordinates negative
    shifted.add(x, 1e-3, w2(rng2));
  }
  remesh(shifted, lattice);
  ASSERT_EQ(shifted.size(), ps.size());
  for (std::size_t p = 0; p < ps.size(); ++p) EXPECT_NEAR(shifted.weight[p], ps.weight[p], 1e-14 * mass);
}

// A wall at x = 0 (not periodic): a particle at 0.3 h from it sends weight to the nodes at
// -1/2 h and -3/2 h, which are dropped; the change returned is minus that mass.
TEST(Remesh, DropsNodesBeyondAWallAndReturnsTheirMass) {
  const Lattice<2> lattice = make_lattice<2>(unit_box<2>(), 0.1);
  ParticleStore<2> ps;
  ps.add({0.03, 0.55}, 0.01, 100.0);  // weight 1; lattice coordinate s = -0.2 along x, 5 along y
  const double change = remesh(ps, lattice);
  // s = -0.2: nodes -2 (M4'(1.8)) and -1 (M4'(0.8)) are outside; y lies on a node.
  const double lost = M4PrimeKernel::profile(1.8) + M4PrimeKernel::profile(0.8);
  EXPECT_NEAR(change, -lost, 1e-15);
  EXPECT_NEAR(compensated_total(ps.weight), 1 - lost, 1e-15);
  EXPECT_EQ(ps.size(), 2u);  // nodes 0 and 1 along x, one node along y
  EXPECT_NEAR(lost, 0.152, 1e-12);  // M4'(1.8) = -0.016, M4'(0.8) = 0.168
}

// Uniform flow into the wall x = 1, remeshing every step: the mass the wall takes (nodes
// beyond it and particles crossing it) is booked, and the ledger closes at every step. With
// U dt < h / 2 (3D) no particle ever crosses the wall: all of it goes through the remesh
// account.
TYPED_TEST(Remesh, LedgerClosesWithAWallRemeshingEveryStep) {
  constexpr int D = TypeParam::value;
  const Box<D> box = unit_box<D>();
  Vec<D> vel{};
  vel[0] = 1.0;
  const UniformFlow<D> f(box, vel);
  const double h = D == 2 ? 0.02 : 0.05;
  Vec<D> c;
  c.fill(0.5);
  c[0] = 0.8;
  ParticleStore<D> ps;
  seed_lattice<D>(ps, box, h, Profile<D>{ProfileShape::gaussian, c, 0.1, 1.0});
  TransportOptions opt;
  opt.remesh_every = 1;
  opt.remesh_spacing = h;
  Transport<D> tr(f, ps, opt);
  for (int n = 0; n < 40; ++n) {
    const StepReport r = tr.step(n * 0.0123, 0.0123);
    EXPECT_TRUE(r.remeshed);
    EXPECT_EQ(r.min_volume_ratio, 1.0);
    check_ledger(tr, n);
  }
  const MassLedger& l = tr.ledger();
  // The sign of the remesh account depends on which M4' lobes fall beyond the wall (measured
  // +7.7e-3 in 2D, where the negative lobes of the particles near the wall are dropped, and
  // -1.5e-2 in 3D); together with the outflow it is the mass that left.
  EXPECT_NE(l.remesh.value(), 0.0);
  EXPECT_GT(l.outflow.value() - l.remesh.value(), 0.5 * l.initial);  // most of the hill left
  if (D == 3) {
    EXPECT_EQ(l.outflow.value(), 0.0);
  } else {
    EXPECT_GT(l.outflow.value(), 0.0);
  }
}

// 1 and 2 threads: the same bits (the gather per plane has a fixed order); a shuffled store
// gives the same nodes and the weights up to round-off.
TEST(Remesh, SameBitsAtOneAndTwoThreadsAndOrderIndependent) {
  std::mt19937 rng(43);
  const Lattice<3> lattice = make_lattice<3>(unit_box<3>(), 0.04, {false, true, false});
  const auto cloud = random_cloud<3>(20000, -0.05, 1.05, rng);
  const int saved = omp_get_max_threads();
  auto run = [&](int threads, const ParticleStore<3>& in) {
    omp_set_num_threads(threads);
    ParticleStore<3> ps = in;
    const double change = remesh(ps, lattice);
    return std::pair{ps, change};
  };
  const auto [one, c1] = run(1, cloud);
  const auto [two, c2] = run(2, cloud);
  omp_set_num_threads(saved);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(one.position[a], two.position[a]);
  EXPECT_EQ(one.weight, two.weight);
  EXPECT_EQ(one.concentration, two.concentration);
  EXPECT_EQ(one.id, two.id);
  EXPECT_EQ(c1, c2);
  EXPECT_LT(c1, 0.0);  // the cloud pokes out of the non-periodic walls

  std::vector<std::size_t> perm(cloud.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  ParticleStore<3> shuffled;
  for (std::size_t p : perm) {
    shuffled.add(cloud.point(p), cloud.nominal_volume[p], cloud.concentration[p]);
    shuffled.weight.back() = cloud.weight[p];
  }
  const auto [three, c3] = run(2, shuffled);
  ASSERT_EQ(three.size(), one.size());
  for (int a = 0; a < 3; ++a) EXPECT_EQ(three.position[a], one.position[a]);
  for (std::size_t p = 0; p < one.size(); ++p) ASSERT_NEAR(three.weight[p], one.weight[p], 1e-14);
  EXPECT_NEAR(c3, c1, 1e-14 * compensated_total(cloud.weight));
}

// One workspace reused over clouds that grow, shrink, and touch no node at all: every call gives
// the bits of a remesh with scratch space of its own (stale entries of the workspace and of the
// spare store it swaps in do not leak into the result), and next_id carries over.
TEST(Remesh, ReusedWorkspaceGivesTheSameBits) {
  std::mt19937 rng(44);
  const Lattice<3> lattice = make_lattice<3>(unit_box<3>(), 0.05, {false, true, false});
  RemeshWorkspace<3> work;
  for (auto [count, lo, hi] : {std::tuple{8000, -0.05, 1.05}, {20000, 0.2, 0.9}, {500, 0.4, 0.5}, {300, 2.0, 3.0}}) {
    ParticleStore<3> cloud = random_cloud<3>(std::size_t(count), lo, hi, rng);
    cloud.next_id += 1000;  // a gap, as removal leaves
    ParticleStore<3> fresh = cloud, reused = cloud;
    const double c1 = remesh(fresh, lattice);
    const double c2 = remesh(reused, lattice, work);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(fresh.position[a], reused.position[a]);
    EXPECT_EQ(fresh.nominal_volume, reused.nominal_volume);
    EXPECT_EQ(fresh.log_volume, reused.log_volume);
    EXPECT_EQ(fresh.concentration, reused.concentration);
    EXPECT_EQ(fresh.weight, reused.weight);
    EXPECT_EQ(fresh.id, reused.id);
    EXPECT_EQ(fresh.next_id, reused.next_id);
    EXPECT_EQ(c1, c2);
    EXPECT_EQ(reused.empty(), lo > 1.5) << count;  // the last cloud lies beyond every wall
  }
}

// Divergent field u = alpha (x - c) with remeshing every 5 steps, plain and relax: the
// ledger closes at every step, the volumes restart at v_p after each remesh.
TEST(Remesh, LedgerClosesInDivergentFieldEveryFiveSteps) {
  const Box<2> box = unit_box<2>();
  const LinearExpansion<2> f(box, {0.3, 0.45}, 0.5);
  const double h = 0.02;
  for (Method m : {Method::plain, Method::relax}) {
    ParticleStore<2> ps;
    seed_lattice<2>(ps, box, h, [](const Vec<2>& x) { return 1 + x[0] * x[1]; });
    TransportOptions opt;
    opt.method = m;
    opt.relax_factor = 1.0;
    opt.remesh_every = 5;
    opt.remesh_spacing = h;
    Transport<2> tr(f, ps, opt);
    for (int n = 0; n < 60; ++n) {
      const StepReport r = tr.step(n * 0.01, 0.01);
      EXPECT_EQ(r.remeshed, (n + 1) % 5 == 0) << "step " << n;
      if (r.remeshed) {
        EXPECT_EQ(r.max_volume_ratio, 1.0);
      } else {
        EXPECT_GT(r.max_volume_ratio, 1.0);
      }
      check_ledger(tr, n);
    }
    const MassLedger& l = tr.ledger();
    EXPECT_GT(l.outflow.value(), 0.0);
    EXPECT_NE(l.remesh.value(), 0.0);
    if (m == Method::relax) {
      EXPECT_GT(l.relax.value(), 0.01 * l.scale());
    }
  }
}

// docs/method.md §6, case 1 with remeshing: a Gaussian hill (sigma 0.05 at (0.5, 0.75)) turned once about
// the centre of [0,1]^2, RK4, 200 steps, lattice h = 0.01, remeshed every 10 steps (the last
// remesh is at the last step, so the particles end on the lattice). Measured relative L2
// error of the node concentrations against the exact (initial) profile: 8.55e-3 (the
// diffusion of 20 remeshes; without remeshing c_p is carried unchanged); reconstructed with M4
// at eps = 1.5 h on the 101 x 101 grid: 0.0237 (0.0225 without remeshing, the smoothing error
// of test_transport). Peak 0.99205. Asserted: node error < 0.009, grid error < 0.025,
// peak > 0.99.
TEST(Remesh, SolidBodyRotationReturnsTheGaussianHill) {
  using std::numbers::pi;
  const Box<2> box = unit_box<2>();
  const SolidBodyRotation<2> f(box, {0.5, 0.5}, 2 * pi);
  const Profile<2> hill{ProfileShape::gaussian, {0.5, 0.75}, 0.05, 1.0};
  const double h = 0.01;
  ParticleStore<2> ps;
  seed_lattice<2>(ps, box, h, hill);
  TransportOptions opt;
  opt.remesh_every = 10;
  opt.remesh_spacing = h;
  Transport<2> tr(f, ps, opt);
  const int steps = 200;
  int remeshes = 0;
  for (int n = 0; n < steps; ++n) {
    remeshes += tr.step(n * (1.0 / steps), 1.0 / steps).remeshed;
    check_ledger(tr, n);
  }
  EXPECT_EQ(remeshes, 20);
  const ParticleStore<2>& end = tr.particles();
  double num = 0, den = 0, peak = 0;
  for (std::size_t p = 0; p < end.size(); ++p) {
    const double exact = hill(end.point(p));
    num += (end.concentration[p] - exact) * (end.concentration[p] - exact);
    den += exact * exact;
    peak = std::max(peak, end.concentration[p]);
  }
  const double node_error = std::sqrt(num / den);
  const Grid<2> g = Grid<2>::uniform(box, {101, 101});
  ReconstructionOptions<2> ro;
  ro.epsilon = 1.5 * h;
  const auto c1 = reconstruct<2>(end, GridTargets<2>{g}, ro).concentration;
  num = den = 0;
  for (std::size_t i = 0; i < g.node_count(); ++i) {
    const double exact = hill(g.node(i));
    num += (c1[i] - exact) * (c1[i] - exact);
    den += exact * exact;
  }
  const double grid_error = std::sqrt(num / den);
  EXPECT_LT(node_error, 0.009);
  EXPECT_GT(node_error, 0.004);  // the remeshes' diffusion is there (unremeshed c_p only carry the RK4 error)
  EXPECT_LT(grid_error, 0.025);
  EXPECT_GT(peak, 0.99);
}

TEST(Remesh, RejectsBadInput) {
  try {
    make_lattice<2>(unit_box<2>(), 0.0);
    ADD_FAILURE() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("remesh: lattice spacing must be positive"));
  }
  ParticleStore<2> ps;
  ps.add({0.5, 0.5}, 0.01, 1.0);
  ps.add({std::numeric_limits<double>::quiet_NaN(), 0.5}, 0.01, 1.0);
  try {
    remesh(ps, make_lattice<2>(unit_box<2>(), 0.1));
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("remesh: particle 1 (id 1) has a non-finite position"));
  }
  const UniformFlow<2> f(unit_box<2>(), {1, 0});
  TransportOptions opt;
  opt.remesh_every = 3;
  try {
    Transport<2> tr(f, {}, opt);
    ADD_FAILURE() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("transport: remesh_every > 0 needs a positive remesh_spacing"));
  }
}
