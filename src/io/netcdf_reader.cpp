// Reading and writing CF NetCDF velocity fields on rectilinear grids.
#include "partrans/io/netcdf_reader.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <optional>
#include <string_view>

#include <fmt/format.h>

#include "detail/file_checks.hpp"
#include "detail/metadata.hpp"
#include "detail/netcdf_call.hpp"
#include "detail/read_counts.hpp"
#include "partrans/core/error.hpp"
#include "partrans/io/atomic_file.hpp"

namespace partrans::io {

namespace {

using detail::NcDimension;
using detail::NcVariable;
using detail::NetcdfFile;

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr const char* axis_letters = "XYZ";
constexpr const char* axis_names = "xyz";

/// standard_name values accepted per velocity component when its default name is absent.
const std::array<std::vector<std::string_view>, 3> velocity_standard_names = {{
    {"x_velocity", "sea_water_x_velocity", "x_wind", "eastward_sea_water_velocity", "eastward_wind"},
    {"y_velocity", "sea_water_y_velocity", "y_wind", "northward_sea_water_velocity", "northward_wind"},
    {"z_velocity", "upward_sea_water_velocity", "upward_air_velocity"},
}};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string joined(const std::vector<std::string>& items, std::string_view separator = ", ") {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : std::string(separator)) + s;
  return out;
}

/// The variables of an open file, looked up by name and by attributes.
class Catalogue {
public:
  explicit Catalogue(const NetcdfFile& file) : file_(file), all_(file.variables()) {}

  const NetcdfFile& file() const { return file_; }
  const std::string& path() const { return file_.path(); }

  std::string present() const {
    std::vector<std::string> names;
    for (const auto& v : all_) names.push_back(v.name);
    return names.empty() ? std::string("none") : joined(names);
  }

  std::optional<NcVariable> by_name(const std::string& name) const {
    for (const auto& v : all_)
      if (v.name == name) return v;
    return std::nullopt;
  }

  /// A text attribute, empty when absent or not text (an attribute used for detection).
  std::string text_or_empty(const NcVariable& v, const std::string& attribute) const {
    const auto a = file_.find_attribute(v, attribute);
    if (!a || !a->text()) return {};
    return file_.text_attribute(v, attribute).value_or("");
  }

