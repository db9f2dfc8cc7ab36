#pragma once
// The velocity field of a case: an analytic flow or velocity files, then the divergence
// errors added on purpose, the sampling on a grid, a synthetic PIV measurement (window,
// noise, stride, missing vectors), the projection and the storage precision, in this order
// (FieldStack keeps every layer, since a perturbation borrows its base).
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "case_geometry.hpp"
#include "partrans/app/case_config.hpp"
#if PARTRANS_HAVE_PROJECTION  // partrans_projection is built with FFTW (PARTRANS_WITH_FFTW)
#include "partrans/core/correct/projection.hpp"
#endif
#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/field/invalid_data.hpp"
#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/verify/perturbations.hpp"
#include "partrans/core/verify/synthetic_measurement.hpp"
#include "partrans/io/units.hpp"
#include "partrans/io/velocity_reader.hpp"

namespace partrans::app {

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
/// a grid, window, noise, stride, missing vectors (filled or kept as holes), projection,
/// float32 storage.
template <int D>
struct FieldStack {
  std::vector<std::unique_ptr<VelocityField<D>>> layers;
  const VelocityField<D>& top() const { return *layers.back(); }
  const GridVelocityField<D>* gridded() const { return dynamic_cast<const GridVelocityField<D>*>(layers.back().get()); }
};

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
  ro.piv.davis_zero_is_invalid = f.davis_zero_is_invalid;
  std::optional<io::PixelCalibration> calibration;
  if (f.pixel_size > 0) {
    if (c.length_unit.empty())
      throw ConfigError(fmt::format("{}: field.pixel_size: give case.length_unit and case.time_unit, the units of "
                                    "pixel_size and frame_interval",
                                    c.file));
    calibration = io::PixelCalibration{f.pixel_size * io::length_scale(c.length_unit),
                                       f.frame_interval * io::time_scale(c.time_unit)};
  }
  std::vector<io::VectorFieldData<D>> data;
  for (const auto& file : f.files) {
    // One read per file, in the dimension it holds.
    io::VelocitySnapshots read = io::read_velocity_file_any(file, ro);
    if (read.dimension != D)
      throw InputError(fmt::format("{}: the field is {}D but the case {} has case.dimension = {}", file, read.dimension,
                                   c.file, D));
    for (auto& snap : read.get<D>()) {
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
        const auto no_time = [&] {
          return ConfigError(fmt::format("{}: field.times: {} has no time the case can use; give field.times (one "
                                         "per snapshot, {} in all)",
                                         c.file, snap.source, data.size()));
        };
        if (!snap.time) throw no_time();
        if (snap.time_unit.empty()) {
          times.push_back(*snap.time);
          continue;
        }
        double scale = 0, to_case = 1;
        try {  // the one table of time units (units.hpp)
          scale = io::time_scale(snap.time_unit);
          if (!c.time_unit.empty()) to_case = io::time_scale(c.time_unit);
        } catch (const ConfigError&) {
          throw no_time();
        }
        times.push_back(*snap.time * scale / to_case);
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
  // A synthetic PIV measurement (synthetic_measurement.hpp): the interrogation window
  // averages the true motion, the noise is the error of each vector, then the vector spacing
  // and the vectors a validation removed.
  if (f.window > 1) {
    const auto* g = stack.gridded();
    auto snaps = g->snapshots();
    window_average<D>(g->grid(), snaps, f.window, g->periodic());
    stack.layers.push_back(std::make_unique<GridVelocityField<D>>(g->grid(), std::move(snaps), order, g->periodic(),
                                                                  fmt::format("{} + window {}", g->origin(), f.window),
                                                                  g->validity()));
  }
  if (f.noise > 0) {
    const auto* g = stack.gridded();
    auto snaps = g->snapshots();
    add_noise<D>(g->grid(), snaps, f.noise, f.noise_seed, f.noise_window);
    stack.layers.push_back(std::make_unique<GridVelocityField<D>>(
        g->grid(), std::move(snaps), order, g->periodic(), fmt::format("{} + {:g} noise", g->origin(), f.noise)));
  }
  if (f.stride > 1) {
    const auto* g = stack.gridded();
    StridedField<D> kept;
    try {
      kept = keep_every<D>(g->grid(), g->snapshots(), f.stride, g->periodic(), g->validity());
    } catch (const ConfigError& e) {
      throw ConfigError(fmt::format("{}: field.stride: {}", c.file, e.what()));
    }
    const Box<D> box = kept.grid.bounds();
    std::string domain;
    for (int a = 0; a < D; ++a) domain += fmt::format("{}[{:g}, {:g}]", a ? " x " : "", box.lower[a], box.upper[a]);
    const std::size_t s = f.stride;
    const char* suffix = s % 100 / 10 == 1 ? "th" : s % 10 == 1 ? "st" : s % 10 == 2 ? "nd" : s % 10 == 3 ? "rd" : "th";
    stack.layers.push_back(std::make_unique<GridVelocityField<D>>(
        std::move(kept.grid), std::move(kept.snapshots), order, g->periodic(),
        fmt::format("{} at every {}{} node (the domain ends at the last kept node: {})", g->origin(), s, suffix,
                    domain),
        std::move(kept.valid)));
  }
  if (f.missing > 0) {
    const auto* g = stack.gridded();
    auto snaps = g->snapshots();
    ValidityMask valid = g->validity();  // the files' holes, with invalid = "remove"
    std::size_t lost = 0;
    if (f.invalid == InvalidNodes::remove) {
      // One mask for the whole field: the holes of a single snapshot.
      if (snaps.size() > 1)
        throw ConfigError(fmt::format("{}: field.missing: with field.invalid = \"remove\" the holes are those of "
                                      "the whole field, but each of its {} snapshots loses other vectors; use "
                                      "field.invalid = \"fill\"",
                                      c.file, snaps.size()));
      const ValidityMask drawn = draw_missing<D>(g->grid(), f.missing, f.noise_seed, 0, g->periodic());
      if (valid.empty()) valid.assign(drawn.size(), 1);
      for (std::size_t k = 0; k < drawn.size(); ++k)
        if (!drawn[k]) lost += 1, valid[k] = 0;
    } else {
      lost = fill_missing<D>(g->grid(), snaps, f.missing, f.noise_seed, g->periodic(), g->origin());
    }
    const double drawn = 100.0 * double(lost) / double(g->grid().node_count() * snaps.size());
    stack.layers.push_back(std::make_unique<GridVelocityField<D>>(
        g->grid(), std::move(snaps), order, g->periodic(),
        fmt::format("{} + {:g}% missing ({:.2f}% drawn), {}", g->origin(), 100 * f.missing, drawn,
                    f.invalid == InvalidNodes::remove ? "kept as holes" : "filled"),
        std::move(valid)));
  }
  if (f.project) {
#if PARTRANS_HAVE_PROJECTION
    try {
      stack.layers.push_back(std::make_unique<GridVelocityField<D>>(project<D>(*stack.gridded())));
    } catch (const ConfigError& e) {
      throw ConfigError(fmt::format("{}: field.project: {}", c.file, e.what()));
    }
#else
    throw ConfigError(fmt::format("{}: field.project: this partrans was built without the projection "
                                  "(PARTRANS_WITH_FFTW=OFF); build it with FFTW to project fields",
                                  c.file));
#endif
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

}  // namespace partrans::app
