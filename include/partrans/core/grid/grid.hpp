#pragma once
// Structured grids: uniform (ImageData-like) or rectilinear (one coordinate array per axis).
// Node (i, j, k) has linear index i + nx * (j + ny * k): x varies fastest, as in VTK.
#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "partrans/core/error.hpp"
#include "partrans/core/vec.hpp"

namespace partrans {

/// Node coordinates along one axis, strictly increasing, at least two nodes.
class Axis {
public:
  Axis() = default;

  /// Uniform axis of `count` nodes from `first` to `last` inclusive.
  static Axis uniform(double first, double last, std::size_t count) {
    PARTRANS_REQUIRE(count >= 2 && last > first, ConfigError,
                     "Axis::uniform: expected at least 2 nodes and last > first");
    Axis a;
    a.nodes_.resize(count);
    a.spacing_ = (last - first) / double(count - 1);
    for (std::size_t i = 0; i < count; ++i) a.nodes_[i] = first + double(i) * a.spacing_;
    a.nodes_.back() = last;
    a.uniform_ = a.equispaced_ = true;
    a.inverse_spacing_ = 1 / a.spacing_;
    return a;
  }

  /// Rectilinear axis from node coordinates; detects uniform spacing to 1e-12 relative.
  static Axis from_nodes(std::vector<double> nodes) {
    PARTRANS_REQUIRE(nodes.size() >= 2, ConfigError, "Axis: expected at least 2 nodes per axis");
    for (std::size_t i = 1; i < nodes.size(); ++i)
      PARTRANS_REQUIRE(nodes[i] > nodes[i - 1], ConfigError,
                       "Axis: node coordinates must be strictly increasing (node " +
                           std::to_string(i) + " is not)");
    Axis a;
    a.spacing_ = (nodes.back() - nodes.front()) / double(nodes.size() - 1);
    a.uniform_ = true;
    for (std::size_t i = 1; i < nodes.size(); ++i)
      if (std::abs(nodes[i] - nodes[i - 1] - a.spacing_) > 1e-12 * (nodes.back() - nodes.front()))
        a.uniform_ = false;
    a.nodes_ = std::move(nodes);
    a.inverse_spacing_ = 1 / a.spacing_;
    a.equispaced_ = a.uniform_;
    for (std::size_t i = 0; i + 1 < a.nodes_.size(); ++i)
      if (std::bit_cast<std::uint64_t>(a.nodes_[i]) !=
          std::bit_cast<std::uint64_t>(a.nodes_.front() + double(i) * a.spacing_))
        a.equispaced_ = false;
    return a;
  }

  std::size_t size() const { return nodes_.size(); }
  double node(std::size_t i) const { return nodes_[i]; }
  const std::vector<double>& nodes() const { return nodes_; }
  double first() const { return nodes_.front(); }
  double last() const { return nodes_.back(); }
  bool is_uniform() const { return uniform_; }
  /// Mean spacing (the spacing of a uniform axis).
  double spacing() const { return spacing_; }
  /// 1 / spacing(), rounded once.
  double inverse_spacing() const { return inverse_spacing_; }
  /// Every node but the last is exactly first() + i * spacing(), as Axis::uniform makes them
  /// (the last is last()): interpolation then computes a cell's lower node instead of
  /// looking it up (linear_stencil).
  bool equispaced() const { return equispaced_; }

  /// Cell index i in [0, size-2] with nodes[i] <= x <= nodes[i+1], clamping x to the axis.
  std::size_t cell(double x) const {
    const std::size_t last_cell = nodes_.size() - 2;
    if (uniform_) {
      const double s = (x - nodes_.front()) / spacing_;
      if (!(s > 0)) return 0;  // also catches NaN
      const auto i = static_cast<std::size_t>(s);
      return std::min(i, last_cell);
    }
    const auto it = std::upper_bound(nodes_.begin(), nodes_.end(), x);
    const auto i = static_cast<std::ptrdiff_t>(it - nodes_.begin()) - 1;
    return std::clamp<std::ptrdiff_t>(i, 0, static_cast<std::ptrdiff_t>(last_cell));
  }

private:
  std::vector<double> nodes_;
  double spacing_ = 0, inverse_spacing_ = 0;
  bool uniform_ = false, equispaced_ = false;
};

/// Tensor-product structured grid in D dimensions.
template <int D>
class Grid {
public:
  Grid() = default;
  explicit Grid(std::array<Axis, D> axes) : axes_(std::move(axes)) {}

  /// Uniform grid with `shape` nodes spanning `box` (nodes on the box faces).
  static Grid uniform(const Box<D>& box, const std::array<std::size_t, D>& shape) {
    std::array<Axis, D> axes;
    for (int a = 0; a < D; ++a) axes[a] = Axis::uniform(box.lower[a], box.upper[a], shape[a]);
    return Grid(std::move(axes));
  }

  const Axis& axis(int a) const { return axes_[a]; }
  std::size_t shape(int a) const { return axes_[a].size(); }
  std::array<std::size_t, D> shape() const {
    std::array<std::size_t, D> s{};
    for (int a = 0; a < D; ++a) s[a] = axes_[a].size();
    return s;
  }
  std::size_t node_count() const {
    std::size_t n = 1;
    for (int a = 0; a < D; ++a) n *= axes_[a].size();
    return n;
  }
  bool is_uniform() const {
    for (int a = 0; a < D; ++a)
      if (!axes_[a].is_uniform()) return false;
    return true;
  }
  Box<D> bounds() const {
    Box<D> b;
    for (int a = 0; a < D; ++a) {
      b.lower[a] = axes_[a].first();
      b.upper[a] = axes_[a].last();
    }
    return b;
  }

  std::size_t linear_index(const std::array<std::size_t, D>& ijk) const {
    std::size_t idx = 0;
    for (int a = D - 1; a >= 0; --a) idx = idx * axes_[a].size() + ijk[a];
    return idx;
  }
  std::array<std::size_t, D> multi_index(std::size_t idx) const {
    std::array<std::size_t, D> ijk{};
    for (int a = 0; a < D; ++a) {
      ijk[a] = idx % axes_[a].size();
      idx /= axes_[a].size();
    }
    return ijk;
  }
  Vec<D> node(std::size_t idx) const {
    const auto ijk = multi_index(idx);
    Vec<D> x{};
    for (int a = 0; a < D; ++a) x[a] = axes_[a].node(ijk[a]);
    return x;
  }

private:
  std::array<Axis, D> axes_{};
};

}  // namespace partrans
