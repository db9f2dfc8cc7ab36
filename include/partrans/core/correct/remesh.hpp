#pragma once
// Remeshing (docs/method.md §3): spread the particle weights onto the particle lattice with
// the M4' kernel and restart from regular particles, one per lattice node that received a
// contribution, with V_p = v_p = h^D. M4' is a partition of unity on the lattice and
// reproduces polynomials up to degree 2, so mass, centre of mass and second moments are kept
// to round-off for particles away from walls. Near a non-periodic face the nodes that fall
// outside the domain are dropped; the mass they would have received is part of the mass
// change that `remesh` returns for the ledger (no one-sided kernel is used at walls).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "partrans/core/error.hpp"
#include "partrans/core/kernels/kernels.hpp"
#include "partrans/core/integrate/mass_ledger.hpp"
#include "partrans/core/particles/particles.hpp"
#include "partrans/core/sources/seeding.hpp"

namespace partrans {

/// The lattice particles are remeshed onto: `shape[a]` cells of side spacing(a) =
/// domain.extent(a) / shape[a] along axis a, one node at the centre of each cell,
///   node (i_0, ..., i_{D-1}) at  domain.lower[a] + (i_a + 1/2) spacing(a),
/// with exactly the arithmetic of `seed_lattice`, so particles seeded over `domain` at the same
/// spacing sit on the nodes. Along a periodic axis node indices wrap with period shape[a]
/// (the period of the domain); along the others nodes outside [0, shape[a]) do not exist.
template <int D>
struct Lattice {
  Box<D> domain{};
  std::array<std::size_t, D> shape{};
  std::array<bool, D> periodic{};

