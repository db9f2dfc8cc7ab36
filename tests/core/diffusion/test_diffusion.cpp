// Diffusion (diffusion.hpp): the PSE kernel's moments; the counter-based normals; specular
// reflection; a Gaussian blob in a fluid at rest spreads with variance s0^2 + 2 D t per axis,
// by random walk (within 3 standard errors) and by PSE (within 1 %, better with eps / h); the
// PSE profile converges at second order to the exact Gaussian; the ledger closes with walls
// and periodic axes; 1 and 2 threads give the same bits; the random walk does not depend on
// the order of the store; PSE with D = 0 changes nothing, conserves the total to round-off,
// keeps a uniform concentration uniform with volumes away from the nominal ones, and gives the
// same bits with a reused workspace. With a width per particle (PseWidth::volume) on two
// lattices of spacings h and h / 4: the total is conserved to round-off, 1 and 3 threads give
// the same bits, a pair exchanges with the mean width antisymmetrically, one lattice gives the
// uniform result, the operator converges away from the interface and weakly (not pointwise in
// the band at the jump), and a Gaussian blob spreads as the exact one; the uniform entry points
// give the uniform call's bits.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <tuple>
#include <vector>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/diffusion/diffusion.hpp"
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

/// Particles on a lattice of spacing h over the cube centre +- half, c = exp(-|x - centre|^2 / (2 s0^2)).
template <int D>
ParticleStore<D> blob(const Vec<D>& centre, double s0, double h, double half) {
  Box<D> region;
  for (int a = 0; a < D; ++a) region.lower[a] = centre[a] - half, region.upper[a] = centre[a] + half;
  ParticleStore<D> ps;
  seed_lattice<D>(ps, region, h, [&](const Vec<D>& x) {
    double r2 = 0;
    for (int a = 0; a < D; ++a) r2 += (x[a] - centre[a]) * (x[a] - centre[a]);
    return std::exp(-r2 / (2 * s0 * s0));
  });
  return ps;
}

/// sum Gamma_p (x_p - centre)^2 / sum Gamma_p along `axis`.
template <int D>
double second_moment(const ParticleStore<D>& ps, int axis, double centre) {
  double m = 0, w = 0;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    const double d = ps.position[axis][p] - centre;
    m += ps.weight[p] * d * d;
    w += ps.weight[p];
  }
  return m / w;
}

template <int D>
Vec<D> filled(double v) {
  Vec<D> x;
  for (int a = 0; a < D; ++a) x[a] = v;
  return x;
}

template <int D>
void check_ledger(const Transport<D>& tr, int n) {
  const MassLedger& l = tr.ledger();
  ASSERT_LE(std::abs(l.residual()), 1e-12 * l.scale()) << "step " << n;
  ASSERT_EQ(l.in_domain, compensated_total(tr.particles().weight));
}

template <int D>
void expect_same_bits(const ParticleStore<D>& a, const ParticleStore<D>& b) {
  for (int k = 0; k < D; ++k) EXPECT_EQ(a.position[k], b.position[k]);
  EXPECT_EQ(a.weight, b.weight);
  EXPECT_EQ(a.concentration, b.concentration);
  EXPECT_EQ(a.log_volume, b.log_volume);
  EXPECT_EQ(a.id, b.id);
}

}  // namespace

template <class T>
class Diffusion : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(Diffusion, Dims);

// Lattice quadrature (spacing 0.02, far finer than the kernel) of the PSE kernel at eps = 1:
// second moment 2 delta_ij (the normalisation), zeroth moment 4 (eta = 4 zeta untruncated).
template <int D>
void check_pse_moments() {
  const double h = D == 3 ? 0.05 : 0.02, R = PseKernel::support;
  const auto m = static_cast<long>(std::ceil(R / h));
  double m0 = 0, m11 = 0, m22 = 0, m12 = 0;
  std::array<long, D> i;
  i.fill(-m);
  for (;;) {
    Vec<D> z;
    for (int a = 0; a < D; ++a) z[a] = double(i[a]) * h;
    const double w = PseKernel::value<D>(z, 1.0) * detail::power<D>(h);
    m0 += w;
    m11 += w * z[0] * z[0];
    if constexpr (D > 1) m22 += w * z[1] * z[1], m12 += w * z[0] * z[1];
    int a = 0;
    for (; a < D; ++a) {
      if (++i[a] <= m) break;
      i[a] = -m;
    }
    if (a == D) break;
  }
  // The jump of the truncation at R (e^-9) limits the quadrature to about 1e-4.
  EXPECT_NEAR(m11, 2.0, 2e-4) << "D = " << D;
  // 4 untruncated; the truncated kernel is scaled up by 1.2e-3 (2D), 3.7e-3 (3D) to keep m11 = 2.
  EXPECT_NEAR(m0, 4.0, 0.012) << "D = " << D;
  if constexpr (D > 1) {
    EXPECT_NEAR(m22, 2.0, 2e-4);
    EXPECT_NEAR(m12, 0.0, 1e-12);
  }
  // Scaling: eta_eps(x) = eps^-D eta(x / eps).
  Vec<D> x = filled<D>(0.3);
  EXPECT_NEAR(PseKernel::value<D>(x, 0.5), PseKernel::value<D>(filled<D>(0.6), 1.0) / detail::power<D>(0.5), 1e-14);
}

TEST(PseKernel, SecondMomentIsTwoInEveryDimension) {
  check_pse_moments<1>();
  check_pse_moments<2>();
  check_pse_moments<3>();
  EXPECT_NEAR(PseKernel::normalisation<2>(), 4 / std::numbers::pi, 1e-2);
}

