// `partrans inspect`: what was read from each velocity file and how divergent it is.
#include "partrans/app/inspect.hpp"

#include <cmath>
#include <functional>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "partrans/core/field/diagnostics.hpp"
#include "partrans/core/field/grid_field.hpp"
#include "partrans/io/vtk_writer.hpp"

namespace partrans::app {
namespace {

using nlohmann::json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

/// Reports on the snapshots read from one file. For the first file, `write_later` receives the
/// writing of the --write-divergence file, done once every file has been read.
template <int D>
json inspect_file(const std::string& path, const std::vector<io::VectorFieldData<D>>& snapshots,
                  const InspectOptions& options, std::function<void()>* write_later) {
  const auto& s0 = snapshots.front();
  const Grid<D>& grid = s0.grid;
  json j;
  j["file"] = path;
  j["format"] = s0.format;
  j["dimension"] = D;
  json shape = json::array(), lower = json::array(), upper = json::array(), hmin = json::array(), hmax = json::array();
  double mean_spacing = 0;
  for (int a = 0; a < D; ++a) {
    const Axis& ax = grid.axis(a);
    shape.push_back(ax.size());
    lower.push_back(ax.first());
    upper.push_back(ax.last());
    double lo = INFINITY, hi = 0;
    for (std::size_t i = 0; i + 1 < ax.size(); ++i) {
      lo = std::min(lo, ax.node(i + 1) - ax.node(i));
      hi = std::max(hi, ax.node(i + 1) - ax.node(i));
    }
    hmin.push_back(lo);
    hmax.push_back(hi);
    mean_spacing += ax.spacing() / D;
  }
  j["grid"] = {{"shape", shape}, {"nodes", grid.node_count()}, {"uniform", grid.is_uniform()},
               {"lower", lower}, {"upper", upper}, {"spacing_min", hmin}, {"spacing_max", hmax}};
  j["units"] = {{"length", s0.length_unit}, {"velocity", s0.velocity_unit}, {"time", s0.time_unit}};
  json times = json::array();
  for (const auto& s : snapshots) times.push_back(s.time ? json(*s.time) : json(nullptr));
  j["snapshots"] = {{"count", snapshots.size()}, {"times", times}};

  // Value ranges and invalid vectors over all snapshots.
  const char* names[3] = {"u", "v", "w"};
  double vmin[D], vmax[D], speed_max = 0;
  for (int c = 0; c < D; ++c) vmin[c] = INFINITY, vmax[c] = -INFINITY;
  io::InvalidCounts invalid;
  std::size_t nodes = 0;
  for (const auto& s : snapshots) {
    nodes += s.grid.node_count();
    invalid.non_finite += s.invalid.non_finite, invalid.fill_value += s.invalid.fill_value;
    invalid.flagged += s.invalid.flagged, invalid.outside += s.invalid.outside;
    for (std::size_t k = 0; k < s.grid.node_count(); ++k) {
      if (!s.valid[k]) continue;
      double sp = 0;
      for (int c = 0; c < D; ++c) {
        const double v = s.values[k * D + c];
        vmin[c] = std::min(vmin[c], v), vmax[c] = std::max(vmax[c], v);
        sp += v * v;
      }
      speed_max = std::max(speed_max, std::sqrt(sp));
    }
  }
  json values;
  for (int c = 0; c < D; ++c) values[names[c]] = {{"min", number_or_null(vmin[c])}, {"max", number_or_null(vmax[c])}};
  values["speed_max"] = speed_max;
  j["values"] = values;
  j["invalid"] = {{"count", invalid.total()}, {"share", nodes ? double(invalid.total()) / double(nodes) : 0.0},
                  {"non_finite", invalid.non_finite}, {"fill_value", invalid.fill_value},
                  {"flagged", invalid.flagged}, {"outside", invalid.outside}};

  // Divergence of the (bi/tri)linear interpolant at cell centres, per snapshot.
  json per = json::array();
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    const auto& s = snapshots[k];
    const GridVelocityField<D> field(s.grid, {Snapshot{0.0, s.values}}, Interpolation::linear, {}, s.source, s.valid);
    const auto cells = cell_diagnostics<D>(field, 0.0);
    const auto sum = summarise(cells, mean_spacing);
    per.push_back({{"cells", sum.cells}, {"valid_cells", sum.valid_cells}, {"spacing", mean_spacing},
                   {"rms_divergence", sum.rms_divergence}, {"max_divergence", sum.max_divergence},
                   {"rms_vorticity", sum.rms_vorticity}, {"rms_speed", sum.rms_speed},
                   {"relative_rms", sum.relative_rms}, {"relative_max", sum.relative_max},
                   {"vorticity_rms_ratio", sum.vorticity_rms_ratio}, {"vorticity_max_ratio", sum.vorticity_max_ratio}});
    if (write_later && k == 0 && !options.write_divergence.empty())
      *write_later = [cells, out = options.write_divergence] {
        const std::vector<double> valid(cells.valid.begin(), cells.valid.end());
        io::write_grid<D>(out, cells.centres,
                          {{"divergence", &cells.divergence, 1}, {"vorticity", &cells.vorticity, 1},
                           {"speed", &cells.speed, 1}, {"valid", &valid, 1}});
      };
  }
  j["divergence"] = per.front();
  j["divergence_per_snapshot"] = per;
  return j;
}

std::string text_report(const json& j) {
  std::string t = fmt::format("{}\n  format      {}\n", j["file"].get<std::string>(), j["format"].get<std::string>());
  if (j.contains("array") && !j["array"].is_null()) {
    std::string present;
    for (const auto& a : j["point_arrays"])
      present += fmt::format("{}{} ({})", present.empty() ? "" : ", ", a["name"].get<std::string>(),
                             a["components"].get<int>());
    t += fmt::format("  array       {} ({}{})\n", j["array"].get<std::string>(), j["array_reason"].get<std::string>(),
                     present.empty() ? "" : "; point arrays: " + present);
  }
  const auto& g = j["grid"];
  std::string shape, extent, spacing;
  for (std::size_t a = 0; a < g["shape"].size(); ++a) {
    shape += fmt::format("{}{}", a ? " x " : "", g["shape"][a].get<std::size_t>());
    extent += fmt::format("{}[{:.6g}, {:.6g}]", a ? " x " : "", g["lower"][a].get<double>(), g["upper"][a].get<double>());
    spacing += fmt::format("{}{:.6g}", a ? ", " : "", g["spacing_max"][a].get<double>());
  }
  const auto unit = [](const json& u) { return u.get<std::string>().empty() ? std::string("(not given)") : u.get<std::string>(); };
  t += fmt::format("  grid        {} nodes, {} ({}D), {}\n", shape, g["uniform"].get<bool>() ? "uniform" : "rectilinear",
                   j["dimension"].get<int>(), extent);
  t += fmt::format("  spacing     {} (largest per axis)\n", spacing);
  t += fmt::format("  units       length {}, velocity {}\n", unit(j["units"]["length"]), unit(j["units"]["velocity"]));
  std::string times;
  for (const auto& x : j["snapshots"]["times"]) times += x.is_null() ? " -" : fmt::format(" {:g}", x.get<double>());
  t += fmt::format("  snapshots   {} (times:{})\n", j["snapshots"]["count"].get<std::size_t>(), times);
  for (const char* c : {"u", "v", "w"})
    if (j["values"].contains(c) && !j["values"][c]["min"].is_null())
      t += fmt::format("  {}           [{:.6g}, {:.6g}]\n", c, j["values"][c]["min"].get<double>(), j["values"][c]["max"].get<double>());
  t += fmt::format("  |u| max     {:.6g}\n", j["values"]["speed_max"].get<double>());
  const auto& inv = j["invalid"];
  t += fmt::format("  invalid     {} ({:.2f} %): non-finite {}, fill value {}, flagged {}, outside mesh {}\n",
                   inv["count"].get<std::size_t>(), 100 * inv["share"].get<double>(), inv["non_finite"].get<std::size_t>(),
                   inv["fill_value"].get<std::size_t>(), inv["flagged"].get<std::size_t>(), inv["outside"].get<std::size_t>());
  const auto& d = j["divergence"];
  t += fmt::format("  divergence  h rms(div)/rms|u| = {:.3e}, h max|div|/rms|u| = {:.3e}\n", d["relative_rms"].get<double>(),
                   d["relative_max"].get<double>());
  t += fmt::format("              rms(div)/rms(vorticity) = {:.3f}, max|div|/rms(vorticity) = {:.3f}  ({} of {} cells valid)\n",
                   d["vorticity_rms_ratio"].get<double>(), d["vorticity_max_ratio"].get<double>(),
                   d["valid_cells"].get<std::size_t>(), d["cells"].get<std::size_t>());
  return t;
}

}  // namespace