  double spacing(int axis) const { return domain.extent(axis) / double(shape[axis]); }
  /// h^D, the nominal volume of a remeshed particle (product over the axes in axis order).
  double cell_volume() const {
    double v = 1;
    for (int a = 0; a < D; ++a) v *= spacing(a);
    return v;
  }
  double node_coordinate(int axis, std::size_t i) const {
    return domain.lower[axis] + (double(i) + 0.5) * spacing(axis);
  }
  std::size_t node_count() const {
    std::size_t n = 1;
    for (int a = 0; a < D; ++a) n *= shape[a];
    return n;
  }
};

/// The lattice over `domain` whose spacing is as close to `spacing` as an integer number of
/// cells per axis allows: the lattice `seed_lattice(particles, domain, spacing, ...)` seeds.
/// Throws ConfigError if the spacing is not positive or the domain is empty along an axis.
template <int D>
Lattice<D> make_lattice(const Box<D>& domain, double spacing,
                        const std::type_identity_t<std::array<bool, D>>& periodic = {}) {
  PARTRANS_REQUIRE(spacing > 0 && std::isfinite(spacing), ConfigError,
                   fmt::format("remesh: lattice spacing must be positive and finite, got {}", spacing));
  for (int a = 0; a < D; ++a)
    PARTRANS_REQUIRE(domain.extent(a) > 0 && std::isfinite(domain.extent(a)), ConfigError,
                     fmt::format("remesh: domain is empty along {}", axis_name(a)));
  return Lattice<D>{domain, lattice_shape(domain, spacing), periodic};
}

namespace detail {

/// Lattice coordinates within this distance of a node (in units of the spacing) are taken to
/// be on it, so that particles seeded on the lattice are reproduced exactly whatever the
/// rounding of their coordinates. Shifts a particle by at most 1e-10 h.
inline constexpr double remesh_snap = 1e-10;

/// M4' weights along one axis: nodes first, ..., first + 3 receive w[0..3] of a particle at
/// lattice coordinate s (node i at s = i). The weights sum to 1 up to round-off; on a node
/// they are exactly (0, 1, 0, 0).
struct RemeshStencil {
  std::int64_t first = 0;
  std::array<double, 4> w{};
};

inline RemeshStencil m4prime_stencil(double s) {
  const double nearest = std::nearbyint(s);
  if (std::abs(s - nearest) <= remesh_snap) s = nearest;
  const double base = std::floor(s);
  const double r = s - base;  // in [0, 1)
  using K = M4PrimeKernel;
  return {static_cast<std::int64_t>(base) - 1, {K::profile(1 + r), K::profile(r), K::profile(1 - r), K::profile(2 - r)}};
}

/// Lattice coordinate of x along `axis`, wrapped into [0, n] on a periodic axis. Returns
/// false when the particle touches no node of a non-periodic axis (it lies more than two
/// cells outside the domain).
template <int D>
bool lattice_coordinate(const Lattice<D>& lattice, int axis, double x, double& s) {
  const double n = double(lattice.shape[axis]);
  s = (x - lattice.domain.lower[axis]) / lattice.spacing(axis) - 0.5;
  if (lattice.periodic[axis]) {
    if (!(s >= 0 && s < n)) s -= n * std::floor(s / n);
    return true;
  }
  return s >= -3 && s <= n + 2;
}

/// Node index along `axis` of the raw stencil index i: wrapped on a periodic axis, -1 when
/// outside a non-periodic one.
template <int D>
std::int64_t lattice_index(const Lattice<D>& lattice, int axis, std::int64_t i) {
  const auto n = static_cast<std::int64_t>(lattice.shape[axis]);
  if (lattice.periodic[axis]) return ((i % n) + n) % n;
  return i >= 0 && i < n ? i : -1;
}

/// Empties every array of `ps`, keeping their capacity (next_id is left as it is).
template <int D>
void clear_arrays(ParticleStore<D>& ps) {
  // a member added to ParticleStore must be cleared here too (and carried by remesh)
  static_assert(sizeof(ParticleStore<D>) == (D + 5) * sizeof(std::vector<double>) + sizeof(std::uint64_t));
  for (auto& x : ps.position) x.clear();
  ps.nominal_volume.clear();
  ps.log_volume.clear();
  ps.concentration.clear();
  ps.weight.clear();
  ps.id.clear();
}

}  // namespace detail

/// Scratch space of remesh, kept by the caller between calls so that they reuse it: the
/// gather's arrays, and `spare`, the store the new particles are written into, which is then
/// swapped with the caller's (so the old particles' arrays receive the next remeshing).
template <int D>
struct RemeshWorkspace {
  std::vector<std::int64_t> bucket;
  std::vector<std::size_t> start, order, fill;
  std::vector<double> mass;
  std::vector<char> touched;
  ParticleStore<D> spare;
};

/// Replaces `particles` by one particle per lattice node that received a nonzero M4' kernel
/// weight from some particle (also when the weights brought there sum to zero: a c = 0
/// particle leaves c = 0 particles, which rsf needs). Node weight
///   Gamma_node = sum_p Gamma_p prod_a M4'((x_node,a - x_p,a) / h_a),
/// nominal and current volume h^D (log_volume = ln h^D), concentration Gamma_node / h^D, new
/// ids from particles.next_id on. The new particles are ordered by node linear index, x
/// fastest. Contributions to nodes outside a non-periodic face are dropped.
///
/// Returns the mass change, (mass after) - (mass before), as a compensated sum: round-off
/// for particles more than 1.5 h inside the walls, minus the dropped mass otherwise. The
/// caller books it in `ledger.remesh`.
///
/// Determinism: each node's sum is gathered by the one thread that owns its plane of the
/// slowest axis, over the particles in a fixed order (by their first stencil plane, then store
/// order), without atomics; the result is the same bits at any thread count. Reordering the
/// particles changes it by round-off only.
///
/// Memory: a dense array of doubles over the bounding box of the touched nodes. The scratch
/// space and the new store are taken from `work`: once the particle count and that bounding
/// box stop growing, a call allocates nothing.
/// Throws InputError if a position is not finite, ConfigError for an empty lattice.
template <int D>
double remesh(ParticleStore<D>& particles, const Lattice<D>& lattice, RemeshWorkspace<D>& work) {
  for (int a = 0; a < D; ++a) {
    PARTRANS_REQUIRE(lattice.shape[a] > 0, ConfigError,
                     fmt::format("remesh: lattice has no cells along {}", axis_name(a)));
    PARTRANS_REQUIRE(lattice.domain.extent(a) > 0 && std::isfinite(lattice.domain.extent(a)), ConfigError,
                     fmt::format("remesh: lattice domain is empty along {}", axis_name(a)));
  }
  constexpr int slow = D - 1;  // the axis whose planes are gathered in parallel
  const std::size_t n = particles.size();
  const auto np = static_cast<std::ptrdiff_t>(n);

  // 1. Per particle: the bucket of its first stencil plane along the slow axis (-1: touches
  //    nothing) and the bounding box of the in-domain nodes with a nonzero weight.
  const auto shape_slow = static_cast<std::int64_t>(lattice.shape[slow]);
  // stencil starts: wrapped into [0, n) on a periodic axis, in [-4, n + 1] between walls
  const std::int64_t bucket_offset = lattice.periodic[slow] ? 0 : 4;
  const std::int64_t buckets = lattice.periodic[slow] ? shape_slow : shape_slow + 6;
  auto& bucket = work.bucket;
  bucket.assign(n, -1);
  std::int64_t lo[D], hi[D];
  for (int a = 0; a < D; ++a) lo[a] = std::numeric_limits<std::int64_t>::max(), hi[a] = -1;
  std::ptrdiff_t bad = np;  // first particle with a non-finite position
#pragma omp parallel for schedule(static) reduction(min : lo[:D], bad) reduction(max : hi[:D])
  for (std::ptrdiff_t p = 0; p < np; ++p) {
    std::array<detail::RemeshStencil, D> st;
    bool inside = true;
    for (int a = 0; a < D; ++a) {
      const double x = particles.position[a][p];
      if (!std::isfinite(x)) {
        bad = std::min(bad, p);
        inside = false;
        break;
      }
      double s;
      if (!detail::lattice_coordinate(lattice, a, x, s)) {
        inside = false;
        break;
      }
      st[a] = detail::m4prime_stencil(s);
    }
    if (!inside) continue;
    std::array<std::int64_t, D> plo, phi;
    for (int a = 0; a < D && inside; ++a) {
      plo[a] = std::numeric_limits<std::int64_t>::max(), phi[a] = -1;
      for (int o = 0; o < 4; ++o) {
        const std::int64_t i = detail::lattice_index(lattice, a, st[a].first + o);
        if (i < 0 || st[a].w[o] == 0) continue;
        plo[a] = std::min(plo[a], i);
        phi[a] = std::max(phi[a], i);
      }
      inside = phi[a] >= 0;
    }
    if (!inside) continue;  // every node it touches is outside a wall
    for (int a = 0; a < D; ++a) lo[a] = std::min(lo[a], plo[a]), hi[a] = std::max(hi[a], phi[a]);
    const std::int64_t f = st[slow].first;
    bucket[p] = lattice.periodic[slow] ? detail::lattice_index(lattice, slow, f) : f + bucket_offset;
  }
  if (bad < np)
    throw InputError(fmt::format("remesh: particle {} (id {}) has a non-finite position; expected finite coordinates",
                                 bad, particles.id[bad]));

  CompensatedSum change;
  for (std::size_t p = 0; p < n; ++p) change.add(-particles.weight[p]);

  ParticleStore<D>& out = work.spare;
  detail::clear_arrays(out);
  out.next_id = particles.next_id;
  if (hi[0] < 0) {  // no particle touches a node in the domain
    std::swap(particles, out);
    return change.value();
  }

  // 2. Particles listed by bucket, in store order inside a bucket (stable counting sort).
  auto& start = work.start;
  start.assign(static_cast<std::size_t>(buckets) + 1, 0);
  for (std::size_t p = 0; p < n; ++p)
    if (bucket[p] >= 0) ++start[static_cast<std::size_t>(bucket[p]) + 1];
  for (std::size_t b = 0; b < static_cast<std::size_t>(buckets); ++b) start[b + 1] += start[b];
  auto& order = work.order;
  order.resize(start.back());  // every entry is written below
  {
    auto& fill = work.fill;
    fill.assign(start.begin(), start.end() - 1);
    for (std::size_t p = 0; p < n; ++p)
      if (bucket[p] >= 0) order[fill[static_cast<std::size_t>(bucket[p])]++] = p;
  }

  // 3. Gather plane by plane of the slow axis over the bounding box [lo, hi], x fastest.
  std::array<std::size_t, D> extent{}, stride{};
  std::size_t cells = 1;
  for (int a = 0; a < D; ++a) {
    extent[a] = static_cast<std::size_t>(hi[a] - lo[a] + 1);
    stride[a] = cells;
    cells *= extent[a];
  }
  auto& mass = work.mass;
  auto& touched = work.touched;
  mass.assign(cells, 0.0);
  touched.assign(cells, 0);
  constexpr int combos = 1 << (2 * (D - 1));  // 4^(D-1) nodes of a plane's stencil
  const std::int64_t k_lo = lo[slow], k_hi = hi[slow];
#pragma omp parallel for schedule(dynamic, 1)
  for (std::int64_t k = k_lo; k <= k_hi; ++k) {
    const std::size_t plane = static_cast<std::size_t>(k - k_lo) * stride[slow];
    for (int o = 0; o < 4; ++o) {
      // particles whose stencil starts at plane k - o reach plane k with their weight w[o]
      const std::int64_t first = k - o;
      const std::int64_t b = lattice.periodic[slow] ? detail::lattice_index(lattice, slow, first)
                                                    : first + bucket_offset;
      const auto bu = static_cast<std::size_t>(b);
      for (std::size_t q = start[bu]; q < start[bu + 1]; ++q) {
        const std::size_t p = order[q];
        std::array<detail::RemeshStencil, D> st;
        for (int a = 0; a < D; ++a) {
          double s;
          detail::lattice_coordinate(lattice, a, particles.position[a][p], s);
          st[a] = detail::m4prime_stencil(s);
        }
        const double ws = st[slow].w[o];
        if (ws == 0) continue;
        const double gamma = particles.weight[p];
        for (int c = 0; c < combos; ++c) {
          double w = ws;
          std::size_t cell = plane;
          bool in = true;
          for (int a = 0, rest = c; a < slow; ++a, rest >>= 2) {
            const int oa = rest & 3;
            const std::int64_t i = detail::lattice_index(lattice, a, st[a].first + oa);
            if (i < 0 || st[a].w[oa] == 0) {  // beyond a wall, or not in the stencil
              in = false;
              break;
            }
            w *= st[a].w[oa];
            cell += static_cast<std::size_t>(i - lo[a]) * stride[a];  // i in [lo, hi]
          }
          if (!in) continue;
          mass[cell] += gamma * w;
          touched[cell] = 1;
        }
      }
    }
  }

  // 4. One particle per touched node, in linear order.
  const std::size_t count = static_cast<std::size_t>(std::count(touched.begin(), touched.end(), char(1)));
  out.reserve(count);
  const double volume = lattice.cell_volume();
  const double log_volume = std::log(volume);
  for (std::size_t cell = 0; cell < cells; ++cell) {
    if (!touched[cell]) continue;
    std::size_t rest = cell;
    for (int a = 0; a < D; ++a) {
      const auto i = static_cast<std::size_t>(lo[a]) + rest % extent[a];
      rest /= extent[a];
      out.position[a].push_back(lattice.node_coordinate(a, i));
    }
    out.nominal_volume.push_back(volume);
    out.log_volume.push_back(log_volume);
    out.concentration.push_back(mass[cell] / volume);
    out.weight.push_back(mass[cell]);
    out.id.push_back(out.next_id++);
    change.add(mass[cell]);
  }
  std::swap(particles, out);
  return change.value();
}

/// remesh with scratch space and a new store of its own, allocated for this call.
template <int D>
double remesh(ParticleStore<D>& particles, const Lattice<D>& lattice) {
  RemeshWorkspace<D> work;
  return remesh<D>(particles, lattice, work);
}

}  // namespace partrans