TEST(RandomWalk, CounterBasedNormalsAreStandardAndIndependent) {
  const int n = 100000;
  double s[3] = {}, s2[3] = {}, s01 = 0, s02 = 0;
  for (int i = 0; i < n; ++i) {
    const Vec<3> xi = detail::standard_normals<3>(7, std::uint64_t(i), 3);
    for (int a = 0; a < 3; ++a) s[a] += xi[a], s2[a] += xi[a] * xi[a];
    s01 += xi[0] * xi[1];
    s02 += xi[0] * xi[2];
  }
  // Standard errors: mean 1/sqrt(n) = 3.2e-3, variance sqrt(2/n) = 4.5e-3; 4 of them allowed.
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(s[a] / n, 0.0, 0.013) << a;
    EXPECT_NEAR(s2[a] / n, 1.0, 0.018) << a;
  }
  EXPECT_NEAR(s01 / n, 0.0, 0.013);
  EXPECT_NEAR(s02 / n, 0.0, 0.013);
  // A pure function of the counter; another step, seed or id gives other numbers.
  EXPECT_EQ(detail::standard_normals<3>(7, 5, 3), detail::standard_normals<3>(7, 5, 3));
  EXPECT_NE(detail::standard_normals<3>(7, 5, 3)[0], detail::standard_normals<3>(7, 5, 4)[0]);
  EXPECT_NE(detail::standard_normals<3>(7, 5, 3)[0], detail::standard_normals<3>(8, 5, 3)[0]);
  EXPECT_NE(detail::standard_normals<3>(7, 5, 3)[0], detail::standard_normals<3>(7, 6, 3)[0]);
}

