// The transport step (transport.hpp): the mass ledger closes to round-off at every step with
// inflow, outflow and relaxation, in 2D and 3D; inflow follows the flux over long runs; a
// Gaussian hill comes back after one turn of solid-body rotation (docs/method.md §6, case 1); periodic
// axes conserve mass; the step report; the same bits at 1 and 2 threads; sorting by cell
// changes the order of the particles only; a step allocates nothing, also one that remeshes
// or diffuses by PSE (counted by replacing operator new in this program).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <map>
#include <new>
#include <numbers>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/sources/profiles.hpp"
#include "partrans/core/integrate/transport.hpp"

using namespace partrans;

// Every allocation through operator new while `counting` is set is counted. Not inlined: the
// compiler would otherwise see free() applied to what new returned and warn.
namespace {
std::atomic<bool> counting{false};
std::atomic<std::size_t> allocations{0};
}  // namespace

[[gnu::noinline]] void* operator new(std::size_t size) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
// The library's nothrow form calls the one above, but a sanitizer's runtime replaces it with
// its own, whose blocks would then come back through the free() below: replaced too.
[[gnu::noinline]] void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size ? size : 1);
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace {

template <int D>
InflowPatch<D> face_patch(int axis, double c, double h) {
  InflowPatch<D> p;
  p.axis = axis;
  p.concentration = c;
  p.spacing = h;
  return p;
}

/// Runs `steps` steps and checks |residual| <= 1e-12 scale after every one.
template <int D>
void run_checking_ledger(Transport<D>& tr, double dt, int steps) {
  for (int n = 0; n < steps; ++n) {
    tr.step(n * dt, dt);
    const MassLedger& l = tr.ledger();
    ASSERT_LE(std::abs(l.residual()), 1e-12 * l.scale()) << "step " << n;
    ASSERT_EQ(l.in_domain, compensated_total(tr.particles().weight));
  }
}

template <int D>
Box<D> channel() {
  Box<D> b;
  for (int a = 0; a < D; ++a) b.lower[a] = 0, b.upper[a] = a == 0 ? 1.0 : 0.5 - 0.1 * a;
  return b;
}

}  // namespace

template <class T>
class TransportLedger : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(TransportLedger, Dims);

// Uniform flow along x through a channel: a hill seeded inside flows out at x = 1 while an
// inflow on x = 0 (a jet listed before an ambient c = 0 fill) refills it.
TYPED_TEST(TransportLedger, ClosesWithInflowAndOutflow) {
  constexpr int D = TypeParam::value;
  const Box<D> box = channel<D>();
  Vec<D> vel{};
  vel[0] = 1.0;
  vel[1] = 0.05;  // some outflow through the side walls too
  const UniformFlow<D> f(box, vel);
  const double h = D == 2 ? 0.02 : 0.05;
  Profile<D> hill{ProfileShape::gaussian, {}, 0.1, 1.0};
  for (int a = 0; a < D; ++a) hill.center[a] = 0.5 * box.upper[a];
  ParticleStore<D> ps;
  seed_lattice<D>(ps, box, h, hill);
  InflowPatch<D> jet = face_patch<D>(0, 1.5, h);
  jet.shape = PatchShape::disc;
  for (int a = 1; a < D; ++a) jet.center[a] = 0.5 * box.upper[a];
  jet.radius = 0.1;
  Transport<D> tr(f, ps, {TimeScheme::rk4, Method::plain, 1.0},
                  Inflow<D>({jet, face_patch<D>(0, 0.0, h)}, box));
  const int steps = D == 2 ? 300 : 150;
  run_checking_ledger(tr, 0.0137, steps);
  const MassLedger& l = tr.ledger();
  EXPECT_GT(l.injected.value(), 0.1 * l.scale());
  EXPECT_GT(l.outflow.value(), 0.1 * l.scale());
  EXPECT_EQ(l.relax.value(), 0.0);
}

