#pragma once
// Searches for the nodes of an axis within reach of a point: the box of nodes a particle's
// kernel support covers, for the scatter onto a grid (grid_scatter.hpp).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

#include "partrans/core/grid/grid.hpp"

namespace partrans::detail {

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

}  // namespace partrans::detail