TEST(RandomWalk, ReflectsSpecularlyAtWalls) {
  EXPECT_EQ(detail::reflect_into(0.25, 0.0, 1.0), 0.25);
  EXPECT_EQ(detail::reflect_into(0.0, 0.0, 1.0), 0.0);
  EXPECT_EQ(detail::reflect_into(1.0, 0.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(detail::reflect_into(-0.25, 0.0, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(detail::reflect_into(1.25, 0.0, 1.0), 0.75);
  EXPECT_DOUBLE_EQ(detail::reflect_into(2.5, 0.0, 1.0), 0.5);    // at 1, then at 0
  EXPECT_DOUBLE_EQ(detail::reflect_into(-1.75, 0.0, 1.0), 0.25);  // at 0, then at 1
  EXPECT_DOUBLE_EQ(detail::reflect_into(-1.5, -1.0, 3.0), -0.5);
}

// A blob (s0 = 0.05, lattice h = s0 / 10 in 2D, s0 / 4 in 3D over +- 4 s0) in a fluid at rest
// spreads to variance s0^2 + 2 D t, here 2 D t = s0^2, far from the walls. The estimator
// sum Gamma (x - centre)^2 / sum Gamma is unbiased given the initial positions x0; its random
// part, sum Gamma_p (2 (x0_p - centre) sigma xi_p + sigma^2 (xi_p^2 - 1)) / sum Gamma with
// sigma^2 = 2 D t, has the standard error
//   SE = sqrt(sum Gamma_p^2 (4 (x0_p - centre)^2 sigma^2 + 2 sigma^4)) / sum Gamma,
// computed from the initial store; asserted within 3 SE per axis (about 4 % of the variance in 2D).
TYPED_TEST(Diffusion, RandomWalkBlobSpreadsWithVarianceTwoDt) {
  constexpr int D = TypeParam::value;
  const double s0 = 0.05, h = D == 2 ? s0 / 10 : s0 / 4, centre = 0.5;
  const double diffusivity = 1e-3, steps = 10, dt = s0 * s0 / (2 * diffusivity) / steps;
  const UniformFlow<D> still(unit_box<D>(), Vec<D>{});
  const ParticleStore<D> ps = blob<D>(filled<D>(centre), s0, h, 4 * s0);
  TransportOptions opt;
  opt.scheme = TimeScheme::euler;
  opt.diffusion = DiffusionMethod::random_walk;
  opt.diffusivity = diffusivity;
  opt.diffusion_seed = 2024;
  Transport<D> tr(still, ps, opt);
  for (int n = 0; n < steps; ++n) {
    tr.step(n * dt, dt);
    check_ledger(tr, n);
  }
  const double two_dt = 2 * diffusivity * steps * dt;
  double w = 0;
  for (double g : ps.weight) w += g;
  for (int a = 0; a < D; ++a) {
    const double v0 = second_moment(ps, a, centre);
    double se2 = 0;
    for (std::size_t p = 0; p < ps.size(); ++p) {
      const double d = ps.position[a][p] - centre;
      se2 += ps.weight[p] * ps.weight[p] * (4 * d * d * two_dt + 2 * two_dt * two_dt);
    }
    const double se = std::sqrt(se2) / w;
    const double v = second_moment(tr.particles(), a, centre);
    EXPECT_NEAR(v, v0 + two_dt, 3 * se) << "axis " << a;
    std::printf("[   info   ] D=%d axis %d: v0 %.6e exact %.6e measured %.6e, (v-exact)/SE %.2f, SE/var %.3g\n", D, a,
                v0, v0 + two_dt, v, (v - v0 - two_dt) / se, se / (v0 + two_dt));
  }
  EXPECT_EQ(tr.ledger().outflow.value(), 0.0);
  EXPECT_EQ(tr.ledger().in_domain, tr.ledger().initial);
}

// PSE: the weights move, the positions do not. On a lattice the second moment grows by
// exactly 2 D t sum_d V eta_eps(d) d_1^2 / (2 eps^2) per unit mass (explicit Euler integrates
// the linear moment exactly, whatever dt), so the error is the lattice quadrature of the
// kernel's second moment, which falls fast with eps / h, plus the blob's truncation (at 4 final
// standard deviations). Asserted within 1 % of the variance; the growth error falls with eps / h.
template <int D>
double pse_growth_error(double eps_over_h, double* variance_error = nullptr) {
  const double s0 = 0.05, h = D == 2 ? s0 / 6 : s0 / 2.5, eps = eps_over_h * h, centre = 0.5;
  const double diffusivity = 1e-3, ratio = D == 2 ? 0.5 : 0.25, t = ratio * s0 * s0 / (2 * diffusivity);
  const int steps = static_cast<int>(std::ceil(diffusivity * t / (0.225 * eps * eps)));
  const double dt = t / steps;
  const UniformFlow<D> still(unit_box<D>(), Vec<D>{});
  const ParticleStore<D> ps = blob<D>(filled<D>(centre), s0, h, 4 * std::sqrt(1 + ratio) * s0);
  TransportOptions opt;
  opt.diffusion = DiffusionMethod::pse;
  opt.diffusivity = diffusivity;
  opt.pse_epsilon = eps;
  Transport<D> tr(still, ps, opt);
  for (int n = 0; n < steps; ++n) {
    tr.step(n * dt, dt);
    check_ledger(tr, n);
  }
  const double two_dt = 2 * diffusivity * t;
  double worst = 0, worst_var = 0;
  for (int a = 0; a < D; ++a) {
    const double v0 = second_moment(ps, a, centre), v = second_moment(tr.particles(), a, centre);
    if (std::abs((v - v0) / two_dt - 1) > std::abs(worst)) worst = (v - v0) / two_dt - 1;
    if (std::abs(v / (v0 + two_dt) - 1) > std::abs(worst_var)) worst_var = v / (v0 + two_dt) - 1;
  }
  for (int a = 0; a < D; ++a) EXPECT_EQ(tr.particles().position[a], ps.position[a]);
  const double total = compensated_total(tr.particles().weight), initial = compensated_total(ps.weight);
  EXPECT_LT(std::abs(total - initial), 1e-13 * initial);
  std::printf("[   info   ] D=%d eps/h %.2f (%d particles, %d steps): variance error %.3e, growth error %.3e, mass %.1e\n",
              D, eps_over_h, int(ps.size()), steps, worst_var, worst, (total - initial) / initial);
  if (variance_error) *variance_error = worst_var;
  return worst;
}

TYPED_TEST(Diffusion, PseBlobSpreadsWithVarianceTwoDt) {
  constexpr int D = TypeParam::value;
  double var = 0;
  const double growth = pse_growth_error<D>(1.0, &var);
  EXPECT_LT(std::abs(var), 0.01);
  EXPECT_LT(std::abs(growth), 0.01);
}

TEST(Pse, VarianceErrorFallsWithEpsilonOverH) {
  const double e1 = pse_growth_error<2>(0.75), e2 = pse_growth_error<2>(1.0), e3 = pse_growth_error<2>(1.5);
  EXPECT_LT(std::abs(e2), 0.2 * std::abs(e1));
  EXPECT_LT(std::abs(e3), 0.5 * std::abs(e2));
}

// The profile itself, not only its variance: a Gaussian blob (s0 = 0.15) diffused by PSE
// until its variance has grown by half, against the exact Gaussian, relative L2 over the
// particles, for eps = 0.06 and 0.03 at eps = 2 h. The kernel's error is O(eps^2); the
// explicit step's is O(dt), kept below it with D dt / eps^2 = 0.05 (at 0.25 the errors for
// eps = 0.06, 0.03, 0.015 were 1.2e-3, 4.0e-5, 9.1e-5: not monotone). Measured: 8.74e-3 and
// 2.19e-3, order 2.00; with eps = 0.08,
// 0.04, 0.02: 1.55e-2, 3.94e-3, 1.01e-3, orders 1.98 and 1.97 (the finest takes 15 s).
double pse_profile_error(double eps) {
  const double s0 = 0.15, h = eps / 2, diffusivity = 1.0, t = 0.25 * s0 * s0 / diffusivity;
  const int steps = static_cast<int>(std::ceil(diffusivity * t / (0.05 * eps * eps)));
  const double dt = t / steps;
  ParticleStore<2> ps = blob<2>(filled<2>(0.0), s0, h, 0.8);
  const Box<2> box{{-1, -1}, {1, 1}};
  PseWorkspace<2> work;
  for (int n = 0; n < steps; ++n) pse_exchange<2>(ps, box, {false, false}, diffusivity, eps, dt, work);
  const double s2 = s0 * s0 + 2 * diffusivity * t;
  double num = 0, den = 0;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    const double r2 = ps.position[0][p] * ps.position[0][p] + ps.position[1][p] * ps.position[1][p];
    const double exact = s0 * s0 / s2 * std::exp(-r2 / (2 * s2));
    num += (ps.concentration[p] - exact) * (ps.concentration[p] - exact);
    den += exact * exact;
  }
  const double e = std::sqrt(num / den);
  std::printf("[   info   ] PSE profile, eps %.3f (%zu particles, %d steps): relative L2 %.3e\n", eps, ps.size(), steps, e);
  return e;
}

TEST(Pse, ProfileConvergesAtSecondOrder) {
  const double e1 = pse_profile_error(0.06), e2 = pse_profile_error(0.03);
  EXPECT_GT(std::log2(e1 / e2), 1.8);
  EXPECT_LT(std::log2(e1 / e2), 2.2);
  EXPECT_LT(e2, 3e-3);
}

// Ledger closes every step with a wall next to the blob (random walk reflects, PSE exchanges
// only inside) and with periodic axes (flow along the periodic x), relax and remesh on.
TYPED_TEST(Diffusion, LedgerClosesWithWallsAndPeriodicAxes) {
  constexpr int D = TypeParam::value;
  const double s0 = 0.05, h = D == 2 ? 0.01 : 0.025;
  Vec<D> centre = filled<D>(0.5);
  centre[1] = 0.06;  // 1.2 s0 from the wall y = 0
  for (bool periodic : {false, true}) {
    std::array<bool, D> per{};
    per[0] = periodic;
    Vec<D> vel{};
    if (periodic) vel[0] = 0.3;
    const UniformFlow<D> f(unit_box<D>(), vel, per);
    const ParticleStore<D> ps = blob<D>(centre, s0, h, 0.05);
    for (DiffusionMethod m : {DiffusionMethod::random_walk, DiffusionMethod::pse}) {
      TransportOptions opt;
      opt.method = Method::relax;
      opt.remesh_every = periodic ? 4 : 0;
      opt.remesh_spacing = h;
      opt.diffusion = m;
      opt.diffusivity = 2e-3;
      opt.pse_epsilon = h;
      Transport<D> tr(f, ps, opt);
      const double dt = 0.2 * h * h / opt.diffusivity;
      for (int n = 0; n < 12; ++n) {
        tr.step(n * dt, dt);
        check_ledger(tr, n);
        for (std::size_t p = 0; p < tr.particles().size(); ++p)
          ASSERT_TRUE(unit_box<D>().contains(tr.particles().point(p)));
      }
      EXPECT_EQ(tr.ledger().outflow.value(), 0.0);
      if (!periodic) {
        EXPECT_NEAR(tr.ledger().in_domain, tr.ledger().initial, 1e-13 * tr.ledger().initial);
      }
      if (!periodic && m == DiffusionMethod::random_walk) {  // some particles met the wall
        double lowest = 1;
        for (double y : tr.particles().position[1]) lowest = std::min(lowest, y);
        EXPECT_LT(lowest, 0.5 * h);
      }
    }
  }
}

// 1 and 2 threads: the same bits, both methods, through the transport step.
TYPED_TEST(Diffusion, SameBitsAtOneAndTwoThreads) {
  constexpr int D = TypeParam::value;
  const double h = D == 2 ? 0.01 : 0.04;
  const UniformFlow<D> f(unit_box<D>(), filled<D>(0.1), {true});
  const ParticleStore<D> ps = blob<D>(filled<D>(0.5), 0.08, h, 0.3);
  const int saved = omp_get_max_threads();
  for (DiffusionMethod m : {DiffusionMethod::random_walk, DiffusionMethod::pse}) {
    auto run = [&](int threads) {
      omp_set_num_threads(threads);
      TransportOptions opt;
      opt.diffusion = m;
      opt.diffusivity = 1e-3;
      opt.pse_epsilon = h;
      Transport<D> tr(f, ps, opt);
      for (int n = 0; n < 5; ++n) tr.step(n * 0.02, 0.02);
      return tr.particles();
    };
    const ParticleStore<D> one = run(1), two = run(2);
    expect_same_bits(one, two);
  }
  omp_set_num_threads(saved);
}

// A shuffled store walks every particle to the same place: the normals depend on the id only.
TYPED_TEST(Diffusion, RandomWalkDoesNotDependOnTheOrderOfTheStore) {
  constexpr int D = TypeParam::value;
  const ParticleStore<D> ps = blob<D>(filled<D>(0.5), 0.1, D == 2 ? 0.01 : 0.04, 0.45);
  std::vector<std::size_t> perm(ps.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(5));
  ParticleStore<D> shuffled = ps;
  for (std::size_t k = 0; k < perm.size(); ++k) {
    for (int a = 0; a < D; ++a) shuffled.position[a][k] = ps.position[a][perm[k]];
    shuffled.id[k] = ps.id[perm[k]];
  }
  ParticleStore<D> a = ps;
  std::array<bool, D> per{};
  per[0] = true;
  for (std::uint64_t step = 1; step <= 3; ++step) {
    random_walk<D>(a, unit_box<D>(), per, 0.01, 0.1, 99, step);
    random_walk<D>(shuffled, unit_box<D>(), per, 0.01, 0.1, 99, step);
  }
  for (std::size_t k = 0; k < perm.size(); ++k)
    for (int ax = 0; ax < D; ++ax) ASSERT_EQ(shuffled.position[ax][k], a.position[ax][perm[k]]) << k;
}

// PSE with D = 0 changes nothing, bit for bit, against no diffusion at all.
TYPED_TEST(Diffusion, PseWithZeroDiffusivityChangesNothing) {
  constexpr int D = TypeParam::value;
  const LinearExpansion<D> f(unit_box<D>(), filled<D>(-0.5), 0.3);  // volumes change
  const ParticleStore<D> ps = blob<D>(filled<D>(0.5), 0.1, D == 2 ? 0.02 : 0.05, 0.3);
  auto run = [&](DiffusionMethod m) {
    TransportOptions opt;
    opt.method = Method::relax;
    opt.relax_factor = 0.5;
    opt.diffusion = m;
    opt.pse_epsilon = 0.03;
    Transport<D> tr(f, ps, opt);
    for (int n = 0; n < 4; ++n) tr.step(n * 0.05, 0.05);
    return tr.particles();
  };
  expect_same_bits(run(DiffusionMethod::none), run(DiffusionMethod::pse));
  ParticleStore<D> direct = ps;
  EXPECT_EQ(pse_exchange<D>(direct, unit_box<D>(), {}, 0.0, 0.03, 0.1), 0.0);
  expect_same_bits(direct, ps);
}

/// The largest relative change of a weight from `before` to `after`, after checking that each
/// particle's concentration moved with its weight, Delta c_p = Delta Gamma_p / V_p.
template <int D>
double largest_weight_change_with_c_following(const ParticleStore<D>& before, const ParticleStore<D>& after) {
  double moved = 0;
  for (std::size_t p = 0; p < after.size(); ++p) {
    moved = std::max(moved, std::abs(after.weight[p] - before.weight[p]) / before.weight[p]);
    EXPECT_NEAR(after.concentration[p] - before.concentration[p],
                (after.weight[p] - before.weight[p]) / std::exp(after.log_volume[p]), 1e-12)
        << "particle " << p;
  }
  return moved;
}

// An irregular cloud with scattered volumes, periodic along x: the total weight changes by
// less than 1e-13 relative (pair terms cancel bit for bit; only the per-particle sums round),
// and c_p moves with the weight.
TEST(Pse, ConservesTheTotalOnAnIrregularCloud) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1), vol(0.5, 2.0);
  ParticleStore<3> ps;
  const double h = 0.04;
  for (int i = 0; i < 15000; ++i)
    ps.add({u(rng), u(rng), u(rng)}, vol(rng) * h * h * h, 1 + std::sin(6 * u(rng)));
  const ParticleStore<3> before = ps;
  const double change = pse_exchange<3>(ps, unit_box<3>(), {true, false, false}, 1e-3, h, 0.05 * h * h / 1e-3);
  const double m0 = compensated_total(before.weight), m1 = compensated_total(ps.weight);
  std::printf("[   info   ] mass change %.2e relative (returned %.2e)\n", (m1 - m0) / m0, change / m0);
  EXPECT_LT(std::abs(m1 - m0), 1e-13 * m0);
  EXPECT_LT(std::abs(change), 1e-13 * m0);
  EXPECT_GT(largest_weight_change_with_c_following(before, ps), 1e-3);  // the exchange did something
}

// A uniform concentration is a steady state of the exchange whatever the volumes: with
// Gamma_p = c V_p, V_p Gamma_q - V_q Gamma_p = 0. The volumes here are the current ones,
// exp(ln V_p), spread by a factor e^{+-0.5} away from the nominal ones (a flow that compressed
// some particles and expanded others); an exchange with the nominal volumes, or with V_p and
// V_q swapped, would move weight between them.
TEST(Pse, UniformConcentrationStaysUniformWithCurrentVolumes) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1), shift(-0.5, 0.5);
  ParticleStore<2> ps;
  const double h = 0.02, c = 1.7;
  for (int i = 0; i < 4000; ++i) ps.add({u(rng), u(rng)}, h * h, c);
  for (std::size_t p = 0; p < ps.size(); ++p) {
    ps.log_volume[p] += shift(rng);
    ps.weight[p] = c * std::exp(ps.log_volume[p]);
  }
  const ParticleStore<2> before = ps;
  const double D = 1e-3, eps = 1.5 * h;
  pse_exchange<2>(ps, unit_box<2>(), {true, false}, D, eps, 0.05 * eps * eps / D);
  for (std::size_t p = 0; p < ps.size(); ++p) {
    ASSERT_NEAR(ps.concentration[p], c, 1e-13) << "particle " << p;
    ASSERT_NEAR(ps.weight[p], before.weight[p], 1e-13 * before.weight[p]) << "particle " << p;
  }
  // The same cloud with a bump in c does exchange (the test can see an exchange).
  ParticleStore<2> varied = before;
  for (std::size_t p = 0; p < varied.size(); ++p) {
    const double dx = varied.position[0][p] - 0.5, dy = varied.position[1][p] - 0.5;
    varied.concentration[p] = c * (1 + std::exp(-(dx * dx + dy * dy) / 0.02));
    varied.weight[p] = varied.concentration[p] * std::exp(varied.log_volume[p]);
  }
  const ParticleStore<2> varied_before = varied;
  pse_exchange<2>(varied, unit_box<2>(), {false, false}, D, eps, 0.05 * eps * eps / D);
  double moved = 0;
  for (std::size_t p = 0; p < varied.size(); ++p)
    moved = std::max(moved, std::abs(varied.concentration[p] - varied_before.concentration[p]));
  EXPECT_GT(moved, 1e-3);
}

