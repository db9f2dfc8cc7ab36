// TSI Insight .vec: a Tecplot ASCII header (TITLE, VARIABLES, DATASETAUXDATA, ZONE I J F=POINT)
// and I*J comma-separated rows X, Y, U, V, CHC, ...
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "piv/column_rows.hpp"
#include "piv/formats.hpp"
#include "piv/named_columns.hpp"

namespace partrans::io::piv {

namespace {

struct Token {
  enum Kind { word, quoted, equals } kind;
  std::string text;
  std::size_t line;
};

/// Tecplot header tokens: words, "quoted strings" and '=', separated by white space and commas.
std::vector<Token> tokens_of(const TextFile& file, std::size_t first, std::size_t last) {
  std::vector<Token> out;
  for (std::size_t line = first; line <= last; ++line) {
    const std::string_view s = file.line(line);
    std::size_t i = 0;
    while (i < s.size()) {
      const char c = s[i];
      if (c == ' ' || c == '\t' || c == ',' || c == '\r') {
        ++i;
      } else if (c == '=') {
        out.push_back({Token::equals, "=", line});
        ++i;
      } else if (c == '"') {
        const auto end = s.find('"', i + 1);
        if (end == std::string_view::npos) file.fail(line, "unterminated quoted string in the Tecplot header");
        out.push_back({Token::quoted, std::string(s.substr(i + 1, end - i - 1)), line});
        i = end + 1;
      } else {
        const std::size_t start = i;
        while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != ',' && s[i] != '=' && s[i] != '"' && s[i] != '\r')
          ++i;
        out.push_back({Token::word, std::string(s.substr(start, i - start)), line});
      }
    }
  }
  return out;
}

bool is_keyword(const std::string& word) {
  const std::string w = lower(word);
  return w == "zone" || w == "title" || w == "variables" || w == "datasetauxdata" || w == "auxdata" ||
         w == "varauxdata" || w == "text" || w == "geometry" || w == "filetype";
}

struct Header {
  std::vector<std::string> variables;  ///< as written: "X mm"
  std::size_t variables_line = 0;
  std::map<std::string, std::string> zone;  ///< upper-case key -> value: I, J, K, F, T
  std::size_t zone_line = 0;
};

Header parse_header_tokens(const std::vector<Token>& t) {
  Header h;
  const auto followed_by_equals = [&](std::size_t i) { return i + 1 < t.size() && t[i + 1].kind == Token::equals; };
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i].kind != Token::word) continue;
    const std::string key = lower(t[i].text);
    if (key == "variables" && followed_by_equals(i) && h.variables_line == 0) {
      h.variables_line = t[i].line;
      std::size_t k = i + 2;
      for (; k < t.size(); ++k) {
        if (t[k].kind == Token::quoted ||
            (t[k].kind == Token::word && !is_keyword(t[k].text) && !followed_by_equals(k)))
          h.variables.push_back(t[k].text);
        else
          break;
      }
      i = k - 1;
    } else if (key == "zone" && h.zone_line == 0) {
      h.zone_line = t[i].line;
      std::size_t k = i + 1;
      while (k + 2 < t.size() && t[k].kind == Token::word && t[k + 1].kind == Token::equals &&
             t[k + 2].kind != Token::equals) {
        std::string name = t[k].text;
        for (char& c : name)
          if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
        h.zone[name] = t[k + 2].text;
        k += 3;
      }
      i = k - 1;
    }
  }
  return h;
}

std::size_t zone_size(const TextFile& file, const Header& h, const std::string& key, bool required) {
  const auto it = h.zone.find(key);
  if (it == h.zone.end()) {
    if (required) file.fail(h.zone_line, fmt::format("ZONE has no {}=; expected ZONE I=.., J=.., F=POINT", key));
    return 1;
  }
  const auto n = parse_number(it->second);
  if (!n || *n < 1 || *n != double(static_cast<std::size_t>(*n)))
    file.fail(h.zone_line, fmt::format("ZONE {}={}: expected a positive whole number", key, it->second));
  return static_cast<std::size_t>(*n);
}

}  // namespace

PointTable read_tsi_vec(const TextFile& file) {
  const std::size_t first = file.next_nonblank(1);
  // The data start at the first line that starts like a number (a bad row among them is then
  // reported as such, not taken for more header).
  const auto starts_numeric = [](std::string_view s) {
    s = trim(s);
    return !s.empty() && ((s[0] >= '0' && s[0] <= '9') || s[0] == '-' || s[0] == '+' || s[0] == '.');
  };
  std::size_t data = first;
  while (data <= file.line_count() && !starts_numeric(file.line(data))) ++data;
  const std::size_t last_header = data - 1;
  if (last_header < first)
    file.fail(first, "expected a Tecplot header (TITLE=, VARIABLES=, ZONE I=.., J=..) before the data rows");
  const Header h = parse_header_tokens(tokens_of(file, first, last_header));
  if (h.variables_line == 0)
    file.fail(first,
              "the header has no VARIABLES=; expected a TSI Insight .vec header (VARIABLES=\"X mm\", "
              "\"Y mm\", \"U m/s\", \"V m/s\", \"CHC\", ... ZONE I=.., J=.., F=POINT)");
  if (h.zone_line == 0) file.fail(last_header, "the header has no ZONE; expected ZONE I=.., J=.., F=POINT");

  const std::size_t ni = zone_size(file, h, "I", true);
  const std::size_t nj = zone_size(file, h, "J", true);
  const std::size_t nk = zone_size(file, h, "K", false);
  if (nk != 1) file.fail(h.zone_line, fmt::format("ZONE K={}: expected a 2D zone (K=1)", nk));
  for (const char* key : {"F", "DATAPACKING"})
    if (const auto it = h.zone.find(key); it != h.zone.end() && lower(it->second) != "point")
      file.fail(h.zone_line, fmt::format("ZONE {}={}: expected {}=POINT (one row per vector)", key, it->second, key));

  // "X mm" -> column x in mm; "CHC" -> chc.
  std::vector<ColumnName> names;
  for (const auto& v : h.variables) {
    const std::string_view s = trim(v);
    const auto space = s.find_first_of(" \t");
    ColumnName c;
    c.name = lower(s.substr(0, space));
    if (space != std::string_view::npos) c.unit = std::string(trim(s.substr(space)));
    names.push_back(std::move(c));
  }
  NamedLayout named = named_layout(file, h.variables_line, names, {{"chc", invalid_unless_positive}});
  named.layout.names.clear();
  for (const auto& v : h.variables) named.layout.names.emplace_back(trim(v));
  named.layout.separator = Separator::comma_or_whitespace;

  PointTable table;
  const std::string announced_by = fmt::format("ZONE I={}, J={}", ni, nj);
  table.rows = read_rows(file, data, named.layout, AnnouncedRows{ni * nj, announced_by});
  table.length_unit = std::move(named.length_unit);
  table.velocity_unit = std::move(named.velocity_unit);
  table.format = "TSI Insight .vec";
  table.announced_shape = std::array<std::size_t, 2>{ni, nj};
  table.announced_by = announced_by;
  table.header_line = h.zone_line;
  return table;
}

}  // namespace partrans::io::piv
