// The data rows of a PIV export, column by column.
#include "piv/column_rows.hpp"

#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace partrans::io::piv {

namespace {

std::string column_text(const ColumnLayout& layout, std::size_t index) {
  return fmt::format("column {} ({})", index + 1, layout.names[index]);
}

double number_at(const TextFile& file, std::size_t line, const ColumnLayout& layout,
                 const std::vector<std::string_view>& fields, std::size_t index) {
  const std::string_view field = fields[index];
  if (layout.empty_is_missing && trim(field).empty()) return std::numeric_limits<double>::quiet_NaN();
  if (auto value = parse_number(field, layout.decimal_comma)) return *value;
  file.fail(line, fmt::format("{}: expected a number, found '{}'", column_text(layout, index), trim(field)));
}

double position_at(const TextFile& file, std::size_t line, const ColumnLayout& layout,
                   const std::vector<std::string_view>& fields, std::size_t index) {
  const double value = number_at(file, line, layout, fields, index);
  if (!std::isfinite(value))
    file.fail(line, fmt::format("{}: expected a finite position, found '{}'", column_text(layout, index),
                                trim(fields[index])));
  return value;
}

}  // namespace

std::vector<PointRow> read_rows(const TextFile& file, std::size_t first, const ColumnLayout& layout,
                                const std::optional<AnnouncedRows>& announced) {
  std::vector<PointRow> rows;
  if (announced) rows.reserve(announced->count);
  for (std::size_t line = first; line <= file.line_count(); ++line) {
    const std::string_view text = trim(file.line(line));
    if (text.empty() || text.front() == '#') continue;
    if (announced && rows.size() == announced->count)
      file.fail(line, fmt::format("more data rows than the {} that {} announces", announced->count, announced->by));
    const auto fields = split_fields(text, layout.separator);
    if (fields.size() != layout.names.size())
      file.fail(line, fmt::format("expected {} columns ({}), found {}", layout.names.size(), join(layout.names),
                                  fields.size()));
    PointRow row;
    row.line = line;
    row.x = position_at(file, line, layout, fields, layout.x);
    row.y = position_at(file, line, layout, fields, layout.y);
    row.u = number_at(file, line, layout, fields, layout.u);
    row.v = number_at(file, line, layout, fields, layout.v);
    for (const auto& s : layout.status)
      if (s.invalid(number_at(file, line, layout, fields, s.index))) row.flagged = true;
    rows.push_back(row);
  }
  if (announced && rows.size() < announced->count)
    file.fail(file.line_count() + 1, fmt::format("expected {} data rows ({}), the file ends after {}; truncated?",
                                                 announced->count, announced->by, rows.size()));
  return rows;
}

bool invalid_unless_positive(double status) { return !(status > 0); }
bool invalid_if_zero(double status) { return std::isnan(status) || status == 0; }
bool invalid_unless_zero(double status) { return !(status == 0); }

}  // namespace partrans::io::piv
