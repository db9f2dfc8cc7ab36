#pragma once
// Diffusion with a uniform diffusivity D (docs/method.md §4), dc/dt = D lap c, in one of two
// ways, applied once per transport step after the advection (a first-order splitting):
//
//   random_walk  x_p += sqrt(2 D dt) xi_p, xi_p standard normal per axis. The normals are a
//                pure function of (seed, particle id, step, axis): a counter-based hash
//                (SplitMix64 finaliser, nested) gives uniforms, Box-Muller turns pairs of them
//                into normals. No generator state is shared, so the result does not depend on
//                the thread count nor on the order of the particles in the store. Weights,
//                concentrations and volumes are unchanged.
//                Walls: a particle that leaves through a non-periodic face is reflected
//                specularly back into the domain (x -> 2 lower - x, folded as many times as
//                needed): the no-flux wall, mass is conserved. Periodic axes wrap, with the
//                arithmetic of apply_boundaries, so particles are in the domain after the step.
//   pse          particle strength exchange (Degond & Mas-Gallic): deterministic exchange of
//                weight between the particles within the kernel support, positions fixed,
//                  dGamma_p/dt = (D / eps^2) sum_q (V_p Gamma_q - V_q Gamma_p) eta_eps(x_p - x_q),
//                one explicit Euler step of length dt, eta the PseKernel below. The width is
//                one eps for all (PseWidth::uniform), or per particle (PseWidth::volume):
//                eps_p = ratio V_p^(1/D), for particles of very different volumes (a jet emitted
//                on a fine lattice into an ambient fill on a coarse one), each pair taking the
//                mean width eps_pq = (eps_p + eps_q) / 2 in eta and in the 1 / eps^2, so that
//                the pair term stays antisymmetric and mass is conserved.
//
// Thread safety: the drivers run one OpenMP loop over the particles (the random walk over
// blocks of them in vector lanes), each iteration writing only its own particles (PSE
// gathers into scratch space, no atomics).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

#include "partrans/core/choice.hpp"
#include "partrans/core/particles/cell_list.hpp"
#include "partrans/core/error.hpp"
#include "partrans/core/kernels/kernels.hpp"
#include "partrans/core/detail/lanes.hpp"
#include "partrans/core/detail/periodic_images.hpp"
#include "partrans/core/integrate/mass_ledger.hpp"
#include "partrans/core/particles/particles.hpp"