  /// The one variable `matches` accepts, preferring coordinate variables (1D, named as
  /// their dimension) when several do; IoError when still ambiguous.
  template <class Pred>
  std::optional<NcVariable> by_attributes(Pred matches, const std::string& role, const std::string& rule,
                                          const std::string& option) const {
    std::vector<NcVariable> found;
    for (const auto& v : all_)
      if (matches(v)) found.push_back(v);
    if (found.size() > 1) {
      std::vector<NcVariable> coordinate;
      for (const auto& v : found)
        if (v.dimensions.size() == 1 && file_.dimension(v.dimensions[0]).name == v.name) coordinate.push_back(v);
      if (!coordinate.empty()) found = coordinate;
    }
    if (found.size() > 1) {
      std::vector<std::string> names;
      for (const auto& v : found) names.push_back("'" + v.name + "'");
      throw IoError(fmt::format("{}: several variables could be the {} ({}): {}; name one with NetcdfVariables::{}",
                                path(), role, rule, joined(names), option));
    }
    if (found.empty()) return std::nullopt;
    return found.front();
  }

private:
  const NetcdfFile& file_;
  std::vector<NcVariable> all_;
};

/// Which variable plays a role, how it was asked for and how else it may be found.
struct Lookup {
  std::string role;     // "x coordinate", "x velocity"
  std::string name;     // the name asked for
  bool is_default;      // the name is NetcdfVariables' default: attributes may stand in
  std::string option;   // the NetcdfVariables member
  std::string rule;     // the attribute rule, in words
};

/// The coordinate variable of axis 'X', 'Y', 'Z' or 'T', by name, else by attributes.
std::optional<NcVariable> find_coordinate(const Catalogue& cat, char axis, const Lookup& lookup) {
  if (auto v = cat.by_name(lookup.name)) return v;
  if (!lookup.is_default) return std::nullopt;
  return cat.by_attributes(
      [&](const NcVariable& v) {
        const std::string a = lower(cat.text_or_empty(v, "axis"));
        if (a.size() == 1 && a[0] == std::tolower(static_cast<unsigned char>(axis))) return true;
        if (axis == 'Z') {
          const std::string p = lower(cat.text_or_empty(v, "positive"));
          return (p == "up" || p == "down") && v.dimensions.size() == 1;
        }
        if (axis == 'T') return cat.text_or_empty(v, "standard_name") == "time";
        return false;
      },
      lookup.role, lookup.rule, lookup.option);
}

/// Velocity component c by name, else by standard_name.
std::optional<NcVariable> find_velocity(const Catalogue& cat, int c, const Lookup& lookup) {
  if (auto v = cat.by_name(lookup.name)) return v;
  if (!lookup.is_default) return std::nullopt;
  const auto& names = velocity_standard_names[static_cast<std::size_t>(c)];
  return cat.by_attributes(
      [&](const NcVariable& v) {
        const std::string s = cat.text_or_empty(v, "standard_name");
        return std::find(names.begin(), names.end(), s) != names.end();
      },
      lookup.role, lookup.rule, lookup.option);
}

Lookup coordinate_lookup(char axis, const NetcdfVariables& vars) {
  const NetcdfVariables defaults;
  const auto pick = [&](auto member) { return std::pair{vars.*member, vars.*member == defaults.*member}; };
  switch (axis) {
    case 'X': { auto [n, d] = pick(&NetcdfVariables::x); return {"x coordinate", n, d, "x", "axis = \"X\""}; }
    case 'Y': { auto [n, d] = pick(&NetcdfVariables::y); return {"y coordinate", n, d, "y", "axis = \"Y\""}; }
    case 'Z': {
      auto [n, d] = pick(&NetcdfVariables::z);
      return {"z coordinate", n, d, "z", "axis = \"Z\" or a 'positive' attribute"};
    }
    default: {
      auto [n, d] = pick(&NetcdfVariables::time);
      return {"time coordinate", n, d, "time", "axis = \"T\" or standard_name = \"time\""};
    }
  }
}

Lookup velocity_lookup(int c, const NetcdfVariables& vars) {
  const NetcdfVariables defaults;
  const std::string* names[] = {&vars.u, &vars.v, &vars.w};
  const std::string* default_names[] = {&defaults.u, &defaults.v, &defaults.w};
  std::vector<std::string> standard;
  for (auto s : velocity_standard_names[static_cast<std::size_t>(c)]) standard.emplace_back(s);
  const auto i = static_cast<std::size_t>(c);
  return {fmt::format("{} velocity", axis_names[c]), *names[i], *names[i] == *default_names[i], "uvw"[c] + std::string(),
          "standard_name " + joined(standard, " / ")};
}

[[noreturn]] void missing(const Catalogue& cat, const Lookup& lookup, const std::string& why = "") {
  throw IoError(fmt::format("{}: no {} variable '{}'{}{}; variables present: {}", cat.path(), lookup.role,
                            lookup.name, lookup.is_default ? fmt::format(" (nor one with {})", lookup.rule) : "",
                            why, cat.present()));
}

/// How stored values of a variable become values, and which are missing.
struct Packing {
  double scale = 1, offset = 0;
  std::vector<double> missing;  // _FillValue (or the type's default), missing_value
  double valid_min = -inf, valid_max = inf;

