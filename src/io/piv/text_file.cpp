// Lines, fields and numbers of the PIV text exports.
#include "piv/text_file.hpp"

#include <cerrno>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <system_error>

#include <fmt/format.h>

#include "detail/read_counts.hpp"
#include "partrans/core/error.hpp"

namespace partrans::io::piv {

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

}  // namespace

TextFile::TextFile(std::string path) : TextFile(std::move(path), std::string::npos) {}

TextFile::TextFile(std::string path, std::size_t max_bytes) : path_(std::move(path)) {
  std::error_code ec;
  PARTRANS_REQUIRE(!std::filesystem::is_directory(path_, ec), IoError, path_ + ": cannot open file (it is a folder)");
  errno = 0;
  std::ifstream in(path_, std::ios::binary);
  if (!in) {
    const int code = errno;
    throw IoError(
        code ? fmt::format("{}: cannot open file ({})", path_, std::error_code(code, std::generic_category()).message())
             : path_ + ": cannot open file");
  }
  bool cut = false;
  if (max_bytes == std::string::npos) {
    detail::count_read(detail::ReadKind::data);
    std::ostringstream buffer;
    buffer << in.rdbuf();
    PARTRANS_REQUIRE(!in.bad(), IoError, path_ + ": cannot read file");
    text_ = std::move(buffer).str();
  } else {
    detail::count_read(detail::ReadKind::header);
    text_.resize(max_bytes + 1);
    in.read(text_.data(), static_cast<std::streamsize>(text_.size()));
    PARTRANS_REQUIRE(!in.bad(), IoError, path_ + ": cannot read file");
    text_.resize(static_cast<std::size_t>(in.gcount()));
    cut = text_.size() > max_bytes;
    if (cut) text_.resize(max_bytes);
  }

  std::string_view rest(text_);
  if (rest.starts_with("\xEF\xBB\xBF")) rest.remove_prefix(3);
  while (!rest.empty()) {
    const auto end = rest.find('\n');
    std::string_view line = rest.substr(0, end);
    if (end == std::string_view::npos && cut) break;  // a line the head cuts
    if (line.ends_with('\r')) line.remove_suffix(1);
    lines_.push_back(line);
    if (end == std::string_view::npos) break;
    rest.remove_prefix(end + 1);
  }
  if (next_nonblank(1) > line_count())
    fail(1, "empty file; expected a PIV export (TSI .vec, DaVis, OpenPIV, PIVlab or CSV text)");
}

std::size_t TextFile::next_nonblank(std::size_t from) const {
  std::size_t n = from;
  while (n <= lines_.size() && blank(lines_[n - 1])) ++n;
  return n;
}

void TextFile::fail(std::size_t line, const std::string& what) const {
  throw IoError(fmt::format("{}:{}: {}", path_, line, what));
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && is_space(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_space(text.back())) text.remove_suffix(1);
  return text;
}

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

bool blank(std::string_view text) { return trim(text).empty(); }

std::vector<std::string_view> split_fields(std::string_view line, Separator separator) {
  std::vector<std::string_view> fields;
  if (separator == Separator::whitespace || separator == Separator::comma_or_whitespace) {
    const auto is_sep = [separator](char c) {
      return is_space(c) || (separator == Separator::comma_or_whitespace && c == ',');
    };
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && is_sep(line[i])) ++i;
      if (i == line.size()) break;
      const std::size_t start = i;
      while (i < line.size() && !is_sep(line[i])) ++i;
      fields.push_back(line.substr(start, i - start));
    }
    return fields;
  }
  const char sep = separator == Separator::comma ? ',' : separator == Separator::semicolon ? ';' : '\t';
  line = trim(line);
  if (line.empty()) return fields;
  std::size_t start = 0;
  while (true) {
    const auto end = line.find(sep, start);
    fields.push_back(trim(line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start)));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return fields;
}

Separator separator_of_header(std::string_view header) {
  if (header.find(',') != std::string_view::npos) return Separator::comma;
  if (header.find(';') != std::string_view::npos) return Separator::semicolon;
  if (header.find('\t') != std::string_view::npos) return Separator::tab;
  return Separator::whitespace;
}

std::optional<double> parse_number(std::string_view field, bool decimal_comma) {
  field = trim(field);
  if (field.starts_with('+')) field.remove_prefix(1);
  if (field.empty()) return std::nullopt;
  std::string copy;
  if (decimal_comma && field.find(',') != std::string_view::npos) {
    copy.assign(field);
    for (char& c : copy)
      if (c == ',') c = '.';
    field = copy;
  }
  double value = 0;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;  // also out of double's range
  return value;
}

bool all_numbers(const std::vector<std::string_view>& fields, bool decimal_comma) {
  if (fields.empty()) return false;
  for (auto f : fields)
    if (!parse_number(f, decimal_comma)) return false;
  return true;
}

ColumnName parse_column_name(std::string_view text) {
  text = trim(text);
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"') text = trim(text.substr(1, text.size() - 2));
  ColumnName out;
  if (!text.empty() && (text.back() == ']' || text.back() == ')')) {
    const char open = text.back() == ']' ? '[' : '(';
    const auto at = text.rfind(open);
    if (at != std::string_view::npos) {
      out.unit = std::string(trim(text.substr(at + 1, text.size() - at - 2)));
      text = trim(text.substr(0, at));
    }
  }
  out.name = lower(text);
  return out;
}

std::vector<ColumnName> parse_header(std::string_view line, Separator separator) {
  std::vector<ColumnName> out;
  const auto fields = split_fields(line, separator);
  if (separator != Separator::whitespace || line.find_first_of("[(") == std::string_view::npos) {
    for (auto f : fields) out.push_back(parse_column_name(f));
    return out;
  }
  // "x [px] y [px] u [px/frame] v [px/frame] Vector type [-]": a name runs to the word that
  // closes its bracket.
  std::string current;
  for (auto f : fields) {
    if (!current.empty()) current += ' ';
    current += f;
    if (f.back() == ']' || f.back() == ')') {
      out.push_back(parse_column_name(current));
      current.clear();
    }
  }
  if (!current.empty()) {
    for (auto f : split_fields(current, Separator::whitespace)) out.push_back(parse_column_name(f));
  }
  return out;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace partrans::io::piv
