#pragma once
// The Runge-Kutta step of a gridded velocity field (GridVelocityField, linear interpolation
// without a validity mask) a block of points at a time in the vector lanes of lanes.hpp:
// the stencils of a block's points (the field's fused_linear_stencil, lane by lane), the
// corner sums of the bilinear/trilinear interpolant and its divergence (as
// linear_value_and_diagonal, rows loaded by lanes::gather_rows), the blending of two
// snapshots in time, the stages of the step, and the prefetch of the next tile's corner rows.
// GridLanes reads the grid, the node values and the field's tables (inverse cell widths,
// periodic axes, wrap limits) through references; the field builds one per call of advance.
// Each lane does the scalar path's operations in its order, so the bits are those of the
// field's pointwise path at any vector width.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "partrans/core/detail/lanes.hpp"
#include "partrans/core/field/velocity_field.hpp"
#include "partrans/core/grid/grid.hpp"
#include "partrans/core/vec.hpp"

namespace partrans::detail {

/// The node values of a stage's time: v0 alone (w1 = 0), or v0 blended with v1 by w1. v1 is
/// only read when w1 > 0.
template <class T>
struct LaneTimeSlice {
  const T* v0 = nullptr;
  const T* v1 = nullptr;
  double w1 = 0;
};

/// The step of a GridVelocityField<D, T> in lanes, from the field's grid and tables (held by
/// reference: a GridLanes lives no longer than the field's call that builds it).
template <int D, class T>
class GridLanes {
public:
  using Lane = lanes::Real;
  using LaneIndex = lanes::Index;

  /// `inverse_spacing[a][i]` is 1 / (x_{i+1} - x_i) along axis a; `no_wrap_below[a]` the
  /// offset from the axis start below which a point of a periodic axis wraps to itself;
  /// `cells_per_length[a]` the cells per unit length (for the prefetch's estimate).
  GridLanes(const Grid<D>& grid, const std::array<bool, D>& periodic,
            const std::array<std::vector<double>, D>& inverse_spacing, const Vec<D>& no_wrap_below,
            const std::array<double, D>& cells_per_length)
      : grid_(grid), periodic_(periodic), inverse_spacing_(inverse_spacing), no_wrap_below_(no_wrap_below),
        cells_per_length_(cells_per_length) {}

