// Reconstruction from particles (reconstruction.hpp): rsf is exact on constants for any
// particle cloud, plain is a partition of unity on a lattice and conserves mass, current
// volumes enter rsf+relax, the floor, periodic images, and results that do not depend on the
// thread count.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "partrans/core/integrate/mass_ledger.hpp"
#include "partrans/core/sources/profiles.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/sources/seeding.hpp"

using namespace partrans;

namespace {

constexpr KernelType all_kernels[] = {KernelType::m4, KernelType::wendland_c2, KernelType::wendland_c4,
                                      KernelType::gaussian, KernelType::m4prime};

/// Jittered lattice of spacing h over `box` (positions moved up to 0.3 h per axis), volumes
/// random in [0.5, 1.5] h^D, concentration c.
template <int D>
ParticleStore<D> irregular_cloud(const Box<D>& box, double h, double c, std::mt19937& rng) {
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), vol(0.5, 1.5);
  ParticleStore<D> ps;
  seed_lattice<D>(ps, box, h, [&](const Vec<D>&) { return c; });
  ParticleStore<D> out;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    Vec<D> x = ps.point(p);
    for (auto& v : x) v += h * jitter(rng);
    out.add(x, std::pow(h, D) * vol(rng), c);
  }
  return out;
}

template <int D>
ReconstructionOptions<D> options(Method m, KernelType k, double eps) {
  ReconstructionOptions<D> o;
  o.method = m;
  o.kernel = k;
  o.epsilon = eps;
  return o;
}

}  // namespace

TEST(Reconstruction, RsfIsExactOnConstantsForIrregularCloud2D) {
  std::mt19937 rng(31);
  const double h = 0.05;
  for (double c : {1.0, 0.37}) {
    const auto ps = irregular_cloud<2>({{0, 0}, {1, 1}}, h, c, rng);
    const Grid<2> g = Grid<2>::uniform({{0.25, 0.25}, {0.75, 0.75}}, {21, 21});  // covered targets
    for (KernelType k : all_kernels) {
      const auto r = reconstruct<2>(ps, GridTargets<2>{g}, options<2>(Method::rsf, k, 1.5 * h));
      for (std::size_t i = 0; i < g.node_count(); ++i) ASSERT_NEAR(r.concentration[i], c, 1e-12 * c);
      // And plain is not exact there: the cloud is irregular, which is what rsf repairs.
      const auto plain = reconstruct<2>(ps, GridTargets<2>{g}, options<2>(Method::plain, k, 1.5 * h));
      double worst = 0;
      for (double v : plain.concentration) worst = std::max(worst, std::abs(v - c));
      EXPECT_GT(worst, 0.01 * c);
    }
  }
}

TEST(Reconstruction, RsfIsExactOnConstantsForIrregularCloud3D) {
  std::mt19937 rng(32);
  const double h = 0.1;
  const auto ps = irregular_cloud<3>({{0, 0, 0}, {1, 1, 1}}, h, 1.0, rng);
  std::vector<Vec<3>> probes;
  std::uniform_real_distribution<double> u(0.3, 0.7);
  for (int k = 0; k < 200; ++k) probes.push_back({u(rng), u(rng), u(rng)});
  for (KernelType k : all_kernels) {
    const auto r = reconstruct<3>(ps, PointTargets<3>{probes}, options<3>(Method::rsf, k, 1.5 * h));
    for (double v : r.concentration) ASSERT_NEAR(v, 1.0, 1e-12);
  }
}

