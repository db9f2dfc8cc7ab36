#pragma once
// A velocity field given at the nodes of a structured grid, steady (one snapshot) or as a
// sequence of snapshots with times, linear in time between them.
#include <algorithm>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "partrans/core/error.hpp"
#include "partrans/core/grid.hpp"
#include "partrans/core/interpolation.hpp"
#include "partrans/core/velocity_field.hpp"

namespace partrans {

/// One snapshot: `values[node * D + c]` is component c at a node (x fastest, as in VTK).
struct Snapshot {
  double time = 0;
  std::vector<double> values;
};

/// Per node: 1 where the field has data, 0 where it has none (a PIV vector rejected by its
/// status, a fill value, a point outside the source mesh). Empty: valid everywhere.
using ValidityMask = std::vector<unsigned char>;

template <int D>
class GridVelocityField : public PointwiseField<D, GridVelocityField<D>> {
public:
  /// Snapshots must have strictly increasing times, the grid's node count times D values
  /// each, and finite values at every valid node. `valid` (one entry per node, shared by all
  /// snapshots; empty: all valid) marks nodes without data: their values are ignored, and a
  /// point whose interpolation stencil gives weight to one of them gets NaN velocity and
  /// divergence, so that the transport removes it into the ledger's `invalid` account instead
  /// of moving it with made-up values. `origin` names the data in messages (a file name).
  GridVelocityField(Grid<D> grid, std::vector<Snapshot> snapshots, Interpolation order,
                    std::array<bool, D> periodic = {}, std::string origin = "grid field",
                    ValidityMask valid = {})
      : grid_(std::move(grid)), snapshots_(std::move(snapshots)), order_(order),
        periodic_(periodic), origin_(std::move(origin)), valid_(std::move(valid)) {
    PARTRANS_REQUIRE(!snapshots_.empty(), InputError, origin_ + ": no velocity snapshot");
    PARTRANS_REQUIRE(valid_.empty() || valid_.size() == grid_.node_count(), InputError,
                     fmt::format("{}: validity mask has {} entries, expected {} (one per node)", origin_,
                                 valid_.size(), grid_.node_count()));
    if (std::all_of(valid_.begin(), valid_.end(), [](unsigned char v) { return v != 0; })) valid_.clear();
    const std::size_t expected = grid_.node_count() * D;
    for (std::size_t s = 0; s < snapshots_.size(); ++s) {
      const auto& snap = snapshots_[s];
      PARTRANS_REQUIRE(snap.values.size() == expected, InputError,
                       fmt::format("{}: snapshot {} has {} values, expected {} ({} nodes x {})",
                                   origin_, s, snap.values.size(), expected, grid_.node_count(), D));
      if (s > 0)
        PARTRANS_REQUIRE(snap.time > snapshots_[s - 1].time, InputError,
                         fmt::format("{}: snapshot times must increase (snapshot {} at t = {} "
                                     "follows t = {})",
                                     origin_, s, snap.time, snapshots_[s - 1].time));
      for (std::size_t k = 0; k < snap.values.size(); ++k) {
        if (!valid_.empty() && !valid_[k / D]) {
          snapshots_[s].values[k] = 0;  // never used: stencils touching it give NaN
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
  }

  Box<D> domain() const override { return grid_.bounds(); }
  std::array<bool, D> periodic() const override { return periodic_; }
  const Grid<D>& grid() const { return grid_; }
  const std::vector<Snapshot>& snapshots() const { return snapshots_; }
  Interpolation order() const { return order_; }
  /// What the data is, for messages: a file name or a description.
  const std::string& origin() const { return origin_; }
  /// Per node validity; empty when every node is valid.
  const ValidityMask& validity() const { return valid_; }

  std::string describe() const override {
    std::string shape;
    for (int a = 0; a < D; ++a) shape += fmt::format("{}{}", a ? "x" : "", grid_.shape(a));
    return fmt::format("{}: {} {} grid, {} snapshot(s), {} interpolation", origin_, shape,
                       grid_.is_uniform() ? "uniform" : "rectilinear", snapshots_.size(),
                       order_ == Interpolation::linear ? "linear" : "cubic");
  }

  /// Pointwise value and Jacobian (grad may be null). Times outside the snapshots' range
  /// use the nearest snapshot.
  void at(double t, const Vec<D>& x, Vec<D>& u, double* grad) const {
    std::size_t s0 = 0;
    double w1 = 0;
    if (snapshots_.size() > 1 && t > snapshots_.front().time) {
      const auto it = std::upper_bound(snapshots_.begin(), snapshots_.end(), t,
                                       [](double v, const Snapshot& s) { return v < s.time; });
      if (it == snapshots_.end()) {
        s0 = snapshots_.size() - 1;
      } else {
        s0 = static_cast<std::size_t>(it - snapshots_.begin()) - 1;
        w1 = (t - snapshots_[s0].time) / (snapshots_[s0 + 1].time - snapshots_[s0].time);
      }
    }
    Vec<D> xw = wrapped(x);
    if (order_ == Interpolation::linear) {
      std::array<Stencil<2>, D> st;
      for (int a = 0; a < D; ++a) st[a] = linear_stencil(grid_.axis(a), xw[a]);
      if (!valid_.empty() && touches_invalid(st)) return no_data(u, grad);
      blend(st, s0, w1, u, grad);
    } else {
      std::array<Stencil<4>, D> st;
      for (int a = 0; a < D; ++a) st[a] = cubic_stencil(grid_.axis(a), xw[a], periodic_[a]);
      if (!valid_.empty() && touches_invalid(st)) return no_data(u, grad);
      blend(st, s0, w1, u, grad);
    }
  }

private:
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
  void blend(const std::array<Stencil<W>, D>& st, std::size_t s0, double w1, Vec<D>& u,
             double* grad) const {
    interpolate<D, W, D>(grid_, snapshots_[s0].values.data(), st, u.data(), grad);
    if (w1 > 0) {
      Vec<D> u1;
      std::array<double, D * D> g1;
      interpolate<D, W, D>(grid_, snapshots_[s0 + 1].values.data(), st, u1.data(),
                           grad ? g1.data() : nullptr);
      for (int c = 0; c < D; ++c) u[c] += w1 * (u1[c] - u[c]);
      if (grad)
        for (int k = 0; k < D * D; ++k) grad[k] += w1 * (g1[k] - grad[k]);
    }
  }

  Grid<D> grid_;
  std::vector<Snapshot> snapshots_;
  Interpolation order_;
  std::array<bool, D> periodic_;
  std::string origin_;
  ValidityMask valid_;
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
