#pragma once
// Initial particles on a lattice (docs/method.md §5): one particle at the centre of each cell
// of a regular lattice over a box, carrying the initial concentration sampled there.
#include <array>
#include <cmath>
#include <functional>

#include <fmt/format.h>

#include "partrans/core/error.hpp"
#include "partrans/core/particles/particles.hpp"

namespace partrans {

template <int D>
using ScalarFunction = std::function<double(const Vec<D>&)>;

/// Cells per axis so that the lattice spacing is as close to `spacing` as an integer count
/// allows (each axis then has spacing extent / count).
template <int D>
std::array<std::size_t, D> lattice_shape(const Box<D>& region, double spacing) {
  PARTRANS_REQUIRE(spacing > 0, ConfigError, "seed: spacing must be positive");
  std::array<std::size_t, D> n{};
  for (int a = 0; a < D; ++a) {
    PARTRANS_REQUIRE(region.extent(a) > 0, ConfigError,
                     fmt::format("seed: region is empty along {}", axis_name(a)));
    n[a] = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(region.extent(a) / spacing)));
  }
  return n;
}

/// Appends one particle per lattice cell over `region`, with concentration c0(x).
/// Cells where c0 is exactly zero are skipped when `skip_zero` (rsf needs them kept).
/// Throws InputError if c0 is not finite somewhere.
template <int D>
void seed_lattice(ParticleStore<D>& particles, const Box<D>& region, double spacing,
                  const ScalarFunction<D>& c0, bool skip_zero = false) {
  const auto n = lattice_shape(region, spacing);
  Vec<D> h;
  double volume = 1;
  std::size_t total = 1;
  for (int a = 0; a < D; ++a) {
    h[a] = region.extent(a) / double(n[a]);
    volume *= h[a];
    total *= n[a];
  }
  particles.reserve(particles.size() + total);
  for (std::size_t k = 0; k < total; ++k) {
    std::size_t rest = k;
    Vec<D> x;
    for (int a = 0; a < D; ++a) {
      x[a] = region.lower[a] + (double(rest % n[a]) + 0.5) * h[a];
      rest /= n[a];
    }
    const double c = c0(x);
    if (!std::isfinite(c)) {
      std::string where;
      for (int a = 0; a < D; ++a) where += fmt::format("{}{}", a ? ", " : "", x[a]);
      throw InputError(fmt::format("seed: initial concentration is {} at ({}); expected a finite value", c, where));
    }
    if (skip_zero && c == 0) continue;
    particles.add(x, volume, c);
  }
}

}  // namespace partrans
