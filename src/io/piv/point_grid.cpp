// Scattered PIV rows onto the tensor grid they form.
#include "piv/point_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <utility>

#include <fmt/format.h>

namespace partrans::io::piv {

namespace {

/// The distinct values of one coordinate and which of them each row has.
struct GridLines {
  std::vector<double> nodes;        ///< increasing: the mean of the values of each line
  std::vector<std::size_t> of_row;  ///< of_row[r]: the line of row r
  std::vector<std::size_t> count;   ///< rows on each line
};

GridLines grid_lines(const std::vector<double>& values) {
  const std::size_t n = values.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  double largest_gap = 0;
  double largest_abs = 0;
  for (std::size_t k = 0; k < n; ++k) {
    largest_abs = std::max(largest_abs, std::abs(values[order[k]]));
    if (k > 0) largest_gap = std::max(largest_gap, values[order[k]] - values[order[k - 1]]);
  }
  // Rounding noise of the largest coordinate counts as the same value even when all are equal.
  const double tolerance = std::max(same_coordinate_tolerance * largest_gap, 1e-12 * largest_abs);

  GridLines lines;
  lines.of_row.resize(n);
  double start = 0;
  double sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double x = values[order[k]];
    if (k == 0 || x - start > tolerance) {
      if (k > 0) lines.nodes.push_back(sum / double(lines.count.back()));
      start = x;
      sum = 0;
      lines.count.push_back(0);
    }
    sum += x;
    ++lines.count.back();
    lines.of_row[order[k]] = lines.count.size() - 1;
  }
  if (n > 0) lines.nodes.push_back(sum / double(lines.count.back()));
  return lines;
}

/// The most common number of points on a line (the larger one on a tie).
std::size_t usual_count(const std::vector<std::size_t>& counts) {
  std::map<std::size_t, std::size_t> how_often;
  for (auto c : counts) ++how_often[c];
  std::size_t best = 0;
  std::size_t best_often = 0;
  for (const auto& [c, often] : how_often)
    if (often >= best_often) {
      best = c;
      best_often = often;
    }
  return best;
}

Axis make_axis(std::vector<double> nodes) {
  const std::size_t n = nodes.size();
  const double first = nodes.front();
  const double last = nodes.back();
  const double spacing = (last - first) / double(n - 1);
  bool uniform = true;
  for (std::size_t i = 0; i < n && uniform; ++i)
    uniform = std::abs(nodes[i] - (first + double(i) * spacing)) <= uniform_axis_tolerance * spacing;
  return uniform ? Axis::uniform(first, last, n) : Axis::from_nodes(std::move(nodes));
}

}  // namespace

VectorFieldData<2> build_field(const TextFile& file, PointTable table) {
  const auto& rows = table.rows;
  if (rows.empty())
    file.fail(std::max<std::size_t>(1, file.line_count()),
              table.header_line > 0
                  ? fmt::format("expected rows of vectors after the header (line {}), found none", table.header_line)
                  : std::string("expected rows of vectors, found none"));

  std::vector<double> xs(rows.size());
  std::vector<double> ys(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    xs[r] = rows[r].x;
    ys[r] = rows[r].y;
  }
  const GridLines gx = grid_lines(xs);
  const GridLines gy = grid_lines(ys);
  const std::size_t nx = gx.nodes.size();
  const std::size_t ny = gy.nodes.size();
  if (nx < 2 || ny < 2)
    file.fail(rows.front().line,
              fmt::format("all {} points have the same {} ({}); expected a 2D plane with at least 2 distinct x "
                          "and 2 distinct y",
                          rows.size(), nx < 2 ? "x" : "y", nx < 2 ? gx.nodes.front() : gy.nodes.front()));

  // Every node at most once, in the order of the file.
  constexpr std::size_t none = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> row_of_node(nx * ny, none);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::size_t node = gx.of_row[r] + nx * gy.of_row[r];
    if (row_of_node[node] != none)
      file.fail(rows[r].line, fmt::format("duplicate point ({}, {}): also on line {}; expected every point of the "
                                          "grid once",
                                          rows[r].x, rows[r].y, rows[row_of_node[node]].line));
    row_of_node[node] = r;
  }
  if (rows.size() != nx * ny) {
    // Some grid line has another number of points than the others: the first row on one.
    const std::size_t usual_x = usual_count(gx.count);
    const std::size_t usual_y = usual_count(gy.count);
    std::size_t bad = none;
    for (std::size_t r = 0; r < rows.size() && bad == none; ++r)
      if (gx.count[gx.of_row[r]] != usual_x || gy.count[gy.of_row[r]] != usual_y) bad = r;
    for (std::size_t r = 0; r < rows.size() && bad == none; ++r)
      if (gx.count[gx.of_row[r]] < ny || gy.count[gy.of_row[r]] < nx) bad = r;
    const std::size_t r = bad == none ? 0 : bad;
    const std::size_t cx = gx.count[gx.of_row[r]];
    const std::size_t cy = gy.count[gy.of_row[r]];
    std::string why;
    if (cx != usual_x)
      why = fmt::format("its line x = {} has {} points, most have {}", gx.nodes[gx.of_row[r]], cx, usual_x);
    if (cy != usual_y)
      why += fmt::format("{}its line y = {} has {} points, most have {}", why.empty() ? "" : "; ",
                         gy.nodes[gy.of_row[r]], cy, usual_y);
    if (why.empty())
      why = cx < ny
                ? fmt::format("its line x = {} has {} of the {} points of a full line", gx.nodes[gx.of_row[r]], cx, ny)
                : fmt::format("its line y = {} has {} of the {} points of a full line", gy.nodes[gy.of_row[r]], cy, nx);
    file.fail(rows[r].line,
              fmt::format("scattered points: not a structured grid: point ({}, {}): {} ({} points on {} distinct x "
                          "and {} distinct y; a tensor grid has all {} pairs once)",
                          rows[r].x, rows[r].y, why, rows.size(), nx, ny, nx * ny));
  }
  if (table.announced_shape) {
    const auto [a, b] = *table.announced_shape;
    if (!((a == nx && b == ny) || (a == ny && b == nx)))
      file.fail(std::max<std::size_t>(1, table.header_line),
                fmt::format("the points form a {}x{} grid but {} announces {}x{}", nx, ny, table.announced_by, a, b));
  }

  VectorFieldData<2> out;
  out.grid = Grid<2>({make_axis(gx.nodes), make_axis(gy.nodes)});
  const std::size_t nodes = nx * ny;
  out.values.assign(2 * nodes, std::numeric_limits<double>::quiet_NaN());
  out.valid.assign(nodes, 0);
  for (std::size_t node = 0; node < nodes; ++node) {
    const PointRow& row = rows[row_of_node[node]];
    if (row.flagged) {
      ++out.invalid.flagged;
    } else if (!std::isfinite(row.u) || !std::isfinite(row.v)) {
      ++out.invalid.non_finite;
    } else {
      out.values[2 * node] = row.u;
      out.values[2 * node + 1] = row.v;
      out.valid[node] = 1;
    }
  }
  out.length_unit = std::move(table.length_unit);
  out.velocity_unit = std::move(table.velocity_unit);
  out.format = std::move(table.format);
  out.source = file.path();
  return out;
}

}  // namespace partrans::io::piv