// Relaxation (f = 0.5) in a divergent field, u = alpha (x - c) with c outside the box: the
// flow enters through x = 0 and leaves through the other faces, volumes grow as exp(D alpha t),
// and relaxation changes the mass; all of it is booked.
TYPED_TEST(TransportLedger, ClosesWithRelaxationInDivergentField) {
  constexpr int D = TypeParam::value;
  const Box<D> box = channel<D>();
  Vec<D> c{};
  c[0] = -0.5;
  for (int a = 1; a < D; ++a) c[a] = 0.5 * box.upper[a];
  const double alpha = 0.6;
  const LinearExpansion<D> f(box, c, alpha);
  const double h = D == 2 ? 0.02 : 0.05;
  for (Method m : {Method::relax, Method::rsf_relax}) {
    ParticleStore<D> ps;
    seed_lattice<D>(ps, box, h, [](const Vec<D>& x) { return 1 + x[0]; });
    Transport<D> tr(f, ps, {TimeScheme::rk4, m, 0.5}, Inflow<D>({face_patch<D>(0, 2.0, h)}, box));
    run_checking_ledger(tr, 0.01, D == 2 ? 200 : 100);
    const MassLedger& l = tr.ledger();
    EXPECT_GT(l.relax.value(), 0.01 * l.scale());  // expansion: relaxation adds mass
    EXPECT_GT(l.injected.value(), 0.0);
    EXPECT_GT(l.outflow.value(), 0.0);
  }
}

// Relaxation uses the volumes of the step it ends: every surviving particle's weight becomes
// Γ + f (c V - Γ) with V from the step's own ln V (a relaxation run before the advection
// would use the volumes of the step before), and the ledger books the sum of those changes.
// With f = 1 and c = 1 in u = α (x - x_c), whose divergence D α is constant so that RK4's
// ln V is exact, the mass relaxation adds over a step is the survivors' volume growth,
// (exp(D α dt) - 1) Σ V_p: the ∫ c δ of docs/method.md §3.
TYPED_TEST(TransportLedger, RelaxUsesTheVolumesOfTheStepItEnds) {
  constexpr int D = TypeParam::value;
  const Box<D> box = channel<D>();
  Vec<D> centre{};
  for (int a = 0; a < D; ++a) centre[a] = 0.5 * box.upper[a];
  const double alpha = 0.6, dt = 0.01, h = D == 2 ? 0.02 : 0.05;
  const LinearExpansion<D> f(box, centre, alpha);
  for (const double factor : {1.0, 0.5}) {
    ParticleStore<D> ps;
    if (factor == 1.0)
      seed_lattice<D>(ps, box, h, [](const Vec<D>&) { return 1.0; });
    else
      seed_lattice<D>(ps, box, h, [](const Vec<D>& x) { return 1 + x[0]; });
    Transport<D> tr(f, ps, {TimeScheme::rk4, Method::relax, factor});
    for (int n = 0; n < 20; ++n) {
      std::map<std::uint64_t, std::array<double, 2>> before;  // id -> (weight, ln V)
      const ParticleStore<D>& p = tr.particles();
      for (std::size_t i = 0; i < p.size(); ++i) before[p.id[i]] = {p.weight[i], p.log_volume[i]};
      const double relax_before = tr.ledger().relax.value();
      tr.step(n * dt, dt);
      CompensatedSum changes, old_volumes;
      for (std::size_t i = 0; i < p.size(); ++i) {
        const auto [weight, log_volume] = before.at(p.id[i]);
        ASSERT_NEAR(p.log_volume[i] - log_volume, D * alpha * dt, 1e-12) << "step " << n;
        const double expected = weight + factor * (p.concentration[i] * std::exp(p.log_volume[i]) - weight);
        ASSERT_EQ(p.weight[i], expected) << "particle " << p.id[i] << ", step " << n << ", f = " << factor;
        changes.add(p.weight[i] - weight);
        old_volumes.add(std::exp(log_volume));
      }
      ASSERT_GT(p.size(), 0u);
      const double booked = tr.ledger().relax.value() - relax_before;
      EXPECT_NEAR(booked, changes.value(), 1e-12 * std::abs(changes.value())) << "step " << n;
      if (factor == 1.0) {
        EXPECT_NEAR(booked, std::expm1(D * alpha * dt) * old_volumes.value(), 1e-10 * std::abs(booked))
            << "step " << n;
      }
    }
  }
}

TEST(Transport, LongRunInflowMatchesFluxAndFillsTheChannel) {
  const Box<2> box{{0, 0}, {1, 0.5}};
  // U dt < h / 2: several steps per emitted particle.
  const double U = 1.0, c = 2.0, h = 0.02, dt = 0.00713;
  const UniformFlow<2> f(box, {U, 0});
  Transport<2> tr(f, {}, {}, Inflow<2>({face_patch<2>(0, c, h)}, box));
  const int steps = 3000;  // t = 21.4: the channel is flushed 21 times
  run_checking_ledger(tr, dt, steps);
  const double t = steps * dt, A = 0.5;
  const MassLedger& l = tr.ledger();
  EXPECT_NEAR(l.injected.value() / (c * U * A * t), 1.0, 1e-3);  // measured -4.7e-4
  EXPECT_LE(std::abs(l.injected.value() - c * U * A * t), c * A * h);  // one particle per point
  // Full channel: c times its area, within one column of particles.
  EXPECT_NEAR(l.in_domain, c * box.measure(), c * A * h);
}