std::string run_inspect(const InspectOptions& options) {
  PARTRANS_REQUIRE(!options.files.empty(), ConfigError, "inspect: no file given");
  json all = json::array();
  std::function<void()> write_divergence;
  for (std::size_t k = 0; k < options.files.size(); ++k) {
    const auto& path = options.files[k];
    auto* later = k == 0 ? &write_divergence : nullptr;
    // The velocity array chosen once, so that the report can say which and why.
    const io::VelocityArray array = io::velocity_array(path, options.read);
    io::ReadOptions read_options = options.read;
    if (!array.name.empty()) read_options.array = array.name;
    const io::VelocitySnapshots read = io::read_velocity_file_any(path, read_options);  // one read
    json j = read.dimension == 2 ? inspect_file<2>(path, read.in_2d, options, later)
                                 : inspect_file<3>(path, read.in_3d, options, later);
    j["array"] = array.name.empty() ? json(nullptr) : json(array.name);
    j["array_reason"] = array.reason.empty() ? json(nullptr) : json(array.reason);
    json names = json::array();
    for (const auto& a : array.arrays) names.push_back({{"name", a.name}, {"components", a.components}});
    j["point_arrays"] = names;  // when they were looked at to choose
    all.push_back(std::move(j));
  }
  if (write_divergence) write_divergence();
  std::string out;
  if (options.json) {
    out = all.dump(2) + "\n";
  } else {
    for (const auto& j : all) out += text_report(j);
    if (!options.write_divergence.empty()) out += fmt::format("divergence, vorticity and speed at cell centres: {}\n", options.write_divergence);
  }
  fmt::print("{}", out);
  return out;
}

}  // namespace partrans::app