// One workspace reused over stores that shrink and grow: every exchange gives the bits of one
// with scratch space of its own (the cell list is rebuilt over each store).
TEST(Pse, ReusedWorkspaceGivesTheSameBits) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> vol(0.5, 2.0);
  const double h = 0.04;
  PseWorkspace<3> work;
  for (auto [count, lo, hi] : {std::tuple{8000, 0.0, 1.0}, {2000, 0.2, 0.9}, {12000, 0.1, 1.0}}) {
    std::uniform_real_distribution<double> u(lo, hi);
    ParticleStore<3> ps;
    for (int i = 0; i < count; ++i)
      ps.add({u(rng), u(rng), u(rng)}, vol(rng) * h * h * h, 1 + std::sin(6 * u(rng)));
    ParticleStore<3> fresh = ps, reused = ps;
    const double dt = 0.05 * h * h / 1e-3;
    const double c1 = pse_exchange<3>(fresh, unit_box<3>(), {true, false, false}, 1e-3, h, dt);
    const double c2 = pse_exchange<3>(reused, unit_box<3>(), {true, false, false}, 1e-3, h, dt, work);
    expect_same_bits(fresh, reused);
    EXPECT_EQ(c1, c2);
    EXPECT_NE(fresh.weight, ps.weight);
  }
}

