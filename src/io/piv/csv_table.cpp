// Plain CSV: a header naming x, y, u, v (z, w ignored; valid, mask, flag status columns; units
// in brackets or parentheses), then rows.
#include <cstddef>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "piv/column_rows.hpp"
#include "piv/formats.hpp"
#include "piv/named_columns.hpp"

namespace partrans::io::piv {

PointTable read_csv_table(const TextFile& file) {
  // The header is the first line, or the first '#' line naming x, y, u, v after '#' comments.
  std::size_t header = file.next_nonblank(1);
  std::string_view text;
  Separator separator = Separator::comma;
  std::vector<ColumnName> names;
  while (true) {
    text = trim(file.line(header));
    const bool comment = text.starts_with('#');
    if (comment) text = trim(text.substr(1));
    separator = separator_of_header(text);
    names = parse_header(text, separator);
    const std::size_t next = file.next_nonblank(header + 1);
    if (!comment || names_xyuv(names) || next > file.line_count()) break;
    header = next;
  }
  if (!names_xyuv(names))
    file.fail(header, fmt::format("expected a header naming the columns x, y, u, v (as \"x [mm],y [mm],u [m/s],"
                                  "v [m/s]\"), found '{}'",
                                  text));
  NamedLayout named = named_layout(file, header, names,
                                   {{"valid", invalid_if_zero},
                                    {"mask", invalid_unless_zero},
                                    {"flag", invalid_unless_zero},
                                    {"flags", invalid_unless_zero}});
  named.layout.separator = separator;
  named.layout.decimal_comma = separator != Separator::comma;
  named.layout.empty_is_missing = separator != Separator::whitespace;

  PointTable table;
  table.rows = read_rows(file, header + 1, named.layout);
  table.length_unit = std::move(named.length_unit);
  table.velocity_unit = std::move(named.velocity_unit);
  table.format = "CSV";
  table.header_line = header;
  return table;
}

}  // namespace partrans::io::piv
