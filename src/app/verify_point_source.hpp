#pragma once
// The continuous point source of `partrans verify` (docs/accuracy.md): a release of rate Q at
// the origin of a uniform flow U e_x with diffusivity D, the domain filled with particles and
// fed with clean fluid through its upstream face, diffused by PSE (no noise, so the steady
// state needs no average), run for a flow-through and a half of the compared region and
// compared with the exact steady solution (point_source_reference.hpp) on a fixed grid
// downstream of the source, with the exact flow and with a gradient divergence error. Each
// transport (frozen and relaxed weights) serves the recipes that use its weights.
#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include "partrans/core/integrate/transport.hpp"
#include "partrans/core/sources/seeding.hpp"
#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/verify/perturbations.hpp"
#include "partrans/core/verify/point_source_reference.hpp"
#include "verify_table.hpp"

namespace partrans::app::verify_detail {

struct PointSourceSpec {
  double speed = 1, diffusivity = 0.01, rate = 1;
  Box<2> domain{{-0.5, -0.5}, {2.0, 0.5}};
  Box<2> compared{{0.25, -0.3}, {1.5, 0.3}};  ///< away from the source's own spread
  double grid_spacing = 0.02;                 ///< of the compared grid, for every resolution
  double end = 3;                             ///< the compared region is crossed by t = 1.5
  double cfl = 0.25;                          ///< dt = cfl h / U (PSE needs D dt / eps^2 <= 1/4)
  std::vector<std::size_t> resolutions;       ///< particles per unit length
  int gradient_mode = 4;
};

/// Runs the point source for each perturbation and resolution; `record(p, div_rel, recipe, n,
/// t, c, reference, seconds)` takes each reconstruction on the compared grid.
template <class Record>
void run_point_source(const PointSourceSpec& spec, const std::vector<Perturbation>& perturbations,
                      const std::vector<Recipe>& recipes, Record&& record) {
  using Clock = std::chrono::steady_clock;
  std::array<std::size_t, 2> shape{};
  for (int a = 0; a < 2; ++a) shape[a] = std::size_t(std::llround(spec.compared.extent(a) / spec.grid_spacing)) + 1;
  const Grid<2> grid = Grid<2>::uniform(spec.compared, shape);
  const std::vector<double> reference =
      point_source_reference<2>(GridTargets<2>{grid}, Vec<2>{0, 0}, spec.rate, spec.speed, spec.diffusivity);
  const UniformFlow<2> exact(spec.domain, {spec.speed, 0});
  for (const Perturbation& p : perturbations) {
    std::unique_ptr<VelocityField<2>> perturbed;
    if (p.name == "gradient")
      perturbed = std::make_unique<GradientPerturbation<2>>(exact, p.amplitude * spec.speed, spec.gradient_mode);
    const VelocityField<2>& field = perturbed ? *perturbed : static_cast<const VelocityField<2>&>(exact);
    const double div_rel =
        divergence_stats<2>(field, HaltonTargets<2>{spec.domain}, 0.0, spec.grid_spacing).relative_rms;
    for (std::size_t n : spec.resolutions) {
      const double h = 1.0 / double(n), dt = spec.cfl * h / spec.speed;
      const auto steps = static_cast<std::size_t>(std::ceil(spec.end / dt - 1e-9));
      for (const bool relaxed : {false, true}) {
        const auto t0 = Clock::now();
        ParticleStore<2> particles;
        seed_lattice<2>(particles, spec.domain, h, [](const Vec<2>&) { return 0.0; });
        InflowPatch<2> upstream;  // clean fluid through x = lower
        upstream.spacing = h;
        TransportOptions topt;
        topt.method = relaxed ? Method::relax : Method::plain;
        topt.diffusion = DiffusionMethod::pse;
        topt.diffusivity = spec.diffusivity;
        topt.pse_epsilon = 1.5 * h;
        Transport<2> transport(field, std::move(particles), topt, Inflow<2>({upstream}, spec.domain));
        Release<2> source;
        source.center = {0, 0};
        source.radius = 1.5 * h;
        source.schedule = ReleaseSchedule::from(0, spec.rate);
        source.label = "point source";
        transport.set_releases({source});
        for (std::size_t s = 0; s < steps; ++s) transport.step(double(s) * dt, dt);
        const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        for (const Recipe& r : recipes) {
          if (uses_relax(r.method) != relaxed) continue;
          const auto t1 = Clock::now();
          ReconstructionOptions<2> ropt;
          ropt.method = r.method;
          ropt.kernel = r.kernel;
          ropt.epsilon = r.eps_over_h * h;
          const auto rec = reconstruct<2>(transport.particles(), GridTargets<2>{grid}, ropt);
          record(p, div_rel, r, n, double(steps) * dt, rec.concentration, reference,
                 seconds + std::chrono::duration<double>(Clock::now() - t1).count());
        }
      }
    }
  }
}

}  // namespace partrans::app::verify_detail
