#pragma once
// The colour sweeps of the scatter onto a grid (grid_scatter.hpp): the tiles are processed
// in 2^D sweeps, each of the tiles whose index parities equal the colour's bits, so that two
// tiles of one sweep are a whole tile apart and the node boxes of their particles cannot
// overlap: threads never write one node at the same time, and each node gets its terms in
// an order fixed by the data.
#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include <omp.h>

namespace partrans::detail {

/// Calls f(t) for every tile t with entries (entries_in(t) > 0), sweep by sweep, the tiles of
/// a sweep in parallel. `tiles`: tiles per axis, axis 0 fastest in the tile index.
///
/// Inside a sweep the tiles are independent, so their order changes no value: the busiest go
/// first, which balances the threads when the particles crowd into a few tiles (a jet, a
/// plume). The list is then dealt into one interleaved part per thread (the first tile of
/// each part, then the second of each, ...), so that tiles handed out one after the other are
/// far apart: two tiles of a colour next to each other along axis 0 write rows that can share
/// a cache line, which two threads would pass back and forth (10^7 particles onto 128^3
/// nodes ran no faster on 2 threads than on 1). A thread taking every other tile still goes
/// through neighbouring tiles, whose particles and nodes stay in its cache.
template <int D, class Count, class F>
void for_each_tile_in_colour_sweeps(const std::array<std::size_t, D>& tiles, std::size_t tile_count,
                                    Count&& entries_in, F&& f) {
  std::vector<std::size_t> sweep, dealt;
  sweep.reserve(tile_count / 2 + 1);
  const auto threads = static_cast<std::size_t>(omp_get_max_threads());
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
    for (std::ptrdiff_t m = 0; m < static_cast<std::ptrdiff_t>(sweep.size()); ++m)
      f(sweep[static_cast<std::size_t>(m)]);
  }
}

}  // namespace partrans::detail
