#pragma once
// A gridded velocity field degraded the way a PIV measurement degrades the true motion, to
// see what the corrections do on a measured-like field (docs/case-file.md, "Synthetic PIV"):
//   - window_average: the interrogation window, a centred top-hat over `width` spacings
//     (PIV returns the mean displacement of the particles in each window);
//   - keep_every: the vector spacing, every stride-th node (windows overlap by less than
//     their size, so the vectors are coarser than the field);
//   - draw_missing: the spurious vectors a validation removed, drawn per snapshot and node
//     from a counter-based hash, for the holes of invalid_data.hpp (fill_missing fills them).
// The noise of each vector is add_noise (perturbations.hpp), applied between the window and
// the stride. This models what PIV does to the field, not how: there are no particle
// images, no cross-correlation and no peak locking.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "partrans/core/error.hpp"
#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/field/invalid_data.hpp"
#include "partrans/core/grid/grid.hpp"

namespace partrans {

namespace detail {

/// SplitMix64's finaliser: a bijection of 64-bit words whose output bits each depend on
/// every input bit.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/// A uniform number in [0, 1) that depends only on (seed, snapshot, node): no generator
/// state, so the draw of one node does not depend on the order or the thread of the others.
inline double hash_uniform(std::uint64_t seed, std::uint64_t snapshot, std::uint64_t node) {
  const std::uint64_t h = mix64(mix64(mix64(seed) ^ snapshot) ^ node);
  return double(h >> 11) * 0x1p-53;
}

/// The node a periodic axis's last node repeats (node n-1 is node 0 a period on), so that
/// both get one value.
template <int D>
std::size_t canonical_node(const Grid<D>& grid, std::size_t node, const std::array<bool, D>& periodic) {
  auto ijk = grid.multi_index(node);
  for (int a = 0; a < D; ++a)
    if (periodic[a] && ijk[a] + 1 == grid.shape(a)) ijk[a] = 0;
  return grid.linear_index(ijk);
}

}  // namespace detail

/// Replaces every snapshot's values by their top-hat average of width `width` grid spacings
/// along each axis in turn (separable): an odd width averages `width` nodes with equal
/// weights, an even one `width + 1` nodes with half weights at the two ends, so that the
/// window is centred for either parity and never shifts the field (unlike add_noise's
/// `window`). Near a face the window is truncated and its weights renormalised (a linear
/// field is then no longer reproduced within width/2 nodes of the face); along a periodic
/// axis (node n-1 repeating node 0) it wraps. Widths count nodes: on a rectilinear axis the
/// weights are per node, not per length. Thread-count independent: each value is one sum in
/// a fixed order. width 1 leaves the values as they are.
template <int D>
void window_average(const Grid<D>& grid, std::vector<Snapshot>& snapshots, std::size_t width,
                    const std::array<bool, D>& periodic = {}) {
  PARTRANS_REQUIRE(width >= 1, ConfigError, "window_average: expected a width of at least 1");
  if (width == 1) return;
  const std::size_t nodes = grid.node_count();
  const auto half = static_cast<std::ptrdiff_t>(width / 2);
  const bool even = width % 2 == 0;
  std::vector<double> out;
  for (auto& snap : snapshots) {
    PARTRANS_REQUIRE(snap.values.size() == nodes * D, InputError,
                     fmt::format("window_average: {} values, expected {} ({} nodes x {})", snap.values.size(),
                                 nodes * D, nodes, D));
    out.resize(snap.values.size());
    for (int a = 0; a < D; ++a) {
      std::size_t stride = 1;
      for (int b = 0; b < a; ++b) stride *= grid.shape(b);
      const auto n = static_cast<std::ptrdiff_t>(grid.shape(a));
      const std::ptrdiff_t period = n - 1;  // distinct nodes of a periodic axis
      const double* v = snap.values.data();
      double* o = out.data();
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t node = 0; node < static_cast<std::ptrdiff_t>(nodes); ++node) {
        const auto i = static_cast<std::ptrdiff_t>((std::size_t(node) / stride) % std::size_t(n));
        const std::ptrdiff_t row = node - i * static_cast<std::ptrdiff_t>(stride);
        double acc[D] = {}, weights = 0;
        for (std::ptrdiff_t k = -half; k <= half; ++k) {
          std::ptrdiff_t j = i + k;
          if (periodic[a]) {
            j = ((j % period) + period) % period;
          } else if (j < 0 || j >= n) {
            continue;
          }
          const double w = even && (k == -half || k == half) ? 0.5 : 1.0;
          const double* vj = v + (row + j * static_cast<std::ptrdiff_t>(stride)) * D;
          for (int c = 0; c < D; ++c) acc[c] += w * vj[c];
          weights += w;
        }
        for (int c = 0; c < D; ++c) o[node * D + c] = acc[c] / weights;
      }
      snap.values.swap(out);
    }
  }
}