// A regular lattice of c = 1 reconstructs to about 1 away from its edges: the lattice sum of
// the kernel approximates its integral. Measured worst interior deviation at eps = 1.5 h in
// 2D: M4 3.8e-3, Wendland C2 5.0e-3, C4 2.9e-3, Gaussian 7.5e-5; M4' at eps = h is 1 to
// round-off (a partition of unity on its own lattice).
TEST(Reconstruction, PlainOnLatticeIsAboutOneInTheInterior) {
  const double h = 0.05;
  ParticleStore<2> ps;
  seed_lattice<2>(ps, {{0, 0}, {1, 1}}, h, [](const Vec<2>&) { return 1.0; });
  std::mt19937 rng(33);
  std::uniform_real_distribution<double> u(0.25, 0.75);
  std::vector<Vec<2>> probes;
  for (int k = 0; k < 500; ++k) probes.push_back({u(rng), u(rng)});
  struct Expect {
    KernelType kernel;
    double eps, tol;
  };
  for (const Expect e : {Expect{KernelType::m4, 1.5 * h, 5e-3}, Expect{KernelType::wendland_c2, 1.5 * h, 7e-3},
                         Expect{KernelType::wendland_c4, 1.5 * h, 4e-3},
                         Expect{KernelType::gaussian, 1.5 * h, 1.5e-4}, Expect{KernelType::m4prime, h, 1e-13}}) {
    const auto r = reconstruct<2>(ps, PointTargets<2>{probes}, options<2>(Method::plain, e.kernel, e.eps));
    for (std::size_t i = 0; i < probes.size(); ++i) {
      ASSERT_NEAR(r.concentration[i], 1.0, e.tol) << "kernel " << int(e.kernel);
      ASSERT_NEAR(r.density[i], 1.0, e.tol);
    }
  }
  // At the lattice's edge half the support is empty: about half.
  const auto edge = reconstruct<2>(ps, PointTargets<2>{{{0.0, 0.5}}}, options<2>(Method::plain, KernelType::m4, 1.5 * h));
  EXPECT_NEAR(edge.concentration[0], 0.5, 0.02);
}

TEST(Reconstruction, PlainConservesMass) {
  // The integral of sum Gamma_p zeta(x - x_p) is sum Gamma_p; checked by the midpoint rule on
  // a grid finer than eps that covers every support (measured quadrature error 4e-11 at most).
  std::mt19937 rng(34);
  const double h = 0.05, eps = 1.5 * h;
  auto ps = irregular_cloud<2>({{0.2, 0.2}, {0.8, 0.8}}, h, 1.0, rng);
  Profile<2> hill{ProfileShape::gaussian, {0.5, 0.5}, 0.1, 2.0};
  for (std::size_t p = 0; p < ps.size(); ++p) ps.weight[p] = hill(ps.point(p)) * ps.nominal_volume[p];
  const std::size_t n = 400;
  const double step = 1.0 / double(n);
  std::vector<Vec<2>> cells;
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t i = 0; i < n; ++i) cells.push_back({(double(i) + 0.5) * step, (double(j) + 0.5) * step});
  const double mass = compensated_total(ps.weight);
  for (KernelType k : {KernelType::m4, KernelType::wendland_c4, KernelType::m4prime}) {
    const auto r = reconstruct<2>(ps, PointTargets<2>{cells}, options<2>(Method::plain, k, eps));
    EXPECT_NEAR(compensated_total(r.concentration) * step * step / mass, 1.0, 1e-9);
  }
}

TEST(Reconstruction, RsfRelaxUsesCurrentVolumes) {
  // Particles that have doubled in volume with weights relaxed to c V: rsf+relax gives c;
  // rsf (nominal volumes in the denominator) gives 2c.
  const double h = 0.05, c = 0.8;
  ParticleStore<2> ps;
  seed_lattice<2>(ps, {{0, 0}, {1, 1}}, h, [&](const Vec<2>&) { return c; });
  for (std::size_t p = 0; p < ps.size(); ++p) {
    ps.log_volume[p] += std::log(2.0);
    ps.weight[p] = c * ps.volume(p);
  }
  const std::vector<Vec<2>> probe{{0.5, 0.5}, {0.3, 0.61}};
  const auto rr = reconstruct<2>(ps, PointTargets<2>{probe}, options<2>(Method::rsf_relax, KernelType::m4, 1.5 * h));
  const auto rs = reconstruct<2>(ps, PointTargets<2>{probe}, options<2>(Method::rsf, KernelType::m4, 1.5 * h));
  const auto rx = reconstruct<2>(ps, PointTargets<2>{probe}, options<2>(Method::relax, KernelType::m4, 1.5 * h));
  for (std::size_t i = 0; i < probe.size(); ++i) {
    EXPECT_NEAR(rr.concentration[i], c, 1e-12);
    EXPECT_NEAR(rs.concentration[i], 2 * c, 1e-12);
    EXPECT_NEAR(rx.density[i], 2 * rs.density[i], 1e-12);  // relax: density of current volumes
    EXPECT_EQ(rx.concentration[i], reconstruct<2>(ps, PointTargets<2>{probe},
                                                  options<2>(Method::plain, KernelType::m4, 1.5 * h))
                                       .concentration[i]);
  }
}