// docs/method.md §6, case 1: a Gaussian hill (sigma 0.05 at (0.5, 0.75)) turned once about the centre of
// [0,1]^2 with RK4 (200 steps) on a lattice h = 0.01, reconstructed with M4 at eps = 1.5 h on
// the 101 x 101 grid. Measured relative L2 error against the exact (initial) profile:
// plain 0.0225, rsf 0.0197, both the smoothing error already present at t = 0; the
// reconstruction changed over the turn by 2.9e-7 (plain) and 7.7e-7 (rsf) relative L2.
// Asserted: error < 0.025, change < 2e-6.
TEST(Transport, SolidBodyRotationReturnsTheGaussianHill) {
  using std::numbers::pi;
  const Box<2> box{{0, 0}, {1, 1}};
  const SolidBodyRotation<2> f(box, {0.5, 0.5}, 2 * pi);
  const Profile<2> hill{ProfileShape::gaussian, {0.5, 0.75}, 0.05, 1.0};
  const double h = 0.01;
  ParticleStore<2> ps;
  seed_lattice<2>(ps, box, h, hill);
  const Grid<2> g = Grid<2>::uniform(box, {101, 101});
  auto field = [&](const ParticleStore<2>& p, Method m) {
    ReconstructionOptions<2> o;
    o.method = m;
    o.epsilon = 1.5 * h;
    return reconstruct<2>(p, GridTargets<2>{g}, o).concentration;
  };
  auto l2 = [&](auto&& diff) {  // relative L2 norm over the grid, against the exact profile
    double num = 0, den = 0;
    for (std::size_t i = 0; i < g.node_count(); ++i) {
      num += diff(i) * diff(i);
      den += hill(g.node(i)) * hill(g.node(i));
    }
    return std::sqrt(num / den);
  };
  const auto c0_plain = field(ps, Method::plain), c0_rsf = field(ps, Method::rsf);
  Transport<2> tr(f, ps, {TimeScheme::rk4, Method::plain, 1.0});
  const int steps = 200;
  run_checking_ledger(tr, 1.0 / steps, steps);
  for (Method m : {Method::plain, Method::rsf}) {
    const auto& c0 = m == Method::plain ? c0_plain : c0_rsf;
    const auto c1 = field(tr.particles(), m);
    const double error = l2([&](std::size_t i) { return c1[i] - hill(g.node(i)); });
    const double change = l2([&](std::size_t i) { return c1[i] - c0[i]; });
    EXPECT_LT(error, 0.025) << "method " << int(m);
    EXPECT_LT(change, 2e-6) << "method " << int(m);
  }
  // Particles outside the inscribed circle left the square (outflow), taking only the far tail
  // of the hill (measured 1.7e-9, relative 1e-7).
  EXPECT_GT(tr.ledger().outflow.value(), 0.0);
  EXPECT_LT(tr.ledger().outflow.value(), 1e-6 * tr.ledger().in_domain);
}

TEST(Transport, GriddedFieldFollowsTheAnalyticOne) {
  // LeVeque's swirl sampled on a 65 x 65 grid (cubic) every 0.01 in time: particles follow
  // the analytic field's trajectories to the interpolation error (measured max 9.1e-6 after
  // 0.2 time units; snapshots 0.1 apart give 7e-4, the error of linear time interpolation).
  const Swirl exact(1.5);
  const Grid<2> g = Grid<2>::uniform(exact.domain(), {65, 65});
  std::vector<double> times;
  for (int k = 0; k <= 20; ++k) times.push_back(0.01 * k);
  const GridVelocityField<2> gridded(g, sample_on_grid<2>(exact, g, times), Interpolation::cubic);
  ParticleStore<2> ps;
  seed_lattice<2>(ps, exact.domain(), 0.02, Profile<2>{ProfileShape::cosine_bell, {0.5, 0.75}, 0.15, 1.0});
  Transport<2> ta(exact, ps, {}), tg(gridded, ps, {});
  const double dt = 0.01;
  for (int n = 0; n < 20; ++n) {
    ta.step(n * dt, dt);
    tg.step(n * dt, dt);
  }
  ASSERT_EQ(ta.particles().size(), tg.particles().size());  // the swirl has no wall flux
  double worst = 0;
  for (std::size_t p = 0; p < ps.size(); ++p)
    worst = std::max(worst, norm(ta.particles().point(p) - tg.particles().point(p)));
  EXPECT_LT(worst, 2e-5);
  EXPECT_LE(std::abs(tg.ledger().residual()), 1e-12 * tg.ledger().scale());
}

