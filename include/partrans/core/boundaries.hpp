#pragma once
// Domain boundaries after a step: periodic axes wrap positions back into the domain; on the
// other axes particles outside the domain are removed and their mass booked as outflow.
// A particle whose position or volume is not finite met a region without data (a field
// gives NaN there, grid_field.hpp): it is removed and its mass booked as `invalid`.
#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "partrans/core/mass_ledger.hpp"
#include "partrans/core/particles.hpp"

namespace partrans {

/// Returns the number of particles removed. `keep` is scratch space (resized here). The
/// positions and the flags are found in parallel; the removed particles' weights are booked
/// in the order of the store afterwards, so the ledger's sums do not depend on the thread count.
template <int D>
std::size_t apply_boundaries(ParticleStore<D>& particles, const Box<D>& domain,
                             const std::type_identity_t<std::array<bool, D>>& periodic, MassLedger& ledger,
                             std::vector<char>& keep) {
  constexpr char kept = 1, outflow = 0, invalid = 2;
  const auto n = static_cast<std::ptrdiff_t>(particles.size());
  keep.resize(particles.size());
  std::size_t removed = 0;
#pragma omp parallel for schedule(static) reduction(+ : removed)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const auto p = static_cast<std::size_t>(i);
    bool inside = true;
    for (int a = 0; a < D; ++a) {
      double& x = particles.position[a][p];
      if (periodic[a]) {
        const double period = domain.extent(a);
        if (x < domain.lower[a] || x >= domain.upper[a])
          x -= period * std::floor((x - domain.lower[a]) / period);
      } else if (!(x >= domain.lower[a] && x <= domain.upper[a])) {
        inside = false;
      }
    }
    bool finite = std::isfinite(particles.log_volume[p]);
    for (int a = 0; a < D; ++a) finite = finite && std::isfinite(particles.position[a][p]);
    keep[p] = !finite ? invalid : inside ? kept : outflow;
    removed += keep[p] != kept;
  }
  if (removed == 0) return 0;
  for (std::size_t p = 0; p < particles.size(); ++p) {
    if (keep[p] == kept) continue;
    (keep[p] == invalid ? ledger.invalid : ledger.outflow).add(particles.weight[p]);
    keep[p] = 0;
  }
  particles.compact(keep);
  return removed;
}

}  // namespace partrans