TEST(Reconstruction, RsfFloorZeroesUncoveredTargets) {
  const double h = 0.05;
  ParticleStore<2> ps;
  seed_lattice<2>(ps, {{0, 0}, {0.5, 1}}, h, [](const Vec<2>&) { return 3.0; });
  const std::vector<Vec<2>> probe{{0.9, 0.5}, {0.5 + 2.4 * h, 0.5}, {0.25, 0.5}};
  auto o = options<2>(Method::rsf, KernelType::m4, 1.5 * h);
  const auto r = reconstruct<2>(ps, PointTargets<2>{probe}, o);
  EXPECT_EQ(r.density[0], 0.0);
  EXPECT_EQ(r.concentration[0], 0.0);  // no particle: 0, not 0 / 0
  EXPECT_GT(r.density[1], 0.0);        // a sliver of support: below the floor
  EXPECT_LT(r.density[1], o.rsf_floor);
  EXPECT_EQ(r.concentration[1], 0.0);
  EXPECT_NEAR(r.concentration[2], 3.0, 1e-12);
  o.rsf_floor = 0;
  EXPECT_NEAR(reconstruct<2>(ps, PointTargets<2>{probe}, o).concentration[1], 3.0, 1e-12);
}

TEST(Reconstruction, PeriodicImagesAcrossTheBoundary) {
  // Periodic in x on [0,1]: a hill straddling x = 0 reconstructs as the same hill with
  // explicit copies of the particles a period to either side, and a uniform lattice gives 1
  // on the periodic faces instead of one half.
  const double h = 0.04;
  const Box<2> box{{0, 0}, {1, 1}};
  Profile<2> hill{ProfileShape::gaussian, {0.02, 0.5}, 0.08, 1.0};
  auto periodic_hill = [&](const Vec<2>& x) {
    return hill(x) + hill({x[0] - 1, x[1]}) + hill({x[0] + 1, x[1]});
  };
  ParticleStore<2> ps, ghosts;
  seed_lattice<2>(ps, box, h, periodic_hill);
  for (double shift : {-1.0, 0.0, 1.0})
    for (std::size_t p = 0; p < ps.size(); ++p)
      ghosts.add({ps.position[0][p] + shift, ps.position[1][p]}, ps.nominal_volume[p], ps.concentration[p]);
  const Grid<2> g = Grid<2>::uniform(box, {26, 26});
  for (Method m : {Method::plain, Method::rsf}) {
    auto o = options<2>(m, KernelType::m4, 1.5 * h);
    const auto ref = reconstruct<2>(ghosts, GridTargets<2>{g}, o);
    o.periodic = {true, false};
    o.period = {1, 0};
    const auto per = reconstruct<2>(ps, GridTargets<2>{g}, o);
    for (std::size_t i = 0; i < g.node_count(); ++i) {
      ASSERT_NEAR(per.concentration[i], ref.concentration[i], 1e-14);
      ASSERT_NEAR(per.density[i], ref.density[i], 1e-14);
    }
    // The hill's peak reconstructs on both faces alike.
    const std::size_t left = g.linear_index({0, 12}), right = g.linear_index({25, 12});
    EXPECT_NEAR(per.concentration[left], per.concentration[right], 1e-14);
    EXPECT_GT(per.concentration[left], 0.5);
  }
  ParticleStore<2> flat;
  seed_lattice<2>(flat, box, h, [](const Vec<2>&) { return 1.0; });
  auto o = options<2>(Method::plain, KernelType::m4, 1.5 * h);
  o.periodic = {true, false};
  o.period = {1, 0};
  const auto r = reconstruct<2>(flat, PointTargets<2>{{{0.0, 0.5}, {1.0, 0.5}}}, o);
  EXPECT_NEAR(r.concentration[0], 1.0, 5e-3);  // as in the interior
  EXPECT_NEAR(r.concentration[1], 1.0, 5e-3);
}

