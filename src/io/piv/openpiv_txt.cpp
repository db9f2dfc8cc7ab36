// OpenPIV text (tools.save): whitespace columns x y u v [s2n | flags mask], optionally under a
// '#' header naming them; pixels and pixels per frame unless the names give units.
#include <cstddef>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "piv/column_rows.hpp"
#include "piv/formats.hpp"
#include "piv/named_columns.hpp"

namespace partrans::io::piv {

PointTable read_openpiv_txt(const TextFile& file) {
  // A '#' line before the data that names x, y, u and v is the header; other '#' lines are
  // comments.
  std::size_t header = 0;
  std::vector<ColumnName> names;
  std::size_t data = file.next_nonblank(1);
  for (; data <= file.line_count(); data = file.next_nonblank(data + 1)) {
    const std::string_view text = trim(file.line(data));
    if (text.front() != '#') break;
    auto candidate = parse_header(trim(text.substr(1)), Separator::whitespace);
    if (header == 0 && names_xyuv(candidate)) {
      header = data;
      names = std::move(candidate);
    }
  }
  if (data > file.line_count())
    file.fail(std::max<std::size_t>(1, file.line_count()), "expected rows x y u v ..., found none");

  NamedLayout named;
  if (header > 0) {
    named =
        named_layout(file, header, names,
                     {{"flags", invalid_unless_zero}, {"flag", invalid_unless_zero}, {"mask", invalid_unless_zero}});
  } else {
    const std::size_t columns = split_fields(file.line(data), Separator::whitespace).size();
    if (columns == 4) {
      names = {{"x", ""}, {"y", ""}, {"u", ""}, {"v", ""}};
    } else if (columns == 5) {
      names = {{"x", ""}, {"y", ""}, {"u", ""}, {"v", ""}, {"s2n", ""}};
    } else if (columns == 6) {
      names = {{"x", ""}, {"y", ""}, {"u", ""}, {"v", ""}, {"flags", ""}, {"mask", ""}};
    } else {
      file.fail(data, fmt::format("expected 4 columns (x y u v), 5 (x y u v s2n) or 6 (x y u v flags mask) "
                                  "without a '# x y u v ...' header, found {}",
                                  columns));
    }
    named = named_layout(file, data, names, {{"flags", invalid_unless_zero}, {"mask", invalid_unless_zero}});
  }
  named.layout.separator = Separator::whitespace;

  PointTable table;
  table.rows = read_rows(file, data, named.layout);
  table.length_unit = named.length_unit.empty() ? std::string("px") : named.length_unit;
  table.velocity_unit = named.velocity_unit.empty() ? std::string("px/frame") : named.velocity_unit;
  table.format = "OpenPIV text";
  table.header_line = header;
  return table;
}

}  // namespace partrans::io::piv
