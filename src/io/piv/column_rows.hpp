#pragma once
// Private to partrans_io: reading the data rows of a PIV export once its header has said which
// column holds what.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "piv/point_grid.hpp"
#include "piv/text_file.hpp"

namespace partrans::io::piv {

/// A column whose value says whether the row's vector is valid.
struct StatusColumn {
  std::size_t index = 0;
  bool (*invalid)(double status) = nullptr;  ///< true: the vector is invalid (NaN must give true)
};

/// Where x, y, u, v and the status columns are, and how the fields are written.
struct ColumnLayout {
  std::vector<std::string> names;  ///< one per column, as messages name them
  std::size_t x = 0, y = 1, u = 2, v = 3;
  std::vector<StatusColumn> status;
  Separator separator = Separator::whitespace;
  bool decimal_comma = false;
  bool empty_is_missing = false;  ///< an empty u, v or status field is NaN (CSV writers leave NaN empty)
};

/// The number of rows the header announces.
struct AnnouncedRows {
  std::size_t count = 0;
  std::string by;  ///< "ZONE I=63, J=63"
};

/// Reads the rows from line `first` to the end, skipping blank lines and lines starting with
/// '#'. Every row must have names.size() fields; x and y must be finite numbers, u, v and the
/// status fields numbers (NaN allowed). Only the columns of the layout are parsed. With
/// `announced`, exactly that many rows ("truncated?" when fewer). IoError "FILE:LINE: ".
std::vector<PointRow> read_rows(const TextFile& file, std::size_t first, const ColumnLayout& layout,
                                const std::optional<AnnouncedRows>& announced = std::nullopt);

/// Status rules.
bool invalid_unless_positive(double status);  ///< TSI CHC: valid when > 0
bool invalid_if_zero(double status);          ///< a `valid` column, PIVlab's vector type
bool invalid_unless_zero(double status);      ///< a `mask` or `flags` column

}  // namespace partrans::io::piv
