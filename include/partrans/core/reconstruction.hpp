#pragma once
// From particles to a concentration field (docs/method.md §3), at any set of target points
// (the nodes of an output grid, or probes). Gathered per target point in a fixed particle
// order: the result is the same for any number of threads.
//
//   plain      c(x) = sum Gamma_p zeta(x - x_p)
//   rsf        c(x) = sum Gamma_p zeta / sum v_p zeta      (v_p nominal volume)
//   relax      weights relaxed towards c_p V_p during transport, then plain
//   rsf+relax  c(x) = sum Gamma_p zeta / sum V_p zeta      (V_p current volume)
// The denominator ("density", sum of volume times kernel, about 1 where particles cover the
// space) is returned for every method; for `rsf`, where it is below `rsf_floor` there are too
// few particles to renormalise and the concentration is set to 0.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "partrans/core/cell_list.hpp"
#include "partrans/core/grid.hpp"
#include "partrans/core/kernels.hpp"
#include "partrans/core/particles.hpp"

namespace partrans {

enum class Method { plain, rsf, relax, rsf_relax };

constexpr bool uses_rsf(Method m) { return m == Method::rsf || m == Method::rsf_relax; }
constexpr bool uses_relax(Method m) { return m == Method::relax || m == Method::rsf_relax; }

struct ReconstructionOptions {
  Method method = Method::plain;
  KernelType kernel = KernelType::m4;
  double epsilon = 0;      ///< smoothing length eps (length), > 0
  double rsf_floor = 0.05; ///< minimum denominator for rsf, relative to full coverage (1)
  std::array<bool, 3> periodic{};  ///< periodic axes (first D used), period from `domain`
  std::array<double, 3> period{};
};

struct Reconstruction {
  std::vector<double> concentration;
  std::vector<double> density;
};

/// Reconstructs at `targets.size()` points given by `targets.point(i)` (a Vec<D>).
template <int D, class Targets>
Reconstruction reconstruct(const ParticleStore<D>& particles, const Targets& targets,
                           const ReconstructionOptions& opt) {
  PARTRANS_REQUIRE(opt.epsilon > 0, ConfigError, "reconstruct: epsilon must be positive");
  Reconstruction out;
  const std::size_t nt = targets.size();
  out.concentration.assign(nt, 0.0);
  out.density.assign(nt, 0.0);
  with_kernel(opt.kernel, [&](auto kernel) {
    using K = decltype(kernel);
    const double radius = K::support * opt.epsilon;
    const CellList<D> cells(particles.positions(), radius);
    const bool current_volume = uses_relax(opt.method);
    const bool renormalise = uses_rsf(opt.method);
    const auto n = static_cast<std::ptrdiff_t>(nt);
#pragma omp parallel for schedule(dynamic, 256)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      const Vec<D> x = targets.point(static_cast<std::size_t>(i));
      double num = 0, den = 0;
      auto gather = [&](const Vec<D>& xi) {
        cells.for_each_near(xi, radius, [&](std::size_t p) {
          Vec<D> dx;
          for (int a = 0; a < D; ++a) dx[a] = xi[a] - particles.position[a][p];
          const double w = K::template value<D>(dx, opt.epsilon);
          if (w == 0) return;
          num += particles.weight[p] * w;
          den += (current_volume ? std::exp(particles.log_volume[p]) : particles.nominal_volume[p]) * w;
        });
      };
      // Periodic images of the target point that lie within the support of a boundary.
      std::array<int, D> lo_shift{}, hi_shift{};
      for (int a = 0; a < D; ++a)
        if (opt.periodic[a]) lo_shift[a] = -1, hi_shift[a] = 1;
      std::array<int, D> s = lo_shift;
      for (;;) {
        Vec<D> xi = x;
        for (int a = 0; a < D; ++a) xi[a] += s[a] * opt.period[a];
        gather(xi);
        int a = 0;
        for (; a < D; ++a) {
          if (++s[a] <= hi_shift[a]) break;
          s[a] = lo_shift[a];
        }
        if (a == D) break;
      }
      out.density[i] = den;
      out.concentration[i] = renormalise ? (den > opt.rsf_floor ? num / den : 0.0) : num;
    }
  });
  return out;
}

/// Targets: the nodes of a grid.
template <int D>
struct GridTargets {
  const Grid<D>& grid;
  std::size_t size() const { return grid.node_count(); }
  Vec<D> point(std::size_t i) const { return grid.node(i); }
};

/// Targets: a list of probe points.
template <int D>
struct PointTargets {
  const std::vector<Vec<D>>& points;
  std::size_t size() const { return points.size(); }
  Vec<D> point(std::size_t i) const { return points[i]; }
};

}  // namespace partrans