  enum class Kind { ok, non_finite, missing };
  Kind classify(double stored) const {
    if (!std::isfinite(stored)) return Kind::non_finite;
    if (stored < valid_min || stored > valid_max) return Kind::missing;
    for (double m : missing)
      if (stored == m) return Kind::missing;
    return Kind::ok;
  }
  double unpack(double stored) const { return stored * scale + offset; }
};

std::optional<double> default_fill(nc_type type) {
  switch (type) {
    case NC_SHORT: return NC_FILL_SHORT;
    case NC_INT: return NC_FILL_INT;
    case NC_FLOAT: return double(NC_FILL_FLOAT);
    case NC_DOUBLE: return NC_FILL_DOUBLE;
    case NC_USHORT: return NC_FILL_USHORT;
    case NC_UINT: return NC_FILL_UINT;
    case NC_INT64: return static_cast<double>(NC_FILL_INT64);
    case NC_UINT64: return static_cast<double>(NC_FILL_UINT64);
    default: return std::nullopt;  // bytes: no default fill applies (NetCDF users' guide)
  }
}

Packing packing_of(const NetcdfFile& file, const NcVariable& v) {
  Packing p;
  const auto single = [&](const char* name) -> std::optional<double> {
    const auto values = file.numeric_attribute(v, name);
    if (!values) return std::nullopt;
    PARTRANS_REQUIRE(values->size() == 1, IoError,
                     fmt::format("{}: attribute '{}' of variable '{}' has {} values; expected 1", file.path(), name,
                                 v.name, values->size()));
    return values->front();
  };
  p.scale = single("scale_factor").value_or(1.0);
  p.offset = single("add_offset").value_or(0.0);
  if (const auto fill = file.numeric_attribute(v, "_FillValue"))
    p.missing = *fill;
  else if (const auto d = default_fill(v.type))
    p.missing.push_back(*d);
  if (const auto m = file.numeric_attribute(v, "missing_value")) p.missing.insert(p.missing.end(), m->begin(), m->end());
  if (const auto range = file.numeric_attribute(v, "valid_range")) {
    PARTRANS_REQUIRE(range->size() == 2, IoError,
                     fmt::format("{}: attribute 'valid_range' of variable '{}' has {} values; expected 2", file.path(),
                                 v.name, range->size()));
    p.valid_min = (*range)[0];
    p.valid_max = (*range)[1];
  } else {
    p.valid_min = single("valid_min").value_or(-inf);
    p.valid_max = single("valid_max").value_or(inf);
  }
  return p;
}

void require_numeric(const Catalogue& cat, const NcVariable& v, const std::string& role) {
  PARTRANS_REQUIRE(v.numeric(), IoError,
                   fmt::format("{}: the {} variable '{}' is not numeric (NetCDF type {}); expected numbers", cat.path(),
                               role, v.name, static_cast<int>(v.type)));
}

/// A 1D coordinate variable's values, unpacked, checked and made increasing.
struct Coordinate {
  NcVariable variable;
  NcDimension dimension;
  std::vector<double> values;
  bool reversed = false;
  std::string units;
};

Coordinate read_coordinate(const Catalogue& cat, const NcVariable& v, const std::string& role) {
  const NetcdfFile& file = cat.file();
  require_numeric(cat, v, role);
  PARTRANS_REQUIRE(v.dimensions.size() == 1, IoError,
                   fmt::format("{}: the {} variable '{}' has {} dimensions; expected 1 (rectilinear grids only)",
                               cat.path(), role, v.name, v.dimensions.size()));
  Coordinate c;
  c.variable = v;
  c.dimension = file.dimension(v.dimensions[0]);
  c.units = file.text_attribute(v, "units").value_or("");
  PARTRANS_REQUIRE(c.dimension.length >= 2, IoError,
                   fmt::format("{}: the {} variable '{}' has {} value{}; expected at least 2", cat.path(), role,
                               v.name, c.dimension.length, c.dimension.length == 1 ? "" : "s"));
  std::vector<double> stored(c.dimension.length);
  file.read(v, {0}, {c.dimension.length}, stored.data());
  const Packing packing = packing_of(file, v);
  c.values.resize(stored.size());
  for (std::size_t i = 0; i < stored.size(); ++i) {
    c.values[i] = packing.unpack(stored[i]);
    PARTRANS_REQUIRE(packing.classify(stored[i]) == Packing::Kind::ok && std::isfinite(c.values[i]), IoError,
                     fmt::format("{}: the {} variable '{}' has a missing or non-finite value at index {} ({}); "
                                 "expected finite coordinates",
                                 cat.path(), role, v.name, i, stored[i]));
  }
  c.reversed = c.values[1] < c.values[0];
  for (std::size_t i = 1; i < c.values.size(); ++i) {
    const bool ok = c.reversed ? c.values[i] < c.values[i - 1] : c.values[i] > c.values[i - 1];
    PARTRANS_REQUIRE(ok, IoError,
                     fmt::format("{}: the {} variable '{}' is not strictly monotonic (index {}: {} after {}); "
                                 "expected strictly increasing or decreasing values",
                                 cat.path(), role, v.name, i, c.values[i], c.values[i - 1]));
  }
  if (c.reversed) std::reverse(c.values.begin(), c.values.end());
  return c;
}

/// The length of the z coordinate (1 for a scalar one).
std::size_t coordinate_length(const NetcdfFile& file, const NcVariable& v) {
  std::size_t n = 1;
  for (int d : v.dimensions) n *= file.dimension(d).length;
  return n;
}

std::string dimension_list(const NetcdfFile& file, const std::vector<int>& dims) {
  std::vector<std::string> names;
  for (int d : dims) names.push_back(file.dimension(d).name);
  return "(" + joined(names) + ")";
}

/// The units stated on some of `variables` (empty if none), IoError if they differ.
std::string common_units(const Catalogue& cat, const std::vector<std::pair<std::string, std::string>>& stated,
                         const char* what) {
  std::string units;
  std::vector<std::string> all;
  bool differ = false;
  for (const auto& [name, u] : stated) {
    if (u.empty()) continue;
    all.push_back(fmt::format("'{}' in {}", name, u));
    if (units.empty()) units = u;
    else if (u != units) differ = true;
  }
  PARTRANS_REQUIRE(!differ, IoError,
                   fmt::format("{}: the {} variables state different units: {}; expected one {} unit", cat.path(),
                               what, joined(all), what == std::string("coordinate") ? "length" : "velocity"));
  return units;
}

struct Layout {
  std::vector<int> dims;             // of the velocity variables, slowest first
  std::optional<std::size_t> steps;  // time steps when the first dimension is time
};

/// Checks the velocities' dimensions against the coordinates' (CF order, slowest first).
template <int D>
Layout velocity_layout(const Catalogue& cat, const std::array<NcVariable, D>& velocity,
                       const std::array<Coordinate, 3>& coord, const std::optional<NcVariable>& z2d,
                       const std::optional<NcVariable>& time, const NetcdfVariables& vars) {
  const NetcdfFile& file = cat.file();
  for (int c = 1; c < D; ++c)
    PARTRANS_REQUIRE(velocity[c].dimensions == velocity[0].dimensions, IoError,
                     fmt::format("{}: the velocity variables '{}' {} and '{}' {} have different dimensions; "
                                 "expected the same",
                                 cat.path(), velocity[0].name, dimension_list(file, velocity[0].dimensions),
                                 velocity[c].name, dimension_list(file, velocity[c].dimensions)));
  Layout layout;
  layout.dims = velocity[0].dimensions;
  // -1: none (a dimension id is never negative).
  const int time_dim = time && time->dimensions.size() == 1 ? time->dimensions[0] : -1;
  const int z_dim = z2d && z2d->dimensions.size() == 1 ? z2d->dimensions[0] : -1;

  std::vector<int> spatial;
  for (int a = D - 1; a >= 0; --a) spatial.push_back(coord[static_cast<std::size_t>(a)].dimension.id);
  std::vector<int> prefix;
  bool ok = layout.dims.size() >= spatial.size() &&
            std::equal(spatial.begin(), spatial.end(), layout.dims.end() - static_cast<std::ptrdiff_t>(spatial.size()));
  if (ok) prefix.assign(layout.dims.begin(), layout.dims.end() - static_cast<std::ptrdiff_t>(spatial.size()));
  if (ok && D == 2 && !prefix.empty() && z_dim >= 0 && prefix.back() == z_dim) {
    const std::size_t nz = file.dimension(z_dim).length;
    PARTRANS_REQUIRE(nz == 1, IoError,
                     fmt::format("{}: the velocity variable '{}' has {} values along z ('{}'); the field is 3D, "
                                 "expected a 2D field (read it with read_netcdf<3>)",
                                 cat.path(), velocity[0].name, nz, z2d->name));
    prefix.pop_back();
  }
  if (ok && prefix.size() == 1) {
    const NcDimension t = file.dimension(prefix[0]);
    ok = time_dim >= 0 ? prefix[0] == time_dim : t.name == vars.time;
    if (ok) layout.steps = t.length;
  } else if (ok) {
    ok = prefix.empty();
  }
  if (!ok) {
    std::vector<std::string> names;
    for (int a = D - 1; a >= 0; --a) names.push_back(coord[static_cast<std::size_t>(a)].dimension.name);
    const std::string time_name = time_dim >= 0 ? file.dimension(time_dim).name : vars.time;
    throw IoError(fmt::format(
        "{}: the velocity variable '{}' has dimensions {}; expected ({}, {}) or ({}){}: the CF order, slowest "
        "first, of the dimensions of the coordinate variables",
        cat.path(), velocity[0].name, dimension_list(file, layout.dims), time_name, joined(names), joined(names),
        D == 2 ? ", possibly with a z dimension of length 1 before y" : ""));
  }
  PARTRANS_REQUIRE(!layout.steps || *layout.steps > 0, IoError,
                   fmt::format("{}: the velocity variable '{}' has no time step (dimension '{}' has length 0)",
                               cat.path(), velocity[0].name, file.dimension(layout.dims[0]).name));
  return layout;
}

/// The snapshots' times: the time variable's values along the time dimension, or its single
/// value when the velocities have no time dimension.
std::vector<std::optional<double>> read_times(const Catalogue& cat, const std::optional<NcVariable>& time,
                                              const Layout& layout) {
  const std::size_t steps = layout.steps.value_or(1);
  std::vector<std::optional<double>> out(steps);
  if (!time) return out;
  const NetcdfFile& file = cat.file();
  const std::size_t count = coordinate_length(file, *time);
  const bool along_steps = layout.steps && time->dimensions.size() == 1 && time->dimensions[0] == layout.dims[0];
  if (!along_steps && (layout.steps || count != 1)) return out;  // not this field's time
  require_numeric(cat, *time, "time coordinate");
  std::vector<double> stored(count);
  file.read(*time, std::vector<std::size_t>(time->dimensions.size(), 0),
            time->dimensions.empty() ? std::vector<std::size_t>{} : std::vector<std::size_t>{count}, stored.data());
  const Packing packing = packing_of(file, *time);
  for (std::size_t k = 0; k < steps; ++k) {
    const double t = packing.unpack(stored[k]);
    PARTRANS_REQUIRE(packing.classify(stored[k]) == Packing::Kind::ok && std::isfinite(t), IoError,
                     fmt::format("{}: the time coordinate variable '{}' has a missing or non-finite value at index "
                                 "{} ({}); expected finite times",
                                 cat.path(), time->name, k, stored[k]));
    out[k] = t;
  }
  return out;
}

/// Node index of each stored value (stored x fastest, reversed axes flipped); empty when
/// the order is the grid's.
template <int D>
std::vector<std::size_t> node_order(const Grid<D>& grid, const std::array<bool, D>& reversed) {
  if (std::none_of(reversed.begin(), reversed.end(), [](bool r) { return r; })) return {};
  std::vector<std::size_t> order(grid.node_count());
  for (std::size_t f = 0; f < order.size(); ++f) {
    auto ijk = grid.multi_index(f);
    for (int a = 0; a < D; ++a)
      if (reversed[a]) ijk[a] = grid.shape(a) - 1 - ijk[a];
    order[f] = grid.linear_index(ijk);
  }
  return order;
}

std::array<std::optional<NcVariable>, 4> find_all(const Catalogue& cat, const NetcdfVariables& vars) {
  return {find_coordinate(cat, 'X', coordinate_lookup('X', vars)), find_coordinate(cat, 'Y', coordinate_lookup('Y', vars)),
          find_coordinate(cat, 'Z', coordinate_lookup('Z', vars)), find_coordinate(cat, 'T', coordinate_lookup('T', vars))};
}

}  // namespace