TEST(Transport, PeriodicAxisConservesMassAndReturnsParticles) {
  const Box<2> box{{0, 0}, {1, 1}};
  const UniformFlow<2> f(box, {0.8, 0}, {true, false});
  ParticleStore<2> ps;
  seed_lattice<2>(ps, box, 0.05, [](const Vec<2>& x) { return std::sin(3 * x[0]) + 2; });
  const ParticleStore<2> start = ps;
  Transport<2> tr(f, ps, {});
  run_checking_ledger(tr, 1.25 / 50, 50);  // one period: L / U = 1.25
  EXPECT_EQ(tr.particles().size(), start.size());
  EXPECT_EQ(tr.ledger().outflow.value(), 0.0);
  EXPECT_EQ(tr.ledger().in_domain, tr.ledger().initial);
  for (std::size_t p = 0; p < start.size(); ++p) {
    const double dx = std::abs(tr.particles().position[0][p] - start.position[0][p]);
    EXPECT_LT(std::min(dx, 1 - dx), 1e-12);
    EXPECT_EQ(tr.particles().position[1][p], start.position[1][p]);
  }
}

TEST(Transport, StepReportCountsAndVolumeRatios) {
  const Box<2> box{{0, 0}, {1, 1}};
  const double alpha = 0.3;
  const LinearExpansion<2> f(box, {0.5, 0.5}, alpha);
  ParticleStore<2> ps;
  seed_lattice<2>(ps, box, 0.1, [](const Vec<2>&) { return 1.0; });
  Transport<2> tr(f, ps, {});
  std::size_t removed = 0;
  const double dt = 0.1;
  for (int n = 0; n < 10; ++n) {
    const std::size_t before = tr.particles().size();
    const StepReport r = tr.step(n * dt, dt);
    EXPECT_EQ(r.removed, before - tr.particles().size());
    EXPECT_EQ(r.injected, 0u);
    removed += r.removed;
    if (!tr.particles().empty()) {  // uniform divergence: every volume grew alike
      EXPECT_NEAR(r.min_volume_ratio, std::exp(2 * alpha * (n + 1) * dt), 1e-9);
      EXPECT_NEAR(r.max_volume_ratio, r.min_volume_ratio, 1e-12);
    }
  }
  EXPECT_GT(removed, 0u);
  // Inflow count: uniform flow, one face of 10 points, 0.3 spacing of travel per step.
  const UniformFlow<2> u(box, {0.3, 0});
  InflowPatch<2> patch = face_patch<2>(0, 1.0, 0.1);
  Transport<2> ti(u, {}, {}, Inflow<2>({patch}, box));
  EXPECT_EQ(ti.step(0, 0.1).injected, 0u);     // column 0.03 < h / 2
  EXPECT_EQ(ti.step(0.1, 0.1).injected, 10u);  // 0.06: the first particle of each point
  EXPECT_EQ(ti.step(0.2, 0.1).injected, 0u);   // 0.09 < 3 h / 2
  EXPECT_EQ(ti.step(0.3, 0.1).injected, 0u);   // 0.12 < 3 h / 2
  EXPECT_EQ(ti.step(0.4, 0.1).injected, 10u);  // 0.15: the second
}

TEST(Transport, RejectsRelaxFactorOutsideUnitInterval) {
  const UniformFlow<2> f({{0, 0}, {1, 1}}, {1, 0});
  for (double bad : {-0.1, 1.5}) {
    try {
      Transport<2> tr(f, {}, {TimeScheme::rk4, Method::relax, bad});
      ADD_FAILURE() << "expected ConfigError for " << bad;
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("transport: relax factor must lie in [0, 1]"));
    }
  }
}