namespace partrans {

enum class DiffusionMethod { none, random_walk, pse };

inline constexpr std::array<Choice<DiffusionMethod>, 3> diffusion_choices = {{
    {"none", DiffusionMethod::none, "pure advection"},
    {"random_walk", DiffusionMethod::random_walk, "x += sqrt(2 D dt) xi, drawn by particle id"},
    {"pse", DiffusionMethod::pse, "particle strength exchange: deterministic, conserves mass to round-off"},
}};

/// PSE's kernel width: one for all particles, or each particle's from its volume.
enum class PseWidth { uniform, volume };

inline constexpr std::array<Choice<PseWidth>, 2> pse_width_choices = {{
    {"uniform", PseWidth::uniform, "one width eps for every particle"},
    {"volume", PseWidth::volume, "eps_p = ratio V_p^(1/D) per particle, each pair at (eps_p + eps_q) / 2"},
}};

struct DiffusionOptions {
  DiffusionMethod method = DiffusionMethod::none;
  double diffusivity = 0;  ///< D (length^2 / time), >= 0
  std::uint64_t seed = 1;  ///< random walk: seed of the counter-based normals
  double epsilon = 0;      ///< PSE, > 0: uniform: the width eps (length); volume: the ratio eps_p / V_p^(1/D)
  PseWidth width = PseWidth::uniform;  ///< PSE
};

/// The PSE kernel: eta_eps(x) = eps^-D eta(|x| / eps) with
///   eta(z) = A_D exp(-|z|^2) for |z| < R = 3, 0 beyond.
/// Normalisation. The PSE operator is
///   L_eps c(x) = eps^-2 int (c(y) - c(x)) eta_eps(x - y) dy.
/// Taylor expansion of c(y) about x, z = (y - x) / eps: the odd moments of a radial eta vanish,
/// so L_eps c = (1/2) d_i d_j c  int eta(z) z_i z_j dz + O(eps^2), and L_eps = lap + O(eps^2)
/// exactly when the second-moment condition
///   int eta(z) z_i z_j dz = 2 delta_ij
/// holds. Untruncated: int exp(-|z|^2) z_1^2 dz = pi^(D/2) / 2, so A_D = 4 pi^(-D/2), i.e.
/// eta = 4 zeta with zeta = pi^(-D/2) exp(-|z|^2) the unit-integral Gaussian (of kernels.hpp's
/// profile exp(-q^2)); its zeroth moment is then 4. Truncated at R, A_D = 2 / m_D(R) with the
/// truncated per-axis moment m_D(R) = int_{|z|<R} z_1^2 exp(-|z|^2) dz, in closed form:
///   D = 1: sqrt(pi)/2 erf(R) - R e^{-R^2}
///   D = 2: pi/2 (1 - (1 + R^2) e^{-R^2})
///   D = 3: 4 pi/3 (3 sqrt(pi)/8 erf(R) - (R^3/2 + 3R/4) e^{-R^2})
/// so the condition holds exactly for the truncated kernel (A_2 = 4/pi (1 + 1.2e-3)).
struct PseKernel {
  static constexpr double support = 3.0;
  static constexpr const char* name = "pse_gaussian";
  template <int D>
  static double normalisation() {
    using std::numbers::pi;
    constexpr double r = support;
    const double tail = std::exp(-r * r);
    const double m = D == 1   ? std::sqrt(pi) / 2 * std::erf(r) - r * tail
                     : D == 2 ? pi / 2 * (1 - (1 + r * r) * tail)
                              : 4 * pi / 3 * (3 * std::sqrt(pi) / 8 * std::erf(r) - (r * r * r / 2 + 0.75 * r) * tail);
    return 2 / m;
  }
  /// eta_eps at displacement dx; depends on dx only through |dx|^2, so eta(-dx) == eta(dx)
  /// bit for bit.
  template <int D>
  static double value(const Vec<D>& dx, double eps) {
    static const double scale = normalisation<D>();  // erf is not constexpr: compute once
    double q2 = 0;
    for (int a = 0; a < D; ++a) q2 += dx[a] * dx[a];
    q2 /= eps * eps;
    return q2 < support * support ? scale / detail::power<D>(eps) * std::exp(-q2) : 0.0;
  }
};

namespace detail {

/// PseWidth::volume: the particles whose width lies in [2^k, 2^(k+1)) eps_min, in store order
/// (their store indices and positions), the largest of those widths and their cell list.
template <int D>
struct PseWidthClass {
  std::array<std::vector<double>, D> position;
  std::vector<std::size_t> index;
  double eps_max = 0;
  CellList<D> cells;
};

/// x_p - x_q for PSE's pair (p, q) found by the query of the periodic image `shift` of p:
/// along periodic axes the minimum image dx - L nearbyint(dx / L). False when that image is
/// another query's, so that each neighbour is taken once.
template <int D>
inline bool pse_displacement(const Vec<D>& xp, const ParticleStore<D>& particles, std::size_t q, const Box<D>& domain,
                             const std::array<bool, D>& periodic, const std::array<int, D>& shift, Vec<D>& dx) {
  for (int a = 0; a < D; ++a) {
    dx[a] = xp[a] - particles.position[a][q];
    if (periodic[a]) {
      const double L = domain.extent(a);
      const double k = std::nearbyint(dx[a] / L);
      if (-k != shift[a]) return false;
      dx[a] -= L * k;
    }
  }
  return true;
}

}  // namespace detail

/// Scratch space of pse_exchange, kept by the caller between calls so that they reuse it.
template <int D>
struct PseWorkspace {
  std::vector<double> volume, sum, rate;  // V_p, the exchange sum and the stability rate of p
  CellList<D> cells;
  std::vector<double> width;                      // PseWidth::volume: eps_p
  std::vector<detail::PseWidthClass<D>> classes;  // PseWidth::volume: the width classes
};

namespace detail {

/// SplitMix64 (Steele, Lea & Flood 2014): a bijective mixer of 64-bit words. Word is
/// std::uint64_t or a vector of them (lanes::Bits), mixed lane by lane with the same bits.
template <class Word>
constexpr Word splitmix64(Word z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// 64 random bits as a pure function of the counter (seed, id, step, k); id may be a vector
/// of ids (Word as in splitmix64).
template <class Word>
constexpr Word counter_hash(std::uint64_t seed, Word id, std::uint64_t step, std::uint64_t k) {
  return splitmix64<Word>(splitmix64<Word>(splitmix64<Word>(splitmix64(seed) ^ id) ^ step) ^ k);
}

/// D standard normals for particle `id` at step `step`: Box-Muller on the uniform pairs of
/// counters k = 2j, 2j + 1 (u1 in (0, 1], u2 in [0, 1)); axes 2j and 2j + 1 get the cosine and
/// the sine branch of pair j.
template <int D>
Vec<D> standard_normals(std::uint64_t seed, std::uint64_t id, std::uint64_t step) {
  constexpr double unit = 0x1.0p-53;
  Vec<D> xi{};
  for (int j = 0; 2 * j < D; ++j) {
    const auto k = static_cast<std::uint64_t>(2 * j);
    const double u1 = double((counter_hash(seed, id, step, k) >> 11) + 1) * unit;
    const double u2 = double(counter_hash(seed, id, step, k + 1) >> 11) * unit;
    const double r = std::sqrt(-2 * std::log(u1));
    const double phi = 2 * std::numbers::pi * u2;
    xi[2 * j] = r * std::cos(phi);
    if (2 * j + 1 < D) xi[2 * j + 1] = r * std::sin(phi);
  }
  return xi;
}

/// standard_normals of the ids in the lanes of `id`, lane by lane with the same bits: the
/// hash, the uniforms, the square root and the products in vector lanes, and glibc's
/// log, cos and sin once per lane (a vector version of them would not keep their bits).
template <int D>
std::array<lanes::Real, D> standard_normals_in_lanes(std::uint64_t seed, const lanes::Bits& id, std::uint64_t step) {
  using lanes::Real;
  constexpr double unit = 0x1.0p-53;
  std::array<Real, D> xi{};
  for (int j = 0; 2 * j < D; ++j) {
    const auto k = static_cast<std::uint64_t>(2 * j);
    // (h >> 11) + 1 <= 2^53: converted exactly, as the scalar conversion.
    const Real u1 = __builtin_convertvector((counter_hash(seed, id, step, k) >> 11) + 1, Real) * unit;
    const Real u2 = __builtin_convertvector(counter_hash(seed, id, step, k + 1) >> 11, Real) * unit;
    const Real r = lanes::sqrt(-2.0 * lanes::from_lanes<Real>([&](int q) { return std::log(u1[q]); }));
    const Real phi = 2 * std::numbers::pi * u2;
    xi[2 * j] = r * lanes::from_lanes<Real>([&](int q) { return std::cos(phi[q]); });
    if (2 * j + 1 < D) xi[2 * j + 1] = r * lanes::from_lanes<Real>([&](int q) { return std::sin(phi[q]); });
  }
  return xi;
}

/// Specular reflection of x into [lower, upper], folded as often as needed (a displacement of
/// several domain widths reflects at each wall in turn). Points inside are returned unchanged.
inline double reflect_into(double x, double lower, double upper) {
  if (x >= lower && x <= upper) return x;
  const double width = upper - lower;
  double y = std::fmod(x - lower, 2 * width);  // in (-2 width, 2 width)
  if (y < 0) y += 2 * width;
  if (y > width) y = 2 * width - y;
  return lower + y;
}

}  // namespace detail

/// Random-walk step: x_p += sqrt(2 D dt) xi(seed, id_p, step) for every particle, then
/// reflection at the non-periodic faces of `domain` and wrapping along periodic axes.
/// Positions only; no mass changes. Particles must be finite (apply_boundaries removed the
/// others). Result independent of the thread count and of the order of the store.
template <int D>
void random_walk(ParticleStore<D>& particles, const Box<D>& domain,
                 const std::type_identity_t<std::array<bool, D>>& periodic, double diffusivity, double dt,
                 std::uint64_t seed, std::uint64_t step) {
  PARTRANS_REQUIRE(diffusivity >= 0 && std::isfinite(diffusivity), ConfigError,
                   fmt::format("random_walk: diffusivity must be finite and >= 0, got {}", diffusivity));
  PARTRANS_REQUIRE(dt >= 0 && std::isfinite(dt), ConfigError,
                   fmt::format("random_walk: time step must be finite and >= 0, got {}", dt));
  if (diffusivity == 0 || dt == 0) return;
  const double sigma = std::sqrt(2 * diffusivity * dt);
  const auto n = static_cast<std::ptrdiff_t>(particles.size());
  const std::ptrdiff_t blocks = (n + lanes::width - 1) / lanes::width;
  // A block of particles at a time in vector lanes: each lane does the operations of the
  // scalar walk (standard_normals, then the displacement), so the bits are the same.
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t b = 0; b < blocks; ++b) {
    const std::ptrdiff_t start = b * lanes::width, m = std::min<std::ptrdiff_t>(lanes::width, n - start);
    const std::uint64_t* id = particles.id.data() + start;
    // Lanes past the last particle repeat its first id: computed, never stored.
    const auto ids = lanes::from_lanes<lanes::Bits>([&](int q) { return id[q < m ? q : 0]; });
    const auto xi = detail::standard_normals_in_lanes<D>(seed, ids, step);
    for (int a = 0; a < D; ++a) {
      double* px = particles.position[a].data() + start;
      lanes::Real x = lanes::load(px, m) + sigma * xi[a];
      const double lower = domain.lower[a], upper = domain.upper[a];
      const auto inside = periodic[a] ? (x >= lower) & (x < upper) : (x >= lower) & (x <= upper);
      if (!lanes::all(inside))
        for (int q = 0; q < lanes::width; ++q) {
          if (inside[q]) continue;
          if (periodic[a]) {
            const double period = domain.extent(a);
            x[q] -= period * std::floor((x[q] - lower) / period);
          } else {
            x[q] = detail::reflect_into(x[q], lower, upper);
          }
        }
      lanes::store(px, x, m);
    }
  }
}

/// PSE step (Degond & Mas-Gallic), one explicit Euler step of length dt:
///   Gamma_p += dt (D / eps^2) sum_q (V_p Gamma_q - V_q Gamma_p) eta_eps(x_p - x_q),
/// V_p = exp(log_volume_p) the current volume, eta the PseKernel (second moment 2, so the
/// operator is V_p D lap c + O(eps^2) with c_q = Gamma_q / V_q: V_p Gamma_q - V_q Gamma_p =
/// V_p V_q (c_q - c_p)). Neighbours come from a CellList; along periodic axes the displacement
/// is the minimum image dx - L nearbyint(dx / L), and each neighbour is taken once.
/// Positions and volumes are unchanged; c_p changes by the same amount as the weight's
/// concentration, c_p += Delta Gamma_p / V_p, which is c_p = Gamma_p / V_p whenever
/// c_p V_p = Gamma_p held before the step and otherwise leaves the difference c_p V_p - Gamma_p
/// (the pending correction of `relax`) as it was.
/// Width. PseWidth::uniform: eps = `epsilon` for every pair. PseWidth::volume: `epsilon` is a
/// ratio, eps_p = epsilon V_p^(1/D), and the pair (p, q) uses eps_pq = (eps_p + eps_q) / 2 in
/// both eta and the factor 1 / eps^2:
///   Gamma_p += dt D sum_q (V_p Gamma_q - V_q Gamma_p) eta_{eps_pq}(x_p - x_q) / eps_pq^2.
/// A symmetric width keeps the pair term antisymmetric (with eps_p from p's side and eps_q
/// from q's the two terms would not cancel and mass would not be conserved). The second
/// moment of eta_eps / eps^2 is 2 whatever eps, so for a smooth c the operator is still
/// V_p D lap c + O(eps^2) where the widths vary slowly; where they jump (the edge of a fine
/// lattice) it is consistent only weakly: over a band of about R eps the error at a particle
/// is O(|grad c| / eps), and the diffused field converges (tests: order 1.5). The particles are sorted into width classes
/// (a factor 2 each) with a cell list per class, and p queries class k with the radius
/// R (eps_p + eps_max,k) / 2 >= R eps_pq: every pair in the support is found, and a fine
/// particle scans the cells of fine particles at its own scale, not those of the widest width.
/// Conservation: each pair term is antisymmetric bit for bit (the same products, a - b against
/// b - a, eta(-dx) == eta(dx), and eps_pq has the same bits from both sides since IEEE
/// addition is commutative), so the total changes only by the rounding of the per-particle
/// sums (measured < 1e-15 relative). Gathered per particle in the cell lists' fixed order: the
/// same bits at any thread count. Near a non-periodic wall there are no partners beyond it, so
/// no weight crosses it (a no-flux wall, first-order accurate there).
/// Stability: the new weight is a combination of the old ones with the coefficient
/// 1 - dt D sum_{q != p} V_q eta_pq / eps_pq^2 on Gamma_p and positive ones on its
/// neighbours; the step requires that coefficient to be >= 0 for every particle (positivity,
/// and von Neumann stability on a lattice) and throws ConfigError otherwise. On a quasi-uniform
/// set the sum is below int eta / eps^2 = 4 / eps^2, so D dt / eps^2 <= 1/4 always passes (with
/// volume widths: for the smallest eps_p, as long as the neighbours are no sparser).
/// Periodic axes must be at least twice the support R eps long (R eps_max with volume widths,
/// checked when D dt > 0). Returns the total change of the weights (round-off), as a
/// compensated sum.
/// Scratch space is taken from `work`: once the particle count (and the number of cells over
/// their bounding box, and with volume widths the size of each class) stops growing, a call
/// allocates nothing.
template <int D>
double pse_exchange(ParticleStore<D>& particles, const Box<D>& domain,
                    const std::type_identity_t<std::array<bool, D>>& periodic, double diffusivity, PseWidth width,
                    double epsilon, double dt, PseWorkspace<D>& work) {
  PARTRANS_REQUIRE(diffusivity >= 0 && std::isfinite(diffusivity), ConfigError,
                   fmt::format("pse: diffusivity must be finite and >= 0, got {}", diffusivity));
  PARTRANS_REQUIRE(epsilon > 0 && std::isfinite(epsilon), ConfigError,
                   fmt::format("pse: epsilon must be positive and finite, got {}", epsilon));
  PARTRANS_REQUIRE(dt >= 0 && std::isfinite(dt), ConfigError,
                   fmt::format("pse: time step must be finite and >= 0, got {}", dt));
  const bool uniform = width == PseWidth::uniform;
  const double radius = PseKernel::support * epsilon;
  if (uniform)
    for (int a = 0; a < D; ++a)
      PARTRANS_REQUIRE(!periodic[a] || domain.extent(a) >= 2 * radius, ConfigError,
                       fmt::format("pse: periodic extent along {} ({}) must be at least twice the kernel support ({})",
                                   axis_name(a), domain.extent(a), radius));
  if (diffusivity == 0 || dt == 0 || particles.empty()) return 0;
  const std::size_t np = particles.size();
  auto& volume = work.volume;
  auto& sum = work.sum;
  auto& rate = work.rate;
  volume.resize(np), sum.resize(np), rate.resize(np);  // every entry is written before it is read
  for (std::size_t p = 0; p < np; ++p) volume[p] = std::exp(particles.log_volume[p]);
  const auto n = static_cast<std::ptrdiff_t>(np);
  const detail::PeriodicImages<D> images(periodic);
  double coef = 0;  // the step's factor on sum[p]
  if (uniform) {
    work.cells.rebuild(particles.positions(), 0.5 * radius);
    const CellList<D>& cells = work.cells;
#pragma omp parallel for schedule(dynamic, 256)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      const auto p = static_cast<std::size_t>(i);
      const Vec<D> xp = particles.point(p);
      const double vp = volume[p], gp = particles.weight[p];
      double s = 0, r = 0;
      images.for_each([&](const std::array<int, D>& shift) {
        Vec<D> xs = xp;
        for (int a = 0; a < D; ++a) xs[a] += shift[a] * domain.extent(a);
        cells.for_each_near(xs, radius, [&](std::size_t q) {
          if (q == p) return;
          Vec<D> dx;
          if (!detail::pse_displacement<D>(xp, particles, q, domain, periodic, shift, dx)) return;
          const double eta = PseKernel::value<D>(dx, epsilon);
          if (eta == 0) return;
          s += (vp * particles.weight[q] - volume[q] * gp) * eta;
          r += volume[q] * eta;
        });
      });
      sum[p] = s;
      rate[p] = r;
    }
    coef = dt * diffusivity / (epsilon * epsilon);
  } else {
    // eps_p = epsilon V_p^(1/D), from ln V_p (one exp, no pow of the rounded V_p).
    auto& eps = work.width;
    eps.resize(np);
    double eps_min = INFINITY, eps_max = 0;
    for (std::size_t p = 0; p < np; ++p) {
      eps[p] = epsilon * std::exp(particles.log_volume[p] / D);
      eps_min = std::min(eps_min, eps[p]);
      eps_max = std::max(eps_max, eps[p]);
    }
    PARTRANS_REQUIRE(eps_min > 0 && std::isfinite(eps_max), ConfigError,
                     fmt::format("pse: per-particle widths must be positive and finite, got {} to {}", eps_min,
                                 eps_max));
    for (int a = 0; a < D; ++a)
      PARTRANS_REQUIRE(!periodic[a] || domain.extent(a) >= 2 * PseKernel::support * eps_max, ConfigError,
                       fmt::format("pse: periodic extent along {} ({}) must be at least twice the widest kernel's "
                                   "support ({})",
                                   axis_name(a), domain.extent(a), PseKernel::support * eps_max));
    // Width classes: class k holds eps_p / eps_min in [2^k, 2^(k+1)), the last all beyond.
    constexpr int max_classes = 16;
    auto class_of = [&](std::size_t p) { return std::min(std::ilogb(eps[p] / eps_min), max_classes - 1); };
    int count = 1;
    for (std::size_t p = 0; p < np; ++p) count = std::max(count, class_of(p) + 1);
    auto& classes = work.classes;
    if (classes.size() < std::size_t(count)) classes.resize(std::size_t(count));
    for (int k = 0; k < count; ++k) {
      classes[std::size_t(k)].index.clear();
      for (int a = 0; a < D; ++a) classes[std::size_t(k)].position[a].clear();
      classes[std::size_t(k)].eps_max = 0;
    }
    for (std::size_t p = 0; p < np; ++p) {  // in store order: the cell lists' order is the data's
      auto& c = classes[std::size_t(class_of(p))];
      c.index.push_back(p);
      for (int a = 0; a < D; ++a) c.position[a].push_back(particles.position[a][p]);
      c.eps_max = std::max(c.eps_max, eps[p]);
    }
    for (int k = 0; k < count; ++k) {
      auto& c = classes[std::size_t(k)];
      if (c.index.empty()) continue;  // never queried
      ConstPoints<D> points;
      for (int a = 0; a < D; ++a) points.axis[a] = c.position[a].data();
      points.size = c.index.size();
      c.cells.rebuild(points, 0.5 * PseKernel::support * c.eps_max);
    }
#pragma omp parallel for schedule(dynamic, 256)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      const auto p = static_cast<std::size_t>(i);
      const Vec<D> xp = particles.point(p);
      const double vp = volume[p], gp = particles.weight[p], ep = eps[p];
      double s = 0, r = 0;
      images.for_each([&](const std::array<int, D>& shift) {
        Vec<D> xs = xp;
        for (int a = 0; a < D; ++a) xs[a] += shift[a] * domain.extent(a);
        for (int k = 0; k < count; ++k) {
          const auto& c = classes[std::size_t(k)];
          if (c.index.empty()) continue;
          // R eps_pq <= R (eps_p + eps_max,k) / 2 for every q of the class.
          c.cells.for_each_near(xs, PseKernel::support * (0.5 * (ep + c.eps_max)), [&](std::size_t j) {
            const std::size_t q = c.index[j];
            if (q == p) return;
            Vec<D> dx;
            if (!detail::pse_displacement<D>(xp, particles, q, domain, periodic, shift, dx)) return;
            const double epq = 0.5 * (ep + eps[q]);  // the same bits from q's side
            const double e2 = epq * epq;
            // Most candidates lie beyond the support: rejected without a division (a test on
            // |dx|^2 and eps_pq alone, so the same from both sides).
            double r2 = 0;
            for (int a = 0; a < D; ++a) r2 += dx[a] * dx[a];
            if (!(r2 < PseKernel::support * PseKernel::support * e2)) return;
            const double eta = PseKernel::value<D>(dx, epq);
            if (eta == 0) return;
            const double w = eta / e2;
            s += (vp * particles.weight[q] - volume[q] * gp) * w;
            r += volume[q] * w;
          });
        }
      });
      sum[p] = s;
      rate[p] = r;
    }
    coef = dt * diffusivity;
  }
  std::size_t worst = 0;
  for (std::size_t p = 1; p < np; ++p)
    if (rate[p] > rate[worst]) worst = p;
  if (uniform)
    PARTRANS_REQUIRE(
        coef * rate[worst] <= 1, ConfigError,
        fmt::format("pse: explicit step unstable at particle {} (id {}): D dt / eps^2 sum_q V_q eta = {} > 1; "
                    "reduce dt or increase eps",
                    worst, particles.id[worst], coef * rate[worst]));
  else
    PARTRANS_REQUIRE(coef * rate[worst] <= 1, ConfigError,
                     fmt::format("pse: explicit step unstable at particle {} (id {}, width eps_p = {:.4g}): "
                                 "D dt sum_q V_q eta_pq / eps_pq^2 = {} > 1; reduce dt or increase the width ratio "
                                 "epsilon",
                                 worst, particles.id[worst], work.width[worst], coef * rate[worst]));
  CompensatedSum change;
  for (std::size_t p = 0; p < np; ++p) {
    const double delta = coef * sum[p];
    particles.weight[p] += delta;
    particles.concentration[p] += delta / volume[p];
    change.add(delta);
  }
  return change.value();
}

