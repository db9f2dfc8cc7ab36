#pragma once
// A velocity field given at the nodes of a structured grid, steady (one snapshot) or as a
// sequence of snapshots with times, linear in time between them.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "partrans/core/error.hpp"
#include "partrans/core/grid/grid.hpp"
#include "partrans/core/grid/interpolation.hpp"
#include "partrans/core/detail/lanes.hpp"
#include "partrans/core/field/velocity_field.hpp"

namespace partrans {

/// One snapshot: `values[node * D + c]` is component c at a node (x fastest, as in VTK).
/// Fields are built from double values; a GridVelocityField<D, float> keeps them as float.
template <class T = double>
struct BasicSnapshot {
  double time = 0;
  std::vector<T> values;
};
using Snapshot = BasicSnapshot<double>;

/// Per node: 1 where the field has data, 0 where it has none (a PIV vector rejected by its
/// status, a fill value, a point outside the source mesh). Empty: valid everywhere.
using ValidityMask = std::vector<unsigned char>;

/// Node values are stored as T (double, or float for half the memory and memory traffic);
/// interpolation, time blending and everything downstream are in double either way.
template <int D, class T = double>
class GridVelocityField : public PointwiseField<D, GridVelocityField<D, T>> {
  static_assert(std::is_same_v<T, double> || std::is_same_v<T, float>, "GridVelocityField: double or float values");
  using Base = PointwiseField<D, GridVelocityField<D, T>>;

public:
  using value_type = T;

  /// Snapshots must have strictly increasing times, the grid's node count times D values
  /// each, and finite values at every valid node. `valid` (one entry per node, shared by all
  /// snapshots; empty: all valid) marks nodes without data: their values are ignored, and a
  /// point whose interpolation stencil gives weight to one of them gets NaN velocity and
  /// divergence, so that the transport removes it into the ledger's `invalid` account instead
  /// of moving it with made-up values. `origin` names the data in messages (a file name).
  /// With T = float the values are rounded to float after these checks; a value beyond
  /// float's range is an InputError.
  GridVelocityField(Grid<D> grid, std::vector<Snapshot> snapshots, Interpolation order,
                    std::array<bool, D> periodic = {}, std::string origin = "grid field",
                    ValidityMask valid = {})
      : grid_(std::move(grid)), order_(order), periodic_(periodic), origin_(std::move(origin)),
        valid_(std::move(valid)) {
    PARTRANS_REQUIRE(!snapshots.empty(), InputError, origin_ + ": no velocity snapshot");
    PARTRANS_REQUIRE(valid_.empty() || valid_.size() == grid_.node_count(), InputError,
                     fmt::format("{}: validity mask has {} entries, expected {} (one per node)", origin_,
                                 valid_.size(), grid_.node_count()));
    if (std::all_of(valid_.begin(), valid_.end(), [](unsigned char v) { return v != 0; })) valid_.clear();
    const std::size_t expected = grid_.node_count() * D;
    for (std::size_t s = 0; s < snapshots.size(); ++s) {
      const auto& snap = snapshots[s];
      PARTRANS_REQUIRE(snap.values.size() == expected, InputError,
                       fmt::format("{}: snapshot {} has {} values, expected {} ({} nodes x {})",
                                   origin_, s, snap.values.size(), expected, grid_.node_count(), D));
      if (s > 0)
        PARTRANS_REQUIRE(snap.time > snapshots[s - 1].time, InputError,
                         fmt::format("{}: snapshot times must increase (snapshot {} at t = {} "
                                     "follows t = {})",
                                     origin_, s, snap.time, snapshots[s - 1].time));
      for (std::size_t k = 0; k < snap.values.size(); ++k) {
        if (!valid_.empty() && !valid_[k / D]) {
          snapshots[s].values[k] = 0;  // never used: stencils touching it give NaN
          continue;
        }
        if (!std::isfinite(snap.values[k])) {
          const auto x = grid_.node(k / D);
          std::string where;
          for (int a = 0; a < D; ++a) where += fmt::format("{}{}", a ? ", " : "", x[a]);
          throw InputError(fmt::format(
              "{}: non-finite velocity (component {}) in snapshot {} at node {} = ({}); "
              "expected finite values everywhere",
              origin_, axis_name(int(k % D)), s, k / D, where));
        }
      }
    }
    store(std::move(snapshots));
    for (int a = 0; a < D; ++a) {
      const Axis& ax = grid_.axis(a);
      inverse_spacing_[a].resize(ax.size() - 1);
      for (std::size_t i = 0; i + 1 < ax.size(); ++i) inverse_spacing_[a][i] = 1 / (ax.node(i + 1) - ax.node(i));
      // Below this offset from the axis start (x - lo)/period rounds to less than 1, so a
      // point inside the period wraps to itself without a division and a floor.
      no_wrap_below_[a] = (ax.last() - ax.first()) * (1 - 0x1p-50);
      cells_per_length_[a] = double(ax.size() - 1) / (ax.last() - ax.first());
    }
  }