TEST(Transport, SameBitsAtOneAndTwoThreads) {
  const Deformation3D f(3);
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    ParticleStore<3> ps;
    seed_lattice<3>(ps, f.domain(), 0.05, Profile<3>{ProfileShape::cosine_bell, {0.35, 0.35, 0.35}, 0.3, 1.0});
    Transport<3> tr(f, ps, {TimeScheme::rk4, Method::rsf_relax, 0.5});
    for (int n = 0; n < 10; ++n) tr.step(n * 0.03, 0.03);
    return std::pair{tr.particles(), tr.ledger().residual()};
  };
  const int saved = omp_get_max_threads();
  const auto [one, r1] = run(1);
  const auto [two, r2] = run(2);
  omp_set_num_threads(saved);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(one.position[a], two.position[a]);
  EXPECT_EQ(one.log_volume, two.log_volume);
  EXPECT_EQ(one.weight, two.weight);
  EXPECT_EQ(r1, r2);
}

namespace {

/// The ABC flow sampled on 17^3 nodes, periodic in x and y only: particles leave through the
/// z faces, so outflow and compaction happen every step.
struct AbcChannel {
  ABCFlow abc{1, std::sqrt(2.0 / 3.0), std::sqrt(1.0 / 3.0)};
  Grid<3> grid = Grid<3>::uniform(abc.domain(), {17, 17, 17});
  GridVelocityField<3> field{grid, sample_on_grid<3>(abc, grid, {0.0}), Interpolation::linear, {true, true, false}};
  ParticleStore<3> seeds() const {
    ParticleStore<3> ps;
    seed_lattice<3>(ps, abc.domain(), 0.15, Profile<3>{ProfileShape::gaussian, {2, 3, 3}, 1.5, 1.0});
    return ps;
  }
};

/// Index of each id in a store.
std::map<std::uint64_t, std::size_t> by_id(const ParticleStore<3>& ps) {
  std::map<std::uint64_t, std::size_t> m;
  for (std::size_t p = 0; p < ps.size(); ++p) m[ps.id[p]] = p;
  return m;
}

}  // namespace

// Sorting before steps 1, 4, 7, ...: each particle (by id) ends with the bits it has without
// sorting (every per-particle update is independent of the order), the store is in bin order
// of the positions before each sorted step, and the ledger closes; the totals differ by
// round-off only (they are summed in store order).
TEST(Transport, SortingByCellChangesOnlyTheOrder) {
  const AbcChannel c;
  TransportOptions plain_opt{TimeScheme::rk4, Method::relax, 0.5};
  plain_opt.diffusion = DiffusionMethod::random_walk;
  plain_opt.diffusivity = 1e-3;
  TransportOptions sort_opt = plain_opt;
  sort_opt.sort_every = 3;
  sort_opt.sort_spacing = c.grid.axis(0).spacing();
  Transport<3> unsorted(c.field, c.seeds(), plain_opt), sorted(c.field, c.seeds(), sort_opt);
  ASSERT_TRUE(sorted.sorter().has_value());
  EXPECT_FALSE(unsorted.sorter().has_value());
  ParticleSorter<3> reference(c.field.domain(), sort_opt.sort_spacing);
  const double dt = 0.05;
  for (int n = 0; n < 10; ++n) {
    ParticleStore<3> before = sorted.particles();
    if (n % 3 == 0) reference.sort(before);
    unsorted.step(n * dt, dt);
    sorted.step(n * dt, dt);
    // The order after the step is `before`'s, less the particles that left.
    const auto after = by_id(sorted.particles());
    std::vector<std::uint64_t> expected;
    for (std::uint64_t id : before.id)
      if (after.count(id)) expected.push_back(id);
    ASSERT_EQ(sorted.particles().id, expected) << "step " << n + 1;
    const MassLedger& l = sorted.ledger();
    ASSERT_LE(std::abs(l.residual()), 1e-12 * l.scale()) << "step " << n + 1;
  }
  const ParticleStore<3>& a = unsorted.particles();
  const ParticleStore<3>& b = sorted.particles();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_NE(a.id, b.id);
  const auto index = by_id(b);
  for (std::size_t p = 0; p < a.size(); ++p) {
    const std::size_t q = index.at(a.id[p]);
    for (int d = 0; d < 3; ++d) ASSERT_EQ(a.position[d][p], b.position[d][q]) << "id " << a.id[p];
    ASSERT_EQ(a.log_volume[p], b.log_volume[q]);
    ASSERT_EQ(a.weight[p], b.weight[q]);
    ASSERT_EQ(a.concentration[p], b.concentration[q]);
    ASSERT_EQ(a.nominal_volume[p], b.nominal_volume[q]);
  }
  const MassLedger &la = unsorted.ledger(), &lb = sorted.ledger();
  EXPECT_GT(la.outflow.value(), 0.0);
  EXPECT_NEAR(la.in_domain, lb.in_domain, 1e-13 * la.scale());
  EXPECT_NEAR(la.outflow.value(), lb.outflow.value(), 1e-13 * la.scale());
  EXPECT_NEAR(la.relax.value(), lb.relax.value(), 1e-13 * la.scale());
  EXPECT_THROW(Transport<3>(c.field, {}, [] {
                 TransportOptions o;
                 o.sort_every = 2;
                 return o;
               }()),
               ConfigError);
}

