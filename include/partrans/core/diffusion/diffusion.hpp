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
//                one explicit Euler step of length dt, eta the PseKernel below.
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

struct DiffusionOptions {
  DiffusionMethod method = DiffusionMethod::none;
  double diffusivity = 0;     ///< D (length^2 / time), >= 0
  std::uint64_t seed = 1;     ///< random walk: seed of the counter-based normals
  double epsilon = 0;         ///< PSE: smoothing length eps (length), > 0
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

/// Scratch space of pse_exchange, kept by the caller between calls so that they reuse it.
template <int D>
struct PseWorkspace {
  std::vector<double> volume, sum, rate;  // V_p, the exchange sum and the stability rate of p
  CellList<D> cells;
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
/// Conservation: each pair term is antisymmetric bit for bit (the same products, a - b against
/// b - a, eta(-dx) == eta(dx)), so the total changes only by the rounding of the per-particle
/// sums (measured < 1e-15 relative). Gathered per particle in the cell list's fixed order: the
/// same bits at any thread count. Near a non-periodic wall there are no partners beyond it, so
/// no weight crosses it (a no-flux wall, first-order accurate there).
/// Stability: the new weight is a combination of the old ones with the coefficient
/// 1 - dt D / eps^2 sum_{q != p} V_q eta_eps(x_p - x_q) on Gamma_p and positive ones on its
/// neighbours; the step requires that coefficient to be >= 0 for every particle (positivity,
/// and von Neumann stability on a lattice) and throws ConfigError otherwise. On a quasi-uniform
/// set the sum is below int eta = 4, so D dt / eps^2 <= 1/4 always passes.
/// Periodic axes must be at least twice the support R eps long. Returns the total change of
/// the weights (round-off), as a compensated sum.
/// Scratch space is taken from `work`: once the particle count (and the number of cells over
/// their bounding box) stops growing, a call allocates nothing.
template <int D>
double pse_exchange(ParticleStore<D>& particles, const Box<D>& domain,
                    const std::type_identity_t<std::array<bool, D>>& periodic, double diffusivity, double epsilon,
                    double dt, PseWorkspace<D>& work) {
  PARTRANS_REQUIRE(diffusivity >= 0 && std::isfinite(diffusivity), ConfigError,
                   fmt::format("pse: diffusivity must be finite and >= 0, got {}", diffusivity));
  PARTRANS_REQUIRE(epsilon > 0 && std::isfinite(epsilon), ConfigError,
                   fmt::format("pse: epsilon must be positive and finite, got {}", epsilon));
  PARTRANS_REQUIRE(dt >= 0 && std::isfinite(dt), ConfigError,
                   fmt::format("pse: time step must be finite and >= 0, got {}", dt));
  const double radius = PseKernel::support * epsilon;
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
  work.cells.rebuild(particles.positions(), 0.5 * radius);
  const CellList<D>& cells = work.cells;
  const auto n = static_cast<std::ptrdiff_t>(np);
  const detail::PeriodicImages<D> images(periodic);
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
        for (int a = 0; a < D; ++a) {
          dx[a] = xp[a] - particles.position[a][q];
          if (periodic[a]) {
            const double L = domain.extent(a);
            const double k = std::nearbyint(dx[a] / L);
            if (-k != shift[a]) return;  // this image is taken in another query
            dx[a] -= L * k;
          }
        }
        const double eta = PseKernel::value<D>(dx, epsilon);
        if (eta == 0) return;
        s += (vp * particles.weight[q] - volume[q] * gp) * eta;
        r += volume[q] * eta;
      });
    });
    sum[p] = s;
    rate[p] = r;
  }
  const double coef = dt * diffusivity / (epsilon * epsilon);
  std::size_t worst = 0;
  for (std::size_t p = 1; p < np; ++p)
    if (rate[p] > rate[worst]) worst = p;
  PARTRANS_REQUIRE(coef * rate[worst] <= 1, ConfigError,
                   fmt::format("pse: explicit step unstable at particle {} (id {}): D dt / eps^2 sum_q V_q eta = {} > 1; "
                               "reduce dt or increase eps",
                               worst, particles.id[worst], coef * rate[worst]));
  CompensatedSum change;
  for (std::size_t p = 0; p < np; ++p) {
    const double delta = coef * sum[p];
    particles.weight[p] += delta;
    particles.concentration[p] += delta / volume[p];
    change.add(delta);
  }
  return change.value();
}

/// pse_exchange with scratch space of its own, allocated for this call.
template <int D>
double pse_exchange(ParticleStore<D>& particles, const Box<D>& domain,
                    const std::type_identity_t<std::array<bool, D>>& periodic, double diffusivity, double epsilon,
                    double dt) {
  PseWorkspace<D> work;
  return pse_exchange<D>(particles, domain, periodic, diffusivity, epsilon, dt, work);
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
      return pse_exchange<D>(particles, domain, periodic, options.diffusivity, options.epsilon, dt, work);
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
