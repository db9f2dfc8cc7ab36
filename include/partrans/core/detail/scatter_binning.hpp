#pragma once
// The binning of the scatter onto a grid (grid_scatter.hpp): the grid cut into tiles at
// least as wide as a particle's box of nodes, and the particles' entries (a particle, or one
// of its periodic images) listed tile by tile, in store order inside a tile, by a counting
// sort over contiguous chunks of particles, one chunk per thread.
#include <algorithm>
#include <array>
#include <cstddef>
#include <utility>
#include <vector>

#include <omp.h>

#include "partrans/core/detail/node_search.hpp"
#include "partrans/core/detail/scratch_array.hpp"
#include "partrans/core/grid/grid.hpp"

namespace partrans::detail {

/// Tiles of `tile[d]` nodes along each axis, at least 4 and at least the most nodes within
/// 2 reach, so that no box spans more than two tiles along an axis.
template <int D>
struct Tiling {
  std::array<std::size_t, D> shape{}, tile{}, tiles{};
  std::size_t count = 1;                                 ///< tiles in all
  std::array<std::vector<std::size_t>, D> tile_of_node;  ///< i / tile[d], without a division

  Tiling(const Grid<D>& grid, double reach) {
    for (int d = 0; d < D; ++d) {
      shape[d] = grid.shape(d);
      tile[d] = std::max<std::size_t>(most_nodes_within(grid.axis(d), 2 * reach), 4);
      tiles[d] = (shape[d] + tile[d] - 1) / tile[d];
    }
    for (int d = 0; d < D; ++d) count *= tiles[d];
    for (int d = 0; d < D; ++d) {
      tile_of_node[d].resize(shape[d]);
      for (std::size_t i = 0; i < shape[d]; ++i) tile_of_node[d][i] = i / tile[d];
    }
  }
};

/// Entries listed by tile: tile t's are entries[start[t]] .. entries[start[t + 1] - 1].
struct TileBins {
  std::vector<std::size_t> start;
  ScratchArray<std::size_t> entries;
  std::size_t entries_in(std::size_t t) const { return start[t + 1] - start[t]; }
};

/// Bins the entries of particles 0 .. n-1: `entries_of(p, f)` calls f(entry, tile) for each
/// entry of particle p, in a fixed order. Each chunk counts in a row of its own
/// (chunk_first[c * tile_count + t]): counters of two chunks side by side would share cache
/// lines that both threads write.
template <class EntriesOf>
TileBins bin_by_tile(std::size_t n, std::size_t tile_count, EntriesOf&& entries_of) {
  const int chunks = std::max(1, std::min<int>(omp_get_max_threads(), static_cast<int>(n / 4096) + 1));
  std::vector<std::size_t> chunk_first(static_cast<std::size_t>(chunks) * tile_count, 0);
  auto for_each_entry = [&](int c, auto&& f) {
    const std::size_t p0 = n * std::size_t(c) / std::size_t(chunks), p1 = n * std::size_t(c + 1) / std::size_t(chunks);
    for (std::size_t p = p0; p < p1; ++p) entries_of(p, f);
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
  return TileBins{std::move(start), std::move(entries)};
}

}  // namespace partrans::detail