TEST(Diffusion, RejectsBadOptionsWithAMessage) {
  const UniformFlow<2> f(unit_box<2>(), {0, 0}, {true, false});
  TransportOptions opt;
  opt.diffusion = DiffusionMethod::pse;
  opt.diffusivity = 1e-3;
  EXPECT_THAT([&] { Transport<2>(f, {}, opt); },
              ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr("transport: PSE diffusion needs a positive pse_epsilon")));
  opt.pse_epsilon = 0.2;  // support 0.6 > half the period
  EXPECT_THAT([&] { Transport<2>(f, {}, opt); },
              ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr("transport: a periodic axis is shorter")));
  opt.diffusivity = -1;
  EXPECT_THAT([&] { Transport<2>(f, {}, opt); },
              ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr("transport: diffusivity must be finite and >= 0")));
  ParticleStore<2> ps = blob<2>({0.5, 0.5}, 0.1, 0.02, 0.2);
  EXPECT_THAT([&] { pse_exchange<2>(ps, unit_box<2>(), {}, 1e-3, 0.02, 0.2); },  // D dt / eps^2 = 0.5
              ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr("pse: explicit step unstable")));
}

// ---- PSE with a width per particle (PseWidth::volume) ----

namespace {

/// Two lattices side by side over the unit box: spacing `coarse` for x < `split`, `coarse /
/// ratio` beyond, concentration c0.
template <int D>
ParticleStore<D> two_lattices(double coarse, double ratio, double split, const ScalarFunction<D>& c0) {
  Box<D> left = unit_box<D>(), right = unit_box<D>();
  left.upper[0] = split, right.lower[0] = split;
  ParticleStore<D> ps;
  seed_lattice<D>(ps, left, coarse, c0);
  seed_lattice<D>(ps, right, coarse / ratio, c0);
  return ps;
}

template <int D>
ScalarFunction<D> gaussian(const Vec<D>& centre, double s) {
  return [=](const Vec<D>& x) {
    double r2 = 0;
    for (int a = 0; a < D; ++a) r2 += (x[a] - centre[a]) * (x[a] - centre[a]);
    return std::exp(-r2 / (2 * s * s));
  };
}

template <int D>
std::array<bool, D> all_periodic() {
  std::array<bool, D> p;
  p.fill(true);
  return p;
}

}  // namespace

