#pragma once
// The particles within a kernel's support of one target point, for the gathers of
// reconstruction.hpp: every particle p of the cell list near x (and near x's periodic images)
// whose kernel value w = zeta_eps(x' - x_p) is not zero, with x' the target or its image, in
// the cell list's fixed order and then the images' order. Sums built from these visits do not
// depend on the thread count.
#include <array>
#include <cstddef>

#include "partrans/core/detail/periodic_images.hpp"
#include "partrans/core/particles/cell_list.hpp"
#include "partrans/core/particles/particles.hpp"
#include "partrans/core/vec.hpp"

namespace partrans::detail {

/// Calls f(p, dx, w) with dx = x' - x_p and w = K::value(dx, eps) for each such particle.
/// `images` lists the periodic shifts, `period` their lengths.
template <int D, class K, class F>
void for_each_in_support(const ParticleStore<D>& particles, const CellList<D>& cells, const Vec<D>& x, double eps,
                         const PeriodicImages<D>& images, const std::array<double, D>& period, F&& f) {
  const double radius = K::support * eps;
  images.for_each([&](const std::array<int, D>& s) {
    Vec<D> xi = x;
    for (int k = 0; k < D; ++k) xi[k] += s[k] * period[k];
    cells.for_each_near(xi, radius, [&](std::size_t p) {
      Vec<D> dx;
      for (int k = 0; k < D; ++k) dx[k] = xi[k] - particles.position[k][p];
      const double w = K::template value<D>(dx, eps);
      if (w == 0) return;
      f(p, dx, w);
    });
  });
}

}  // namespace partrans::detail