/// The grid of every stride-th node (nodes 0, s, 2s, ... along each axis): the domain ends at
/// the last kept node, up to s - 1 spacings short of the original upper face. A uniform axis
/// stays uniform (Axis::uniform from the first to the last kept node, so the coordinates
/// agree with the kept ones to round-off), a rectilinear one keeps its coordinates. A
/// ConfigError if fewer than 2 nodes would remain along an axis, or if a periodic axis's
/// n - 1 cells are not a multiple of s (the kept nodes would not repeat with the period).
template <int D>
Grid<D> strided_grid(const Grid<D>& grid, std::size_t stride, const std::array<bool, D>& periodic = {}) {
  PARTRANS_REQUIRE(stride >= 1, ConfigError, "keep_every: expected a stride of at least 1");
  std::array<Axis, D> axes;
  for (int a = 0; a < D; ++a) {
    const Axis& axis = grid.axis(a);
    const std::size_t n = axis.size(), kept = (n - 1) / stride + 1;
    PARTRANS_REQUIRE(kept >= 2, ConfigError,
                     fmt::format("keep_every: a stride of {} leaves {} of the {} nodes along {}; expected at least 2",
                                 stride, kept, n, axis_name(a)));
    PARTRANS_REQUIRE(!periodic[a] || (n - 1) % stride == 0, ConfigError,
                     fmt::format("keep_every: the periodic axis {} has {} cells per period, not a multiple of {}: "
                                 "the kept nodes would not repeat with the period (a stride dividing {} keeps it)",
                                 axis_name(a), n - 1, stride, n - 1));
    const double last = axis.node((kept - 1) * stride);
    if (axis.is_uniform()) {
      axes[a] = Axis::uniform(axis.first(), last, kept);
    } else {
      std::vector<double> nodes(kept);
      for (std::size_t i = 0; i < kept; ++i) nodes[i] = axis.node(i * stride);
      axes[a] = Axis::from_nodes(std::move(nodes));
    }
  }
  return Grid<D>(std::move(axes));
}

/// A field on its strided grid: the snapshots' values and the validity (empty: all valid).
template <int D>
struct StridedField {
  Grid<D> grid;
  std::vector<Snapshot> snapshots;
  ValidityMask valid;
};

/// The values (and validity mask, if not empty) at every stride-th node of `grid` (see
/// strided_grid for the grid and its errors).
template <int D>
StridedField<D> keep_every(const Grid<D>& grid, const std::vector<Snapshot>& snapshots, std::size_t stride,
                           const std::array<bool, D>& periodic = {}, const ValidityMask& valid = {}) {
  StridedField<D> out{strided_grid<D>(grid, stride, periodic), {}, {}};
  const std::size_t kept = out.grid.node_count();
  // Source node of each kept node.
  std::vector<std::size_t> source(kept);
  for (std::size_t node = 0; node < kept; ++node) {
    auto ijk = out.grid.multi_index(node);
    for (int a = 0; a < D; ++a) ijk[a] *= stride;
    source[node] = grid.linear_index(ijk);
  }
  for (const auto& snap : snapshots) {
    Snapshot s{snap.time, std::vector<double>(kept * D)};
    for (std::size_t node = 0; node < kept; ++node)
      for (int c = 0; c < D; ++c) s.values[node * D + c] = snap.values[source[node] * D + c];
    out.snapshots.push_back(std::move(s));
  }
  if (!valid.empty()) {
    out.valid.resize(kept);
    for (std::size_t node = 0; node < kept; ++node) out.valid[node] = valid[source[node]];
  }
  return out;
}

/// The vectors of snapshot `snapshot` that a PIV validation lost: 0 at each node whose
/// hash_uniform(seed, snapshot, node) is below `fraction` (each node independently, so the
/// count is binomial about fraction x nodes), 1 elsewhere. Reproducible on any platform and
/// for any thread count, and another snapshot or seed draws other nodes. Along a periodic
/// axis the last node is drawn as the node 0 it repeats.
template <int D>
ValidityMask draw_missing(const Grid<D>& grid, double fraction, std::uint64_t seed, std::size_t snapshot,
                          const std::array<bool, D>& periodic = {}) {
  PARTRANS_REQUIRE(fraction >= 0 && fraction < 1, ConfigError,
                   fmt::format("draw_missing: expected a fraction in [0, 1), got {}", fraction));
  const std::size_t nodes = grid.node_count();
  ValidityMask valid(nodes, 1);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t node = 0; node < static_cast<std::ptrdiff_t>(nodes); ++node) {
    const std::size_t canonical = detail::canonical_node<D>(grid, std::size_t(node), periodic);
    valid[std::size_t(node)] = detail::hash_uniform(seed, snapshot, canonical) < fraction ? 0 : 1;
  }
  return valid;
}

/// Loses the vectors draw_missing draws in each snapshot (seed, snapshot index) and fills
/// them from their neighbours (fill_invalid, snapshot by snapshot, since each loses other
/// nodes); along a periodic axis the repeated last node then takes node 0's filled value.
/// Returns the number of vectors lost over all snapshots. `origin` names the data in messages.
template <int D>
std::size_t fill_missing(const Grid<D>& grid, std::vector<Snapshot>& snapshots, double fraction, std::uint64_t seed,
                         const std::array<bool, D>& periodic, const std::string& origin) {
  std::size_t lost = 0;
  for (std::size_t s = 0; s < snapshots.size(); ++s) {
    const ValidityMask valid = draw_missing<D>(grid, fraction, seed, s, periodic);
    const auto holes = static_cast<std::size_t>(std::count(valid.begin(), valid.end(), 0));
    if (holes == 0) continue;
    lost += holes;
    std::vector<Snapshot> one{std::move(snapshots[s])};
    fill_invalid<D>(grid, one, valid, origin);
    snapshots[s] = std::move(one.front());
    auto& v = snapshots[s].values;
    for (std::size_t node = 0; node < grid.node_count(); ++node) {
      const std::size_t canonical = detail::canonical_node<D>(grid, node, periodic);
      if (canonical != node && !valid[node])
        for (int c = 0; c < D; ++c) v[node * D + c] = v[canonical * D + c];
    }
  }
  return lost;
}

}  // namespace partrans