// Two lattices of spacing h and h/4 side by side, volumes further scattered by e^{+-0.3}
// (widths over a factor 5.5), a wall along x and periodic y (z): the total changes by less
// than 1e-13 relative, the returned change agrees, and c_p moves with the weight.
TYPED_TEST(Diffusion, PseVolumeWidthConservesTheTotalAcrossTwoLattices) {
  constexpr int D = TypeParam::value;
  const double h = D == 2 ? 0.05 : 0.1, ratio = 1.5, diffusivity = 1e-3;
  ParticleStore<D> ps = two_lattices<D>(h, 4, 0.5, gaussian<D>(filled<D>(0.5), 0.15));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> shift(-0.3, 0.3);
  for (std::size_t p = 0; p < ps.size(); ++p) {
    ps.log_volume[p] += shift(rng);
    ps.weight[p] = ps.concentration[p] * std::exp(ps.log_volume[p]);
  }
  std::array<bool, D> per{};
  for (int a = 1; a < D; ++a) per[a] = true;
  const ParticleStore<D> before = ps;
  const double eps_min = ratio * h / 4 * std::exp(-0.3);
  const double dt = 0.05 * eps_min * eps_min / diffusivity;
  double change = 0;
  PseWorkspace<D> work;
  for (int n = 0; n < (D == 2 ? 3 : 1); ++n)
    change += pse_exchange<D>(ps, unit_box<D>(), per, diffusivity, PseWidth::volume, ratio, dt, work);
  const double m0 = compensated_total(before.weight), m1 = compensated_total(ps.weight);
  std::printf("[   info   ] D=%d, %zu particles: mass change %.2e relative (returned %.2e)\n", D, ps.size(),
              (m1 - m0) / m0, change / m0);
  EXPECT_LT(std::abs(m1 - m0), 1e-13 * m0);
  EXPECT_LT(std::abs(change - (m1 - m0)), 1e-13 * m0);
  EXPECT_GT(largest_weight_change_with_c_following(before, ps), 1e-4);  // the exchange did something
}

// 1 and 3 threads: the same bits with volume widths, through the transport step (walls, a
// periodic x axis, a flow that moves the particles between the steps).
TYPED_TEST(Diffusion, PseVolumeWidthSameBitsAtOneAndThreeThreads) {
  constexpr int D = TypeParam::value;
  const double h = D == 2 ? 0.04 : 0.1;
  const UniformFlow<D> f(unit_box<D>(), filled<D>(0.1), {true});
  const ParticleStore<D> ps = two_lattices<D>(h, 4, 0.5, gaussian<D>(filled<D>(0.5), 0.15));
  const int saved = omp_get_max_threads();
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    TransportOptions opt;
    opt.diffusion = DiffusionMethod::pse;
    opt.pse_width = PseWidth::volume;
    opt.diffusivity = 1e-3;
    opt.pse_epsilon = 1.5;
    Transport<D> tr(f, ps, opt);
    for (int n = 0; n < 4; ++n) tr.step(n * 0.02, 0.02);
    return tr.particles();
  };
  const ParticleStore<D> one = run(1), three = run(3);
  omp_set_num_threads(saved);
  expect_same_bits(one, three);
  EXPECT_NE(one.weight, ps.weight);
}

// The uniform width through every entry point gives the bits of the uniform call: the
// overload without a width, PseWidth::uniform, and diffuse() with DiffusionOptions.
TEST(Pse, UniformWidthIsTheUniformCall) {
  const ParticleStore<2> ps = two_lattices<2>(0.04, 4, 0.5, gaussian<2>({0.5, 0.5}, 0.15));
  const double eps = 0.03, dt = 0.05 * eps * eps / 1e-3;
  ParticleStore<2> a = ps, b = ps, c = ps;
  const double ca = pse_exchange<2>(a, unit_box<2>(), {true, false}, 1e-3, eps, dt);
  const double cb = pse_exchange<2>(b, unit_box<2>(), {true, false}, 1e-3, PseWidth::uniform, eps, dt);
  DiffusionOptions opt;
  opt.method = DiffusionMethod::pse;
  opt.diffusivity = 1e-3;
  opt.epsilon = eps;
  const double cc = diffuse<2>(c, unit_box<2>(), {true, false}, opt, dt, 1);
  expect_same_bits(a, b);
  expect_same_bits(a, c);
  EXPECT_EQ(ca, cb);
  EXPECT_EQ(ca, cc);
}

// A pair of particles of different volumes exchanges with the mean width eps_pq = (eps_p +
// eps_q) / 2 in eta and in 1 / eps^2, and the two changes are opposite bit for bit, in either
// order in the store; a third particle out of reach of both changes nothing.
TEST(Pse, VolumeWidthPairUsesTheMeanWidthAntisymmetrically) {
  const double vp = 1e-4, vq = 27e-4, ratio = 1.5, diffusivity = 0.01, dt = 1e-3;
  const Vec<2> xp{0.4, 0.5}, xq{0.45, 0.52};
  for (bool swapped : {false, true}) {
    ParticleStore<2> ps;
    if (swapped)
      ps.add(xq, vq, 1.0), ps.add(xp, vp, 3.0);
    else
      ps.add(xp, vp, 3.0), ps.add(xq, vq, 1.0);
    ps.add({0.95, 0.95}, vp, 2.0);
    const ParticleStore<2> before = ps;
    const double change = pse_exchange<2>(ps, unit_box<2>(), {}, diffusivity, PseWidth::volume, ratio, dt);
    const std::size_t p = swapped ? 1 : 0, q = swapped ? 0 : 1;
    const double dp = ps.weight[p] - before.weight[p], dq = ps.weight[q] - before.weight[q];
    // The two deltas cancel exactly (their sum is returned); the weights round on their own.
    EXPECT_EQ(change, 0.0);
    EXPECT_NEAR(dp, -dq, 1e-12 * std::abs(dp));
    EXPECT_EQ(ps.weight[2], before.weight[2]);
    // By hand: eps_p = 1.5 sqrt(V_p) = 0.015, eps_q = 0.078, eps_pq = 0.0465.
    const double ep = ratio * std::sqrt(vp), eq = ratio * std::sqrt(vq), epq = 0.5 * (ep + eq);
    const Vec<2> dx{xp[0] - xq[0], xp[1] - xq[1]};
    const double expected =
        dt * diffusivity * (vp * 1.0 * vq - vq * 3.0 * vp) * PseKernel::value<2>(dx, epq) / (epq * epq);
    EXPECT_NEAR(dp, expected, 1e-12 * std::abs(expected));
    EXPECT_LT(dp, 0);  // from the higher concentration to the lower
  }
}

