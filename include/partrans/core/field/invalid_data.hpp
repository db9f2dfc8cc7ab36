#pragma once
// Filling the nodes of a gridded field that hold no data (rejected PIV vectors, fill values,
// points outside a CFD mesh), for the `fill` choice of the case file's `field.invalid`: layer
// by layer inward from the valid data, each invalid node touching the filled region gets the
// mean of its already-known axis neighbours. Deterministic (each layer reads only earlier
// layers), exact for an isolated hole in a linear field, and it never invents data where
// there is none at all (an all-invalid field is an error).
#include <vector>

#include <fmt/format.h>

#include "partrans/core/error.hpp"
#include "partrans/core/field/grid_field.hpp"

namespace partrans {

/// Fills the invalid nodes (valid[node] == 0) of every snapshot in place; returns the number
/// of layers used. `origin` names the data in messages.
template <int D>
std::size_t fill_invalid(const Grid<D>& grid, std::vector<Snapshot>& snapshots, const ValidityMask& valid,
                         const std::string& origin) {
  const std::size_t n = grid.node_count();
  PARTRANS_REQUIRE(valid.size() == n, InputError, fmt::format("{}: validity mask of the wrong size", origin));
  std::vector<unsigned char> known(valid.begin(), valid.end());
  std::size_t remaining = 0;
  for (unsigned char v : known) remaining += !v;
  PARTRANS_REQUIRE(remaining < n, InputError,
                   fmt::format("{}: no valid vector at all; there is nothing to fill from", origin));
  std::array<std::size_t, D> stride{};
  for (int a = 0; a < D; ++a) stride[a] = a == 0 ? 1 : stride[a - 1] * grid.shape(a - 1);
  std::size_t layers = 0;
  std::vector<std::size_t> layer;
  while (remaining > 0) {
    layer.clear();
    for (std::size_t node = 0; node < n; ++node) {
      if (known[node]) continue;
      const auto ijk = grid.multi_index(node);
      for (int a = 0; a < D && (layer.empty() || layer.back() != node); ++a) {
        if ((ijk[a] > 0 && known[node - stride[a]]) || (ijk[a] + 1 < grid.shape(a) && known[node + stride[a]]))
          layer.push_back(node);
      }
    }
    for (auto& snap : snapshots)
      for (std::size_t node : layer) {
        const auto ijk = grid.multi_index(node);
        double sum[D] = {};
        int count = 0;
        for (int a = 0; a < D; ++a)
          for (int side : {-1, 1}) {
            if ((side < 0 && ijk[a] == 0) || (side > 0 && ijk[a] + 1 == grid.shape(a))) continue;
            const std::size_t nb = side < 0 ? node - stride[a] : node + stride[a];
            if (!known[nb]) continue;
            for (int c = 0; c < D; ++c) sum[c] += snap.values[nb * D + c];
            ++count;
          }
        for (int c = 0; c < D; ++c) snap.values[node * D + c] = sum[c] / count;
      }
    for (std::size_t node : layer) known[node] = 1;
    remaining -= layer.size();
    ++layers;
  }
  return layers;
}

}  // namespace partrans
