#pragma once
// One transport step of the tracer: trajectories and volumes, boundaries, weight relaxation,
// inflow, and the mass ledger. The driver owns the particles and the scratch space; the
// field is borrowed and must outlive it.
#include <algorithm>
#include <memory>
#include <optional>
#include <vector>

#include "partrans/core/boundaries.hpp"
#include "partrans/core/inflow.hpp"
#include "partrans/core/integrator.hpp"
#include "partrans/core/mass_ledger.hpp"
#include "partrans/core/reconstruction.hpp"
#include "partrans/core/relaxation.hpp"

namespace partrans {

struct TransportOptions {
  TimeScheme scheme = TimeScheme::rk4;
  Method method = Method::plain;
  double relax_factor = 1.0;  ///< f of METHOD section 3, used by relax and rsf+relax
};

/// What one step did, for the step diagnostics.
struct StepReport {
  std::size_t removed = 0;
  std::size_t injected = 0;
  double min_volume_ratio = 1;  ///< min of V_p / v_p over the particles
  double max_volume_ratio = 1;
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
    ledger_.initial = compensated_total(particles_.weight);
    ledger_.in_domain = ledger_.initial;
  }

  /// Advances every particle from t to t + dt.
  StepReport step(double t, double dt) {
    StepReport report;
    integrator_.step(field_, particles_, t, dt);
    report.removed = apply_boundaries(particles_, field_.domain(), field_.periodic(), ledger_, keep_);
    if (uses_relax(options_.method)) ledger_.relax.add(relax_weights(particles_, options_.relax_factor));
    if (inflow_) {
      const std::size_t before = particles_.size();
      inflow_->emit(field_, t, dt, particles_, ledger_);
      report.injected = particles_.size() - before;
    }
    ledger_.in_domain = compensated_total(particles_.weight);
    if (!particles_.empty()) {
      double lo = INFINITY, hi = -INFINITY;
      for (std::size_t p = 0; p < particles_.size(); ++p) {
        const double r = particles_.log_volume[p] - std::log(particles_.nominal_volume[p]);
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

private:
  const VelocityField<D>& field_;
  ParticleStore<D> particles_;
  TransportOptions options_;
  Integrator<D> integrator_;
  std::optional<Inflow<D>> inflow_;
  MassLedger ledger_;
  std::vector<char> keep_;
};

}  // namespace partrans
