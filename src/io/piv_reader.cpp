// PIV exports: telling the format from the first lines, and reading it onto a grid.
#include "partrans/io/piv_reader.hpp"

#include <array>
#include <filesystem>
#include <optional>
#include <string_view>

#include <fmt/format.h>

#include "detail/metadata.hpp"
#include "partrans/core/error.hpp"
#include "piv/formats.hpp"
#include "piv/named_columns.hpp"
#include "piv/point_grid.hpp"
#include "piv/text_file.hpp"

namespace partrans::io {

namespace {

struct FormatInfo {
  std::string_view name;
  std::string_view words;
};

constexpr std::array<FormatInfo, 5> formats{{
    {"tsi", "TSI Insight .vec"},
    {"davis", "LaVision DaVis text export"},
    {"openpiv", "OpenPIV text"},
    {"pivlab", "PIVlab ASCII export"},
    {"csv", "CSV with a header naming x, y, u, v"},
}};

std::string known_formats() {
  std::string out;
  for (const auto& f : formats) out += fmt::format("{}{} ({})", out.empty() ? "" : ", ", f.name, f.words);
  return out;
}

/// Columns only PIVlab writes, beside x, y, u, v.
bool has_pivlab_column(const std::vector<piv::ColumnName>& names) {
  for (const auto& n : names)
    if (n.name == "vector type" || n.name == "vorticity" || n.name == "magnitude" || n.name == "divergence" ||
        n.name == "q criterion" || n.name == "simple shear" || n.name == "simple strain" ||
        n.name == "vector direction")
      return true;
  return false;
}

bool starts_with_keyword(std::string_view low, std::string_view keyword) {
  if (!low.starts_with(keyword)) return false;
  return piv::trim(low.substr(keyword.size())).starts_with('=');
}

/// The format the lines of `file` show, or nullopt (with the line that decided nothing).
std::optional<std::string> detect_quietly(const piv::TextFile& file, std::size_t* undecided_line = nullptr) {
  std::size_t line = file.next_nonblank(1);
  const std::size_t first = line;
  for (; line <= file.line_count(); line = file.next_nonblank(line + 1)) {
    const std::string_view text = piv::trim(file.line(line));
    const std::string low = piv::lower(text);
    if (low.starts_with("#davis")) return "davis";
    if (starts_with_keyword(low, "title") || starts_with_keyword(low, "variables")) return "tsi";
    if (low.starts_with("pivlab")) return "pivlab";
    if (text.front() == '#') {
      const std::string_view rest = piv::trim(text.substr(1));
      const piv::Separator sep = piv::separator_of_header(rest);
      if (piv::names_xyuv(piv::parse_header(rest, sep)))
        return sep == piv::Separator::comma || sep == piv::Separator::semicolon ? "csv" : "openpiv";
      continue;  // a comment
    }
    const auto fields = piv::split_fields(text, piv::Separator::whitespace);
    if (fields.size() >= 4 && piv::all_numbers(fields)) return "openpiv";
    const auto names = piv::parse_header(text, piv::separator_of_header(text));
    if (piv::names_xyuv(names)) return has_pivlab_column(names) ? "pivlab" : "csv";
    break;
  }
  std::string ext = std::filesystem::path(file.path()).extension().string();
  if (piv::lower(ext) == ".vec") return "tsi";
  if (undecided_line) *undecided_line = line <= file.line_count() ? line : first;
  return std::nullopt;
}

std::string detect(const piv::TextFile& file) {
  std::size_t at = 1;
  if (auto format = detect_quietly(file, &at)) return *format;
  std::string shown(piv::trim(file.line(at)).substr(0, 80));
  file.fail(at, fmt::format("cannot tell the PIV format from '{}'{}; known formats: {}; expected one of their "
                            "headers, a header naming x, y, u, v, or rows of numbers separated by white space",
                            shown, shown.size() == 80 ? "..." : "", known_formats()));
}

VectorFieldData<2> read_as(const piv::TextFile& file, const std::string& format, const PivReadOptions& options) {
  piv::PointTable table;
  if (format == "tsi") {
    table = piv::read_tsi_vec(file);
  } else if (format == "davis") {
    table = piv::read_davis_txt(file, options.davis_zero_is_invalid);
  } else if (format == "openpiv") {
    table = piv::read_openpiv_txt(file);
  } else if (format == "pivlab") {
    table = piv::read_pivlab_txt(file);
  } else {
    table = piv::read_csv_table(file);
  }
  return piv::build_field(file, std::move(table));
}

}  // namespace

const std::vector<std::string>& piv_formats() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& f : formats) out.emplace_back(f.name);
    return out;
  }();
  return names;
}

std::string detect_piv_format(const std::string& path) { return detect(piv::TextFile(path)); }

VectorFieldData<2> read_piv(const std::string& path, const PivReadOptions& options) {
  return read_piv(path, "auto", options);
}

namespace {

/// The format name, lower case; IoError for an unknown one.
std::string checked_name(const std::string& path, const std::string& format) {
  const std::string name = piv::lower(piv::trim(format));
  bool known = name == "auto";
  for (const auto& f : formats) known = known || name == f.name;
  PARTRANS_REQUIRE(
      known, IoError,
      fmt::format("{}: unknown PIV format '{}'; known formats: auto (detect), {}", path, format, known_formats()));
  return name;
}

}  // namespace

VectorFieldData<2> read_piv(const std::string& path, const std::string& format, const PivReadOptions& options) {
  const std::string name = checked_name(path, format);
  const piv::TextFile file(path);
  return read_as(file, name == "auto" ? detect(file) : name, options);
}

std::optional<std::string> sniff_piv_format(const std::string& path) {
  try {
    return detect_quietly(piv::TextFile(path, std::size_t{64} << 10));
  } catch (const IoError&) {
    return std::nullopt;  // unreadable or empty: no format
  }
}

FieldMetadata probe_piv(const std::string& path, const std::string& format, const PivReadOptions& options) {
  const std::string name = checked_name(path, format);
  const piv::TextFile file(path);
  FieldMetadata m;
  m.path = path;
  m.format = name == "auto" ? detect(file) : name;
  std::vector<VectorFieldData<2>> read;
  read.push_back(read_as(file, m.format, options));
  detail::set_from_snapshots<2>(m, read);
  m.file_shape = {m.axes[0].size, m.axes[1].size, 1};
  m.arrays = {{"velocity", 2}};
  m.velocity = "velocity";
  return m;
}

}  // namespace partrans::io