namespace {

int dimension_of(const Catalogue& cat, const NetcdfVariables& vars) {
  const auto z = find_coordinate(cat, 'Z', coordinate_lookup('Z', vars));
  if (!z || coordinate_length(cat.file(), *z) <= 1) return 2;
  return find_velocity(cat, 2, velocity_lookup(2, vars)) ? 3 : 2;
}

/// Everything about a file's field but its velocities' values: coordinates, velocity
/// variables and their layout, units, times and the grid.
template <int D>
struct Prepared {
  std::array<Coordinate, 3> coord;
  std::array<NcVariable, D> velocity;
  Layout layout;
  std::array<Packing, D> packing;
  std::string length_unit, velocity_unit, time_unit;
  std::vector<std::optional<double>> times;
  Grid<D> grid;
  std::array<bool, D> reversed{};
};

template <int D>
Prepared<D> prepare(const Catalogue& cat, const NetcdfVariables& vars) {
  const NetcdfFile& file = cat.file();
  const std::string& path = cat.path();
  const auto found = find_all(cat, vars);
  Prepared<D> p;
  auto& coord = p.coord;
  detail::count_read(detail::ReadKind::geometry);  // the coordinate and time variables
  for (int a = 0; a < D; ++a) {
    const auto lookup = coordinate_lookup(axis_letters[a], vars);
    const auto& v = found[static_cast<std::size_t>(a)];
    if (!v) missing(cat, lookup, a == 2 ? "; a 3D field needs one" : "");
    coord[static_cast<std::size_t>(a)] = read_coordinate(cat, *v, lookup.role);
  }
  if constexpr (D == 3) {
    PARTRANS_REQUIRE(coord[0].dimension.id != coord[1].dimension.id && coord[1].dimension.id != coord[2].dimension.id &&
                         coord[0].dimension.id != coord[2].dimension.id,
                     IoError, fmt::format("{}: the coordinate variables share a dimension; expected one each", path));
  } else {
    PARTRANS_REQUIRE(coord[0].dimension.id != coord[1].dimension.id, IoError,
                     fmt::format("{}: the coordinate variables share a dimension; expected one each", path));
  }

  for (int c = 0; c < D; ++c) {
    const auto lookup = velocity_lookup(c, vars);
    auto v = find_velocity(cat, c, lookup);
    if (!v) missing(cat, lookup);
    require_numeric(cat, *v, lookup.role);
    p.velocity[static_cast<std::size_t>(c)] = *v;
  }
  p.layout = velocity_layout<D>(cat, p.velocity, coord, D == 2 ? found[2] : std::nullopt, found[3], vars);

  std::vector<std::pair<std::string, std::string>> axis_units, velocity_units;
  for (int a = 0; a < D; ++a)
    axis_units.emplace_back(coord[static_cast<std::size_t>(a)].variable.name, coord[static_cast<std::size_t>(a)].units);
  for (int c = 0; c < D; ++c) {
    const auto& v = p.velocity[static_cast<std::size_t>(c)];
    velocity_units.emplace_back(v.name, file.text_attribute(v, "units").value_or(""));
    p.packing[static_cast<std::size_t>(c)] = packing_of(file, v);
  }
  p.length_unit = common_units(cat, axis_units, "coordinate");
  p.velocity_unit = common_units(cat, velocity_units, "velocity");
  p.times = read_times(cat, found[3], p.layout);
  p.time_unit = p.times[0] ? file.text_attribute(*found[3], "units").value_or("") : std::string();

  std::array<Axis, D> axes;
  for (int a = 0; a < D; ++a) {
    axes[a] = Axis::from_nodes(coord[static_cast<std::size_t>(a)].values);
    p.reversed[a] = coord[static_cast<std::size_t>(a)].reversed;
  }
  p.grid = Grid<D>(std::move(axes));
  return p;
}

/// The numeric variables over the velocities' spatial dimensions (coordinates left out), one
/// component each, in the file's order.
template <int D>
std::vector<ArrayInfo> data_variables(const Catalogue& cat, const Prepared<D>& p) {
  std::vector<ArrayInfo> out;
  const std::vector<int>& dims = p.layout.dims;
  const std::size_t spatial = std::size_t(D);
  for (const auto& v : cat.file().variables()) {
    if (!v.numeric() || v.dimensions.size() < spatial) continue;
    if (!std::equal(dims.end() - static_cast<std::ptrdiff_t>(spatial), dims.end(),
                    v.dimensions.end() - static_cast<std::ptrdiff_t>(spatial)))
      continue;
    out.push_back({v.name, 1});
  }
  return out;
}

template <int D>
FieldMetadata metadata_of(const Catalogue& cat, const Prepared<D>& p) {
  FieldMetadata m;
  m.path = cat.path();
  m.format = "netcdf";
  m.format_text = "NetCDF (CF)";
  detail::set_grid<D>(m, p.grid);
  m.file_shape = {1, 1, 1};
  for (int a = 0; a < D; ++a) m.file_shape[std::size_t(a)] = p.grid.shape(a);
  m.arrays = data_variables<D>(cat, p);
  std::vector<std::string> names;
  for (const auto& v : p.velocity) names.push_back(v.name);
  m.velocity = joined(names);
  m.snapshots = p.times.size();
  if (p.times[0])
    for (const auto& t : p.times) m.times.push_back(t.value_or(0));
  m.time_unit = p.time_unit;
  m.length_unit = p.length_unit;
  m.velocity_unit = p.velocity_unit;
  return m;
}

}  // namespace

