#pragma once
// Private to partrans_io: the rows a PIV format reader produces and the one function that
// turns them into a VectorFieldData on the tensor grid they form.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "partrans/io/field_data.hpp"
#include "piv/text_file.hpp"

namespace partrans::io::piv {

/// One vector of a PIV export as its row states it.
struct PointRow {
  double x = 0;
  double y = 0;
  double u = 0;  ///< NaN (or infinite) when the file has no valid vector there
  double v = 0;
  bool flagged = false;  ///< a status, mask or flag column marks the vector invalid
  std::size_t line = 0;  ///< where the row is in the file (1-based)
};

/// What a format reader hands to build_field.
struct PointTable {
  std::vector<PointRow> rows;
  std::string length_unit;
  std::string velocity_unit;
  std::string format;  ///< in words: "TSI Insight .vec"
  /// The grid size the header announces (TSI's ZONE I, J; DaVis's nx ny), in either order.
  std::optional<std::array<std::size_t, 2>> announced_shape;
  std::string announced_by;     ///< "ZONE I=63, J=63": names it in messages
  std::size_t header_line = 1;  ///< the (last) header line, 0 when there is none
};

/// Relative tolerance, to the largest gap between distinct coordinates, within which two x (or
/// two y) are the same grid line.
inline constexpr double same_coordinate_tolerance = 1e-6;
/// An axis whose nodes all lie within this fraction of its mean spacing from equally spaced
/// ones is made uniform: the exports print coordinates to about 6 significant digits.
inline constexpr double uniform_axis_tolerance = 1e-3;

/// Maps each row to its node of the tensor grid of the distinct x and y (any row order),
/// and fills values (NaN at invalid nodes), valid and the invalid counts (flagged first, then
/// non_finite). IoError "FILE:LINE: " when there are no rows, fewer than 2 distinct x or y,
/// a point occurs twice ("duplicate point", the second row), the points are not a tensor grid
/// ("scattered points: not a structured grid", the first row of a grid line with another
/// number of points than most), or the grid differs from the announced shape.
VectorFieldData<2> build_field(const TextFile& file, PointTable table);

}  // namespace partrans::io::piv
