#pragma once
// The weight correction from the volume evolution (docs/method.md §3, "relax"): each step
//   Gamma_p <- Gamma_p + f (c_p V_p - Gamma_p),  f in [0, 1],
// so that with f = 1 the carried concentration c_p stays constant along paths, as it does in
// an incompressible flow. The total change of mass is returned for the ledger.
#include <cmath>

#include "partrans/core/integrate/mass_ledger.hpp"
#include "partrans/core/particles/particles.hpp"

namespace partrans {

template <int D>
double relax_weights(ParticleStore<D>& particles, double factor) {
  CompensatedSum change;
  for (std::size_t p = 0; p < particles.size(); ++p) {
    const double target = particles.concentration[p] * std::exp(particles.log_volume[p]);
    const double delta = factor * (target - particles.weight[p]);
    particles.weight[p] += delta;
    change.add(delta);
  }
  return change.value();
}

}  // namespace partrans