// On one lattice every eps_p is ratio h (to round-off, exp(ln h^D / D)): the volume widths
// give the uniform result with eps = ratio h, within round-off.
TYPED_TEST(Diffusion, PseVolumeWidthOnOneLatticeIsTheUniformWidth) {
  constexpr int D = TypeParam::value;
  const double h = D == 2 ? 0.02 : 0.05, ratio = 1.5, diffusivity = 1e-3, eps = ratio * h;
  const ParticleStore<D> ps = blob<D>(filled<D>(0.5), 0.1, h, 0.4);
  const double dt = 0.2 * eps * eps / diffusivity;
  std::array<bool, D> per{};
  per[0] = true;
  ParticleStore<D> uni = ps, vol = ps;
  pse_exchange<D>(uni, unit_box<D>(), per, diffusivity, eps, dt);
  pse_exchange<D>(vol, unit_box<D>(), per, diffusivity, PseWidth::volume, ratio, dt);
  double scale = 0, worst = 0;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    scale = std::max(scale, std::abs(uni.weight[p] - ps.weight[p]));
    worst = std::max(worst, std::abs(vol.weight[p] - uni.weight[p]));
  }
  std::printf("[   info   ] D=%d: volume against uniform width, max |difference| %.2e of the largest change %.2e\n", D,
              worst, scale);
  EXPECT_GT(scale, 0.0);
  EXPECT_LT(worst, 1e-12 * scale);
}

// Accuracy across an interface: two lattices, spacing h for x < 1/2 and h / k beyond, in the
// periodic unit box (interfaces at x = 1/2 and x = 0), c = 1 + cos(2 pi (x - 1/8)) cos(2 pi y)
// (its gradient crosses both interfaces). One exchange of length dt gives Delta Gamma_p / dt ~
// V_p D lap c(x_p); the error e_p = Delta Gamma_p / (dt V_p) - D lap c(x_p), relative to
// max |D lap c| = 8 pi^2 D: in L2 over the particles (weighted by V_p), in max norm over the
// band within R eps_c = 4.5 h of an interface (the particles with partners of other widths)
// and over the particles at least 0.15 from both; and weakly, |sum_p e_p phi_p V_p| against
// phi = c - 1 (over sum_p |D lap c phi| V_p).
struct InterfaceError {
  double l2 = 0, band = 0, far = 0, weak = 0;
};

InterfaceError pse_interface_error(double h, double k, double ratio = 1.5) {
  using std::numbers::pi;
  const double diffusivity = 1.0, peak = 8 * pi * pi * diffusivity;
  auto exact = [](const Vec<2>& x) { return 1 + std::cos(2 * pi * (x[0] - 0.125)) * std::cos(2 * pi * x[1]); };
  ParticleStore<2> ps = two_lattices<2>(h, k, 0.5, exact);
  const double eps_min = ratio * h / k, dt = 1e-3 * eps_min * eps_min / diffusivity;
  const ParticleStore<2> before = ps;
  pse_exchange<2>(ps, unit_box<2>(), {true, true}, diffusivity, PseWidth::volume, ratio, dt);
  const double band = PseKernel::support * ratio * h;
  double num = 0, den = 0, band_max = 0, far_max = 0, wnum = 0, wden = 0;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    const Vec<2> x = before.point(p);
    const double lap = -8 * pi * pi * diffusivity * (exact(x) - 1);
    const double v = std::exp(before.log_volume[p]);
    const double e = (ps.weight[p] - before.weight[p]) / (dt * v) - lap;
    num += e * e * v, den += peak * peak * v;
    const double phi = exact(x) - 1;
    wnum += e * phi * v, wden += std::abs(lap * phi) * v;
    const double d = std::min({std::abs(x[0] - 0.5), x[0], 1 - x[0]});  // to the nearest interface
    if (d < band) band_max = std::max(band_max, std::abs(e));
    if (d >= 0.15) far_max = std::max(far_max, std::abs(e));
  }
  const InterfaceError r{std::sqrt(num / den), band_max / peak, far_max / peak, std::abs(wnum) / wden};
  std::printf("[   info   ] h %.4g, h/%g (%zu particles): L2 %.3e, max in band %.3e, max beyond %.3e, weak %.3e\n", h,
              k, ps.size(), r.l2, r.band, r.far, r.weak);
  return r;
}

// Measured (k = 4; h = 1/32, 1/64, 1/128), relative to max |D lap c|:
//   beyond 0.15 of the interfaces  1.96e-2, 4.47e-3, 6.84e-4   orders 2.13, 2.71 (one width there)
//   weak, against phi = c - 1      1.04e-2, 2.20e-3, 2.52e-5   falls (at least second order)
//   max in the band of 4.5 h       2.75, 5.36, 10.6            grows as 1 / h
//   L2 over all particles          0.28, 0.39, 0.56            grows as h^-1/2
// (k = 2: band 0.73, 1.39, 2.71; weak 1.25e-2, 2.65e-3, 1.07e-4). Where the width jumps, the
// symmetric kernel's second moment sum_q V_q z z eta_pq / eps_pq^2 departs from 2 over a band
// of about R eps: the operator is the divergence of a flux that is off by O(1) there, so it
// is not consistent pointwise (an error of O(|grad c| / eps) in the band) but is in the weak
// sense, which is what a diffusion needs (the blob below converges).
TEST(Pse, VolumeWidthOperatorAcrossAnInterface) {
  const InterfaceError e1 = pse_interface_error(1.0 / 32, 4), e2 = pse_interface_error(1.0 / 64, 4),
                       e3 = pse_interface_error(1.0 / 128, 4);
  EXPECT_GT(std::log2(e1.far / e2.far), 1.8);
  EXPECT_GT(std::log2(e2.far / e3.far), 1.8);
  EXPECT_LT(e2.weak, 0.3 * e1.weak);
  EXPECT_LT(e3.weak, 0.3 * e2.weak);
  EXPECT_LT(e1.far, 0.025);
  // Not worse than 1 / h in the band (2.75 h / h_1 measured).
  for (auto [e, f] : {std::pair{e1, 1.0}, {e2, 2.0}, {e3, 4.0}}) EXPECT_LT(e.band, 3.3 * f);
}