/// pse_exchange with one width `epsilon` for all particles.
template <int D>
double pse_exchange(ParticleStore<D>& particles, const Box<D>& domain,
                    const std::type_identity_t<std::array<bool, D>>& periodic, double diffusivity, double epsilon,
                    double dt, PseWorkspace<D>& work) {
  return pse_exchange<D>(particles, domain, periodic, diffusivity, PseWidth::uniform, epsilon, dt, work);
}

/// pse_exchange with scratch space of its own, allocated for this call.
template <int D>
double pse_exchange(ParticleStore<D>& particles, const Box<D>& domain,
                    const std::type_identity_t<std::array<bool, D>>& periodic, double diffusivity, PseWidth width,
                    double epsilon, double dt) {
  PseWorkspace<D> work;
  return pse_exchange<D>(particles, domain, periodic, diffusivity, width, epsilon, dt, work);
}

/// pse_exchange with one width and scratch space of its own.
template <int D>
double pse_exchange(ParticleStore<D>& particles, const Box<D>& domain,
                    const std::type_identity_t<std::array<bool, D>>& periodic, double diffusivity, double epsilon,
                    double dt) {
  PseWorkspace<D> work;
  return pse_exchange<D>(particles, domain, periodic, diffusivity, PseWidth::uniform, epsilon, dt, work);
}

