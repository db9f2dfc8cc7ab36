// Reading a case file into a CaseConfig: the schema of docs/case-file.md.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <utility>

#include <fnmatch.h>

#include "partrans/app/case_config.hpp"
#include "partrans/io/units.hpp"
#include "partrans/io/velocity_reader.hpp"
#include "toml_reader.hpp"

namespace partrans::app {
namespace {

using detail::TableReader;
namespace fs = std::filesystem;

std::size_t n_axes(int d) { return static_cast<std::size_t>(d); }

/// The files of one folder whose names match a shell pattern (`*`, `?`, `[...]` in the file
/// name only), in lexicographic order: a time series named piv_0001.vec, piv_0002.vec, ...
std::vector<std::string> expand_pattern(const fs::path& base, const std::string& pattern) {
  const fs::path p(pattern);
  fs::path folder = (p.is_absolute() ? p : base / p).parent_path();
  if (folder.empty()) folder = ".";  // a case file named without a folder, and a bare pattern
  const std::string name = p.filename().string();
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (entry.is_regular_file(ec) && fnmatch(name.c_str(), entry.path().filename().c_str(), 0) == 0)
      out.push_back(entry.path().lexically_normal().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string resolve(const fs::path& base, const std::string& file) {
  const fs::path p(file);
  return (p.is_absolute() ? p : base / p).lexically_normal().string();
}

/// The vectors field.missing loses are nodes without data, handled as field.invalid says:
/// "error" (the default) refuses them, and the projection after them needs every node.
void check_missing(const TableReader& t, const FieldConfig& f) {
  if (f.missing > 0 && f.invalid == InvalidNodes::error)
    throw t.error("missing", "the lost vectors are nodes without data: set field.invalid = \"fill\" (filled from "
                             "their neighbours) or \"remove\" (kept as holes)");
  if (f.missing > 0 && f.invalid == InvalidNodes::remove && f.project)
    throw t.error("project", "not with missing and invalid = \"remove\": the holes have no velocity to project; "
                             "use invalid = \"fill\"");
}

void read_field(const TableReader& t, CaseConfig& c, const fs::path& base) {
  FieldConfig& f = c.field;
  const int d = c.dimension;
  f.type = t.choice("type", field_source_choices, FieldSource::analytic);
  f.interpolation = t.choice("interpolation", interpolation_choices, Interpolation::linear);
  f.precision = t.choice("precision", precision_choices, Precision::float64);
  f.gradient_amplitude = t.number("gradient_amplitude", 0.0);
  f.gradient_mode = static_cast<int>(t.count("gradient_mode", 1));
  if (f.gradient_mode < 1) throw t.error("gradient_mode", "expected an integer of at least 1");
  if (t.has("gradient_mode") && f.gradient_amplitude == 0) throw t.error("gradient_mode", "only with gradient_amplitude");
  f.noise = t.number("noise", 0.0);
  if (f.noise < 0) throw t.error("noise", "expected a relative size >= 0");
  f.noise_seed = t.count("noise_seed", 1);
  f.noise_window = t.count("noise_window", 1);
  if (f.noise_window < 1) throw t.error("noise_window", "expected a window of at least 1 node");
  // A synthetic PIV measurement: window, (noise), stride, missing.
  f.window = t.count("window", 1);
  if (f.window < 1) throw t.error("window", "expected a width of at least 1 grid spacing");
  f.stride = t.count("stride", 1);
  if (f.stride < 1) throw t.error("stride", "expected an integer of at least 1 (keep every stride-th node)");
  f.missing = t.number("missing", 0.0);
  if (!(f.missing >= 0 && f.missing <= 0.5))
    throw t.error("missing", fmt::format("expected a fraction of the vectors in [0, 0.5], got {}", f.missing));
  if (t.has("noise_window") && f.noise == 0) throw t.error("noise_window", "only with noise");
  if (t.has("noise_seed") && f.noise == 0 && f.missing == 0) throw t.error("noise_seed", "only with noise or missing");
  f.project = t.boolean("project", false);
  for (const auto& axis : t.strings("periodic")) {
    const std::size_t axes = n_axes(d);
    if (std::none_of(axis_choices.begin(), axis_choices.begin() + d, [&](const auto& a) { return a.name == axis; }))
      throw t.error("periodic", fmt::format("'{}' is not an axis of a {}D case (expected x, y{})", axis, d, d == 3 ? ", z" : ""));
    f.periodic[static_cast<std::size_t>(t.choice_value("periodic", axis_choices, axis, axes))] = true;
  }
  if (f.type == FieldSource::file) {
    for (const char* key : {"flow", "period", "omega", "velocity", "alpha", "abc", "sample_shape", "lower", "upper", "center"})
      if (t.has(key)) throw t.error(key, "only for field.type = \"analytic\"");
    if (t.has("file") == t.has("files")) throw t.error("file", "give either 'file' or 'files' (a series of snapshots)");
    if (t.has("file")) {
      if (t.string("file").empty()) throw t.error("file", "expected a file name, got an empty string");
      f.files = {resolve(base, t.string("file"))};
    } else {
      for (const auto& file : t.strings("files")) {
        if (file.find_first_of("*?[") == std::string::npos) {
          f.files.push_back(resolve(base, file));
          continue;
        }
        const auto matches = expand_pattern(base, file);
        if (matches.empty()) throw t.error("files", fmt::format("no file matches the pattern '{}'", file));
        f.files.insert(f.files.end(), matches.begin(), matches.end());
      }
      if (f.files.empty()) throw t.error("files", "expected at least one file");
    }
    f.times = t.numbers("times", 0);
    std::vector<std::string> formats = {"auto"};
    for (const auto& name : io::velocity_formats()) formats.push_back(name);
    f.format = t.choice("format", formats, "auto");
    f.resample_shape = t.counts("resample_shape", n_axes(d));
    f.pixel_size = t.has("pixel_size") ? t.positive("pixel_size") : 0.0;
    f.frame_interval = t.has("frame_interval") ? t.positive("frame_interval") : 0.0;
    if ((f.pixel_size > 0) != (f.frame_interval > 0))
      throw t.error(f.pixel_size > 0 ? "frame_interval" : "pixel_size", "give both pixel_size and frame_interval");
    f.array = t.string("array", "");
    f.davis_zero_is_invalid = t.boolean("davis_zero_is_invalid", true);
    f.invalid = t.choice("invalid", invalid_choices, InvalidNodes::error);
    // Noise and the projection change every node, holes included, which they would treat as
    // zero velocity: they need a field without holes.
    if (f.invalid == InvalidNodes::remove && (f.noise > 0 || f.project))
      throw t.error(f.noise > 0 ? "noise" : "project",
                    "not with invalid = \"remove\": the field's holes have no velocity to perturb or project; "
                    "use invalid = \"fill\"");
    if (f.invalid == InvalidNodes::remove && f.window > 1)
      throw t.error("window", "not with invalid = \"remove\": the field's holes have no velocity to average; use "
                              "invalid = \"fill\"");
    check_missing(t, f);
    return;
  }
  const bool gridded = t.has("sample_shape");
  for (const char* key : {"window", "stride", "missing"})
    if (t.has(key) && !gridded)
      throw t.error(key, "a synthetic PIV measurement degrades a gridded field: give sample_shape (or use type = "
                         "\"file\")");
  if (t.has("invalid") && f.missing == 0)
    throw t.error("invalid", "only for field.type = \"file\", or with missing (the lost vectors' holes)");
  f.invalid = t.choice("invalid", invalid_choices, InvalidNodes::error);
  check_missing(t, f);
  if (f.noise > 0 && !gridded)
    throw t.error("noise", "noise is added to a gridded field: give sample_shape (or use type = \"file\")");
  if (f.project && !gridded)
    throw t.error("project", "the projection works on a gridded field, and an analytic flow is exactly "
                             "divergence-free already: give sample_shape (or use type = \"file\")");
  for (const char* key : {"file", "files", "times", "array", "format", "resample_shape", "pixel_size", "frame_interval",
                          "davis_zero_is_invalid"})
    if (t.has(key)) throw t.error(key, "only for field.type = \"file\"");
  f.flow = t.choice("flow", flow_choices);
  const std::string_view flow = choice_name(flow_choices, f.flow);
  const int fd = flow_dimension(f.flow);
  if (fd && fd != d)
    throw t.error("flow", fmt::format("the {} flow is {}D but case.dimension is {}", flow, fd, d));
  const auto n = static_cast<std::size_t>(d);
  f.lower = t.numbers("lower", n);
  f.upper = t.numbers("upper", n);
  // Each flow's parameters; a parameter of another flow is an error.
  std::vector<std::string> parameters;
  switch (f.flow) {
    case AnalyticFlow::swirl:
    case AnalyticFlow::deformation:
      f.period = t.positive("period");
      parameters = {"period"};
      break;
    case AnalyticFlow::rotation:
      f.omega = t.number("omega");
      f.center = t.numbers("center", n, std::vector<double>(n, 0.0));
      parameters = {"omega", "center"};
      break;
    case AnalyticFlow::uniform:
      f.velocity = t.numbers("velocity", n);
      if (f.velocity.empty()) throw t.error("velocity", "missing: expected the constant velocity");
      parameters = {"velocity"};
      break;
    case AnalyticFlow::expansion:
      f.alpha = t.number("alpha");
      f.center = t.numbers("center", n, std::vector<double>(n, 0.0));
      parameters = {"alpha", "center"};
      break;
    case AnalyticFlow::abc: {
      const auto abc = t.numbers("abc", 3, {1, 1, 1});
      f.abc = {abc[0], abc[1], abc[2]};
      parameters = {"abc"};
      break;
    }
  }
  for (const char* key : {"period", "omega", "velocity", "alpha", "abc", "center"})
    if (t.has(key) && std::find(parameters.begin(), parameters.end(), key) == parameters.end())
      throw t.error(key, fmt::format("not a parameter of the {} flow", flow));
  const bool has_default_domain = is_time_reversing(f.flow) || f.flow == AnalyticFlow::abc;
  if (f.flow == AnalyticFlow::abc && (!f.lower.empty() || !f.upper.empty()))
    throw t.error("lower", "the abc flow's domain is fixed to [0, 2 pi]^3");
  if (!has_default_domain && (f.lower.empty() || f.upper.empty()))
    throw t.error("lower", fmt::format("the {} flow needs its domain: 'lower' and 'upper'", flow));
  for (std::size_t a = 0; a < f.lower.size() && a < f.upper.size(); ++a)
    if (!(f.upper[a] > f.lower[a])) throw t.error("upper", "expected upper > lower on every axis");
  f.sample_shape = t.counts("sample_shape", n);
  f.sample_snapshots = t.count("sample_snapshots", 0);  // 0 here: the flow's default
  if (t.has("sample_snapshots") && f.sample_snapshots == 0)
    throw t.error("sample_snapshots", "expected at least 1 snapshot");
  if (t.has("sample_snapshots") && f.sample_shape.empty())
    throw t.error("sample_snapshots", "only with sample_shape (the snapshots of a sampled flow)");
  if (f.sample_snapshots == 1 && is_time_reversing(f.flow))
    throw t.error("sample_snapshots", "a time-dependent flow needs at least 2 snapshots");
}

void read_concentration(const TableReader& t, ConcentrationConfig& c, int d, const fs::path& base) {
  const std::pair<const char*, ConcentrationKind> kinds[] = {{"value", ConcentrationKind::value},
                                                              {"profile", ConcentrationKind::profile},
                                                              {"expression", ConcentrationKind::expression},
                                                              {"file", ConcentrationKind::file}};
  int given = 0;
  for (const auto& [key, kind] : kinds)
    if (t.has(key)) ++given, c.kind = kind;
  if (given != 1)
    throw ConfigError(fmt::format("{}{}: expected exactly one of value, profile, expression, file", t.at_table(), t.label()));
  const auto n = static_cast<std::size_t>(d);
  if (c.kind == ConcentrationKind::value) c.value = t.number("value");
  if (c.kind == ConcentrationKind::profile) {
    c.profile = t.choice("profile", profile_choices);
    c.center = t.numbers("center", n);
    if (c.center.empty()) throw t.error("center", "missing: expected the profile's centre");
    const bool gaussian = c.profile == ProfileShape::gaussian;
    c.size = gaussian ? t.positive("sigma") : t.positive("radius");
    if (gaussian && t.has("radius")) throw t.error("radius", "a gaussian profile takes 'sigma'");
    if (!gaussian && t.has("sigma")) throw t.error("sigma", "this profile takes 'radius'");
    c.amplitude = t.number("amplitude", 1.0);
  } else {
    for (const char* key : {"center", "sigma", "radius", "amplitude"})
      if (t.has(key)) throw t.error(key, "only with 'profile'");
  }
  if (c.kind == ConcentrationKind::expression) c.expression = t.string("expression");
  if (c.kind == ConcentrationKind::file) {
    c.file = resolve(base, t.string("file"));
    c.array = t.string("array", "c");
  } else if (t.has("array")) {
    throw t.error("array", "only with 'file'");
  }
}

/// `name[index]` of a --set key part, the element of an array of tables ([[inflow]]):
/// (name, index), or (part, nullopt) for a plain name.
std::pair<std::string, std::optional<std::size_t>> indexed_part(const std::string& part) {
  const auto open = part.find('[');
  if (open == std::string::npos || open == 0 || part.back() != ']') return {part, std::nullopt};
  const std::string digits = part.substr(open + 1, part.size() - open - 2);
  if (digits.empty() || !std::all_of(digits.begin(), digits.end(), [](char ch) { return ch >= '0' && ch <= '9'; }) ||
      digits.size() > 9)
    return {part, std::nullopt};
  return {part.substr(0, open), std::stoul(digits)};
}

/// Applies `section.key=value` overrides from the command line to the parsed file. The value
/// is TOML (`0.5`, `true`, `[1, 2]`, `"text"`); anything that does not parse as TOML is taken
/// as a string, so `reconstruction.method=rsf+relax` needs no quotes. A part `name[i]` is
/// element i (from 0) of the array of tables `[[name]]`: `inflow[0].spacing=0.05`.
void apply_overrides(toml::table& root, const std::vector<std::string>& overrides) {
  for (const std::string& item : overrides) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError(fmt::format("--set {}: expected KEY=VALUE, as in reconstruction.method=rsf", item));
    const std::string key = item.substr(0, eq), text = item.substr(eq + 1);
    std::vector<std::string> path;
    for (std::size_t from = 0;;) {
      const auto dot = key.find('.', from);
      path.push_back(key.substr(from, dot - from));
      if (dot == std::string::npos) break;
      from = dot + 1;
    }
    if (std::any_of(path.begin(), path.end(), [](const std::string& s) { return s.empty(); }))
      throw ConfigError(fmt::format("--set {}: empty part in the key '{}'", item, key));
    if (indexed_part(path.back()).second)
      throw ConfigError(fmt::format("--set {}: '{}' is a whole table; set one of its keys, as {}.spacing", item,
                                    path.back(), key.substr(0, eq)));
    toml::table* table = &root;
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      const auto [name, index] = indexed_part(path[k]);
      toml::node* node = table->get(name);
      if (index) {
        toml::array* list = node ? node->as_array() : nullptr;
        if (!list || !list->is_array_of_tables())
          throw ConfigError(fmt::format("--set {}: '{}' is not an array of tables ([[{}]]) in the case file", item,
                                        name, name));
        if (*index >= list->size())
          throw ConfigError(fmt::format("--set {}: the case file has {} [[{}]] table(s), so the index is 0 to {}; "
                                        "got {}",
                                        item, list->size(), name, list->size() - 1, *index));
        table = list->get(*index)->as_table();
        continue;
      }
      if (!node) node = table->insert(name, toml::table{}).first->second.as_table();
      if (node->is_array_of_tables())
        throw ConfigError(fmt::format("--set {}: '{}' is an array of tables ([[{}]]); address one of them as "
                                      "{}[0].{} (from 0)",
                                      item, name, name, name, path[k + 1]));
      if (!node->is_table())
        throw ConfigError(fmt::format("--set {}: '{}' is not a table in the case file", item, name));
      table = node->as_table();
    }
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + text);
    } catch (const toml::parse_error&) {
      parsed.insert("v", text);
    }
    table->insert_or_assign(path.back(), *parsed.get("v"));
  }
}

}  // namespace

