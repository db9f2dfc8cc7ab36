// PIVlab ASCII export: "PIVlab ..., ASCII chart output" and "FRAME: ..." lines (optional), a
// header "x [m],y [m],u [m/s],v [m/s],Vector type [-],...", rows with NaN for missing vectors.
#include <cstddef>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "piv/column_rows.hpp"
#include "piv/formats.hpp"
#include "piv/named_columns.hpp"

namespace partrans::io::piv {

PointTable read_pivlab_txt(const TextFile& file) {
  std::size_t header = file.next_nonblank(1);
  for (; header <= file.line_count(); header = file.next_nonblank(header + 1)) {
    const std::string low = lower(trim(file.line(header)));
    if (!low.starts_with("pivlab") && !low.starts_with("frame:") && !low.starts_with('#')) break;
  }
  if (header > file.line_count())
    file.fail(std::max<std::size_t>(1, file.line_count()),
              "expected PIVlab's column header (x [m],y [m],u [m/s],v [m/s],...), found none");
  const std::string_view text = trim(file.line(header));
  const Separator separator = separator_of_header(text);
  const auto names = parse_header(text, separator);
  if (!names_xyuv(names))
    file.fail(header,
              fmt::format("expected PIVlab's column header (x [m],y [m],u [m/s],v [m/s],...), found '{}'", text));
  NamedLayout named = named_layout(file, header, names, {{"vector type", invalid_if_zero}});
  named.layout.separator = separator;
  named.layout.empty_is_missing = separator != Separator::whitespace;

  PointTable table;
  table.rows = read_rows(file, header + 1, named.layout);
  table.length_unit = std::move(named.length_unit);
  table.velocity_unit = std::move(named.velocity_unit);
  table.format = "PIVlab text export";
  table.header_line = header;
  return table;
}

}  // namespace partrans::io::piv