TEST(Reconstruction, SameBitsAtOneAndTwoThreads) {
  std::mt19937 rng(35);
  auto ps = irregular_cloud<3>({{0, 0, 0}, {1, 1, 1}}, 0.05, 1.0, rng);
  Profile<3> hill{ProfileShape::cosine_bell, {0.4, 0.5, 0.5}, 0.3, 1.0};
  std::uniform_real_distribution<double> grow(-0.2, 0.2);
  for (std::size_t p = 0; p < ps.size(); ++p) {
    ps.concentration[p] = hill(ps.point(p));
    ps.log_volume[p] += grow(rng);
    ps.weight[p] = ps.concentration[p] * ps.nominal_volume[p];
  }
  const Grid<3> g = Grid<3>::uniform({{0, 0, 0}, {1, 1, 1}}, {21, 21, 21});
  const int saved = omp_get_max_threads();
  for (Method m : {Method::plain, Method::rsf, Method::relax, Method::rsf_relax}) {
    auto o = options<3>(m, KernelType::wendland_c2, 0.075);
    o.periodic = {false, true, false};
    o.period = {0, 1, 0};
    omp_set_num_threads(1);
    const auto one = reconstruct<3>(ps, GridTargets<3>{g}, o);
    omp_set_num_threads(2);
    const auto two = reconstruct<3>(ps, GridTargets<3>{g}, o);
    for (std::size_t i = 0; i < g.node_count(); ++i) {
      ASSERT_EQ(one.concentration[i], two.concentration[i]) << "node " << i;
      ASSERT_EQ(one.density[i], two.density[i]) << "node " << i;
    }
  }
  omp_set_num_threads(saved);
}

TEST(Reconstruction, GridAndPointTargetsAgree) {
  std::mt19937 rng(36);
  const auto ps = irregular_cloud<2>({{0, 0}, {1, 1}}, 0.05, 2.0, rng);
  const Grid<2> g({Axis::from_nodes({0, 0.1, 0.35, 0.4, 0.9}), Axis::uniform(0, 1, 7)});
  std::vector<Vec<2>> pts;
  for (std::size_t i = 0; i < g.node_count(); ++i) pts.push_back(g.node(i));
  const auto o = options<2>(Method::rsf, KernelType::gaussian, 0.06);
  // Grid targets are scattered to, point targets gathered at: the same terms, added in
  // another order, so equal to round-off.
  const auto a = reconstruct<2>(ps, GridTargets<2>{g}, o), b = reconstruct<2>(ps, PointTargets<2>{pts}, o);
  ASSERT_EQ(a.concentration.size(), b.concentration.size());
  for (std::size_t i = 0; i < a.concentration.size(); ++i) {
    EXPECT_NEAR(a.concentration[i], b.concentration[i], 1e-14 * std::abs(b.concentration[i])) << "node " << i;
    EXPECT_NEAR(a.density[i], b.density[i], 1e-14 * std::abs(b.density[i])) << "node " << i;
  }
}

// reconstruct_into overwrites arrays of the right size in place (the sums are zeroed first)
// and replaces arrays of another size: either way the bits of a fresh reconstruction.
TEST(Reconstruction, IntoAUsedResultGivesTheBitsOfAFreshOne) {
  std::mt19937 rng(37);
  const auto ps = irregular_cloud<3>({{0, 0, 0}, {1, 1, 1}}, 0.08, 1.5, rng);
  const Grid<3> g = Grid<3>::uniform({{0, 0, 0}, {1, 1, 1}}, {13, 11, 9});
  std::vector<Vec<3>> pts;
  for (std::size_t i = 0; i < g.node_count(); i += 7) pts.push_back(g.node(i));
  for (Method m : {Method::plain, Method::rsf}) {
    const auto o = options<3>(m, KernelType::m4, 0.1);
    const auto grid_fresh = reconstruct<3>(ps, GridTargets<3>{g}, o);
    const auto points_fresh = reconstruct<3>(ps, PointTargets<3>{pts}, o);
    Reconstruction reused;
    reused.concentration.assign(g.node_count(), 7.0);  // right size, stale values
    reused.density.assign(3, -1.0);                     // wrong size
    for (int round = 0; round < 2; ++round) {
      reconstruct_into<3>(ps, GridTargets<3>{g}, o, reused);
      ASSERT_EQ(reused.concentration, grid_fresh.concentration) << "grid, round " << round;
      ASSERT_EQ(reused.density, grid_fresh.density) << "grid, round " << round;
    }
    reconstruct_into<3>(ps, PointTargets<3>{pts}, o, reused);  // from the grid's size to the points'
    EXPECT_EQ(reused.concentration, points_fresh.concentration);
    EXPECT_EQ(reused.density, points_fresh.density);
  }
}

