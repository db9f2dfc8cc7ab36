#pragma once
// Kernel sums onto the nodes of a tensor grid by scattering from the particles:
//   num[i] = sum_p a(p) zeta(x_i - x_p),   den[i] = sum_p b(p) zeta(x_i - x_p).
// Each particle visits only the box of nodes around it that its support can reach, with the
// kernel evaluated along contiguous rows of nodes (radial kernels in vector lanes, lanes.hpp),
// instead of every target searching the particles of its neighbouring cells.
//
// Threads never write the same node at the same time, and every node receives its terms in
// the same order whatever the thread count: the grid is cut into tiles at least as wide as a
// particle's box, each particle (or periodic image) is listed with the tile of its box's
// first node, and the tiles are processed in 2^D colour sweeps (tile index parities), so
// that two tiles of one colour are a whole tile apart and their boxes cannot overlap. Inside
// a tile, particles go in store order. The order of the terms is not that of the gather in
// reconstruction.hpp, so the sums agree with it to round-off, not bit for bit; each term,
// zeta(x_i - x_p) times a(p), has the same bits.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include <omp.h>

#include "partrans/core/grid/grid.hpp"
#include "partrans/core/detail/lanes.hpp"
#include "partrans/core/particles/particles.hpp"
#include "partrans/core/detail/scratch_array.hpp"

namespace partrans {

namespace detail {

/// The searches of a particle's box along one axis: the first node at or above a coordinate
/// and the last one at or below it, exactly (std::lower_bound and std::upper_bound - 1 over
/// the node coordinates). On a uniform axis a first guess from a product by the inverse
/// spacing is settled on the coordinates themselves, one comparison on either side when the
/// guess is right, so that the guess's rounding never changes the answer.
class NodeSearch {
 public:
  explicit NodeSearch(const Axis& axis)
      : x_(axis.nodes().data()),
        n_(static_cast<std::ptrdiff_t>(axis.nodes().size())),
        inverse_spacing_(axis.is_uniform() ? 1 / axis.spacing() : 0.0),
        uniform_(axis.is_uniform()) {}

  /// The first node i with x_i >= lo; the node count when there is none.
  std::ptrdiff_t first_at_least(double lo) const {
    if (!(lo > x_[0])) return 0;
    if (lo > x_[n_ - 1]) return n_;
    if (!uniform_) return std::lower_bound(x_, x_ + n_, lo) - x_;
    std::ptrdiff_t i = guess(std::ceil((lo - x_[0]) * inverse_spacing_));
    while (i > 0 && x_[i - 1] >= lo) --i;
    while (x_[i] < lo) ++i;  // stops at the last node at the latest
    return i;
  }

  /// The last node i with x_i <= hi; -1 when there is none.
  std::ptrdiff_t last_at_most(double hi) const {
    if (hi < x_[0]) return -1;
    if (!(hi < x_[n_ - 1])) return n_ - 1;
    if (!uniform_) return std::upper_bound(x_, x_ + n_, hi) - x_ - 1;
    std::ptrdiff_t i = guess(std::floor((hi - x_[0]) * inverse_spacing_));
    while (i < n_ - 1 && x_[i + 1] <= hi) ++i;
    while (x_[i] > hi) --i;  // stops at the first node at the latest
    return i;
  }

