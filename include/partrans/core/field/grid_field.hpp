#pragma once
// A velocity field given at the nodes of a structured grid, steady (one snapshot) or as a
// sequence of snapshots with times, linear in time between them: the checks of the data, the
// pointwise interpolation (linear or cubic, with a validity mask) and the fused linear path
// of the batched evaluation. The fused Runge-Kutta step runs in vector lanes in
// detail/grid_lanes.hpp, from the grid and the tables kept here.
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
#include "partrans/core/detail/grid_lanes.hpp"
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
    // The step a block of points at a time in vector lanes (detail/grid_lanes.hpp).
    const std::array<detail::LaneTimeSlice<T>, 4> ts{lane_slice(t + scheme.c[0] * dt), lane_slice(t + scheme.c[1] * dt),
                                                     lane_slice(t + scheme.c[2] * dt),
                                                     lane_slice(t + scheme.c[3] * dt)};
    detail::GridLanes<D, T>(grid_, periodic_, inverse_spacing_, no_wrap_below_, cells_per_length_)
        .advance(scheme, ts, dt, x, log_volume);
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

  /// The values of the snapshots that slice(t) blends, for the lane step.
  detail::LaneTimeSlice<T> lane_slice(double t) const {
    const TimeSlice ts = slice(t);
    return {snapshots_[ts.s0].values.data(), ts.w1 > 0 ? snapshots_[ts.s0 + 1].values.data() : nullptr, ts.w1};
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
  /// For the lane step's prefetch (detail/grid_lanes.hpp): per axis, cells per unit length.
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