  Box<D> domain() const override { return grid_.bounds(); }
  std::array<bool, D> periodic() const override { return periodic_; }
  const Grid<D>& grid() const { return grid_; }
  /// The snapshots as stored (values of type T).
  const std::vector<BasicSnapshot<T>>& snapshots() const { return snapshots_; }
  Interpolation order() const { return order_; }
  /// What the data is, for messages: a file name or a description.
  const std::string& origin() const { return origin_; }
  /// Per node validity; empty when every node is valid.
  const ValidityMask& validity() const { return valid_; }

  std::string describe() const override {
    std::string shape;
    for (int a = 0; a < D; ++a) shape += fmt::format("{}{}", a ? "x" : "", grid_.shape(a));
    return fmt::format("{}: {} {} grid, {} snapshot(s), {} interpolation{}", origin_, shape,
                       grid_.is_uniform() ? "uniform" : "rectilinear", snapshots_.size(),
                       order_ == Interpolation::linear ? "linear" : "cubic",
                       std::is_same_v<T, float> ? ", float32 values" : "");
  }

  /// Pointwise value and Jacobian (grad may be null). Times outside the snapshots' range
  /// use the nearest snapshot.
  void at(double t, const Vec<D>& x, Vec<D>& u, double* grad) const {
    const TimeSlice ts = slice(t);
    Vec<D> xw = wrapped(x);
    if (order_ == Interpolation::linear) {
      std::array<Stencil<2>, D> st;
      for (int a = 0; a < D; ++a) st[a] = linear_stencil(grid_.axis(a), xw[a]);
      if (!valid_.empty() && touches_invalid(st)) return no_data(u, grad);
      blend(st, ts, u, grad);
    } else {
      std::array<Stencil<4>, D> st;
      for (int a = 0; a < D; ++a) st[a] = cubic_stencil(grid_.axis(a), xw[a], periodic_[a]);
      if (!valid_.empty() && touches_invalid(st)) return no_data(u, grad);
      blend(st, ts, u, grad);
    }
  }

  /// Linear interpolation without a validity mask takes a fused path: the time is located
  /// once per batch instead of once per point, only the Jacobian's diagonal is computed,
  /// 1/h of a rectilinear cell comes from a table and points inside a periodic axis skip
  /// the wrap. Same bits as `at` followed by the trace (the tests compare them).
  void evaluate(double t, ConstPoints<D> x, MutablePoints<D> u, double* div) const override {
    if (!fused_linear()) return Base::evaluate(t, x, u, div);
    this->evaluate_with(linear_evaluator(t), x, u, div);
  }
  bool advance(const RkTableau& scheme, double t, double dt, MutablePoints<D> x, double* log_volume) const override {
    if (!fused_linear()) return Base::advance(scheme, t, dt, x, log_volume);
    advance_in_lanes(scheme, t, dt, x, log_volume);
    return true;
  }