/// One diffusion step of length dt with `options` (nothing for DiffusionMethod::none). `step`
/// is the step counter the random walk's normals are drawn for. Returns the total change of
/// the weights: 0 for the random walk, the round-off of the exchange for PSE. PSE takes its
/// scratch space from `work`.
template <int D>
double diffuse(ParticleStore<D>& particles, const Box<D>& domain,
               const std::type_identity_t<std::array<bool, D>>& periodic, const DiffusionOptions& options, double dt,
               std::uint64_t step, PseWorkspace<D>& work) {
  switch (options.method) {
    case DiffusionMethod::none: return 0;
    case DiffusionMethod::random_walk:
      random_walk<D>(particles, domain, periodic, options.diffusivity, dt, options.seed, step);
      return 0;
    case DiffusionMethod::pse:
      return pse_exchange<D>(particles, domain, periodic, options.diffusivity, options.width, options.epsilon, dt,
                             work);
  }
  throw ConfigError("diffuse: unknown diffusion method");
}

/// diffuse with scratch space of its own for PSE, allocated for this call.
template <int D>
double diffuse(ParticleStore<D>& particles, const Box<D>& domain,
               const std::type_identity_t<std::array<bool, D>>& periodic, const DiffusionOptions& options, double dt,
               std::uint64_t step) {
  PseWorkspace<D> work;
  return diffuse<D>(particles, domain, periodic, options, dt, step, work);
}

}  // namespace partrans
