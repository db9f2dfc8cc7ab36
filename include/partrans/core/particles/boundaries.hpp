#pragma once
// Domain boundaries after a step: periodic axes wrap positions back into the domain; on the
// other axes particles outside the domain are removed and their mass booked as outflow.
// A particle whose position or volume is not finite met a region without data (a field
// gives NaN there, grid_field.hpp): it is removed and its mass booked as `invalid`.
#include <cmath>
#include <type_traits>
#include <vector>

#include "partrans/core/integrate/mass_ledger.hpp"
#include "partrans/core/particles/particles.hpp"

namespace partrans {

/// Returns the number of particles removed. `keep` is scratch space (resized here).
template <int D>
std::size_t apply_boundaries(ParticleStore<D>& particles, const Box<D>& domain,
                             const std::type_identity_t<std::array<bool, D>>& periodic, MassLedger& ledger,
                             std::vector<char>& keep) {
  const std::size_t n = particles.size();
  keep.assign(n, 1);
  std::size_t removed = 0;
  for (std::size_t p = 0; p < n; ++p) {
    for (int a = 0; a < D; ++a) {
      double& x = particles.position[a][p];
      if (periodic[a]) {
        const double period = domain.extent(a);
        if (x < domain.lower[a] || x >= domain.upper[a])
          x -= period * std::floor((x - domain.lower[a]) / period);
      } else if (!(x >= domain.lower[a] && x <= domain.upper[a])) {
        keep[p] = 0;
      }
    }
    bool finite = std::isfinite(particles.log_volume[p]);
    for (int a = 0; a < D; ++a) finite = finite && std::isfinite(particles.position[a][p]);
    if (!finite) {
      keep[p] = 0;
      ledger.invalid.add(particles.weight[p]);
      ++removed;
    } else if (!keep[p]) {
      ledger.outflow.add(particles.weight[p]);
      ++removed;
    }
  }
  if (removed) particles.compact(keep);
  return removed;
}

}  // namespace partrans