  /// u and div u of the linear interpolant at time t (see `evaluate`): `e(x, u)` returns div u.
  /// Only for linear interpolation without a validity mask.
  auto linear_evaluator(double t) const {
    const TimeSlice ts = slice(t);
    return [this, ts](const Vec<D>& x, Vec<D>& u) {
      // Built in place: a default-constructed array of stencils would be zeroed first.
      const auto st = [&]<std::size_t... A>(std::index_sequence<A...>) {
        return std::array<Stencil<2>, D>{fused_linear_stencil(int(A), x[A])...};
      }(std::make_index_sequence<D>{});
      Vec<D> g;
      linear_value_and_diagonal<D>(grid_, snapshots_[ts.s0].values.data(), st, u.data(), g.data());
      if (ts.w1 > 0) {
        Vec<D> u1, g1;
        linear_value_and_diagonal<D>(grid_, snapshots_[ts.s0 + 1].values.data(), st, u1.data(), g1.data());
        for (int c = 0; c < D; ++c) u[c] += ts.w1 * (u1[c] - u[c]);
        for (int c = 0; c < D; ++c) g[c] += ts.w1 * (g1[c] - g[c]);
      }
      double d = 0;
      for (int a = 0; a < D; ++a) d += g[a];
      return d;
    };
  }

private:
  /// Snapshot s0 blended with s0 + 1 by w1 (w1 = 0: s0 alone).
  struct TimeSlice {
    std::size_t s0 = 0;
    double w1 = 0;
  };
  TimeSlice slice(double t) const {
    TimeSlice ts;
    if (snapshots_.size() > 1 && t > snapshots_.front().time) {
      const auto it = std::upper_bound(snapshots_.begin(), snapshots_.end(), t,
                                       [](double v, const BasicSnapshot<T>& s) { return v < s.time; });
      if (it == snapshots_.end()) {
        ts.s0 = snapshots_.size() - 1;
      } else {
        ts.s0 = static_cast<std::size_t>(it - snapshots_.begin()) - 1;
        ts.w1 = (t - snapshots_[ts.s0].time) / (snapshots_[ts.s0 + 1].time - snapshots_[ts.s0].time);
      }
    }
    return ts;
  }

  using Lane = lanes::Real;
  using LaneIndex = lanes::Index;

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
  /// Blocks per tile (see advance_in_lanes).
  static constexpr int tile_blocks = 4;