int netcdf_dimension(const std::string& path, const NetcdfVariables& vars) {
  NetcdfFile file = NetcdfFile::open(path);
  detail::count_read(detail::ReadKind::header);
  const Catalogue cat(file);
  return dimension_of(cat, vars);
}

FieldMetadata probe_netcdf(const std::string& path, const NetcdfVariables& vars, int dimension) {
  PARTRANS_REQUIRE(dimension == 0 || dimension == 2 || dimension == 3, ConfigError,
                   fmt::format("probe_netcdf: {}: dimension must be 0 (the file's), 2 or 3, not {}", path, dimension));
  NetcdfFile file = NetcdfFile::open(path);
  detail::count_read(detail::ReadKind::header);
  const Catalogue cat(file);
  const int d = dimension ? dimension : dimension_of(cat, vars);
  FieldMetadata m = d == 2 ? metadata_of<2>(cat, prepare<2>(cat, vars)) : metadata_of<3>(cat, prepare<3>(cat, vars));
  file.close();
  return m;
}

template <int D>
std::vector<VectorFieldData<D>> read_netcdf(const std::string& path, const NetcdfVariables& vars) {
  return read_netcdf<D>(path, vars, 0, std::numeric_limits<std::size_t>::max());
}

template <int D>
std::vector<VectorFieldData<D>> read_netcdf(const std::string& path, const NetcdfVariables& vars, std::size_t first,
                                            std::size_t count) {
  NetcdfFile file = NetcdfFile::open(path);
  detail::count_read(detail::ReadKind::header);
  const Catalogue cat(file);
  const Prepared<D> p = prepare<D>(cat, vars);
  const Layout& layout = p.layout;
  const auto& times = p.times;
  const Grid<D>& grid = p.grid;
  PARTRANS_REQUIRE(first < times.size() && count > 0, ConfigError,
                   fmt::format("{}: snapshots from {} ({} of them) asked for; the file has {} (0 to {})", path, first,
                               count, times.size(), times.size() - 1));
  const std::size_t last = first + std::min(count, times.size() - first);  // one past
  const std::vector<std::size_t> order = node_order<D>(grid, p.reversed);
  const std::size_t nodes = grid.node_count();
  detail::require_memory_for(path, double(nodes) * double(D) * double(last - first + 1) / 2,
                             fmt::format("{} snapshot{} of {} nodes", last - first, last - first == 1 ? "" : "s", nodes));

  std::vector<std::string> quoted;
  for (const auto& v : p.velocity) quoted.push_back("'" + v.name + "'");
  std::vector<VectorFieldData<D>> out;
  std::vector<double> stored(nodes);
  detail::count_read(detail::ReadKind::data);
  for (std::size_t k = first; k < last; ++k) {
    VectorFieldData<D> s;
    s.grid = grid;
    s.values.assign(nodes * D, 0.0);
    s.valid.assign(nodes, 1);
    std::vector<std::size_t> start, count_of;
    for (std::size_t d = 0; d < layout.dims.size(); ++d) {
      const bool is_time = layout.steps && d == 0;
      start.push_back(is_time ? k : 0);
      count_of.push_back(is_time ? 1 : file.dimension(layout.dims[d]).length);
    }
    for (int c = 0; c < D; ++c) {
      const Packing& pk = p.packing[static_cast<std::size_t>(c)];
      file.read(p.velocity[static_cast<std::size_t>(c)], start, count_of, stored.data());
      for (std::size_t f = 0; f < nodes; ++f) {
        const std::size_t n = order.empty() ? f : order[f];
        double value = pk.unpack(stored[f]);
        Packing::Kind kind = pk.classify(stored[f]);
        if (kind == Packing::Kind::ok && !std::isfinite(value)) kind = Packing::Kind::non_finite;
        if (kind != Packing::Kind::ok && s.valid[n]) {
          s.valid[n] = 0;
          ++(kind == Packing::Kind::non_finite ? s.invalid.non_finite : s.invalid.fill_value);
        }
        s.values[n * D + static_cast<std::size_t>(c)] = value;
      }
    }
    for (std::size_t n = 0; n < nodes; ++n)
      if (!s.valid[n])
        for (int c = 0; c < D; ++c) s.values[n * D + static_cast<std::size_t>(c)] = std::numeric_limits<double>::quiet_NaN();
    s.length_unit = p.length_unit;
    s.velocity_unit = p.velocity_unit;
    s.time = times[k];
    s.time_unit = p.time_unit;
    s.format = "NetCDF (CF)";
    s.source = layout.steps ? fmt::format("{} (variables {}, time step {} of {})", path, joined(quoted), k, times.size())
                            : fmt::format("{} (variables {})", path, joined(quoted));
    out.push_back(std::move(s));
  }
  file.close();
  return out;
}