 private:
  std::ptrdiff_t guess(double index) const {  // inside the axis, and a valid integer
    return static_cast<std::ptrdiff_t>(std::clamp(index, 0.0, double(n_ - 1)));
  }
  const double* x_;
  std::ptrdiff_t n_;
  double inverse_spacing_;
  bool uniform_;
};

/// Indices [first, last] of the nodes of `axis` in [lo, hi]; first > last when there are none.
inline std::pair<std::ptrdiff_t, std::ptrdiff_t> nodes_between(const Axis& axis, double lo, double hi) {
  const NodeSearch search(axis);
  return {search.first_at_least(lo), search.last_at_most(hi)};
}

/// The largest number of nodes of `axis` inside any interval of length `width`.
inline std::size_t most_nodes_within(const Axis& axis, double width) {
  const auto& x = axis.nodes();
  std::size_t most = 1;
  for (std::size_t i = 0, j = 0; i < x.size(); ++i) {
    j = std::max(j, i);
    while (j + 1 < x.size() && x[j + 1] - x[i] <= width) ++j;
    most = std::max(most, j - i + 1);
  }
  return most;
}

/// v holding n zeros: zeroed in place by the threads when it already has n values (no
/// allocation, no page faults), else allocated.
inline void zeroed(std::vector<double>& v, std::size_t n) {
  if (v.size() != n) {
    v.assign(n, 0.0);
    return;
  }
  double* p = v.data();
  const auto m = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < m; ++i) p[i] = 0.0;
}

/// scatter_to_grid, and scatter_numerator_to_grid without `den` (WithDen false).
template <int D, class K, bool WithDen, class A, class B>
void scatter(const ParticleStore<D>& particles, const Grid<D>& grid, double eps, const std::array<bool, 3>& periodic,
             const std::array<double, 3>& period, A&& a, B&& b, std::vector<double>& num, std::vector<double>* den) {
  zeroed(num, grid.node_count());
  if constexpr (WithDen) zeroed(*den, grid.node_count());
  // Boxes are widened by a relative 1e-12 so that no node the kernel's own test would accept
  // is missed by rounding; nodes outside the support add an exact zero.
  const double reach = K::support * eps * (1 + 1e-12);

  std::array<std::size_t, D> shape{}, tile{}, tiles{};
  for (int d = 0; d < D; ++d) {
    shape[d] = grid.shape(d);
    tile[d] = std::max<std::size_t>(detail::most_nodes_within(grid.axis(d), 2 * reach), 4);
    tiles[d] = (shape[d] + tile[d] - 1) / tile[d];
  }
  std::size_t tile_count = 1;
  for (int d = 0; d < D; ++d) tile_count *= tiles[d];

  std::array<const double*, D> node{};
  for (int d = 0; d < D; ++d) node[d] = grid.axis(d).nodes().data();

  // Periodic images: shift s in {-1, 0, 1} along each periodic axis, 3^P combinations.
  int images = 1;
  std::array<int, D> image_stride{};
  for (int d = 0; d < D; ++d) {
    image_stride[d] = images;
    if (periodic[d]) images *= 3;
  }
  auto image_point = [&](std::size_t p, int image) {
    Vec<D> x;
    for (int d = 0; d < D; ++d) {
      x[d] = particles.position[d][p];
      if (periodic[d]) x[d] -= double((image / image_stride[d]) % 3 - 1) * period[d];
    }
    return x;
  };
  // The node box of a point, [first, last] along each axis; the listing passes need only the
  // tile of its first node, and whether any node is in reach (false: none).
  std::array<NodeSearch, D> search = [&]<std::size_t... Axes>(std::index_sequence<Axes...>) {
    return std::array<NodeSearch, D>{NodeSearch(grid.axis(Axes))...};
  }(std::make_index_sequence<D>{});
  std::array<std::vector<std::size_t>, D> tile_of_node;  // i / tile[d], without a division
  for (int d = 0; d < D; ++d) {
    tile_of_node[d].resize(shape[d]);
    for (std::size_t i = 0; i < shape[d]; ++i) tile_of_node[d][i] = i / tile[d];
  }
  auto tile_of = [&](const Vec<D>& x, std::size_t& tile_index) {
    tile_index = 0;
    for (int d = D - 1; d >= 0; --d) {
      const std::ptrdiff_t first = search[d].first_at_least(x[d] - reach);
      if (first == std::ptrdiff_t(shape[d]) || node[d][first] > x[d] + reach) return false;
      tile_index = tile_index * tiles[d] + tile_of_node[d][std::size_t(first)];
    }
    return true;
  };
  auto box_of = [&](const Vec<D>& x, std::array<std::ptrdiff_t, D>& first, std::array<std::ptrdiff_t, D>& last) {
    for (int d = 0; d < D; ++d) {
      first[d] = search[d].first_at_least(x[d] - reach);
      last[d] = search[d].last_at_most(x[d] + reach);
    }
  };

  // Entries (particle * images + image) listed tile by tile, in store order inside a tile:
  // a counting sort over contiguous chunks of particles, one chunk per thread. Each chunk
  // counts in a row of its own (chunk_first[c * tile_count + t]): counters of two chunks side
  // by side would share cache lines that both threads write.
  const std::size_t n = particles.size();
  const int chunks = std::max(1, std::min<int>(omp_get_max_threads(), static_cast<int>(n / 4096) + 1));
  std::vector<std::size_t> chunk_first(static_cast<std::size_t>(chunks) * tile_count, 0);
  auto chunk_range = [&](int c) {
    return std::pair<std::size_t, std::size_t>{n * std::size_t(c) / std::size_t(chunks),
                                               n * std::size_t(c + 1) / std::size_t(chunks)};
  };
  auto for_each_entry = [&](int c, auto&& f) {
    const auto [p0, p1] = chunk_range(c);
    std::size_t t;
    for (std::size_t p = p0; p < p1; ++p) {
      if constexpr (!WithDen)
        if (a(p) == 0) continue;  // adds only zeros to num (see scatter_numerator_to_grid)
      for (int image = 0; image < images; ++image)
        if (tile_of(image_point(p, image), t)) f(p * std::size_t(images) + std::size_t(image), t);
    }
  };
#pragma omp parallel for schedule(static, 1) num_threads(chunks)
  for (int c = 0; c < chunks; ++c) {
    std::size_t* count = chunk_first.data() + std::size_t(c) * tile_count;
    for_each_entry(c, [&](std::size_t, std::size_t t) { ++count[t]; });
  }
  // start[t]: tile t's first entry; then chunk_first[c * tile_count + t]: chunk c's first
  // entry in tile t (tile by tile, chunk by chunk inside a tile).
  std::vector<std::size_t> start(tile_count + 1);
  std::size_t total = 0;
  for (std::size_t t = 0; t < tile_count; ++t) {
    start[t] = total;
    for (int c = 0; c < chunks; ++c) {
      std::size_t& k = chunk_first[std::size_t(c) * tile_count + t];
      total += std::exchange(k, total);
    }
  }
  start[tile_count] = total;
  // Not zeroed: every entry is written by the fill, whose threads also touch the pages first.
  ScratchArray<std::size_t> entries(total);
#pragma omp parallel for schedule(static, 1) num_threads(chunks)
  for (int c = 0; c < chunks; ++c) {
    std::size_t* fill = chunk_first.data() + std::size_t(c) * tile_count;
    for_each_entry(c, [&](std::size_t e, std::size_t t) { entries[fill[t]++] = e; });
  }

  const std::ptrdiff_t row_stride1 = D > 1 ? static_cast<std::ptrdiff_t>(shape[0]) : 0;
  const std::ptrdiff_t row_stride2 = D > 2 ? static_cast<std::ptrdiff_t>(shape[0] * shape[1]) : 0;

  // One particle image: its terms along the rows of its node box.
  auto deposit = [&](std::size_t entry) {
    const std::size_t p = entry / std::size_t(images);
    const Vec<D> x = image_point(p, static_cast<int>(entry % std::size_t(images)));
    std::array<std::ptrdiff_t, D> first, last;
    box_of(x, first, last);
    const double ap = a(p), bp = WithDen ? b(p) : 0.0;
    // One row along axis 0 at offsets d1, d2 along the other axes; the squared distance is
    // summed in the order of norm(), ((dx0^2 + dx1^2) + dx2^2), for the bits of value().
    // A term whose kernel value is zero is skipped, as in the gather (a weight that is not
    // finite must not reach nodes outside its support).
    auto row = [&](std::ptrdiff_t offset, double d1, double d2) {
      // Everything the loop reads is a local copy, so that the compiler sees no aliasing.
      double* __restrict nrow = num.data() + offset;
      double* __restrict drow = WithDen ? den->data() + offset : nullptr;
      const double* __restrict x0 = node[0];
      const std::ptrdiff_t i0 = first[0], i1 = last[0];
      const double xp = x[0], e = eps, an = ap, bd = bp;
      if constexpr (K::radial && D > 1) {
        // Rows that miss the (widened) support sphere are skipped; inside, the whole row of
        // the box is computed, which keeps rows full-width for the vector units.
        if (d1 * d1 + d2 * d2 > reach * reach) return;
      }
      if constexpr (K::radial) {
        // The row in blocks of vector lanes, the last one partial: a box row is often
        // shorter than the vector width (7 nodes at eps = 1.5 h), which a compiler's
        // vectorised loop would leave to its scalar remainder. Lane by lane the same
        // operations as K::value.
        using lanes::Real;
        const double scale = K::template scale<D>(e), d1sq = d1 * d1, d2sq = d2 * d2;
        for (std::ptrdiff_t i = i0; i <= i1; i += lanes::width) {
          const std::ptrdiff_t m = std::min<std::ptrdiff_t>(lanes::width, i1 + 1 - i);
          const Real d0 = lanes::load_or_zero(x0 + i, m) - xp;
          Real r2 = d0 * d0;
          if constexpr (D > 1) r2 += d1sq;
          if constexpr (D > 2) r2 += d2sq;
          const Real q = lanes::sqrt(r2) / e;
          Real profile;
          if constexpr (requires { K::profile(q); }) {
            profile = K::profile(q);
          } else {  // a profile of one value only (std::exp): lane by lane
            profile = lanes::from_lanes<Real>([&](int l) { return K::profile(q[l]); });
          }
          const Real w = scale * profile;
          const Real wn = an * w, wd = bd * w;
          const auto none = w == 0;
          lanes::store(nrow + i, lanes::load_or_zero(nrow + i, m) + (none ? Real{} : wn), m);
          if constexpr (WithDen) lanes::store(drow + i, lanes::load_or_zero(drow + i, m) + (none ? Real{} : wd), m);
        }
      } else {
        for (std::ptrdiff_t i = i0; i <= i1; ++i) {
          Vec<D> dx;
          dx[0] = x0[i] - xp;
          if constexpr (D > 1) dx[1] = d1;
          if constexpr (D > 2) dx[2] = d2;
          const double w = K::template value<D>(dx, e);
          const double wn = an * w, wd = bd * w;
          nrow[i] += w == 0 ? 0.0 : wn;
          if constexpr (WithDen) drow[i] += w == 0 ? 0.0 : wd;
        }
      }
    };
    if constexpr (D == 1) {
      row(0, 0, 0);
    } else if constexpr (D == 2) {
      for (std::ptrdiff_t j = first[1]; j <= last[1]; ++j) {
        row(j * row_stride1, node[1][j] - x[1], 0);
      }
    } else {
      for (std::ptrdiff_t k = first[2]; k <= last[2]; ++k) {
        for (std::ptrdiff_t j = first[1]; j <= last[1]; ++j)
          row(j * row_stride1 + k * row_stride2, node[1][j] - x[1], node[2][k] - x[2]);
      }
    }
  };

  // Colour sweeps: tiles whose index parities equal the colour's bits. Inside a sweep the
  // tiles are independent, so their order changes no value: the busiest go first, which
  // balances the threads when the particles crowd into a few tiles (a jet, a plume). The
  // list is then dealt into one interleaved part per thread (the first tile of each part,
  // then the second of each, ...), so that tiles handed out one after the other are far
  // apart: two tiles of a colour next to each other along axis 0 write rows that can share
  // a cache line, which two threads would pass back and forth (10^7 particles onto 128^3
  // nodes ran no faster on 2 threads than on 1). A thread taking every other tile still
  // goes through neighbouring tiles, whose particles and nodes stay in its cache.
  std::vector<std::size_t> sweep, dealt;
  sweep.reserve(tile_count / 2 + 1);
  const auto threads = static_cast<std::size_t>(omp_get_max_threads());
  auto entries_in = [&](std::size_t t) { return start[t + 1] - start[t]; };
  for (int colour = 0; colour < (1 << D); ++colour) {
    sweep.clear();
    for (std::size_t t = 0; t < tile_count; ++t) {
      std::size_t rest = t;
      bool in_colour = true;
      for (int d = 0; d < D; ++d) {
        in_colour = in_colour && (rest % tiles[d]) % 2 == std::size_t((colour >> d) & 1);
        rest /= tiles[d];
      }
      if (in_colour && entries_in(t) > 0) sweep.push_back(t);
    }
    std::stable_sort(sweep.begin(), sweep.end(),
                     [&](std::size_t l, std::size_t r) { return entries_in(l) > entries_in(r); });
    if (threads > 1) {
      const std::size_t len = sweep.size(), part = (len + threads - 1) / threads;
      dealt.clear();
      for (std::size_t k = 0; k < part; ++k)
        for (std::size_t r = 0; r < threads; ++r)
          if (r * part + k < len) dealt.push_back(sweep[r * part + k]);
      sweep.swap(dealt);
    }
#pragma omp parallel for schedule(dynamic, 1)
    for (std::ptrdiff_t m = 0; m < static_cast<std::ptrdiff_t>(sweep.size()); ++m) {
      const std::size_t t = sweep[static_cast<std::size_t>(m)];
      for (std::size_t k = start[t]; k < start[t + 1]; ++k) deposit(entries[k]);
    }
  }
}

}  // namespace detail