  /// advance_with(linear_evaluator) with the points of a block in the lanes of vectors
  /// (lanes.hpp): each lane does the scalar path's operations in its order, so the bits are
  /// the same at any width and any tile size (the tests compare them). A stage of one block
  /// is one long chain of dependent operations (position, cell, weights, corner loads,
  /// sums), longer than the processor looks ahead; the blocks of a tile go through each
  /// stage together, all their stencils and then all their sums, so that independent chains
  /// are in flight at once.
  void advance_in_lanes(const RkTableau& s, double t, double dt, MutablePoints<D> x, double* log_volume) const {
    const std::array<TimeSlice, 4> ts{slice(t + s.c[0] * dt), slice(t + s.c[1] * dt), slice(t + s.c[2] * dt),
                                      slice(t + s.c[3] * dt)};
    const auto n = static_cast<std::ptrdiff_t>(x.size);
    const std::ptrdiff_t blocks = (n + lanes::width - 1) / lanes::width;
    const std::ptrdiff_t tiles = (blocks + tile_blocks - 1) / tile_blocks;
    // With fewer points than cells most corner rows belong to one point and come from
    // memory: the first stage's rows of the next tile are asked for ahead (the line of a
    // row's first value; with fewer than one point in 8 cells, that of its last value too).
    // With more points than cells the rows are shared and in cache, and the requests cost
    // more than they save (measured in docs/performance.md).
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
          prefetch_rows(snapshots_[ts[0].s0].values.data(), x, b * lanes::width,
                        std::min<std::ptrdiff_t>(lanes::width, n - b * lanes::width), prefetch_lines);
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
  [[gnu::always_inline]] void corners_lanes(const TimeSlice& ts, const LaneStencil& st, std::array<Lane, D>& u,
                                            Lane& div) const {
    const auto& [cell, s1, inv] = st;
    std::array<Lane, D> g;
    sum_corners(snapshots_[ts.s0].values.data(), cell, s1, inv, u, g);
    if (ts.w1 > 0) {
      std::array<Lane, D> u1, g1;
      sum_corners(snapshots_[ts.s0 + 1].values.data(), cell, s1, inv, u1, g1);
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

  bool fused_linear() const { return order_ == Interpolation::linear && valid_.empty(); }

  /// wrapped() then linear_stencil() along axis a, with the inverse widths from the table.
  Stencil<2> fused_linear_stencil(int a, double x) const {
    const Axis& axis = grid_.axis(a);
    if (periodic_[a]) {
      const double lo = axis.first(), period = axis.last() - lo, d = x - lo;
      x = (d > 0 && d < no_wrap_below_[a]) ? lo + d : lo + d - period * std::floor(d / period);
    }
    return linear_stencil_inside(axis, std::clamp(x, axis.first(), axis.last()),
                                 [this, a](std::size_t i) { return inverse_spacing_[a][i]; });
  }

  void store(std::vector<Snapshot>&& snapshots) {
    if constexpr (std::is_same_v<T, double>) {
      snapshots_ = std::move(snapshots);
    } else {
      snapshots_.reserve(snapshots.size());
      for (std::size_t s = 0; s < snapshots.size(); ++s) {
        BasicSnapshot<T> out{snapshots[s].time, std::vector<T>(snapshots[s].values.size())};
        for (std::size_t k = 0; k < out.values.size(); ++k) {
          out.values[k] = static_cast<T>(snapshots[s].values[k]);
          PARTRANS_REQUIRE(std::isfinite(out.values[k]), InputError,
                           fmt::format("{}: velocity {} (component {}) in snapshot {} at node {} is beyond the "
                                       "range of float32 values",
                                       origin_, snapshots[s].values[k], axis_name(int(k % D)), s, k / D));
        }
        snapshots[s].values = {};  // release the double copy as we go
        snapshots_.push_back(std::move(out));
      }
    }
  }

  /// True when a node with nonzero value or derivative weight in the stencil has no data.
  template <int W>
  bool touches_invalid(const std::array<Stencil<W>, D>& st) const {
    constexpr int combos = D == 1 ? W : D == 2 ? W * W : W * W * W;
    for (int m = 0; m < combos; ++m) {
      int rest = m;
      std::size_t idx = 0;
      bool weighted = true;
      std::array<int, D> digit;
      for (int a = 0; a < D; ++a) digit[a] = rest % W, rest /= W;
      for (int a = D - 1; a >= 0; --a) {
        idx = idx * grid_.shape(a) + st[a].node[digit[a]];
        if (st[a].w[digit[a]] == 0 && st[a].dw[digit[a]] == 0) weighted = false;
      }
      if (weighted && !valid_[idx]) return true;
    }
    return false;
  }
  static void no_data(Vec<D>& u, double* grad) {
    u.fill(std::numeric_limits<double>::quiet_NaN());
    if (grad)
      for (int k = 0; k < D * D; ++k) grad[k] = std::numeric_limits<double>::quiet_NaN();
  }

  Vec<D> wrapped(Vec<D> x) const {
    for (int a = 0; a < D; ++a)
      if (periodic_[a]) {
        const double lo = grid_.axis(a).first(), period = grid_.axis(a).last() - lo;
        x[a] = lo + (x[a] - lo) - period * std::floor((x[a] - lo) / period);
      }
    return x;
  }

  template <int W>
  void blend(const std::array<Stencil<W>, D>& st, TimeSlice ts, Vec<D>& u, double* grad) const {
    interpolate<D, W, D>(grid_, snapshots_[ts.s0].values.data(), st, u.data(), grad);
    if (ts.w1 > 0) {
      Vec<D> u1;
      std::array<double, D * D> g1;
      interpolate<D, W, D>(grid_, snapshots_[ts.s0 + 1].values.data(), st, u1.data(),
                           grad ? g1.data() : nullptr);
      for (int c = 0; c < D; ++c) u[c] += ts.w1 * (u1[c] - u[c]);
      if (grad)
        for (int k = 0; k < D * D; ++k) grad[k] += ts.w1 * (g1[k] - grad[k]);
    }
  }

  Grid<D> grid_;
  std::vector<BasicSnapshot<T>> snapshots_;
  Interpolation order_;
  std::array<bool, D> periodic_;
  std::string origin_;
  ValidityMask valid_;
  std::array<std::vector<double>, D> inverse_spacing_;  ///< per axis, 1 / (x_{i+1} - x_i) per cell
  Vec<D> no_wrap_below_{};
  /// For prefetch_rows: per axis, cells per unit length.
  std::array<double, D> cells_per_length_{};
};

/// Samples any field at the nodes of `grid` at the given times.
template <int D>
std::vector<Snapshot> sample_on_grid(const VelocityField<D>& field, const Grid<D>& grid,
                                     const std::vector<double>& times) {
  std::vector<Snapshot> snaps;
  for (double t : times) {
    Snapshot s{t, std::vector<double>(grid.node_count() * D)};
    const auto n = static_cast<std::ptrdiff_t>(grid.node_count());
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < n; ++k) {
      Vec<D> u;
      std::array<double, D * D> g;
      field.sample(t, grid.node(static_cast<std::size_t>(k)), u, g);
      for (int c = 0; c < D; ++c) s.values[static_cast<std::size_t>(k) * D + c] = u[c];
    }
    snaps.push_back(std::move(s));
  }
  return snaps;
}

}  // namespace partrans
