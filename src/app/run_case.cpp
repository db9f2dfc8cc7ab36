// From a CaseConfig to a finished run: builds the core objects (one template for 2D and 3D),
// checks everything before the output folder is created, steps, and writes the outputs.
#include "partrans/app/run_case.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <omp.h>

#include "expression.hpp"
#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/field/diagnostics.hpp"
#include "partrans/core/field/invalid_data.hpp"
#include "partrans/core/verify/perturbations.hpp"
#include "partrans/core/sources/profiles.hpp"
#include "partrans/core/correct/projection.hpp"
#include "partrans/core/verify/steady_reference.hpp"
#include "partrans/core/reconstruct/time_average.hpp"
#include "partrans/core/integrate/transport.hpp"
#include "partrans/io/atomic_file.hpp"
#include "partrans/io/units.hpp"
#include "partrans/io/velocity_reader.hpp"
#include "partrans/io/vtk_reader.hpp"
#include "partrans/io/vtk_writer.hpp"
#include "progress.hpp"

namespace partrans::app {
namespace {

namespace fs = std::filesystem;

template <int D>
Box<D> make_box(const std::vector<double>& lower, const std::vector<double>& upper) {
  Box<D> b;
  for (int a = 0; a < D; ++a) b.lower[a] = lower[a], b.upper[a] = upper[a];
  return b;
}

template <int D>
Vec<D> make_vec(const std::vector<double>& v) {
  Vec<D> x{};
  for (int a = 0; a < D && a < int(v.size()); ++a) x[a] = v[a];
  return x;
}

template <int D>
std::string box_text(const Box<D>& b) {
  std::string s;
  for (int a = 0; a < D; ++a) s += fmt::format("{}[{}, {}]", a ? " x " : "", b.lower[a], b.upper[a]);
  return s;
}

template <int D>
std::array<bool, D> periodic_axes(const FieldConfig& f) {
  std::array<bool, D> p{};
  for (int a = 0; a < D; ++a) p[a] = f.periodic[a];
  return p;
}

/// The analytic flow of the case file (its domain from the file or the flow's default).
template <int D>
std::unique_ptr<VelocityField<D>> make_analytic(const CaseConfig& c) {
  const FieldConfig& f = c.field;
  const bool has_box = !f.lower.empty();
  const Box<D> box = has_box ? make_box<D>(f.lower, f.upper) : Box<D>{};
  const auto periodic = periodic_axes<D>(f);
  const bool any_periodic = std::any_of(periodic.begin(), periodic.end(), [](bool b) { return b; });
  const std::string_view name = choice_name(flow_choices, f.flow);
  if (any_periodic && f.flow != AnalyticFlow::uniform && f.flow != AnalyticFlow::abc)
    throw ConfigError(fmt::format("{}: field.periodic: the {} flow is not periodic (only uniform; abc always is)", c.file, name));
  switch (f.flow) {
    case AnalyticFlow::uniform: return std::make_unique<UniformFlow<D>>(box, make_vec<D>(f.velocity), periodic);
    case AnalyticFlow::expansion: return std::make_unique<LinearExpansion<D>>(box, make_vec<D>(f.center), f.alpha);
    case AnalyticFlow::rotation: return std::make_unique<SolidBodyRotation<D>>(box, make_vec<D>(f.center), f.omega);
    case AnalyticFlow::swirl:
      if constexpr (D == 2) return has_box ? std::make_unique<Swirl>(f.period, box) : std::make_unique<Swirl>(f.period);
      break;
    case AnalyticFlow::deformation:
      if constexpr (D == 3)
        return has_box ? std::make_unique<Deformation3D>(f.period, box) : std::make_unique<Deformation3D>(f.period);
      break;
    case AnalyticFlow::abc:
      if constexpr (D == 3) return std::make_unique<ABCFlow>(f.abc[0], f.abc[1], f.abc[2]);
      break;
  }
  throw ConfigError(fmt::format("{}: field.flow: '{}' is not available in {}D", c.file, name, D));
}

/// The field particles move in and the fields it is built from (a perturbation borrows its
/// base), built in this order: source (analytic or VTK), gradient perturbation, sampling on
/// a grid, noise, projection.
template <int D>
struct FieldStack {
  std::vector<std::unique_ptr<VelocityField<D>>> layers;
  const VelocityField<D>& top() const { return *layers.back(); }
  const GridVelocityField<D>* gridded() const { return dynamic_cast<const GridVelocityField<D>*>(layers.back().get()); }
};

/// Seconds in one `unit` of time ("s", "ms", "min", "h", or "seconds since ..." as CF
/// writes it); 0 when it is not understood.
double seconds_per(std::string unit) {
  if (const auto sp = unit.find(' '); sp != std::string::npos) unit = unit.substr(0, sp);
  if (unit == "s" || unit == "sec" || unit == "second" || unit == "seconds") return 1;
  if (unit == "ms" || unit == "millisecond" || unit == "milliseconds") return 1e-3;
  if (unit == "us" || unit == "microsecond" || unit == "microseconds") return 1e-6;
  if (unit == "min" || unit == "minute" || unit == "minutes") return 60;
  if (unit == "h" || unit == "hour" || unit == "hours") return 3600;
  return 0;
}

/// Velocity from files of any format io::read_velocity_file reads, in the case's units.
/// Nodes without data (the file's status or mask, fill values, NaN, outside a resampled
/// mesh) in any snapshot: an error naming the file ("error"), holes that remove the
/// particles reaching them ("remove"), or filled from their neighbours ("fill",
/// invalid_data.hpp).
template <int D>
std::unique_ptr<VelocityField<D>> read_field_files(const CaseConfig& c, Interpolation order) {
  const FieldConfig& f = c.field;
  io::ReadOptions ro;
  ro.format = f.format;
  ro.array = f.array;
  ro.resample_shape = f.resample_shape;
  std::optional<io::PixelCalibration> calibration;
  if (f.pixel_size > 0) {
    if (c.length_unit.empty())
      throw ConfigError(fmt::format("{}: field.pixel_size: give case.length_unit and case.time_unit, the units of "
                                    "pixel_size and frame_interval",
                                    c.file));
    calibration = io::PixelCalibration{f.pixel_size * io::length_scale(c.length_unit),
                                       f.frame_interval * seconds_per(c.time_unit)};
  }
  std::vector<io::VectorFieldData<D>> data;
  for (const auto& file : f.files) {
    const int d = io::velocity_file_dimension(file, ro);
    if (d != D)
      throw InputError(fmt::format("{}: the field is {}D but the case {} has case.dimension = {}", file, d, c.file, D));
    for (auto& snap : io::read_velocity_file<D>(file, ro)) {
      if (!c.length_unit.empty()) {
        if (snap.length_unit.empty() || snap.velocity_unit.empty())
          throw InputError(fmt::format("{}: the file does not state its units, so it cannot be converted to the case's "
                                       "{} and {}; remove case.length_unit and case.time_unit to take it as it is",
                                       snap.source, c.length_unit, c.time_unit));
        io::convert_units<D>(snap, c.length_unit, c.length_unit + "/" + c.time_unit, calibration);
      }  // else the file's own units (pixels and px/frame are a consistent system too)
      data.push_back(std::move(snap));
    }
  }
  const Grid<D>& grid = data.front().grid;
  for (const auto& snap : data)
    for (int a = 0; a < D; ++a) {
      const Axis &x = snap.grid.axis(a), &x0 = grid.axis(a);
      bool same = x.size() == x0.size();
      for (std::size_t i = 0; same && i < x.size(); ++i)
        same = std::abs(x.node(i) - x0.node(i)) <= 1e-9 * std::max(1.0, std::abs(x0.node(i)));
      if (!same)
        throw InputError(fmt::format("{}: its grid differs from that of {} along {}; expected the same grid in every "
                                     "snapshot", snap.source, data.front().source, axis_name(a)));
    }
  // Times: from the case, else from the files, else one steady snapshot.
  std::vector<double> times = f.times;
  if (times.empty()) {
    if (data.size() == 1) {
      times = {c.time.start};
    } else {
      for (const auto& snap : data) {
        const double scale = seconds_per(snap.time_unit);
        const double to_case = c.time_unit.empty() ? 1.0 : seconds_per(c.time_unit);
        if (!snap.time || (!snap.time_unit.empty() && (scale == 0 || to_case == 0)))
          throw ConfigError(fmt::format("{}: field.times: {} has no time the case can use; give field.times (one per "
                                        "snapshot, {} in all)",
                                        c.file, snap.source, data.size()));
        times.push_back(snap.time_unit.empty() ? *snap.time : *snap.time * scale / to_case);
      }
    }
  }
  if (times.size() != data.size())
    throw ConfigError(fmt::format("{}: field.times: {} times for {} snapshots (files hold {} in all)", c.file,
                                  times.size(), data.size(), data.size()));
  ValidityMask valid(grid.node_count(), 1);
  std::vector<Snapshot> snaps;
  for (std::size_t k = 0; k < data.size(); ++k) {
    auto& snap = data[k];
    if (f.invalid == InvalidNodes::error && snap.invalid.total() > 0) {
      if (snap.invalid.total() == snap.invalid.non_finite)  // names the first node, as for any NaN
        GridVelocityField<D>(snap.grid, {Snapshot{0, snap.values}}, order, {}, snap.source);
      throw InputError(fmt::format(
          "{}: {} of {} vectors hold no data (non-finite {}, fill value {}, flagged by the file {}, outside the mesh "
          "{}); expected none, or set field.invalid = \"remove\" or \"fill\"",
          snap.source, snap.invalid.total(), snap.grid.node_count(), snap.invalid.non_finite, snap.invalid.fill_value,
          snap.invalid.flagged, snap.invalid.outside));
    }
    for (std::size_t n = 0; n < snap.valid.size(); ++n)
      if (!snap.valid[n]) valid[n] = 0;
    snaps.push_back({times[k], std::move(snap.values)});
  }
  const std::string origin = f.files.size() == 1 ? data.front().source : f.files[0] + " ...";
  if (f.invalid == InvalidNodes::fill && std::count(valid.begin(), valid.end(), 0) > 0) {
    fill_invalid<D>(grid, snaps, valid, origin);
    valid.clear();
  }
  return std::make_unique<GridVelocityField<D>>(grid, std::move(snaps), order, periodic_axes<D>(f), origin,
                                                f.invalid == InvalidNodes::remove ? valid : ValidityMask{});
}

template <int D>
FieldStack<D> make_field(const CaseConfig& c) {
  const FieldConfig& f = c.field;
  const Interpolation order = f.interpolation;
  FieldStack<D> stack;
  stack.layers.push_back(f.type == FieldSource::file ? read_field_files<D>(c, order) : make_analytic<D>(c));
  const bool reversing = f.type == FieldSource::analytic && is_time_reversing(f.flow);
  if (f.gradient_amplitude != 0) {
    // Follows the reversal of the time-reversing flows, so that the error reverses with them.
    std::function<double(double)> g = [](double) { return 1.0; };
    if (reversing) g = [T = f.period](double t) { return std::cos(std::numbers::pi * t / T); };
    stack.layers.push_back(
        std::make_unique<GradientPerturbation<D>>(stack.top(), f.gradient_amplitude, f.gradient_mode, g));
  }
  if (!f.sample_shape.empty()) {
    // The flow sampled on a grid: its interpolant is what a gridded field gives.
    std::array<std::size_t, D> shape{};
    for (int a = 0; a < D; ++a) shape[a] = f.sample_shape[a];
    const Grid<D> grid = Grid<D>::uniform(stack.top().domain(), shape);
    const std::size_t count = f.sample_snapshots ? f.sample_snapshots : (reversing ? 65 : 1);
    std::vector<double> times;
    for (std::size_t k = 0; k < count; ++k)
      times.push_back(count == 1 ? c.time.start : c.time.start + (c.time.end - c.time.start) * double(k) / double(count - 1));
    auto periodic = stack.top().periodic();
    for (int a = 0; a < D; ++a) periodic[a] = periodic[a] || periodic_axes<D>(f)[a];
    stack.layers.push_back(std::make_unique<GridVelocityField<D>>(grid, sample_on_grid<D>(stack.top(), grid, times),
                                                                  order, periodic, "sampled " + stack.top().describe()));
  }
  if (f.noise > 0) {
    const auto* g = stack.gridded();
    auto snaps = g->snapshots();
    add_noise<D>(g->grid(), snaps, f.noise, f.noise_seed, f.noise_window);
    stack.layers.push_back(std::make_unique<GridVelocityField<D>>(
        g->grid(), std::move(snaps), order, g->periodic(), fmt::format("{} + {:g} noise", g->origin(), f.noise)));
  }
  if (f.project) {
    try {
      stack.layers.push_back(std::make_unique<GridVelocityField<D>>(project<D>(*stack.gridded())));
    } catch (const ConfigError& e) {
      throw ConfigError(fmt::format("{}: field.project: {}", c.file, e.what()));
    }
  }
  if (f.precision == Precision::float32) {
    // Last, so that noise and projection work on the double values; the stored values are
    // rounded once, the interpolation itself stays in double.
    const auto* g = stack.gridded();
    if (!g)
      throw ConfigError(fmt::format("{}: field.precision = \"float32\" is for gridded fields (a file, or an analytic "
                                    "flow with sample_shape)", c.file));
    stack.layers.push_back(std::make_unique<GridVelocityField<D, float>>(g->grid(), g->snapshots(), g->order(),
                                                                         g->periodic(), g->origin(), g->validity()));
  }
  return stack;
}

/// Linear interpolation of a gridded scalar, for an initial concentration from a file.
template <int D>
ScalarFunction<D> gridded_scalar(io::GridData<D> data, std::string origin) {
  auto shared = std::make_shared<io::GridData<D>>(std::move(data));
  for (std::size_t k = 0; k < shared->values.size(); ++k)
    if (!std::isfinite(shared->values[k]))
      throw InputError(fmt::format("{}: non-finite concentration at node {}; expected finite values", origin, k));
  return [shared, origin](const Vec<D>& x) {
    if (!shared->grid.bounds().contains(x))
      throw InputError(fmt::format("{}: the concentration grid does not cover the seed point ({}); "
                                   "expected the seed region inside {}",
                                   origin, fmt::join(x, ", "), box_text(shared->grid.bounds())));
    std::array<Stencil<2>, D> st;
    for (int a = 0; a < D; ++a) st[a] = linear_stencil(shared->grid.axis(a), x[a]);
    double v;
    interpolate<D, 2, 1>(shared->grid, shared->values.data(), st, &v, nullptr);
    return v;
  };
}

template <int D>
ScalarFunction<D> make_concentration(const CaseConfig& c) {
  const ConcentrationConfig& k = c.seed.concentration;
  if (k.kind == ConcentrationKind::value) return [v = k.value](const Vec<D>&) { return v; };
  if (k.kind == ConcentrationKind::profile) {
    Profile<D> p;
    p.shape = k.profile;
    p.center = make_vec<D>(k.center);
    p.size = k.size;
    p.amplitude = k.amplitude;
    return p;
  }
  if (k.kind == ConcentrationKind::expression) {
    auto e = std::make_shared<Expression>(k.expression, c.file + ": seed.concentration.expression");
    return [e](const Vec<D>& x) { return (*e)(x); };
  }
  if (io::vtk_grid_dimension(k.file) != D)
    throw InputError(fmt::format("{}: the grid is not {}D as case.dimension says", k.file, D));
  return gridded_scalar<D>(io::read_vtk_grid<D>(k.file, k.array, 1), k.file + " (array '" + k.array + "')");
}

template <int D>
void require_inside(const Box<D>& inner, const Box<D>& outer, const std::string& what) {
  for (int a = 0; a < D; ++a) {
    const double tol = 1e-12 * outer.extent(a);
    if (inner.lower[a] < outer.lower[a] - tol || inner.upper[a] > outer.upper[a] + tol)
      throw InputError(fmt::format("{} {} extends outside the field's domain {} along {}", what, box_text(inner),
                                   box_text(outer), axis_name(a)));
  }
}

/// A lattice of `spacing` over `box` of at most 2^32 points (beyond, its arrays would not fit
/// in memory, and a size_t count of them could wrap).
template <int D>
void require_lattice_size(const Box<D>& box, double spacing, const std::string& what, const char* points) {
  double count = 1;
  for (int a = 0; a < D; ++a) count *= std::max(1.0, box.extent(a) / spacing);
  if (count > 4294967296.0)
    throw ConfigError(fmt::format("{}: {} gives about {:.3g} {}; at most 2^32 (4.29e9)", what, spacing, count, points));
}

template <int D>
InflowPatch<D> make_patch(Face face, double spacing, double concentration) {
  InflowPatch<D> p;
  p.axis = face.axis;
  p.upper_side = face.upper;
  p.spacing = spacing;
  p.concentration = concentration;
  return p;
}

struct OutputSchedule {
  std::vector<char> at_step;  ///< at_step[s]: write after step s (0: initial state)
};

/// After a run: removes the regular files of `dir` that are named as a run names its outputs
/// (field_<step>.vti, particles_<step>.vtp, their .pvd, probes.csv, reference.vti) but
/// were not written by this one, so that a longer earlier run's snapshots do not sit beside
/// this run's as if they were part of it. Other files are not touched. Returns the names.
std::vector<std::string> remove_earlier_outputs(const fs::path& dir, const std::vector<std::string>& written) {
  static const std::regex own(R"((field_[0-9]{6,}\.vti|particles_[0-9]{6,}\.vtp|field\.pvd|particles\.pvd|probes\.csv|reference\.vti))");
  std::vector<std::string> removed;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file(ec) || !std::regex_match(name, own)) continue;
    if (std::find(written.begin(), written.end(), name) != written.end()) continue;
    if (fs::remove(entry.path(), ec)) removed.push_back(name);
  }
  std::sort(removed.begin(), removed.end());
  return removed;
}

