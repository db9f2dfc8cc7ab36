#pragma once
// The plan of a run: the transport and reconstruction options, the output grid and probes,
// the steps and when to write, all checked against the field before anything is written.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "case_geometry.hpp"
#include "partrans/app/case_config.hpp"
#include "partrans/core/field/diagnostics.hpp"
#include "partrans/core/field/velocity_field.hpp"
#include "partrans/core/grid/grid.hpp"
#include "partrans/core/integrate/transport.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"

namespace partrans::app {

template <int D>
struct RunPlan {
  TransportOptions transport;
  ReconstructionOptions<D> reconstruction;
  ReconstructionOptions<D> average;  ///< the time average's: the concentration alone
  Grid<D> out_grid;
  std::vector<Vec<D>> probes;
  DivergenceStats divergence;     ///< of the field over the output box, at the start
  std::size_t steps = 0;
  double dt = 0;
  std::vector<char> write_at;     ///< write_at[s]: write after step s (0: the initial state)
};

/// The smallest spacing at which the case creates particles (the seed lattice, the inflow and
/// ambient patches, the remeshing lattice) and the key that gives it; 0 and "" with none.
inline std::pair<double, std::string> smallest_spacing(const CaseConfig& c) {
  std::pair<double, std::string> best{0.0, ""};
  auto consider = [&](double h, std::string key) {
    if (h > 0 && (best.first == 0 || h < best.first)) best = {h, std::move(key)};
  };
  if (c.seed.enabled) consider(c.seed.spacing, "seed.spacing");
  for (std::size_t k = 0; k < c.inflow.size(); ++k) consider(c.inflow[k].spacing, fmt::format("inflow[{}].spacing", k));
  if (!c.ambient_faces.empty()) consider(c.ambient_spacing, "ambient.spacing");
  if (c.remesh.every) consider(c.remesh.spacing, "remesh.spacing");
  return best;
}

/// The plan of `c` in `field`; `spacing` is the particle spacing (from [seed] or the first
/// patch). Throws ConfigError or InputError naming the case file and key.
template <int D>
RunPlan<D> plan_run(const CaseConfig& c, const VelocityField<D>& field, double spacing) {
  const Box<D> domain = field.domain();
  const auto periodic = field.periodic();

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
    topt.pse_width = c.diffusion.width;
    // uniform: one width, epsilon particle spacings; volume: epsilon is eps_p / V_p^(1/D).
    topt.pse_epsilon = c.diffusion.width == PseWidth::uniform ? c.diffusion.epsilon * spacing : c.diffusion.epsilon;
  }

  ReconstructionOptions<D> ropt;
  ropt.method = topt.method;
  ropt.kernel = rc.kernel;
  ropt.epsilon = rc.epsilon * spacing;
  ropt.rsf_floor = rc.rsf_floor;
  ropt.mls_conditioning = rc.mls_conditioning;
  ropt.volumes = rc.volumes;
  for (int a = 0; a < D; ++a) ropt.periodic[a] = periodic[a], ropt.period[a] = domain.extent(a);
  ReconstructionOptions<D> average_ropt = ropt;
  average_ropt.density = false;  // the average is of the concentration alone

  const Box<D> out_box = rc.lower.empty() ? domain : make_box<D>(rc.lower, rc.upper);
  std::array<std::size_t, D> out_shape{};
  for (int a = 0; a < D; ++a)
    out_shape[a] = rc.shape.empty() ? std::max<std::size_t>(2, std::size_t(std::llround(out_box.extent(a) / spacing)) + 1)
                                    : rc.shape[a];
  const Grid<D> out_grid = Grid<D>::uniform(out_box, out_shape);
  // How divergent the field is where the tracer is reconstructed, at the start.
  const DivergenceStats div_stats =
      divergence_stats<D>(field, HaltonTargets<D>{out_box}, c.time.start, out_grid.axis(0).spacing());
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
  const auto steps = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(span / c.time.dt - 1e-9)));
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
  if (topt.diffusion == DiffusionMethod::pse && topt.pse_width == PseWidth::uniform &&
      topt.diffusivity * dt / (topt.pse_epsilon * topt.pse_epsilon) > 0.25)
    throw ConfigError(fmt::format("{}: diffusion: D dt / eps^2 = {:.3g} is above 1/4, where PSE steps become unstable; "
                                  "reduce time.dt to at most {:.3g} or raise diffusion.epsilon",
                                  c.file, topt.diffusivity * dt / (topt.pse_epsilon * topt.pse_epsilon),
                                  0.25 * topt.pse_epsilon * topt.pse_epsilon / topt.diffusivity));
  // With widths from the volumes, the narrowest kernel is epsilon times the smallest spacing
  // the case creates particles at (a flow that compresses them narrows it further: the
  // check in each step stays the guard).
  if (topt.diffusion == DiffusionMethod::pse && topt.pse_width == PseWidth::volume) {
    const auto [h, key] = smallest_spacing(c);
    const double eps = topt.pse_epsilon * h;
    if (h > 0 && topt.diffusivity * dt / (eps * eps) > 0.25)
      throw ConfigError(
          fmt::format("{}: diffusion: D dt / eps^2 = {:.3g} is above 1/4 for the narrowest kernel, "
                      "eps = diffusion.epsilon x {} ({}, the smallest particle spacing of the case), "
                      "where PSE steps become unstable; reduce time.dt to at most {:.3g} or raise "
                      "diffusion.epsilon",
                      c.file, topt.diffusivity * dt / (eps * eps), h, key, 0.25 * eps * eps / topt.diffusivity));
  }

  return RunPlan<D>{topt, ropt, average_ropt, out_grid, std::move(probes), div_stats, steps, dt, std::move(write_at)};
}

}  // namespace partrans::app