// density = false: plain and relax leave the density empty and give the concentration's bits
// (onto a grid they skip the particles without tracer); the rsf methods, which divide by the
// density, ignore the flag.
TEST(Reconstruction, ConcentrationAloneHasTheBitsOfTheFullReconstruction) {
  std::mt19937 rng(38);
  auto ps = irregular_cloud<2>({{0, 0}, {1, 1}}, 0.04, 1.0, rng);
  for (std::size_t p = 0; p < ps.size(); p += 2) ps.weight[p] = 0;  // half of them clean fluid
  const Grid<2> g = Grid<2>::uniform({{0, 0}, {1, 1}}, {31, 27});
  std::vector<Vec<2>> pts;
  for (std::size_t i = 0; i < g.node_count(); i += 5) pts.push_back(g.node(i));
  for (Method m : {Method::plain, Method::rsf, Method::relax, Method::rsf_relax}) {
    auto o = options<2>(m, KernelType::wendland_c2, 0.06);
    const auto grid_full = reconstruct<2>(ps, GridTargets<2>{g}, o);
    const auto points_full = reconstruct<2>(ps, PointTargets<2>{pts}, o);
    o.density = false;
    const auto grid_alone = reconstruct<2>(ps, GridTargets<2>{g}, o);
    const auto points_alone = reconstruct<2>(ps, PointTargets<2>{pts}, o);
    EXPECT_EQ(grid_alone.concentration, grid_full.concentration) << "method " << int(m);
    EXPECT_EQ(points_alone.concentration, points_full.concentration) << "method " << int(m);
    if (!renormalises(m)) {
      EXPECT_TRUE(grid_alone.density.empty());
      EXPECT_TRUE(points_alone.density.empty());
    } else {
      EXPECT_EQ(grid_alone.density, grid_full.density);
      EXPECT_EQ(points_alone.density, points_full.density);
    }
  }
}

TEST(Reconstruction, RejectsNonPositiveEpsilon) {
  ParticleStore<1> ps;
  ps.add({0.5}, 0.1, 1);
  const std::vector<Vec<1>> probe{{0.5}};
  try {
    reconstruct<1>(ps, PointTargets<1>{probe}, options<1>(Method::plain, KernelType::m4, 0));
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("reconstruct: epsilon must be positive"));
  }
}