  /// advance_with(linear_evaluator) with the points of a block in the lanes of vectors
  /// (lanes.hpp): each lane does the scalar path's operations in its order, so the bits are
  /// the same at any width and any tile size (the tests compare them). A stage of one block
  /// is one long chain of dependent operations (position, cell, weights, corner loads,
  /// sums), longer than the processor looks ahead; the blocks of a tile go through each
  /// stage together, all their stencils and then all their sums, so that independent chains
  /// are in flight at once. `ts[st]` holds the values at stage st's time, t + s.c[st] dt.
  void advance(const RkTableau& s, const std::array<LaneTimeSlice<T>, 4>& ts, double dt, MutablePoints<D> x,
               double* log_volume) const {
    const auto n = static_cast<std::ptrdiff_t>(x.size);
    const std::ptrdiff_t blocks = (n + lanes::width - 1) / lanes::width;
    const std::ptrdiff_t tiles = (blocks + tile_blocks - 1) / tile_blocks;
    // With fewer points than cells most corner rows belong to one point and come from
    // memory: the first stage's rows of the next tile are asked for ahead (the line of a
    // row's first value; with fewer than one point in 8 cells, that of its last value too).
    // With more points than cells the rows are shared and in cache, and the requests cost
    // more than they save (measured in docs/dev/performance-history.md).
    double cells = 1;
    for (int a = 0; a < D; ++a) cells *= double(grid_.shape(a) - 1);
    const double points = static_cast<double>(n);
    const int prefetch_lines = points < cells / 8 ? 2 : points < cells ? 1 : 0;
    // Runs of 64 tiles (2048 points with 8 lanes) taken as threads come free: as fast as equal
    // shares on an idle machine, and a thread whose core is busy with something else takes
    // fewer runs instead of holding up the step.
#pragma omp parallel for schedule(dynamic, 64)
    for (std::ptrdiff_t tile = 0; tile < tiles; ++tile) {
      const std::ptrdiff_t first_block = tile * tile_blocks;
      const int nb = static_cast<int>(std::min<std::ptrdiff_t>(tile_blocks, blocks - first_block));
      const auto start = [&](int b) { return (first_block + b) * lanes::width; };
      const auto size = [&](int b) { return std::min<std::ptrdiff_t>(lanes::width, n - start(b)); };
      std::array<LaneBlock, tile_blocks> block;
      std::array<LaneStencil, tile_blocks> stencil;
      for (int b = 0; b < nb; ++b)
        for (int a = 0; a < D; ++a) block[b].x0[a] = lanes::load(x.axis[a] + start(b), size(b));
      if (prefetch_lines > 0 && tile + 1 < tiles) {
        const std::ptrdiff_t next = (tile + 1) * tile_blocks;
        for (std::ptrdiff_t b = next; b < std::min(next + tile_blocks, blocks); ++b)
          prefetch_rows(ts[0].v0, x, b * lanes::width, std::min<std::ptrdiff_t>(lanes::width, n - b * lanes::width),
                        prefetch_lines);
      }
      for (int st = 0; st < s.stages; ++st) {
        const bool first = (st == 0);
        const double h = dt * s.a[st], weight = s.b[st];
        for (int b = 0; b < nb; ++b) {
          LaneBlock& blk = block[b];
          std::array<Lane, D> xs;
          for (int a = 0; a < D; ++a) xs[a] = first ? blk.x0[a] : lanes::fma(h, blk.k[a], blk.x0[a]);
          stencil_lanes(xs, stencil[b]);
        }
        for (int b = 0; b < nb; ++b) {
          LaneBlock& blk = block[b];
          corners_lanes(ts[st], stencil[b], blk.k, blk.kdiv);
          for (int a = 0; a < D; ++a) blk.acc[a] = lanes::fma(weight, blk.k[a], first ? Lane{} : blk.acc[a]);
          blk.accdiv = lanes::fma(weight, blk.kdiv, first ? Lane{} : blk.accdiv);
        }
      }
      for (int b = 0; b < nb; ++b) {
        const LaneBlock& blk = block[b];
        for (int a = 0; a < D; ++a) lanes::store(x.axis[a] + start(b), lanes::fma(dt, blk.acc[a], blk.x0[a]), size(b));
        double* lv = log_volume + start(b);
        lanes::store(lv, lanes::fma(dt, blk.accdiv, lanes::load(lv, size(b))), size(b));
      }
    }
  }

private:
  /// The stencil of the points of a block along each axis (fused_linear_stencil, lane by
  /// lane): cell, weights 1 - s1 and s1, derivative weights -inv and inv.
  struct LaneStencil {
    std::array<LaneIndex, D> cell;
    std::array<Lane, D> s1, inv;
  };
  /// A block's state through the stages of a step.
  struct LaneBlock {
    std::array<Lane, D> x0, k, acc;
    Lane kdiv, accdiv;
  };
  /// Blocks per tile (see advance).
  static constexpr int tile_blocks = 4;

  /// Asks the memory for the cache line of the first value (lines = 1), or of the first and
  /// the last (2), of each corner row the points x[start .. start + size) would use in the
  /// first stage, from their positions now. Only a hint: the cell is the uniform estimate,
  /// without the wrap and the division, and a wrong one costs a wasted request, never a value.
  [[gnu::always_inline]] void prefetch_rows(const T* values, MutablePoints<D> x, std::ptrdiff_t start,
                                            std::ptrdiff_t size, int lines) const {
    const auto nx = static_cast<std::int64_t>(grid_.shape(0));
    const auto ny = static_cast<std::int64_t>(D > 1 ? grid_.shape(1) : 1);
    std::array<LaneIndex, D> cell;
    for (int a = 0; a < D; ++a) {
      const Axis& axis = grid_.axis(a);
      const Lane estimate = (lanes::load(x.axis[a] + start, size) - axis.first()) * cells_per_length_[a];
      const LaneIndex i = lanes::truncate_positive(estimate);
      const auto last_cell = static_cast<std::int64_t>(axis.size() - 2);
      cell[a] = i < last_cell ? i : lanes::splat_index(last_cell);
    }
    const LaneIndex first = first_row_value(cell);
    constexpr int WY = D > 1 ? 2 : 1, WZ = D > 2 ? 2 : 1;
    for (int q = 0; q < lanes::width; ++q)
      for (int kk = 0; kk < WZ; ++kk)
        for (int j = 0; j < WY; ++j) {
          const T* row = values + (j + ny * kk) * nx * D + first[q];
          __builtin_prefetch(row, 0, 3);
          if (lines > 1) __builtin_prefetch(row + 2 * D - 1, 0, 3);
        }
  }

