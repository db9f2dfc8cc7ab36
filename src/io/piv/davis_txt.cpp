// LaVision DaVis text export: `#DaVis 8.1.6 2D-vector 32 64 64 "position" "mm" "position" "mm"
// "velocity" "m/s"`, then nx*ny tab-separated rows x y u v with a decimal comma.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "piv/column_rows.hpp"
#include "piv/formats.hpp"
#include "piv/named_columns.hpp"

namespace partrans::io::piv {

namespace {

struct Word {
  std::string text;
  bool quoted;
};

std::vector<Word> words_of(const TextFile& file, std::size_t line) {
  std::vector<Word> out;
  const std::string_view s = file.line(line);
  std::size_t i = 0;
  while (i < s.size()) {
    if (s[i] == ' ' || s[i] == '\t') {
      ++i;
    } else if (s[i] == '"') {
      const auto end = s.find('"', i + 1);
      if (end == std::string_view::npos) file.fail(line, "unterminated quoted string in the #DaVis header");
      out.push_back({std::string(s.substr(i + 1, end - i - 1)), true});
      i = end + 1;
    } else {
      const std::size_t start = i;
      while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '"') ++i;
      out.push_back({std::string(s.substr(start, i - start)), false});
    }
  }
  return out;
}

constexpr std::string_view expected_header =
    "expected a DaVis vector header like #DaVis 8.1.6 2D-vector 32 64 64 \"position\" \"mm\" \"position\" \"mm\" "
    "\"velocity\" \"m/s\"";

}  // namespace

PointTable read_davis_txt(const TextFile& file, bool zero_is_invalid) {
  const std::size_t line = file.next_nonblank(1);
  const auto words = words_of(file, line);
  if (words.empty() || lower(words[0].text) != "#davis")
    file.fail(line, fmt::format("{}; found '{}'", expected_header, trim(file.line(line))));
  if (words.size() < 3 || lower(words[2].text) != "2d-vector")
    file.fail(line, fmt::format("a DaVis '{}' export; expected a 2D-vector export (x y u v)",
                                words.size() < 3 ? std::string() : words[2].text));
  std::vector<std::size_t> sizes;
  std::size_t k = 3;
  for (; k < words.size() && !words[k].quoted; ++k) {
    const auto n = parse_number(words[k].text);
    if (!n || *n < 1 || *n != double(static_cast<std::size_t>(*n)))
      file.fail(line, fmt::format("{}; '{}' is not a positive whole number", expected_header, words[k].text));
    sizes.push_back(static_cast<std::size_t>(*n));
  }
  std::vector<std::string> quoted;
  for (; k < words.size(); ++k) quoted.push_back(words[k].text);
  if (sizes.size() < 2 || quoted.size() < 6)
    file.fail(line,
              fmt::format("{}: the grid size nx ny and the names and units of x, y and the velocity", expected_header));
  const std::size_t nx = sizes[sizes.size() - 2];
  const std::size_t ny = sizes[sizes.size() - 1];

  // Quantity/unit pairs: x, y, then the vector.
  const std::vector<ColumnName> names{{"x", quoted[1]}, {"y", quoted[3]}, {"u", quoted[5]}, {"v", quoted[5]}};
  NamedLayout named = named_layout(file, line, names, {});
  named.layout.separator = Separator::whitespace;
  named.layout.decimal_comma = true;

  PointTable table;
  const std::string announced_by = fmt::format("the #DaVis header ({} {})", nx, ny);
  table.rows = read_rows(file, line + 1, named.layout, AnnouncedRows{nx * ny, announced_by});
  if (zero_is_invalid)
    for (auto& row : table.rows)
      if (row.u == 0 && row.v == 0) row.flagged = true;
  table.length_unit = std::move(named.length_unit);
  table.velocity_unit = std::move(named.velocity_unit);
  table.format = "LaVision DaVis text export";
  table.announced_shape = std::array<std::size_t, 2>{nx, ny};
  table.announced_by = announced_by;
  table.header_line = line;
  return table;
}

}  // namespace partrans::io::piv
