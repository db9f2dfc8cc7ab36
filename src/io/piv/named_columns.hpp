#pragma once
// Private to partrans_io: from the column names of a header ("x [mm]", "u (m/s)", "flags") to a
// ColumnLayout and the units the columns state.
#include <cstddef>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "piv/column_rows.hpp"
#include "piv/text_file.hpp"

namespace partrans::io::piv {

/// A status column a format knows by name, and when it marks a vector invalid.
struct StatusName {
  std::string_view name;  ///< lower case
  bool (*invalid)(double status);
};

struct NamedLayout {
  ColumnLayout layout;  ///< names, x y u v and status indices set; the caller sets how fields are written
  std::string length_unit;
  std::string velocity_unit;
};

/// Whether the names include x, y, u and v.
bool names_xyuv(const std::vector<ColumnName>& names);

/// The layout of the columns `names` (from header line `line`): x, y, u, v required, the
/// status columns found among `statuses`, all other columns ignored. Units: those of x and y
/// (which must agree when both are given), those of u and v (likewise), through
/// stated_length_unit and stated_velocity_unit. IoError "FILE:LINE: " when a required column
/// is missing or one appears twice.
NamedLayout named_layout(const TextFile& file, std::size_t line, const std::vector<ColumnName>& names,
                         std::initializer_list<StatusName> statuses);

/// A length unit as the file states it, pixels spelled "px" ("pixel", "pixels", "pix").
std::string stated_length_unit(std::string_view unit);
/// A velocity unit as the file states it; a bare pixel unit (TSI's and DaVis's "pixel": a
/// displacement over the frame pair) reads as "px/frame".
std::string stated_velocity_unit(std::string_view unit);

/// "x [mm]": a column's name with its unit, for messages.
std::string display_name(const ColumnName& column);

}  // namespace partrans::io::piv