// A periodic Gaussian blob diffused on two lattices (h, h / 4 beyond x = 1/2).
double pse_two_lattice_blob_error(double h, double k, double courant) {
  using std::numbers::pi;
  const double s0 = 0.1, diffusivity = 1.0, t = 0.25 * s0 * s0 / diffusivity, ratio = 1.5;
  const Vec<2> centre{0.45, 0.5};
  auto periodic_gaussian = [&](const Vec<2>& x, double s2) {
    double c = 0;
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j) {
        const double dx = x[0] - centre[0] - i, dy = x[1] - centre[1] - j;
        c += s0 * s0 / s2 * std::exp(-(dx * dx + dy * dy) / (2 * s2));
      }
    return c;
  };
  ParticleStore<2> ps = two_lattices<2>(h, k, 0.5, [&](const Vec<2>& x) { return periodic_gaussian(x, s0 * s0); });
  const double eps_min = ratio * h / k;
  const int steps = static_cast<int>(std::ceil(diffusivity * t / (courant * eps_min * eps_min)));
  const double dt = t / steps;
  PseWorkspace<2> work;
  for (int n = 0; n < steps; ++n)
    pse_exchange<2>(ps, unit_box<2>(), {true, true}, diffusivity, PseWidth::volume, ratio, dt, work);
  const double s2 = s0 * s0 + 2 * diffusivity * t;
  double num = 0, den = 0;
  for (std::size_t p = 0; p < ps.size(); ++p) {
    const double v = std::exp(ps.log_volume[p]), e = periodic_gaussian(ps.point(p), s2);
    num += (ps.concentration[p] - e) * (ps.concentration[p] - e) * v;
    den += e * e * v;
  }
  const double err = std::sqrt(num / den);
  std::printf(
      "[   info   ] two-lattice blob, h %.4g, h/%g, D dt/eps_min^2 %.2f (%zu particles, %d steps): relative L2 %.3e\n",
      h, k, courant, ps.size(), steps, err);
  return err;
}

// The blob (s0 = 0.1 centred 0.05 off the interface, its variance grown by half, D dt /
// eps_min^2 = 0.2) against the exact periodic Gaussian, relative L2 over the particles.
// Measured for h = 1/20, 1/40, 1/80: 3.27e-2, 1.15e-2, 4.07e-3, order 1.5 (the last takes
// 100 s); on one lattice of spacing h (k = 1): 1.65e-2, 1.89e-3, 3.53e-4. The first-order weak
// error of the band is what the two-lattice set adds.
TEST(Pse, VolumeWidthBlobOnTwoLatticesSpreadsAsTheExactGaussian) {
  const double e1 = pse_two_lattice_blob_error(1.0 / 20, 4, 0.2), e2 = pse_two_lattice_blob_error(1.0 / 40, 4, 0.2);
  EXPECT_LT(e1, 0.04);
  EXPECT_LT(e2, 0.014);
  EXPECT_LT(e2, 0.45 * e1);
}

// The in-step checks with volume widths name the particle and what to change; one workspace
// reused over uniform and volume calls and stores of other width classes gives fresh bits.
TEST(Pse, VolumeWidthChecksAndReusedWorkspace) {
  const ParticleStore<2> ps = two_lattices<2>(0.04, 4, 0.5, gaussian<2>({0.5, 0.5}, 0.15));
  const double eps_min = 1.5 * 0.01;
  ParticleStore<2> a = ps;
  EXPECT_THAT([&] { pse_exchange<2>(a, unit_box<2>(), {}, 1.0, PseWidth::volume, 1.5, 0.5 * eps_min * eps_min); },
              ::testing::ThrowsMessage<ConfigError>(
                  ::testing::AllOf(::testing::HasSubstr("pse: explicit step unstable at particle"),
                                   ::testing::HasSubstr("width eps_p = 0.015"),
                                   ::testing::HasSubstr("reduce dt or increase the width ratio epsilon"))));
  EXPECT_EQ(a.weight, ps.weight);  // nothing changed
  const ParticleStore<2> coarse = two_lattices<2>(0.1, 2, 0.5, gaussian<2>({0.5, 0.5}, 0.15));
  ParticleStore<2> b = coarse;
  EXPECT_THAT(
      [&] {
        pse_exchange<2>(b, unit_box<2>(), {false, true}, 1e-3, PseWidth::volume, 4.0, 1e-3);
      },
      ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr(
          "pse: periodic extent along y (1) must be at least twice the widest kernel's support (1.2")));
  PseWorkspace<2> work;
  const double dt = 0.1 * eps_min * eps_min;
  for (const ParticleStore<2>* store : {&ps, &coarse, &ps})
    for (PseWidth w : {PseWidth::volume, PseWidth::uniform}) {
      ParticleStore<2> fresh = *store, reused = *store;
      const double c1 =
          pse_exchange<2>(fresh, unit_box<2>(), {true, false}, 1.0, w, 1.5 * (w == PseWidth::uniform ? 0.02 : 1.0), dt);
      const double c2 = pse_exchange<2>(reused, unit_box<2>(), {true, false}, 1.0, w,
                                        1.5 * (w == PseWidth::uniform ? 0.02 : 1.0), dt, work);
      expect_same_bits(fresh, reused);
      EXPECT_EQ(c1, c2);
    }
}
