#pragma once
// One transport step of the tracer: trajectories and volumes, boundaries, diffusion, weight
// relaxation, remeshing, inflow, and the mass ledger. The driver owns the particles and the scratch
// space; the field is borrowed and must outlive it.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "partrans/core/particles/boundaries.hpp"
#include "partrans/core/diffusion/diffusion.hpp"
#include "partrans/core/sources/inflow.hpp"
#include "partrans/core/sources/release.hpp"
#include "partrans/core/integrate/integrator.hpp"
#include "partrans/core/integrate/mass_ledger.hpp"
#include "partrans/core/particles/particle_sort.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/correct/relaxation.hpp"
#include "partrans/core/correct/remesh.hpp"

namespace partrans {

struct TransportOptions {
  TimeScheme scheme = TimeScheme::rk4;
  Method method = Method::plain;
  double relax_factor = 1.0;  ///< f of docs/method.md §3, used by relax and rsf+relax
  /// Remesh after every `remesh_every`-th step (steps n = remesh_every, 2 remesh_every, ...
  /// counted from 1 at the first call of `step`); 0: never.
  std::size_t remesh_every = 0;
  /// Target spacing of the remeshing lattice, which is make_lattice(field.domain(),
  /// remesh_spacing, field.periodic()): the lattice seed_lattice seeds over the whole domain
  /// at this spacing. Must be positive when remesh_every > 0.
  double remesh_spacing = 0;
  /// Diffusion (diffusion.hpp) with the uniform diffusivity `diffusivity` (>= 0), applied each
  /// step after advection and boundaries. The random walk draws its normals from
  /// (diffusion_seed, particle id, step number counted from 1); PSE needs pse_epsilon > 0:
  /// the kernel width with PseWidth::uniform, the ratio eps_p / V_p^(1/D) with
  /// PseWidth::volume (whose periodic-extent check is then made in each step, on the widest).
  DiffusionMethod diffusion = DiffusionMethod::none;
  double diffusivity = 0;
  std::uint64_t diffusion_seed = 1;
  double pse_epsilon = 0;
  PseWidth pse_width = PseWidth::uniform;
  /// Reorder the particles by cell (particle_sort.hpp) before the advection of steps
  /// 1, 1 + sort_every, 1 + 2 sort_every, ...; 0: never. Only the order in the store changes
  /// (ids travel with the particles): sums over particles change by round-off.
  std::size_t sort_every = 0;
  /// Side of the sorting bins over field.domain(), > 0 when sort_every > 0; the field's grid
  /// spacing is the natural choice (particles of one bin share their interpolation nodes).
  double sort_spacing = 0;
};

/// What one step did, for the step diagnostics.
struct StepReport {
  std::size_t removed = 0;
  std::size_t injected = 0;
  double min_volume_ratio = 1;  ///< min of V_p / v_p over the particles
  double max_volume_ratio = 1;
  bool remeshed = false;  ///< the particles were remeshed this step (after relaxation)
  double released = 0;    ///< mass added by the releases (release.hpp)
  double unreleased = 0;  ///< amount of rate releases with no particle in reach
  std::string first_unreleased;  ///< the first such release
};

template <int D>
class Transport {
public:
  Transport(const VelocityField<D>& field, ParticleStore<D> particles, TransportOptions options,
            std::optional<Inflow<D>> inflow = std::nullopt)
      : field_(field), particles_(std::move(particles)), options_(options),
        integrator_(options.scheme), inflow_(std::move(inflow)) {
    PARTRANS_REQUIRE(options.relax_factor >= 0 && options.relax_factor <= 1, ConfigError,
                     "transport: relax factor must lie in [0, 1]");
    if (options.remesh_every > 0) {
      PARTRANS_REQUIRE(options.remesh_spacing > 0, ConfigError,
                       "transport: remesh_every > 0 needs a positive remesh_spacing");
      lattice_ = make_lattice<D>(field.domain(), options.remesh_spacing, field.periodic());
    }
    PARTRANS_REQUIRE(options.diffusivity >= 0 && std::isfinite(options.diffusivity), ConfigError,
                     "transport: diffusivity must be finite and >= 0");
    if (options.diffusion == DiffusionMethod::pse) {
      PARTRANS_REQUIRE(options.pse_epsilon > 0 && std::isfinite(options.pse_epsilon), ConfigError,
                       "transport: PSE diffusion needs a positive pse_epsilon");
      for (int a = 0; a < D && options.pse_width == PseWidth::uniform; ++a)
        PARTRANS_REQUIRE(!field.periodic()[a] || field.domain().extent(a) >= 2 * PseKernel::support * options.pse_epsilon,
                         ConfigError, "transport: a periodic axis is shorter than twice the PSE kernel support");
    }
    if (options.sort_every > 0) {
      PARTRANS_REQUIRE(options.sort_spacing > 0 && std::isfinite(options.sort_spacing), ConfigError,
                       "transport: sort_every > 0 needs a positive sort_spacing");
      sorter_.emplace(field.domain(), options.sort_spacing);
    }
    ledger_.initial = compensated_total(particles_.weight);
    ledger_.in_domain = ledger_.initial;
  }

