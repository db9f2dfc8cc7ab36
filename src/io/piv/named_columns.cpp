// Column names of PIV headers onto x, y, u, v, status columns and units.
#include "piv/named_columns.hpp"

#include <array>
#include <optional>

#include <fmt/format.h>

namespace partrans::io::piv {

namespace {

bool is_pixel(std::string_view unit) {
  const std::string u = lower(trim(unit));
  return u == "px" || u == "pix" || u == "pixel" || u == "pixels";
}

std::optional<std::size_t> find(const TextFile& file, std::size_t line, const std::vector<ColumnName>& names,
                                std::string_view name) {
  std::optional<std::size_t> at;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i].name != name) continue;
    if (at)
      file.fail(line, fmt::format("the header names column '{}' twice (columns {} and {})", name, *at + 1, i + 1));
    at = i;
  }
  return at;
}

std::string common_unit(const TextFile& file, std::size_t line, const ColumnName& a, const ColumnName& b,
                        std::string_view quantity) {
  if (!a.unit.empty() && !b.unit.empty() && a.unit != b.unit)
    file.fail(line, fmt::format("{} is in '{}' but {} in '{}'; expected one {} unit", a.name, a.unit, b.name, b.unit,
                                quantity));
  return a.unit.empty() ? b.unit : a.unit;
}

}  // namespace

bool names_xyuv(const std::vector<ColumnName>& names) {
  std::array<bool, 4> found{};
  for (const auto& n : names)
    for (std::size_t k = 0; k < 4; ++k)
      if (n.name == std::string_view("xyuv" + k, 1)) found[k] = true;
  return found[0] && found[1] && found[2] && found[3];
}

NamedLayout named_layout(const TextFile& file, std::size_t line, const std::vector<ColumnName>& names,
                         std::initializer_list<StatusName> statuses) {
  NamedLayout out;
  for (const auto& n : names) out.layout.names.push_back(display_name(n));
  std::array<std::size_t, 4> at{};
  for (std::size_t k = 0; k < 4; ++k) {
    const std::string_view name("xyuv" + k, 1);
    const auto i = find(file, line, names, name);
    if (!i)
      file.fail(line, fmt::format("the header names no '{}' column; expected x, y, u, v (found {})", name,
                                  join(out.layout.names)));
    at[k] = *i;
  }
  out.layout.x = at[0];
  out.layout.y = at[1];
  out.layout.u = at[2];
  out.layout.v = at[3];
  for (const auto& s : statuses)
    if (const auto i = find(file, line, names, s.name)) out.layout.status.push_back({*i, s.invalid});
  out.length_unit = stated_length_unit(common_unit(file, line, names[at[0]], names[at[1]], "length"));
  out.velocity_unit = stated_velocity_unit(common_unit(file, line, names[at[2]], names[at[3]], "velocity"));
  return out;
}

std::string stated_length_unit(std::string_view unit) {
  return is_pixel(unit) ? std::string("px") : std::string(trim(unit));
}

std::string stated_velocity_unit(std::string_view unit) {
  return is_pixel(unit) ? std::string("px/frame") : std::string(trim(unit));
}

std::string display_name(const ColumnName& column) {
  return column.unit.empty() ? column.name : fmt::format("{} [{}]", column.name, column.unit);
}

}  // namespace partrans::io::piv