  /// The stencils of the lanes' points xs, with fused_linear_stencil's arithmetic.
  [[gnu::always_inline]] void stencil_lanes(const std::array<Lane, D>& xs, LaneStencil& st) const {
    auto& [cell, s1, inv] = st;
#pragma GCC unroll 3
    for (int a = 0; a < D; ++a) {
      const Axis& axis = grid_.axis(a);
      const double* node = axis.nodes().data();
      const double lo = axis.first(), hi = axis.last();
      Lane xq = xs[a];
      if (periodic_[a]) {
        // Points inside the period map to themselves; the division and floor are only
        // done for a block with a point outside.
        const double period = hi - lo;
        const Lane d = xq - lo;
        const LaneIndex inside = (d > 0) & (d < no_wrap_below_[a]);
        xq = lo + d;
        if (!lanes::all(inside))
          for (int q = 0; q < lanes::width; ++q)
            if (!inside[q]) xq[q] = lo + d[q] - period * std::floor(d[q] / period);
      }
      xq = xq < lo ? lanes::splat(lo) : (hi < xq ? lanes::splat(hi) : xq);  // std::clamp
      const auto last_cell = static_cast<std::int64_t>(axis.size() - 2);
      Lane left;
      if (axis.equispaced()) {  // equispaced_cell, then the cell's lower node from its index
        const LaneIndex i = lanes::truncate_positive((xq - lo) * axis.inverse_spacing());
        cell[a] = i < last_cell ? i : lanes::splat_index(last_cell);
        left = lanes::fma(__builtin_convertvector(cell[a], Lane), lanes::splat(axis.spacing()), lanes::splat(lo));
        inv[a] = lanes::splat(axis.inverse_spacing());
      } else {
        if (axis.is_uniform()) {  // Axis::cell, lane-parallel
          const LaneIndex i = lanes::truncate_positive((xq - lo) / axis.spacing());
          cell[a] = i < last_cell ? i : lanes::splat_index(last_cell);
        } else {
          cell[a] = rectilinear_cells(axis, xq);
        }
        left = lanes::gather(node, cell[a]);
        inv[a] = lanes::gather(inverse_spacing_[a].data(), cell[a]);
      }
      s1[a] = (xq - left) * inv[a];
    }
  }

  /// linear_evaluator's value and divergence from the stencils of the lanes' points.
  [[gnu::always_inline]] void corners_lanes(const LaneTimeSlice<T>& ts, const LaneStencil& st, std::array<Lane, D>& u,
                                            Lane& div) const {
    const auto& [cell, s1, inv] = st;
    std::array<Lane, D> g;
    sum_corners(ts.v0, cell, s1, inv, u, g);
    if (ts.w1 > 0) {
      std::array<Lane, D> u1, g1;
      sum_corners(ts.v1, cell, s1, inv, u1, g1);
      for (int c = 0; c < D; ++c) u[c] += ts.w1 * (u1[c] - u[c]);
      for (int c = 0; c < D; ++c) g[c] += ts.w1 * (g1[c] - g[c]);
    }
    Lane d{};
    for (int a = 0; a < D; ++a) d += g[a];
    div = d;
  }

