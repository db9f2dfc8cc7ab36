#pragma once
// Uniform bins over the particles' bounding box, for finding the particles within a kernel's
// support of a point without an all-pairs loop. Particles are listed cell by cell in
// increasing cell index and, inside a cell, in store order: every query visits them in a
// fixed order, so sums built from a query do not depend on the thread count.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "partrans/core/error.hpp"
#include "partrans/core/field/velocity_field.hpp"

namespace partrans {

template <int D>
class CellList {
public:
  /// Bins `points` into cubic cells of side at least `cell_size` (> 0). The cells may be
  /// enlarged so that there are no more of them than about 8 per point.
  CellList(ConstPoints<D> points, double cell_size) { rebuild(points, cell_size); }
  /// An empty list (queries visit nothing) to be filled by `rebuild`.
  CellList() = default;

  /// Bins `points` as the constructor does, in the arrays of the previous binning: no
  /// allocation once the point and cell counts stop growing.
  void rebuild(ConstPoints<D> points, double cell_size) {
    PARTRANS_REQUIRE(cell_size > 0, ConfigError, "CellList: cell size must be positive");
    points_ = points;
    const std::size_t n = points.size;
    for (int a = 0; a < D; ++a) {
      lower_[a] = 0;
      double hi = 0;
      if (n > 0) {
        const auto [mn, mx] = std::minmax_element(points.axis[a], points.axis[a] + n);
        lower_[a] = *mn;
        hi = *mx;
      }
      extent_[a] = hi - lower_[a];
    }
    cell_ = cell_size;
    for (;;) {
      std::size_t cells = 1;
      for (int a = 0; a < D; ++a) {
        count_[a] = static_cast<std::size_t>(extent_[a] / cell_) + 1;
        cells *= count_[a];
      }
      if (cells <= 8 * n + 64) break;
      cell_ *= 2;
    }
    std::size_t cells = 1;
    for (int a = 0; a < D; ++a) cells *= count_[a];
    start_.assign(cells + 1, 0);
    cell_of_.resize(n);
    for (std::size_t p = 0; p < n; ++p) {
      cell_of_[p] = cell_index(p);
      ++start_[cell_of_[p] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    order_.resize(n);
    // Stable counting sort with start_[c] as the fill pointer of cell c (no copy of start_):
    // it ends at the start of cell c + 1, so shifting by one restores the starts.
    for (std::size_t p = 0; p < n; ++p) order_[start_[cell_of_[p]]++] = p;
    for (std::size_t c = cells; c-- > 1;) start_[c] = start_[c - 1];
    start_[0] = 0;
  }

  /// Calls f(p) for every particle p in the cells that intersect the cube of half-width
  /// `radius` around x (a superset of the particles within `radius`).
  template <class F>
  void for_each_near(const Vec<D>& x, double radius, F&& f) const {
    if (order_.empty()) return;
    std::array<std::ptrdiff_t, D> lo, hi;
    for (int a = 0; a < D; ++a) {
      const double s0 = std::floor((x[a] - radius - lower_[a]) / cell_);
      const double s1 = std::floor((x[a] + radius - lower_[a]) / cell_);
      const auto last = static_cast<double>(count_[a] - 1);
      if (s1 < 0 || s0 > last) return;
      lo[a] = static_cast<std::ptrdiff_t>(std::max(s0, 0.0));
      hi[a] = static_cast<std::ptrdiff_t>(std::min(s1, last));
    }
    std::array<std::ptrdiff_t, D> c = lo;
    for (;;) {
      std::size_t idx = 0;
      for (int a = D - 1; a >= 0; --a) idx = idx * count_[a] + static_cast<std::size_t>(c[a]);
      for (std::size_t k = start_[idx]; k < start_[idx + 1]; ++k) f(order_[k]);
      int a = 0;
      for (; a < D; ++a) {
        if (++c[a] <= hi[a]) break;
        c[a] = lo[a];
      }
      if (a == D) break;
    }
  }

  double cell_size() const { return cell_; }

private:
  std::size_t cell_index(std::size_t p) const {
    std::size_t idx = 0;
    for (int a = D - 1; a >= 0; --a) {
      auto s = static_cast<std::size_t>((points_.axis[a][p] - lower_[a]) / cell_);
      idx = idx * count_[a] + std::min(s, count_[a] - 1);
    }
    return idx;
  }

  ConstPoints<D> points_;
  Vec<D> lower_{}, extent_{};
  double cell_ = 1;
  std::array<std::size_t, D> count_{};
  std::vector<std::size_t> start_, order_;
  std::vector<std::size_t> cell_of_;  // cell of each point, kept for the next rebuild's capacity
};

}  // namespace partrans