  /// Releases inside the domain (release.hpp), applied at the end of every step.
  void set_releases(std::vector<Release<D>> releases) {
    for (const auto& r : releases) r.check();
    releases_ = std::move(releases);
  }

  /// Advances every particle from t to t + dt, in this order: (every sort_every-th step,
  /// from the first) sorting by cell, trajectories and volumes,
  /// boundaries, diffusion (random walk: positions, reflected at walls and wrapped on periodic
  /// axes; PSE: weights and c_p, by one explicit Euler step), relaxation, then (every
  /// remesh_every-th step) remeshing, then inflow, then the releases. Diffusion books nothing in the ledger: the
  /// random walk keeps every particle and its weight, PSE conserves the total to round-off.
  /// A step allocates nothing once the particle count stops growing (and, with remeshing or
  /// PSE, the bounding box of the particles with it): every scratch array, the cell list of
  /// PSE and the spare store remeshing writes into are kept here or in the integrator and
  /// sorter.
  StepReport step(double t, double dt) {
    StepReport report;
    ++steps_;
    if (sorter_ && (steps_ - 1) % options_.sort_every == 0) sorter_->sort(particles_);
    integrator_.step(field_, particles_, t, dt);
    report.removed = apply_boundaries(particles_, field_.domain(), field_.periodic(), ledger_, keep_);
    if (options_.diffusion != DiffusionMethod::none)
      diffuse(particles_, field_.domain(), field_.periodic(),
              DiffusionOptions{options_.diffusion, options_.diffusivity, options_.diffusion_seed, options_.pse_epsilon,
                               options_.pse_width},
              dt, steps_, pse_work_);
    if (uses_relax(options_.method)) ledger_.relax.add(relax_weights(particles_, options_.relax_factor));
    if (lattice_ && steps_ % options_.remesh_every == 0) {
      ledger_.remesh.add(remesh(particles_, *lattice_, remesh_work_));
      report.remeshed = true;
    }
    if (inflow_) {
      const std::size_t before = particles_.size();
      inflow_->emit(field_, t, dt, particles_, ledger_);
      report.injected = particles_.size() - before;
    }
    if (!releases_.empty()) {
      const ReleaseReport r = apply_releases(releases_, t, dt, particles_, ledger_);
      report.released = r.released;
      report.unreleased = r.unreleased;
      report.first_unreleased = r.first_unreleased;
    }
    ledger_.in_domain = compensated_total(particles_.weight);
    if (!particles_.empty()) {
      // ln V_p - ln v_p. The nominal volumes take a few distinct values (one per seeding
      // lattice or inflow patch, mixed by sorting), so their logs are kept in a small cache
      // instead of taking one per particle; the same values as std::log each time.
      double lo = INFINITY, hi = -INFINITY;
      std::array<double, 4> volume, log_volume;
      volume.fill(NAN), log_volume.fill(NAN);
      std::size_t replace = 0;
      for (std::size_t p = 0; p < particles_.size(); ++p) {
        const double v = particles_.nominal_volume[p];
        std::size_t k = 0;
        while (k < volume.size() && !(volume[k] == v)) ++k;
        if (k == volume.size()) {
          k = replace;
          replace = (replace + 1) % volume.size();
          volume[k] = v, log_volume[k] = std::log(v);
        }
        const double r = particles_.log_volume[p] - log_volume[k];
        lo = std::min(lo, r);
        hi = std::max(hi, r);
      }
      report.min_volume_ratio = std::exp(lo);
      report.max_volume_ratio = std::exp(hi);
    }
    return report;
  }

  const ParticleStore<D>& particles() const { return particles_; }
  ParticleStore<D>& particles() { return particles_; }
  const MassLedger& ledger() const { return ledger_; }
  const VelocityField<D>& field() const { return field_; }
  const TransportOptions& options() const { return options_; }
  /// The remeshing lattice; empty when remesh_every is 0.
  const std::optional<Lattice<D>>& remesh_lattice() const { return lattice_; }
  /// The particle sorter; empty when sort_every is 0.
  const std::optional<ParticleSorter<D>>& sorter() const { return sorter_; }
  /// Number of calls of `step` so far.
  std::size_t steps() const { return steps_; }

private:
  const VelocityField<D>& field_;
  ParticleStore<D> particles_;
  TransportOptions options_;
  Integrator<D> integrator_;
  std::optional<Inflow<D>> inflow_;
  std::vector<Release<D>> releases_;
  MassLedger ledger_;
  std::vector<char> keep_;
  PseWorkspace<D> pse_work_;
  RemeshWorkspace<D> remesh_work_;
  std::optional<Lattice<D>> lattice_;
  std::optional<ParticleSorter<D>> sorter_;
  std::size_t steps_ = 0;
};

}  // namespace partrans