namespace {

template <int D>
void check_snapshots(const std::string& path, const std::vector<VectorFieldData<D>>& snapshots) {
  const auto fail = [&](const std::string& what) { throw InputError(fmt::format("write_netcdf: {}: {}", path, what)); };
  if (snapshots.empty()) fail("expected at least one snapshot");
  const auto& first = snapshots.front();
  const Grid<D>& grid = first.grid;
  for (int a = 0; a < D; ++a)
    if (grid.shape(a) < 2) fail(fmt::format("the grid has {} nodes along {}; expected at least 2", grid.shape(a), axis_names[a]));
  const std::size_t nodes = grid.node_count();
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    const auto& s = snapshots[k];
    for (int a = 0; a < D; ++a)
      if (s.grid.axis(a).nodes() != grid.axis(a).nodes())
        fail(fmt::format("snapshot {} has other {} coordinates than snapshot 0; expected one grid", k, axis_names[a]));
    if (s.values.size() != nodes * D || s.valid.size() != nodes)
      fail(fmt::format("snapshot {} has {} values and {} validity flags for {} nodes; expected {} and {}", k,
                       s.values.size(), s.valid.size(), nodes, nodes * D, nodes));
    if (s.time.has_value() != first.time.has_value())
      fail(fmt::format("snapshot {} has {} time, snapshot 0 {}; expected times on all snapshots or none", k,
                       s.time ? "a" : "no", first.time ? "has one" : "has none"));
    if (s.length_unit != first.length_unit || s.velocity_unit != first.velocity_unit || s.time_unit != first.time_unit)
      fail(fmt::format("snapshot {} has other units than snapshot 0 ('{}', '{}', '{}' against '{}', '{}', '{}'); "
                       "expected the same",
                       k, s.length_unit, s.velocity_unit, s.time_unit, first.length_unit, first.velocity_unit,
                       first.time_unit));
    if (s.time && (!std::isfinite(*s.time) || (k > 0 && !(*s.time > *snapshots[k - 1].time))))
      fail(fmt::format("snapshot {} has time {}; expected finite times, strictly increasing", k, *s.time));
    for (std::size_t n = 0; n < nodes; ++n) {
      if (!s.valid[n]) continue;
      for (int c = 0; c < D; ++c) {
        const double v = s.values[n * D + static_cast<std::size_t>(c)];
        if (!std::isfinite(v) || v == NC_FILL_DOUBLE)
          fail(fmt::format("snapshot {}, node {} is marked valid but component {} is {}; expected a finite value "
                           "other than the fill value {}",
                           k, n, c, v, NC_FILL_DOUBLE));
      }
    }
  }
}

}  // namespace