// The reconstruction's own error on a smooth field, with eps a fixed multiple (1.5) of the
// lattice spacing h. `rsf` converges at second order (the kernels' nonzero second moment).
// `plain` does until it meets a floor that does not shrink with h: on a lattice, the sum
// h^2 sum_p zeta_eps(x - x_p) is not exactly 1 for a fixed eps / h (M4: 0.4 % off), and
// `rsf` divides exactly that out.
TEST(Reconstruction, RsfIsSecondOrderPlainStopsAtTheLatticeSumFloor) {
  const Box<2> box{{0, 0}, {1, 1}};
  const Profile<2> hill{ProfileShape::gaussian, {0.5, 0.45}, 0.1, 1.0};
  std::vector<Vec<2>> probes;
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 20; ++j) probes.push_back({0.25 + 0.025 * i, 0.2 + 0.025 * j});
  for (KernelType kernel : {KernelType::m4, KernelType::wendland_c2, KernelType::gaussian}) {
    double e_plain[3], e_rsf[3], floor = 0;
    for (int k = 0; k < 3; ++k) {
      const double h = 1.0 / (25 << k);
      ParticleStore<2> ps;
      seed_lattice<2>(ps, box, h, hill);
      ReconstructionOptions<2> ro;
      ro.kernel = kernel;
      ro.epsilon = 1.5 * h;
      for (Method method : {Method::plain, Method::rsf}) {
        ro.method = method;
        const auto rec = reconstruct<2>(ps, PointTargets<2>{probes}, ro);
        double e = 0;
        for (std::size_t i = 0; i < probes.size(); ++i) e = std::max(e, std::abs(rec.concentration[i] - hill(probes[i])));
        (method == Method::plain ? e_plain : e_rsf)[k] = e;
        if (method == Method::plain && k == 2)
          for (double d : rec.density) floor = std::max(floor, std::abs(d - 1));  // the lattice sum
      }
    }
    std::printf("[   info   ] kernel %d: plain %.3e %.3e %.3e, rsf %.3e %.3e %.3e, floor %.3e\n", int(kernel),
                e_plain[0], e_plain[1], e_plain[2], e_rsf[0], e_rsf[1], e_rsf[2], floor);
    EXPECT_GT(std::log2(e_rsf[0] / e_rsf[1]), 1.8) << int(kernel);
    EXPECT_GT(std::log2(e_rsf[1] / e_rsf[2]), 1.8) << int(kernel);
    EXPECT_GT(std::log2(e_plain[0] / e_plain[1]), 1.5) << int(kernel);
    // At the finest spacing plain's error is the smoothing error plus at most the floor.
    EXPECT_LT(e_plain[2], e_rsf[2] + floor * 1.0 + 1e-12) << int(kernel);
    EXPECT_GT(e_plain[2], e_rsf[2]) << int(kernel);
    // Where the floor is a sizeable part of the error (M4, Wendland C2: about half of rsf's
    // error at the finest spacing; the Gaussian's lattice sum is exact to 1e-4), plain's
    // error stays above rsf's by a part of the floor and its order drops below rsf's.
    if (floor > 0.1 * e_rsf[2]) {
      EXPECT_GT(e_plain[2] - e_rsf[2], 0.3 * floor) << int(kernel);
      EXPECT_LT(std::log2(e_plain[1] / e_plain[2]), std::log2(e_rsf[1] / e_rsf[2]) - 0.3) << int(kernel);
    }
  }
}

// Kernel-estimated volumes (1 / sum zeta) for rsf: exact on constants on an irregular cloud
// whose particles carry no volumes, equal to the lattice volume inside a regular lattice, and
// as good as the tracked volumes on a smooth field.
TEST(Reconstruction, KernelEstimatedVolumesForRsf) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  const double h = 0.02;
  ParticleStore<2> cloud;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j)
      cloud.add({(i + 0.5 + jitter(rng)) * h, (j + 0.5 + jitter(rng)) * h}, 1.0 /* unknown: not used */, 2.5);
  ReconstructionOptions<2> ro;
  ro.method = Method::rsf;
  ro.volumes = VolumeSource::kernel;
  ro.epsilon = 1.5 * h;
  const std::vector<Vec<2>> probes = {{0.5, 0.5}, {0.31, 0.77}, {0.2, 0.2}};
  const auto rec = reconstruct<2>(cloud, PointTargets<2>{probes}, ro);
  for (double c : rec.concentration) EXPECT_NEAR(c, 2.5, 1e-12);
  // On a regular lattice the estimated volumes sum to about the lattice volume: density ~ 1.
  ParticleStore<2> lattice;
  const Profile<2> hill{ProfileShape::gaussian, {0.5, 0.5}, 0.1, 1.0};
  seed_lattice<2>(lattice, {{0, 0}, {1, 1}}, h, hill);
  const auto k = reconstruct<2>(lattice, PointTargets<2>{probes}, ro);
  ro.volumes = VolumeSource::particle;
  const auto v = reconstruct<2>(lattice, PointTargets<2>{probes}, ro);
  for (std::size_t i = 0; i < probes.size(); ++i) {
    EXPECT_NEAR(k.density[i], 1.0, 0.01);
    EXPECT_NEAR(k.concentration[i], v.concentration[i], 2e-3);
  }
}
