#pragma once
// Private to partrans_io: FieldMetadata filled from grids and snapshots the readers hold.
#include <cstddef>
#include <vector>

#include "partrans/core/grid/grid.hpp"
#include "partrans/io/field_data.hpp"
#include "partrans/io/field_metadata.hpp"

namespace partrans::io::detail {

inline AxisMetadata axis_metadata(const Axis& axis) {
  AxisMetadata m;
  m.size = axis.size();
  m.first = axis.first();
  m.last = axis.last();
  m.uniform = axis.is_uniform();
  if (!m.uniform) m.nodes = axis.nodes();
  return m;
}

inline AxisMetadata uniform_axis_metadata(double first, double last, std::size_t size) {
  AxisMetadata m;
  m.size = size;
  m.first = first;
  m.last = last;
  m.uniform = true;
  return m;
}

/// Sets the dimension, axes and bounding box (along the grid's axes) from `grid`.
template <int D>
void set_grid(FieldMetadata& m, const Grid<D>& grid) {
  m.dimension = D;
  for (int a = 0; a < D; ++a) {
    const auto i = static_cast<std::size_t>(a);
    m.axes[i] = axis_metadata(grid.axis(a));
    m.lower[i] = grid.axis(a).first();
    m.upper[i] = grid.axis(a).last();
  }
}

/// What read snapshots show of their file: grid, snapshot count, times and units.
template <int D>
void set_from_snapshots(FieldMetadata& m, const std::vector<VectorFieldData<D>>& snapshots) {
  if (snapshots.empty()) return;
  const auto& first = snapshots.front();
  set_grid<D>(m, first.grid);
  m.format_text = first.format;
  m.snapshots = snapshots.size();
  m.times.clear();
  if (first.time)
    for (const auto& s : snapshots) m.times.push_back(s.time.value_or(0));
  m.time_unit = first.time_unit;
  m.length_unit = first.length_unit;
  m.velocity_unit = first.velocity_unit;
}

}  // namespace partrans::io::detail
