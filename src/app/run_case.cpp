// From a CaseConfig to a finished run, one template for 2D and 3D, in three parts: build and
// check everything (the field: case_field.hpp; the particles and patches: case_particles.hpp;
// the options, grid and steps: run_plan.hpp) before the output folder is created; step; write
// (run_outputs.hpp) and print the summary.
#include "partrans/app/run_case.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <omp.h>

#include "case_field.hpp"
#include "case_particles.hpp"
#include "partrans/core/integrate/transport.hpp"
#include "partrans/core/reconstruct/time_average.hpp"
#include "partrans/core/verify/steady_reference.hpp"
#include "progress.hpp"
#include "run_outputs.hpp"
#include "run_plan.hpp"

namespace partrans::app {
namespace {

/// Everything a run needs, built and checked: nothing is written until this exists.
template <int D>
struct BuiltCase {
  FieldStack<D> field;
  std::vector<InflowPatch<D>> patches;
  RunPlan<D> plan;
  std::unique_ptr<Transport<D>> transport;  // refers to the field's top layer, which stays put
};

template <int D>
BuiltCase<D> build_case(const CaseConfig& c, const RunOptions& options) {
  FieldStack<D> stack = make_field<D>(c);
  const VelocityField<D>& field = stack.top();
  const Box<D> domain = field.domain();
  ParticleStore<D> particles = seed_particles<D>(c, domain);
  double spacing = c.seed.spacing;
  std::vector<InflowPatch<D>> patches = make_patches<D>(c, field.periodic(), spacing);
  std::optional<Inflow<D>> inflow;
  if (!patches.empty()) {
    try {
      inflow.emplace(patches, domain);
    } catch (const ConfigError& e) {
      throw ConfigError(c.file + ": " + e.what());
    }
  }
  RunPlan<D> plan = plan_run<D>(c, field, spacing);
  if (options.threads > 0) omp_set_num_threads(options.threads);
  auto transport = std::make_unique<Transport<D>>(field, std::move(particles), plan.transport, std::move(inflow));
  transport->set_releases(make_releases<D>(c, domain, spacing));
  return BuiltCase<D>{std::move(stack), std::move(patches), std::move(plan), std::move(transport)};
}

/// The steady pure-advection answer on the output grid (output.steady_reference), traced back
/// for up to 20 crossings of the domain's diagonal at the rms speed; a node that has not left
/// by then (a stagnant corner) gets the ambient concentration, as do nodes reached through
/// faces without a patch.
template <int D>
std::vector<double> steady_reference(const CaseConfig& c, const BuiltCase<D>& run) {
  const Box<D> domain = run.field.top().domain();
  double diagonal = 0;
  for (int a = 0; a < D; ++a) diagonal += domain.extent(a) * domain.extent(a);
  const double rms_speed = run.plan.divergence.rms_speed;
  const double max_time = rms_speed > 0 ? 20 * std::sqrt(diagonal) / rms_speed : c.time.end - c.time.start;
  return backward_characteristics<D>(run.field.top(), run.patches, GridTargets<D>{run.plan.out_grid}, run.plan.dt,
                                     max_time, c.ambient_concentration);
}

template <int D>
void print_summary(const CaseConfig& c, const BuiltCase<D>& run, const RunSummary& summary,
                   const std::optional<TimeAverage>& average, double seconds) {
  fmt::print("partrans: {} ({}D, {}), {} steps of {:.6g}, {} particles at the end, {:.2f} s\n", c.name, D,
             run.field.top().describe(), summary.steps, summary.dt, summary.particles, seconds);
  fmt::print("field divergence at t = {:g}: h rms(div u) / rms(|u|) = {:.3e} over the output box (h its spacing)\n",
             c.time.start, summary.div_rel_rms);
  fmt::print("mass ledger (tracer units):\n");
  fmt::print("  initial     {:+.12e}\n  injected    {:+.12e}\n  outflow     {:+.12e}\n  no data     {:+.12e}\n",
             summary.initial, summary.injected, summary.outflow, summary.invalid);
  fmt::print("  relax       {:+.12e}\n  remesh      {:+.12e}\n  in domain   {:+.12e}\n", summary.relax,
             summary.remesh, summary.in_domain);
  fmt::print("  residual    {:+.3e}  (initial + injected - outflow - no data + relax + remesh - in domain)\n",
             summary.residual);
  if (!c.sources.empty()) {
    fmt::print("sources: {:+.12e} released (in injected)\n", summary.released);
  }
  if (average)
    fmt::print("time average: {} samples from t = {:g}{}\n", average->samples(), c.average.start,
               summary.steady ? fmt::format("; steady at t = {:g} (window change {:.3e} < {:g})", summary.steady_time,
                                            average->window_change(), c.average.steady_tolerance)
               : c.average.steady_tolerance > 0
                   ? fmt::format("; not steady by the end (last window change {:.3e} >= {:g})",
                                 average->window_change(), c.average.steady_tolerance)
                   : std::string());
  const auto& removed = summary.removed;
  if (!removed.empty())
    fmt::print("removed {} file(s) of an earlier run from the output folder: {}{}\n", removed.size(),
               fmt::join(removed.begin(), removed.begin() + std::min<std::size_t>(removed.size(), 5), ", "),
               removed.size() > 5 ? ", ..." : "");
  fmt::print("outputs in {}/\n", summary.output);
}

template <int D>
RunSummary run(const CaseConfig& c, const RunOptions& options) {
  BuiltCase<D> built = build_case<D>(c, options);
  Transport<D>& transport = *built.transport;
  const RunPlan<D>& plan = built.plan;
  std::size_t steps = plan.steps;        // fewer when the steady criterion ends the run
  std::vector<char> write_at = plan.write_at;

  RunSummary summary;
  summary.output = options.output.empty() ? c.output.directory : options.output;
  summary.dt = plan.dt;
  RunOutputs<D> outputs(summary.output, plan, c.output.particles, c.output.fields);
  std::optional<TimeAverage> average;
  if (c.average.enabled) average.emplace(plan.out_grid.node_count(), c.average.window);
  Reconstruction sample;  // the output grid's sums, reused by every reconstruction
  Progress progress(steps, !options.quiet);
  auto ledger_row = [&](std::size_t step, double t, const StepReport& r) {
    outputs.add_ledger_row(step, t, transport.particles().size(), r, transport.ledger(), progress.seconds());
  };

  // A run that fails part-way (a particle's position turns non-finite, the disk fills) takes
  // back the files it wrote, and the folder if it made it, so that no half-written output is
  // left; an interrupted run keeps them (complete up to the step it stopped at). An error
  // from the core in a step (an inflow that would emit without end) gets the case file and
  // the step in front of its message.
  std::size_t failed_step = 0;
  double failed_time = c.time.start;
  try {
    if (c.output.steady_reference) outputs.write_reference(steady_reference<D>(c, built));
    ledger_row(0, c.time.start, StepReport{});
    if (write_at[0]) outputs.write_snapshot(0, c.time.start, transport.particles(), average ? &*average : nullptr, sample);
    std::size_t since_average = 0;
    for (std::size_t s = 1; s <= steps; ++s) {
      const double t0 = c.time.start + double(s - 1) * plan.dt;
      const double t1 = s == steps ? c.time.end : c.time.start + double(s) * plan.dt;
      failed_step = s, failed_time = t0;
      const StepReport report = transport.step(t0, plan.dt);
      summary.released += report.released;
      if (report.unreleased > 0 && summary.unreleased == 0) summary.first_unreleased = report.first_unreleased;
      summary.unreleased += report.unreleased;
      ledger_row(s, t1, report);
      if (average && t1 >= c.average.start - 1e-9 * plan.dt && since_average++ % c.average.every == 0) {
        reconstruct_into<D>(transport.particles(), GridTargets<D>{plan.out_grid}, plan.average, sample);
        average->add(sample.concentration);
        if (c.average.steady_tolerance > 0 && average->window_change() < c.average.steady_tolerance) {
          summary.steady = true;
          summary.steady_time = t1;
          write_at[s] = 1;  // the last output, then stop
          steps = s;
        }
      }
      if (write_at[s]) {
        outputs.write_snapshot(s, t1, transport.particles(), average ? &*average : nullptr, sample);
        outputs.write_ledger();
      }
      progress.update(s, t1, transport.particles().size());
      if (options.interrupted && *options.interrupted) {
        outputs.write_ledger();
        throw Interrupted{s, t1};
      }
    }
  } catch (const Interrupted&) {
    throw;
  } catch (...) {
    outputs.discard();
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

  summary.files = outputs.files();
  summary.removed = outputs.remove_earlier();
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
  summary.div_rel_rms = plan.divergence.relative_rms;
  summary.steps = steps;
  summary.average_samples = average ? average->samples() : 0;
  if (!options.quiet) print_summary<D>(c, built, summary, average, progress.seconds());
  if (summary.unreleased > 0)
    fmt::print(stderr,
               "partrans: warning: {:.6e} of the sources' tracer was not released: no particle within reach of {} "
               "(the first; give the region particles, [seed] or [ambient], or a point a wider width)\n",
               summary.unreleased, summary.first_unreleased);
  return summary;
}

}  // namespace

RunSummary run_case(const CaseConfig& config, const RunOptions& options) {
  return config.dimension == 2 ? run<2>(config, options) : run<3>(config, options);
}

}  // namespace partrans::app