template <int D>
void write_netcdf(const std::string& path, const std::vector<VectorFieldData<D>>& snapshots, const std::string& title) {
  check_snapshots<D>(path, snapshots);
  const auto& first = snapshots.front();
  const Grid<D>& grid = first.grid;
  const std::size_t nodes = grid.node_count();

  write_atomically(path, [&](const std::string& temporary) {
    NetcdfFile file = NetcdfFile::create(temporary, path);
    const NcVariable global = NetcdfFile::global();
    file.put_text_attribute(global, "Conventions", "CF-1.8");
    if (!title.empty()) file.put_text_attribute(global, "title", title);

    const int time_dim = file.define_dimension("time", 0);
    std::array<int, D> axis_dim{};
    std::array<NcVariable, D> axis_var;
    for (int a = D - 1; a >= 0; --a) {
      const std::string name(1, axis_names[a]);
      axis_dim[a] = file.define_dimension(name, grid.shape(a));
      axis_var[a] = file.define_variable(name, NC_DOUBLE, {axis_dim[a]});
      file.put_text_attribute(axis_var[a], "axis", std::string(1, axis_letters[a]));
      file.put_text_attribute(axis_var[a], "long_name", name + " coordinate");
      if (!first.length_unit.empty()) file.put_text_attribute(axis_var[a], "units", first.length_unit);
    }
    std::optional<NcVariable> time_var;
    if (first.time) {
      time_var = file.define_variable("time", NC_DOUBLE, {time_dim});
      file.put_text_attribute(*time_var, "axis", "T");
      file.put_text_attribute(*time_var, "long_name", "time");
      if (first.time_unit.find(" since ") != std::string::npos)
        file.put_text_attribute(*time_var, "standard_name", "time");
      if (!first.time_unit.empty()) file.put_text_attribute(*time_var, "units", first.time_unit);
    }

    // Chunks of one time step, x rows whole, up to about 4 MiB (fewer y rows, then z planes).
    constexpr std::size_t chunk_target = (std::size_t{4} << 20) / sizeof(double);
    std::array<std::size_t, D> chunk{};
    std::size_t room = chunk_target;
    for (int a = 0; a < D; ++a) {
      chunk[a] = a == 0 ? grid.shape(0) : std::min(grid.shape(a), room);
      room = std::max<std::size_t>(1, room / chunk[a]);
    }
    std::vector<int> dims{time_dim};
    std::vector<std::size_t> chunks{1};
    for (int a = D - 1; a >= 0; --a) {
      dims.push_back(axis_dim[a]);
      chunks.push_back(chunk[a]);
    }
    std::array<NcVariable, D> velocity;
    for (int c = 0; c < D; ++c) {
      velocity[c] = file.define_variable(std::string(1, "uvw"[c]), NC_DOUBLE, dims);
      file.define_compression(velocity[c], chunks, 1);
      file.put_double_attribute(velocity[c], "_FillValue", NC_FILL_DOUBLE);
      file.put_text_attribute(velocity[c], "long_name", fmt::format("{} velocity", axis_names[c]));
      if (!first.velocity_unit.empty()) file.put_text_attribute(velocity[c], "units", first.velocity_unit);
    }
    file.end_definitions();

    for (int a = 0; a < D; ++a) file.write(axis_var[a], {0}, {grid.shape(a)}, grid.axis(a).nodes().data());
    std::vector<std::size_t> start(dims.size(), 0), count{1};
    for (int a = D - 1; a >= 0; --a) count.push_back(grid.shape(a));
    std::vector<double> component(nodes);
    for (std::size_t k = 0; k < snapshots.size(); ++k) {
      const auto& s = snapshots[k];
      start[0] = k;
      if (time_var) file.write(*time_var, {k}, {1}, &*s.time);
      for (int c = 0; c < D; ++c) {
        for (std::size_t n = 0; n < nodes; ++n)
          component[n] = s.valid[n] ? s.values[n * D + static_cast<std::size_t>(c)] : NC_FILL_DOUBLE;
        file.write(velocity[c], start, count, component.data());
      }
    }
    file.close();
  });
}

template std::vector<VectorFieldData<2>> read_netcdf<2>(const std::string&, const NetcdfVariables&);
template std::vector<VectorFieldData<3>> read_netcdf<3>(const std::string&, const NetcdfVariables&);
template std::vector<VectorFieldData<2>> read_netcdf<2>(const std::string&, const NetcdfVariables&, std::size_t,
                                                        std::size_t);
template std::vector<VectorFieldData<3>> read_netcdf<3>(const std::string&, const NetcdfVariables&, std::size_t,
                                                        std::size_t);
template void write_netcdf<2>(const std::string&, const std::vector<VectorFieldData<2>>&, const std::string&);
template void write_netcdf<3>(const std::string&, const std::vector<VectorFieldData<3>>&, const std::string&);

}  // namespace partrans::io