// Once the store has stopped growing, a step (advection in a gridded field, boundaries with
// outflow, random walk, relaxation, sorting, the ledger, the step report) allocates nothing,
// through the fused path and through the batched stages alike.
TEST(Transport, StepsDoNotAllocate) {
  const AbcChannel c;
  TransportOptions opt{TimeScheme::rk4, Method::rsf_relax, 0.5};
  opt.diffusion = DiffusionMethod::random_walk;
  opt.diffusivity = 1e-3;
  opt.sort_every = 2;
  opt.sort_spacing = c.grid.axis(0).spacing();
  Transport<3> tr(c.field, c.seeds(), opt);
  const double dt = 0.05;
  int n = 0;
  allocations = 0;
  counting = true;
  for (; n < 2; ++n) tr.step(n * dt, dt);  // scratch space is allocated here
  counting = false;
  EXPECT_GT(allocations.load(), 0u);  // the counting works
  const std::size_t before = tr.particles().size();
  allocations = 0;
  counting = true;
  for (; n < 8; ++n) tr.step(n * dt, dt);
  counting = false;
  EXPECT_EQ(allocations.load(), 0u);
  EXPECT_LT(tr.particles().size(), before);  // outflow did compact the store

  // A field without `advance`: the integrator's batched stages reuse their scratch arrays.
  ParticleStore<3> ps = c.seeds();
  Integrator<3> rk4(TimeScheme::rk4);
  rk4.step_staged(c.field, ps, 0, dt);
  allocations = 0;
  counting = true;
  for (int k = 1; k < 4; ++k) rk4.step_staged(c.field, ps, k * dt, dt);
  counting = false;
  EXPECT_EQ(allocations.load(), 0u);
}

// Steps that remesh and steps with PSE diffusion allocate nothing either, once warmed up: the
// remeshing gather and its spare store, PSE's arrays and its cell list are kept between steps.
// Uniform flow in a fully periodic box seeded over the whole lattice: every node receives
// weight at each remeshing, so the particle count stays the lattice's, and the bounding box of
// the particles (which sizes the cell list) stays 1 - h wide.
TEST(Transport, RemeshingAndPseStepsDoNotAllocate) {
  const Box<2> box{{0, 0}, {1, 1}};
  const UniformFlow<2> f(box, {0.8, 0.3}, {true, true});
  const double h = 0.02, dt = 0.01;
  ParticleStore<2> ps;
  seed_lattice<2>(ps, box, h, [](const Vec<2>& x) { return std::sin(6 * x[0]) * std::cos(4 * x[1]) + 2; });
  TransportOptions remeshed;
  remeshed.remesh_every = 1;
  remeshed.remesh_spacing = h;
  TransportOptions pse;
  pse.diffusion = DiffusionMethod::pse;
  pse.diffusivity = 1e-3;
  pse.pse_epsilon = 1.5 * h;
  TransportOptions both = pse;  // with relaxation and sorting, remeshing every other step
  both.method = Method::rsf_relax;
  both.relax_factor = 0.5;
  both.remesh_every = 2;
  both.remesh_spacing = h;
  both.sort_every = 3;
  both.sort_spacing = 2 * h;
  for (const TransportOptions& opt : {remeshed, pse, both}) {
    Transport<2> tr(f, ps, opt);
    int n = 0;
    allocations = 0;
    counting = true;
    for (; n < 4; ++n) tr.step(n * dt, dt);  // scratch space and the spare store are allocated here
    counting = false;
    EXPECT_GT(allocations.load(), 0u);
    allocations = 0;
    counting = true;
    for (; n < 10; ++n) tr.step(n * dt, dt);
    counting = false;
    EXPECT_EQ(allocations.load(), 0u) << "remesh_every " << opt.remesh_every << ", diffusion " << int(opt.diffusion);
    EXPECT_EQ(tr.particles().size(), ps.size());
    EXPECT_LE(std::abs(tr.ledger().residual()), 1e-12 * tr.ledger().scale());
  }
}