template <int D>
RunSummary run(const CaseConfig& c, const RunOptions& options) {
  // ---- Build and check everything; nothing is written until this is done. ----
  const FieldStack<D> stack = make_field<D>(c);
  const VelocityField<D>* field = &stack.top();
  const Box<D> domain = field->domain();
  const auto periodic = field->periodic();

  ParticleStore<D> particles;
  double spacing = c.seed.spacing;
  if (c.seed.enabled) {
    const Box<D> region = c.seed.lower.empty() ? domain : make_box<D>(c.seed.lower, c.seed.upper);
    require_inside(region, domain, c.file + ": [seed] region");
    require_lattice_size(region, c.seed.spacing, c.file + ": seed.spacing", "particles over the region");
    try {
      seed_lattice<D>(particles, region, c.seed.spacing, make_concentration<D>(c), c.seed.skip_zero);
    } catch (const InputError& e) {  // a concentration that is not finite somewhere
      throw InputError(fmt::format("{}: [seed.concentration]: {}", c.file, e.what()));
    }
  }

  std::vector<InflowPatch<D>> patches;
  for (std::size_t k = 0; k < c.inflow.size(); ++k) {
    const InflowConfig& in = c.inflow[k];
    auto p = make_patch<D>(in.face, in.spacing, in.concentration);
    if (periodic[p.axis])
      throw ConfigError(fmt::format("{}: inflow[{}].face: {} is on the periodic axis {}", c.file, k,
                                    choice_name(face_choices, in.face), axis_name(p.axis)));
    p.shape = in.shape;
    p.center = make_vec<D>(in.center);
    p.size = make_vec<D>(in.size);
    p.radius = in.radius;
    patches.push_back(p);
    if (spacing <= 0) spacing = in.spacing;
  }
  for (const auto& face : c.ambient_faces) {
    auto p = make_patch<D>(face, c.ambient_spacing, c.ambient_concentration);
    const std::string_view name = choice_name(face_choices, face);
    p.label = fmt::format("ambient.faces: {}", name);
    if (periodic[p.axis])
      throw ConfigError(fmt::format("{}: ambient.faces: {} is on the periodic axis {}", c.file, name, axis_name(p.axis)));
    patches.push_back(p);
    if (spacing <= 0) spacing = c.ambient_spacing;
  }
  std::optional<Inflow<D>> inflow;
  if (!patches.empty()) {
    try {
      inflow.emplace(patches, domain);
    } catch (const ConfigError& e) {
      throw ConfigError(c.file + ": " + e.what());
    }
  }

  TransportOptions topt;
  topt.scheme = c.time.scheme;
  const auto& rc = c.reconstruction;
  topt.method = rc.method;
  topt.relax_factor = rc.relax_factor;
  if (c.time.sort_every) {
    // Bins of the particle spacing: a few particles per bin, neighbours in memory.
    topt.sort_every = c.time.sort_every;
    topt.sort_spacing = spacing;
  }
  if (c.remesh.every) {
    topt.remesh_every = c.remesh.every;
    topt.remesh_spacing = c.remesh.spacing;
    require_lattice_size(domain, c.remesh.spacing, c.file + ": remesh.spacing", "lattice nodes over the domain");
  }
  if (c.diffusion.method != DiffusionMethod::none) {
    topt.diffusion = c.diffusion.method;
    topt.diffusivity = c.diffusion.diffusivity;
    topt.diffusion_seed = c.diffusion.seed;
    topt.pse_epsilon = c.diffusion.epsilon * spacing;
  }

  ReconstructionOptions ropt;
  ropt.method = topt.method;
  ropt.kernel = rc.kernel;
  ropt.epsilon = rc.epsilon * spacing;
  ropt.rsf_floor = rc.rsf_floor;
  ropt.volumes = rc.volumes;
  for (int a = 0; a < D; ++a) ropt.periodic[a] = periodic[a], ropt.period[a] = domain.extent(a);
  ReconstructionOptions average_ropt = ropt;
  average_ropt.density = false;  // the average is of the concentration alone

  const Box<D> out_box = rc.lower.empty() ? domain : make_box<D>(rc.lower, rc.upper);
  std::array<std::size_t, D> out_shape{};
  for (int a = 0; a < D; ++a)
    out_shape[a] = rc.shape.empty() ? std::max<std::size_t>(2, std::size_t(std::llround(out_box.extent(a) / spacing)) + 1)
                                    : rc.shape[a];
  const Grid<D> out_grid = Grid<D>::uniform(out_box, out_shape);
  // How divergent the field is where the tracer is reconstructed, at the start.
  const DivergenceStats div_stats =
      divergence_stats<D>(*field, HaltonTargets<D>{out_box}, c.time.start, out_grid.axis(0).spacing());
  const double div_rel = div_stats.relative_rms;
  std::vector<Vec<D>> probes;
  for (const auto& p : rc.probes) probes.push_back(make_vec<D>(p));
  // Outside the field there are never particles, so the answer there would be 0 whatever
  // the flow: a box or a probe out there is a mistake in the case.
  for (int a = 0; a < D; ++a)
    if (out_box.upper[a] <= domain.lower[a] || out_box.lower[a] >= domain.upper[a])
      throw InputError(fmt::format("{}: reconstruction.lower, upper: the output box {} does not meet the field's "
                                   "domain {} along {}",
                                   c.file, box_text(out_box), box_text(domain), axis_name(a)));
  for (std::size_t k = 0; k < probes.size(); ++k)
    for (int a = 0; a < D; ++a) {
      const double tol = 1e-12 * domain.extent(a);
      if (probes[k][a] < domain.lower[a] - tol || probes[k][a] > domain.upper[a] + tol)
        throw InputError(fmt::format("{}: reconstruction.probes: point {} ({}) lies outside the field's domain {}",
                                     c.file, k + 1, fmt::join(probes[k], ", "), box_text(domain)));
    }

  const double span = c.time.end - c.time.start;
  // At least one step: a dt longer than the run becomes the run (read_case_file bounds the count).
  auto steps = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(span / c.time.dt - 1e-9)));
  const double dt = span / double(steps);
  std::vector<char> write_at(steps + 1, 0);
  write_at[steps] = 1;
  if (c.output.every)
    for (std::size_t s = 0; s <= steps; s += c.output.every) write_at[s] = 1;
  for (double t : c.output.times) {
    const double s = (t - c.time.start) / dt;
    const auto step = static_cast<std::size_t>(std::llround(s));
    if (std::abs(s - double(step)) > 1e-6)
      throw ConfigError(fmt::format("{}: output.times: {} is not a step boundary (steps of {} from {})", c.file, t, dt, c.time.start));
    write_at[step] = 1;
  }

  if (topt.diffusion != DiffusionMethod::none && !std::isfinite(2 * topt.diffusivity * dt))
    throw ConfigError(fmt::format("{}: diffusion.diffusivity: {} gives 2 D dt = {} over a step of {}; expected a "
                                  "finite spread",
                                  c.file, topt.diffusivity, 2 * topt.diffusivity * dt, dt));
  // PSE with explicit steps: D dt / eps^2 <= 1/4 keeps the weights positive on any even
  // spread of particles (diffusion.hpp); checked here so a run does not stop half-way.
  if (topt.diffusion == DiffusionMethod::pse && topt.diffusivity * dt / (topt.pse_epsilon * topt.pse_epsilon) > 0.25)
    throw ConfigError(fmt::format("{}: diffusion: D dt / eps^2 = {:.3g} is above 1/4, where PSE steps become unstable; "
                                  "reduce time.dt to at most {:.3g} or raise diffusion.epsilon",
                                  c.file, topt.diffusivity * dt / (topt.pse_epsilon * topt.pse_epsilon),
                                  0.25 * topt.pse_epsilon * topt.pse_epsilon / topt.diffusivity));
  if (options.threads > 0) omp_set_num_threads(options.threads);
  Transport<D> transport(*field, std::move(particles), topt, std::move(inflow));

  // ---- Outputs. ----
  RunSummary summary;
  summary.output = options.output.empty() ? c.output.directory : options.output;
  summary.dt = dt;
  std::error_code ec;
  const bool existed = fs::exists(summary.output, ec);
  fs::create_directories(summary.output, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create the output folder: {}", summary.output, ec.message()));
  const fs::path out_dir(summary.output);
  // Found now rather than at the first output, which may come at the end of a long run.
  {
    const fs::path probe = out_dir / ".partrans-write-check";
    const bool writable = static_cast<bool>(std::ofstream(probe));
    fs::remove(probe, ec);
    if (!writable) {
      if (!existed) fs::remove(out_dir, ec);
      throw IoError(fmt::format("{}: cannot write into the output folder", summary.output));
    }
  }

  std::optional<TimeAverage> average;
  if (c.average.enabled) average.emplace(out_grid.node_count(), c.average.window);
  io::PvdCollection particle_series, field_series;
  std::string ledger_csv =
      "step,time,particles,removed,emitted,initial,injected,outflow,invalid,relax,remesh,in_domain,residual,"
      "min_volume_ratio,max_volume_ratio,wall_seconds\n";
  std::string probe_csv;
  if (!probes.empty()) {
    probe_csv = "time";
    for (std::size_t k = 0; k < probes.size(); ++k) probe_csv += fmt::format(",probe{}", k);
    probe_csv += "\n";
  }
  auto note = [&](const std::string& file) {
    if (std::find(summary.files.begin(), summary.files.end(), file) == summary.files.end()) summary.files.push_back(file);
  };
  Reconstruction field_sample;  // the output grid's sums, reused by every reconstruction
  auto write_outputs = [&](std::size_t step, double t) {
    const std::string tag = fmt::format("{:06d}", step);
    if (c.output.particles) {
      const std::string name = "particles_" + tag + ".vtp";
      io::write_particles_vtp<D>((out_dir / name).string(), transport.particles());
      particle_series.add(t, name);
      particle_series.write((out_dir / "particles.pvd").string());
      note(name), note("particles.pvd");
    }
    if (c.output.fields) {
      reconstruct_into<D>(transport.particles(), GridTargets<D>{out_grid}, ropt, field_sample);
      const Reconstruction& rec = field_sample;
      const std::string name = "field_" + tag + ".vti";
      std::vector<io::NamedArray> arrays = {{"concentration", &rec.concentration, 1}, {"density", &rec.density, 1}};
      std::vector<double> mean;
      if (average && average->samples()) {
        mean = average->mean();
        arrays.push_back({"mean_concentration", &mean, 1});
      }
      io::write_grid<D>((out_dir / name).string(), out_grid, arrays);
      field_series.add(t, name);
      field_series.write((out_dir / "field.pvd").string());
      note(name), note("field.pvd");
    }
    if (!probes.empty()) {
      const auto rec = reconstruct<D>(transport.particles(), PointTargets<D>{probes}, ropt);
      probe_csv += fmt::format("{:.17g}", t);
      for (double v : rec.concentration) probe_csv += fmt::format(",{:.17g}", v);
      probe_csv += "\n";
      io::write_text_atomically((out_dir / "probes.csv").string(), probe_csv);
      note("probes.csv");
    }
  };

  Progress progress(steps, !options.quiet);
  auto ledger_row = [&](std::size_t step, double t, const StepReport& r) {
    const MassLedger& l = transport.ledger();
    ledger_csv += fmt::format("{},{:.17g},{},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.6e},{:.17g},{:.17g},{:.3f}\n",
                              step, t, transport.particles().size(), r.removed, r.injected, l.initial,
                              l.injected.value(), l.outflow.value(), l.invalid.value(), l.relax.value(), l.remesh.value(), l.in_domain,
                              l.residual(), r.min_volume_ratio, r.max_volume_ratio, progress.seconds());
  };
  // A run that fails part-way (a particle's position turns non-finite, the disk fills) takes
  // back the files it wrote, and the folder if it made it, so that no half-written output is
  // left; an interrupted run keeps them (complete up to the step it stopped at). An error
  // from the core in a step (an inflow that would emit without end) gets the case file and
  // the step in front of its message.
  std::size_t failed_step = 0;
  double failed_time = c.time.start;
  try {
    if (c.output.steady_reference) {
      // Traced back for up to 20 crossings of the domain's diagonal at the rms speed; a node
      // that has not left by then (a stagnant corner) gets the ambient concentration, as do
      // nodes reached through faces without a patch.
      double diagonal = 0;
      for (int a = 0; a < D; ++a) diagonal += domain.extent(a) * domain.extent(a);
      const double max_time = div_stats.rms_speed > 0 ? 20 * std::sqrt(diagonal) / div_stats.rms_speed : span;
      const auto ref = backward_characteristics<D>(*field, patches, GridTargets<D>{out_grid}, dt, max_time,
                                                   c.ambient_concentration);
      io::write_grid<D>((out_dir / "reference.vti").string(), out_grid, {{"reference_concentration", &ref, 1}});
      note("reference.vti");
    }
    ledger_row(0, c.time.start, StepReport{});
    if (write_at[0]) write_outputs(0, c.time.start);
    std::size_t since_average = 0;
    for (std::size_t s = 1; s <= steps; ++s) {
      const double t0 = c.time.start + double(s - 1) * dt;
      const double t1 = s == steps ? c.time.end : c.time.start + double(s) * dt;
      failed_step = s, failed_time = t0;
      const StepReport report = transport.step(t0, dt);
      ledger_row(s, t1, report);
      if (average && t1 >= c.average.start - 1e-9 * dt && since_average++ % c.average.every == 0) {
        reconstruct_into<D>(transport.particles(), GridTargets<D>{out_grid}, average_ropt, field_sample);
        average->add(field_sample.concentration);
        if (c.average.steady_tolerance > 0 && average->window_change() < c.average.steady_tolerance) {
          summary.steady = true;
          summary.steady_time = t1;
          write_at[s] = 1;  // the last output, then stop
          steps = s;
        }
      }
      if (write_at[s]) {
        write_outputs(s, t1);
        io::write_text_atomically((out_dir / "ledger.csv").string(), ledger_csv);
        note("ledger.csv");
      }
      progress.update(s, t1, transport.particles().size());
      if (options.interrupted && *options.interrupted) {
        io::write_text_atomically((out_dir / "ledger.csv").string(), ledger_csv);
        throw Interrupted{s, t1};
      }
    }
  } catch (const Interrupted&) {
    throw;
  } catch (...) {
    for (const auto& file : summary.files) fs::remove(out_dir / file, ec);
    if (!existed) fs::remove(out_dir, ec);  // only if empty: nothing else is touched
    const auto where = [&](const std::exception& e) {
      return fmt::format("{}: step {} (from t = {}): {}", c.file, failed_step, failed_time, e.what());
    };
    try {
      throw;
    } catch (const InputError& e) {
      if (failed_step > 0) throw InputError(where(e));
      throw;
    } catch (const ConfigError& e) {
      if (failed_step > 0) throw ConfigError(where(e));
      throw;
    }
  }

  summary.removed = remove_earlier_outputs(out_dir, summary.files);
  const MassLedger& l = transport.ledger();
  summary.particles = transport.particles().size();
  summary.initial = l.initial;
  summary.injected = l.injected.value();
  summary.outflow = l.outflow.value();
  summary.invalid = l.invalid.value();
  summary.relax = l.relax.value();
  summary.remesh = l.remesh.value();
  summary.in_domain = l.in_domain;
  summary.residual = l.residual();
  summary.div_rel_rms = div_rel;
  summary.steps = steps;
  summary.average_samples = average ? average->samples() : 0;
  if (!options.quiet) {
    fmt::print("partrans: {} ({}D, {}), {} steps of {:.6g}, {} particles at the end, {:.2f} s\n", c.name, D,
               field->describe(), steps, dt, summary.particles, progress.seconds());
    fmt::print("field divergence at t = {:g}: h rms(div u) / rms(|u|) = {:.3e} over the output box (h its spacing)\n", c.time.start, div_rel);
    fmt::print("mass ledger (tracer units):\n");
    fmt::print("  initial     {:+.12e}\n  injected    {:+.12e}\n  outflow     {:+.12e}\n  no data     {:+.12e}\n",
               summary.initial, summary.injected, summary.outflow, summary.invalid);
    fmt::print("  relax       {:+.12e}\n  remesh      {:+.12e}\n  in domain   {:+.12e}\n", summary.relax,
               summary.remesh, summary.in_domain);
    fmt::print("  residual    {:+.3e}  (initial + injected - outflow - no data + relax + remesh - in domain)\n", summary.residual);
    if (average)
      fmt::print("time average: {} samples from t = {:g}{}\n", average->samples(), c.average.start,
                 summary.steady ? fmt::format("; steady at t = {:g} (window change {:.3e} < {:g})", summary.steady_time,
                                              average->window_change(), c.average.steady_tolerance)
                                : c.average.steady_tolerance > 0
                                    ? fmt::format("; not steady by the end (last window change {:.3e} >= {:g})",
                                                  average->window_change(), c.average.steady_tolerance)
                                    : std::string());
    if (!summary.removed.empty())
      fmt::print("removed {} file(s) of an earlier run from the output folder: {}{}\n", summary.removed.size(),
                 fmt::join(summary.removed.begin(), summary.removed.begin() + std::min<std::size_t>(summary.removed.size(), 5), ", "),
                 summary.removed.size() > 5 ? ", ..." : "");
    fmt::print("outputs in {}/\n", summary.output);
  }
  return summary;
}

}  // namespace

RunSummary run_case(const CaseConfig& config, const RunOptions& options) {
  return config.dimension == 2 ? run<2>(config, options) : run<3>(config, options);
}

}  // namespace partrans::app