CaseConfig read_case_file(const std::string& path, const std::vector<std::string>& overrides) {
  toml::table root;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw ConfigError(fmt::format("{}: is a folder; expected a case file (TOML)", path));
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    if (b.line == 0) throw ConfigError(fmt::format("{}: cannot read the case file: {}", path, e.description()));
    throw ConfigError(fmt::format("{}:{}:{}: not valid TOML: {}", path, b.line, b.column, e.description()));
  }
  apply_overrides(root, overrides);
  CaseConfig c;
  c.file = path;
  const fs::path base = fs::path(path).parent_path();
  const TableReader top(root, path, "",
                        {"case", "field", "seed", "inflow", "ambient", "source", "time", "remesh", "diffusion", "reconstruction", "average",
                         "output"});

  const toml::table* case_table = top.subtable("case");
  if (!case_table) throw ConfigError(path + ": missing table [case] (with 'dimension')");
  {
    const TableReader t(*case_table, path, "case", {"name", "dimension", "description", "length_unit", "time_unit"});
    c.length_unit = t.string("length_unit", "");
    c.time_unit = t.string("time_unit", "");
    if (c.length_unit.empty() != c.time_unit.empty())
      throw t.error(c.length_unit.empty() ? "time_unit" : "length_unit", "give both length_unit and time_unit, or neither");
    if (!c.length_unit.empty()) {
      try {
        (void)io::length_scale(c.length_unit);
      } catch (const ConfigError& e) {
        throw t.error("length_unit", e.what());
      }
      // io::time_units() is the one table of time units (io::time_scale, the velocities'
      // denominators): a case's unit is one of it, without an epoch and not a PIV frame.
      const std::optional<io::TimeUnitSpelling> unit = io::find_time_unit(c.time_unit);
      if (!unit || unit->frame)
        throw t.error("time_unit", fmt::format("'{}' is not a time unit{}; expected one of {}", c.time_unit,
                                               unit ? " of a case (frames are a PIV file's unit)" : "",
                                               io::time_units_text(false)));
    }
    c.name = t.string("name", fs::path(path).stem().string());
    const std::size_t d = t.count("dimension");
    if (d != 2 && d != 3) throw t.error("dimension", fmt::format("expected 2 or 3, got {}", d));
    c.dimension = static_cast<int>(d);
    (void)t.string("description", "");
  }
  const auto n = static_cast<std::size_t>(c.dimension);

  const toml::table* field_table = top.subtable("field");
  if (!field_table) throw ConfigError(path + ": missing table [field]");
  read_field(TableReader(*field_table, path, "field",
                         {"type", "flow", "lower", "upper", "period", "omega", "center", "velocity", "alpha", "abc",
                          "sample_shape", "sample_snapshots", "file", "files", "times", "array", "interpolation", "precision",
                          "periodic", "invalid", "format", "resample_shape", "pixel_size", "frame_interval",
                          "davis_zero_is_invalid",
                          "gradient_amplitude", "gradient_mode", "noise", "noise_seed", "noise_window",
                          "window", "stride", "missing", "project"}),
             c, base);

  if (const toml::table* seed = top.subtable("seed")) {
    const TableReader t(*seed, path, "seed", {"spacing", "lower", "upper", "skip_zero", "concentration"});
    c.seed.enabled = true;
    c.seed.spacing = t.positive("spacing");
    c.seed.lower = t.numbers("lower", n);
    c.seed.upper = t.numbers("upper", n);
    if (c.seed.lower.empty() != c.seed.upper.empty()) throw t.error("lower", "give both 'lower' and 'upper', or neither");
    for (std::size_t a = 0; a < c.seed.lower.size(); ++a)
      if (!(c.seed.upper[a] > c.seed.lower[a])) throw t.error("upper", "expected upper > lower on every axis");
    c.seed.skip_zero = t.boolean("skip_zero", false);
    const toml::table* conc = t.subtable("concentration");
    if (!conc) throw ConfigError(fmt::format("{}missing table [seed.concentration]", t.at_table()));
    read_concentration(TableReader(*conc, path, "seed.concentration",
                                   {"value", "profile", "center", "sigma", "radius", "amplitude", "expression", "file", "array"}),
                       c.seed.concentration, c.dimension, base);
  }

  if (const toml::node* inflow = root.get("inflow")) {
    const toml::array* arr = inflow->as_array();
    if (!arr || !arr->is_array_of_tables())
      throw ConfigError(fmt::format("{}inflow: expected an array of tables ([[inflow]])", top.at(*inflow)));
    for (std::size_t k = 0; k < arr->size(); ++k) {
      const TableReader t(*(*arr)[k].as_table(), path, fmt::format("inflow[{}]", k),
                          {"face", "shape", "center", "size", "radius", "concentration", "spacing"});
      InflowConfig in;
      in.face = t.choice("face", face_choices, std::nullopt, 2 * n);
      in.shape = t.choice("shape", patch_shape_choices, PatchShape::face);
      in.center = t.numbers("center", n);
      in.size = t.numbers("size", n);
      if (in.shape != PatchShape::face && in.center.empty()) throw t.error("center", "missing: expected the patch's centre");
      if (in.shape == PatchShape::rectangle && in.size.empty())
        throw t.error("size", "missing: expected the rectangle's side lengths");
      if (in.shape == PatchShape::disc) in.radius = t.positive("radius");
      in.concentration = t.number("concentration");
      in.spacing = t.positive("spacing", c.seed.spacing > 0 ? std::optional<double>(c.seed.spacing) : std::nullopt);
      c.inflow.push_back(in);
    }
  }
  if (const toml::table* ambient = top.subtable("ambient")) {
    const TableReader t(*ambient, path, "ambient", {"faces", "concentration", "spacing"});
    std::vector<std::string> faces;
    for (std::size_t k = 0; k < 2 * n; ++k) faces.emplace_back(face_choices[k].name);
    if (!t.has("faces")) throw t.error("faces", fmt::format("missing: expected the faces to fill, some of: {}", detail::join(faces)));
    const std::vector<std::string> names = t.strings("faces");
    if (names.empty()) throw t.error("faces", fmt::format("expected at least one of: {}", detail::join(faces)));
    for (std::size_t k = 0; k < names.size(); ++k)
      if (std::find(names.begin(), names.begin() + std::ptrdiff_t(k), names[k]) != names.begin() + std::ptrdiff_t(k))
        throw t.error("faces", fmt::format("'{}' is listed twice", names[k]));
    for (const auto& face : names) {
      if (std::find(faces.begin(), faces.end(), face) == faces.end())
        throw t.error("faces", fmt::format("'{}' is not a face; expected some of: {}", face, detail::join(faces)));
      c.ambient_faces.push_back(t.choice_value("faces", face_choices, face, 2 * n));
    }
    c.ambient_concentration = t.number("concentration", 0.0);
    c.ambient_spacing = t.positive("spacing", c.seed.spacing > 0 ? std::optional<double>(c.seed.spacing) : std::nullopt);
  }
  if (!c.seed.enabled && c.inflow.empty() && c.ambient_faces.empty())
    throw ConfigError(path + ": no particles: give [seed], [[inflow]] or [ambient]");

  const toml::table* time_table = top.subtable("time");
  if (!time_table) throw ConfigError(path + ": missing table [time] (with 'dt' and 'end')");
  {
    const TableReader t(*time_table, path, "time", {"scheme", "start", "end", "dt", "sort_every"});
    c.time.scheme = t.choice("scheme", time_scheme_choices, TimeScheme::rk4);
    c.time.start = t.number("start", 0.0);
    c.time.end = t.number("end");
    c.time.dt = t.positive("dt");
    c.time.sort_every = t.count("sort_every", 0);
    if (!(c.time.end > c.time.start)) throw t.error("end", fmt::format("expected end > start ({})", c.time.start));
    // The run takes ceil((end - start) / dt) steps of (end - start) / steps, at least one.
    const double span = c.time.end - c.time.start, steps = std::ceil(span / c.time.dt - 1e-9);
    if (!(span < INFINITY) || !(steps <= 1e9))
      throw t.error("dt", fmt::format("the run from {} to {} would take {:.3g} steps of {}; at most 1e9 are allowed",
                                      c.time.start, c.time.end, steps, c.time.dt));
  }

  if (const toml::node* sources = root.get("source")) {
    const toml::array* arr = sources->as_array();
    if (!arr || !arr->is_array_of_tables())
      throw ConfigError(fmt::format("{}source: expected an array of tables ([[source]])", top.at(*sources)));
    for (std::size_t k = 0; k < arr->size(); ++k) {
      const TableReader t(*(*arr)[k].as_table(), path, fmt::format("source[{}]", k),
                          {"shape", "center", "size", "radius", "width", "rate", "concentration", "start", "stop",
                           "times", "rates"});
      ReleaseConfig r;
      r.shape = t.choice("shape", release_shape_choices, ReleaseShape::point);
      r.center = t.numbers("center", n);
      if (r.center.empty()) throw t.error("center", "missing: expected the release's centre");
      if (r.shape == ReleaseShape::box) {
        r.size = t.numbers("size", n);
        if (r.size.empty()) throw t.error("size", "missing: expected the box's side lengths");
        for (double v : r.size)
          if (!(v > 0 && std::isfinite(v))) throw t.error("size", "expected positive side lengths");
      } else if (t.has("size")) {
        throw t.error("size", "only a box has a size");
      }
      if (r.shape == ReleaseShape::sphere) r.radius = t.positive("radius");
      else if (t.has("radius")) throw t.error("radius", "only a sphere has a radius (a point has a width)");
      if (r.shape == ReleaseShape::point) r.width = t.has("width") ? t.positive("width") : 0.0;
      else if (t.has("width")) throw t.error("width", "only a point has a width");
      const int given = int(t.has("rate")) + int(t.has("concentration")) + int(t.has("rates"));
      if (given != 1)
        throw t.error("rate",
                      "give exactly one of 'rate' (tracer per time), 'concentration', or 'times' with 'rates'");
      auto finite_non_negative = [&](const char* key, double v) {
        if (!(std::isfinite(v) && v >= 0)) throw t.error(key, fmt::format("expected a finite number >= 0, got {}", v));
        return v;
      };
      if (t.has("rates")) {
        if (t.has("start") || t.has("stop")) throw t.error("start", "a schedule ('times', 'rates') has its own times");
        if (!t.has("times")) throw t.error("times", "missing: 'rates' needs the 'times' they start at");
        r.times = t.numbers("times", 0);
        r.rates = t.numbers("rates", 0);
        if (r.times.size() != r.rates.size() || r.times.empty())
          throw t.error("rates", fmt::format("expected as many rates as times ({}), got {}", r.times.size(), r.rates.size()));
        for (std::size_t i = 0; i < r.rates.size(); ++i) {
          finite_non_negative("rates", r.rates[i]);
          if (!std::isfinite(r.times[i])) throw t.error("times", "expected finite times");
          if (i > 0 && !(r.times[i] > r.times[i - 1])) throw t.error("times", "expected increasing times");
        }
      } else {
        if (t.has("times")) throw t.error("times", "'times' go with 'rates'");
        const double rate = t.has("rate") ? finite_non_negative("rate", t.number("rate")) : 1.0;
        if (t.has("concentration")) {
          r.holds_concentration = true;
          r.concentration = finite_non_negative("concentration", t.number("concentration"));
        }
        const double start = t.number("start", c.time.start);
        if (!std::isfinite(start)) throw t.error("start", "expected a finite time");
        const ReleaseSchedule schedule = [&] {
          if (!t.has("stop")) return ReleaseSchedule::from(start, rate);
          const double stop = t.number("stop");
          if (!(stop > start)) throw t.error("stop", fmt::format("expected a time after start ({})", start));
          return ReleaseSchedule::between(start, stop, rate);
        }();
        r.times = schedule.times;
        r.rates = schedule.rates;
      }
      c.sources.push_back(r);
    }
  }

  const toml::table empty;
  if (const toml::table* diffusion = top.subtable("diffusion")) {
    const TableReader t(*diffusion, path, "diffusion", {"method", "diffusivity", "seed", "epsilon", "width"});
    c.diffusion.method = t.choice("method", diffusion_choices);
    c.diffusion.diffusivity =
        c.diffusion.method == DiffusionMethod::none ? t.number("diffusivity", 0.0) : t.positive("diffusivity");
    c.diffusion.seed = t.count("seed", 1);
    c.diffusion.epsilon = t.positive("epsilon", 1.5);
    c.diffusion.width = t.choice("width", pse_width_choices, PseWidth::uniform);
    // With method = "none" the other keys are kept but unused, so that diffusion can be
    // switched off (e.g. with --set diffusion.method=none) without editing them out.
    if (t.has("seed") && c.diffusion.method == DiffusionMethod::pse)
      throw t.error("seed", "only with method = \"random_walk\"");
    if (t.has("epsilon") && c.diffusion.method == DiffusionMethod::random_walk)
      throw t.error("epsilon", "only with method = \"pse\"");
    if (t.has("width") && c.diffusion.method == DiffusionMethod::random_walk)
      throw t.error("width", "only with method = \"pse\"");
  }
  if (const toml::table* remesh = top.subtable("remesh")) {
    const TableReader t(*remesh, path, "remesh", {"every", "spacing"});
    c.remesh.every = t.count("every");
    if (c.remesh.every == 0) throw t.error("every", "expected a number of steps of at least 1");
    c.remesh.spacing = t.positive("spacing", c.seed.spacing > 0 ? std::optional<double>(c.seed.spacing) : std::nullopt);
  }
  {
    const toml::table* rec = top.subtable("reconstruction");
    const TableReader t(rec ? *rec : empty, path, "reconstruction",
                        {"method", "relax_factor", "kernel", "epsilon", "rsf_floor", "mls_conditioning", "volumes", "shape", "lower", "upper", "probes"});
    auto& r = c.reconstruction;
    // The defaults follow the accuracy matrix (docs/accuracy.md): mls2 with the Gaussian at
    // eps = 1.5 h; the other methods keep M4, the kernel they were measured best with.
    r.method = t.choice("method", method_choices, Method::mls2);
    r.relax_factor = t.number("relax_factor", 1.0);
    if (!(r.relax_factor >= 0 && r.relax_factor <= 1)) throw t.error("relax_factor", "expected a number in [0, 1]");
    r.kernel = t.choice("kernel", kernel_choices,
                        consistency_order(r.method) >= 1 ? KernelType::gaussian : KernelType::m4);
    r.epsilon = t.positive("epsilon", 1.5);
    r.rsf_floor = t.positive("rsf_floor", 0.05);
    r.mls_conditioning = t.positive("mls_conditioning", 1e-3);
    if (r.mls_conditioning > 1) throw t.error("mls_conditioning", "expected a number in (0, 1]");
    if (consistency_order(r.method) >= 1 && !is_non_negative(r.kernel))
      throw t.error("kernel", fmt::format("'{}' takes negative values; the mls methods need a kernel that does not "
                                          "(m4, wendland_c2, wendland_c4, gaussian)",
                                          choice_name(kernel_choices, r.kernel)));
    r.volumes = t.choice("volumes", volume_source_choices, VolumeSource::particle);
    if (r.volumes == VolumeSource::kernel && !renormalises(r.method))
      throw t.error("volumes", "kernel volumes are for the renormalised methods (rsf, mls1, mls2 and their +relax)");
    r.shape = t.counts("shape", n);
    r.lower = t.numbers("lower", n);
    r.upper = t.numbers("upper", n);
    if (r.lower.empty() != r.upper.empty()) throw t.error("lower", "give both 'lower' and 'upper', or neither");
    for (std::size_t a = 0; a < r.lower.size(); ++a)
      if (!(r.upper[a] > r.lower[a])) throw t.error("upper", "expected upper > lower on every axis");
    if (const toml::node* probes = t.table().get("probes")) {
      const toml::array* arr = probes->as_array();
      if (!arr) throw t.error("probes", "expected an array of points");
      for (const auto& p : *arr) {
        const toml::array* pt = p.as_array();
        if (!pt || pt->size() != n ||
            !std::all_of(pt->begin(), pt->end(),
                         [](const toml::node& e) { return e.is_number() && std::isfinite(*e.value<double>()); }))
          throw t.error("probes", fmt::format("expected an array of points of {} finite numbers each", n));
        std::vector<double> x;
        for (const auto& e : *pt) x.push_back(*e.value<double>());
        r.probes.push_back(x);
      }
    }
    if (r.shape.empty() && !c.seed.enabled)
      throw t.error("shape", "missing: without [seed] the output grid needs 'shape'");
  }
  {
    const toml::table* out = top.subtable("output");
    const TableReader t(out ? *out : empty, path, "output", {"directory", "every", "times", "particles", "fields", "steady_reference"});
    auto& o = c.output;
    o.directory = t.string("directory", "output");
    o.every = t.count("every", 0);
    o.times = t.numbers("times", 0);
    for (double time : o.times)
      if (time < c.time.start || time > c.time.end)
        throw t.error("times", fmt::format("output time {} lies outside [start, end] = [{}, {}]", time, c.time.start, c.time.end));
    o.particles = t.boolean("particles", true);
    o.fields = t.boolean("fields", true);
    o.steady_reference = t.boolean("steady_reference", false);
    if (o.steady_reference && c.inflow.empty() && c.ambient_faces.empty())
      throw t.error("steady_reference", "needs at least one [[inflow]] patch or [ambient] face to trace back to");
  }
  if (const toml::table* avg = top.subtable("average")) {
    const TableReader t(*avg, path, "average", {"start", "every", "window", "steady_tolerance"});
    auto& a = c.average;
    a.enabled = true;
    a.start = t.number("start", c.time.start);
    if (a.start < c.time.start || a.start >= c.time.end)
      throw t.error("start", fmt::format("expected a time in [start, end) = [{}, {})", c.time.start, c.time.end));
    a.every = t.count("every", 1);
    a.window = t.count("window", 20);
    if (a.every < 1) throw t.error("every", "expected at least 1 step");
    if (a.window < 2) throw t.error("window", "expected at least 2 samples");
    a.steady_tolerance = t.number("steady_tolerance", 0.0);
    if (a.steady_tolerance < 0) throw t.error("steady_tolerance", "expected a relative change >= 0");
  }
  return c;
}

}  // namespace partrans::app