  /// linear_value_and_diagonal in lanes: the same corner order and products.
  [[gnu::always_inline]] void sum_corners(const T* values, const std::array<LaneIndex, D>& cell,
                                          const std::array<Lane, D>& s1, const std::array<Lane, D>& inv,
                                          std::array<Lane, D>& v, std::array<Lane, D>& g) const {
    const auto nx = static_cast<std::int64_t>(grid_.shape(0));
    const auto ny = static_cast<std::int64_t>(D > 1 ? grid_.shape(1) : 1);
    constexpr int WY = D > 1 ? 2 : 1, WZ = D > 2 ? 2 : 1;
    constexpr int Y = D > 1 ? 1 : 0, Z = D > 2 ? 2 : 0;  // valid indices where the axis is absent
    const Lane one = lanes::splat(1.0), zero{};
    for (int c = 0; c < D; ++c) v[c] = Lane{}, g[c] = Lane{};
    // The first value of the lower x-row of each lane; the other rows are a constant offset
    // away, so each lane's index leaves the vector once per stage, not once per row.
    const LaneIndex first = first_row_value(cell);
#pragma GCC unroll 2
    for (int kk = 0; kk < WZ; ++kk) {
      const Lane wz = D > 2 ? (kk == 0 ? 1 - s1[Z] : s1[Z]) : one;
      const Lane dwz = D > 2 ? (kk == 0 ? -inv[Z] : inv[Z]) : zero;
#pragma GCC unroll 2
      for (int j = 0; j < WY; ++j) {
        const Lane wy = D > 1 ? (j == 0 ? 1 - s1[Y] : s1[Y]) : one;
        const Lane dwy = D > 1 ? (j == 0 ? -inv[Y] : inv[Y]) : zero;
        const Lane wyz = wy * wz;
        // Both x corners of the row: 2 D consecutive values per lane.
        const auto f = lanes::gather_rows<2 * D>(values + (j + ny * kk) * nx * D, first);
#pragma GCC unroll 2
        for (int i = 0; i < 2; ++i) {
          const Lane wx = i == 0 ? 1 - s1[0] : s1[0];
          const Lane dwx = i == 0 ? -inv[0] : inv[0];
          const Lane w = wx * wyz;
          v[0] = lanes::fma(w, f[i * D], v[0]);
          g[0] = lanes::fma(dwx * wyz, f[i * D], g[0]);
          if constexpr (D > 1) {
            v[Y] = lanes::fma(w, f[i * D + Y], v[Y]);
            g[Y] = lanes::fma(wx * dwy * wz, f[i * D + Y], g[Y]);
          }
          if constexpr (D > 2) {
            v[Z] = lanes::fma(w, f[i * D + Z], v[Z]);
            g[Z] = lanes::fma(wx * wy * dwz, f[i * D + Z], g[Z]);
          }
        }
      }
    }
  }

  /// Per lane, the index in a snapshot's values of the first value of the cell's lower
  /// x-row (the node at the cell's lower corner, component 0).
  [[gnu::always_inline]] LaneIndex first_row_value(const std::array<LaneIndex, D>& cell) const {
    const auto nx = static_cast<std::int64_t>(grid_.shape(0));
    const auto ny = static_cast<std::int64_t>(D > 1 ? grid_.shape(1) : 1);
    constexpr int Y = D > 1 ? 1 : 0, Z = D > 2 ? 2 : 0;  // valid indices where the axis is absent
    const LaneIndex kz = D > 2 ? cell[Z] : LaneIndex{}, jy = D > 1 ? cell[Y] : LaneIndex{};
    return ((jy + ny * kz) * nx + cell[0]) * D;
  }

  /// Axis::cell lane by lane: a search on a rectilinear axis, kept out of the step's code.
  [[gnu::noinline]] static LaneIndex rectilinear_cells(const Axis& axis, const Lane& x) {
    return lanes::from_lanes<LaneIndex>([&](int q) { return static_cast<std::int64_t>(axis.cell(x[q])); });
  }

  const Grid<D>& grid_;
  const std::array<bool, D>& periodic_;
  const std::array<std::vector<double>, D>& inverse_spacing_;  ///< per axis, 1 / (x_{i+1} - x_i) per cell
  const Vec<D>& no_wrap_below_;
  const std::array<double, D>& cells_per_length_;  ///< per axis, cells per unit length
};

}  // namespace partrans::detail