/// Adds the kernel sums of `particles` (and of their periodic images, shifted by a period
/// along each axis with `periodic[a]`) onto `num` and `den`, which hold one value per node of
/// `grid` and are overwritten (in place when they have that size already). K is a kernel
/// type of kernels.hpp; A and B map a particle index to its numerator and denominator weights.
template <int D, class K, class A, class B>
void scatter_to_grid(const ParticleStore<D>& particles, const Grid<D>& grid, double eps,
                     const std::array<bool, 3>& periodic, const std::array<double, 3>& period, A&& a, B&& b,
                     std::vector<double>& num, std::vector<double>& den) {
  detail::scatter<D, K, true>(particles, grid, eps, periodic, period, a, b, num, &den);
}

/// `num` of scatter_to_grid alone, with the same bits: the particles whose weight a(p) is
/// zero are skipped, since their terms are zeros, which leave a sum that starts at +0 as it
/// is (a plume in clean fluid: most particles carry no tracer).
template <int D, class K, class A>
void scatter_numerator_to_grid(const ParticleStore<D>& particles, const Grid<D>& grid, double eps,
                               const std::array<bool, 3>& periodic, const std::array<double, 3>& period, A&& a,
                               std::vector<double>& num) {
  detail::scatter<D, K, false>(particles, grid, eps, periodic, period, a, [](std::size_t) { return 0.0; }, num,
                               nullptr);
}

}  // namespace partrans
