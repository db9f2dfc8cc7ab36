#pragma once
// From particles to a concentration field (docs/method.md §3), at any set of target points
// (the nodes of an output grid, or probes). Onto a grid the kernel sums are scattered from the
// particles (grid_scatter.hpp); at other targets (probes, the particles themselves) they are
// gathered per target from a cell list. Both add the terms in an order fixed by the data:
// the result is the same for any number of threads. The two agree to round-off.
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
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "partrans/core/choice.hpp"
#include "partrans/core/particles/cell_list.hpp"
#include "partrans/core/grid/grid.hpp"
#include "partrans/core/detail/periodic_images.hpp"
#include "partrans/core/reconstruct/grid_scatter.hpp"
#include "partrans/core/kernels/kernels.hpp"
#include "partrans/core/particles/particles.hpp"

namespace partrans {

enum class Method { plain, rsf, relax, rsf_relax };

inline constexpr std::array<Choice<Method>, 4> method_choices = {{
    {"plain", Method::plain, "c = sum Gamma_p zeta: conserves mass, shows the spurious compression"},
    {"rsf", Method::rsf, "renormalised smoothing function: sum Gamma_p zeta / sum v_p zeta"},
    {"relax", Method::relax, "weights relaxed towards c_p V_p during transport, then plain"},
    {"rsf+relax", Method::rsf_relax, "relaxed weights and rsf with the current volumes V_p"},
}};

constexpr bool uses_rsf(Method m) { return m == Method::rsf || m == Method::rsf_relax; }
constexpr bool uses_relax(Method m) { return m == Method::relax || m == Method::rsf_relax; }

/// The volumes in the rsf denominator: each particle's own (nominal v_p for rsf, current
/// V_p for rsf+relax), or estimated from the particle distribution, v_p = 1 / sum_q zeta(x_p -
/// x_q) (the SPH estimate, for particles whose volumes are not tracked). With `kernel`, rsf
/// is c(x) = sum c_p v_p zeta / sum v_p zeta with the carried concentrations, so it is still
/// exact on constants; the weights Gamma_p are not used.
enum class VolumeSource { particle, kernel };

inline constexpr std::array<Choice<VolumeSource>, 2> volume_source_choices = {{
    {"particle", VolumeSource::particle, "each particle's own volume (nominal for rsf, current for rsf+relax)"},
    {"kernel", VolumeSource::kernel, "estimated from the particle distribution, 1 / sum_q zeta(x_p - x_q)"},
}};

template <int D>
struct ReconstructionOptions {
  Method method = Method::plain;
  VolumeSource volumes = VolumeSource::particle;  ///< for rsf and rsf+relax
  KernelType kernel = KernelType::m4;
  double epsilon = 0;      ///< smoothing length eps (length), > 0
  double rsf_floor = 0.05; ///< minimum denominator for rsf, relative to full coverage (1)
  std::array<bool, D> periodic{};  ///< periodic axes
  std::array<double, D> period{};  ///< the period along each periodic axis
  /// false: `plain` and `relax` leave `density` empty and, onto a grid, skip the particles
  /// that carry no tracer (the concentration keeps its bits): for a time average, which needs
  /// only the concentration. The rsf methods divide by the density and always compute it.
  bool density = true;
};

struct Reconstruction {
  std::vector<double> concentration;
  std::vector<double> density;
};

namespace detail {

/// num[i] = sum_p a(p) zeta(x_i - x_p), den[i] = sum_p b(p) zeta(x_i - x_p) at every target,
/// gathering per target in the cell list's fixed order (thread-count independent).
template <int D, class K, class Targets, class A, class B>
void gather(const ParticleStore<D>& particles, const CellList<D>& cells, const Targets& targets,
            const ReconstructionOptions<D>& opt, A&& a, B&& b, std::vector<double>& num, std::vector<double>& den) {
  const double radius = K::support * opt.epsilon;
  const auto n = static_cast<std::ptrdiff_t>(targets.size());
  num.resize(targets.size());  // every value is assigned below
  den.resize(targets.size());
  const PeriodicImages<D> images(opt.periodic);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const Vec<D> x = targets.point(static_cast<std::size_t>(i));
    double sn = 0, sd = 0;
    auto add_near = [&](const Vec<D>& xi) {
      cells.for_each_near(xi, radius, [&](std::size_t p) {
        Vec<D> dx;
        for (int k = 0; k < D; ++k) dx[k] = xi[k] - particles.position[k][p];
        const double w = K::template value<D>(dx, opt.epsilon);
        if (w == 0) return;
        sn += a(p) * w;
        sd += b(p) * w;
      });
    };
    // Periodic images of the target point that lie within the support of a boundary.
    images.for_each([&](const std::array<int, D>& s) {
      Vec<D> xi = x;
      for (int k = 0; k < D; ++k) xi[k] += s[k] * opt.period[k];
      add_near(xi);
    });
    num[i] = sn;
    den[i] = sd;
  }
}

template <int D>
struct ParticleTargets {
  const ParticleStore<D>& particles;
  std::size_t size() const { return particles.size(); }
  Vec<D> point(std::size_t p) const { return particles.point(p); }
};

}  // namespace detail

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

namespace detail {
template <class Targets>
struct is_grid_targets : std::false_type {};
template <int D>
struct is_grid_targets<GridTargets<D>> : std::true_type {};
}  // namespace detail

/// Reconstructs at `targets.size()` points given by `targets.point(i)` (a Vec<D>) into `out`.
/// Arrays of `out` that already hold one value per target are overwritten in place: repeated
/// reconstructions onto one grid (a time average, outputs) then allocate nothing, and the
/// memory of large grids is not handed back and faulted in again at every call.
template <int D, class Targets>
void reconstruct_into(const ParticleStore<D>& particles, const Targets& targets, const ReconstructionOptions<D>& opt,
                      Reconstruction& out) {
  PARTRANS_REQUIRE(opt.epsilon > 0, ConfigError, "reconstruct: epsilon must be positive");
  with_kernel(opt.kernel, [&](auto kernel) {
    using K = decltype(kernel);
    std::optional<CellList<D>> cells;  // built only for gathers
    auto cell_list = [&]() -> const CellList<D>& {
      if (!cells) cells.emplace(particles.positions(), K::support * opt.epsilon);
      return *cells;
    };
    auto sums = [&](auto&& a, auto&& b, std::vector<double>& num, std::vector<double>& den) {
      if constexpr (detail::is_grid_targets<Targets>::value)
        scatter_to_grid<D, K>(particles, targets.grid, opt.epsilon, opt.periodic, opt.period, a, b, num, den);
      else
        detail::gather<D, K>(particles, cell_list(), targets, opt, a, b, num, den);
    };
    const bool renormalise = uses_rsf(opt.method);
    std::vector<double>& num = out.concentration;  // the numerator sums, divided in place below
    if (renormalise && opt.volumes == VolumeSource::kernel) {
      // Volumes from the particle distribution: 1 / (number density at each particle).
      std::vector<double> ones, density;
      detail::gather<D, K>(particles, cell_list(), detail::ParticleTargets<D>{particles}, opt,
                           [](std::size_t) { return 1.0; }, [](std::size_t) { return 0.0; }, density, ones);
      std::vector<double> volume(particles.size());
      for (std::size_t p = 0; p < volume.size(); ++p) volume[p] = 1.0 / density[p];  // > 0: the particle itself counts
      sums([&](std::size_t p) { return particles.concentration[p] * volume[p]; },
           [&](std::size_t p) { return volume[p]; }, num, out.density);
    } else {
      const bool current_volume = uses_relax(opt.method);
      auto weight = [&](std::size_t p) { return particles.weight[p]; };
      auto volume = [&](std::size_t p) {
        return current_volume ? std::exp(particles.log_volume[p]) : particles.nominal_volume[p];
      };
      bool numerator_alone = false;  // onto a grid, when only the concentration is asked for
      if constexpr (detail::is_grid_targets<Targets>::value) {
        numerator_alone = !renormalise && !opt.density;
        if (numerator_alone)
          scatter_numerator_to_grid<D, K>(particles, targets.grid, opt.epsilon, opt.periodic, opt.period, weight, num);
      }
      if (!numerator_alone) sums(weight, volume, num, out.density);
    }
    if (renormalise) {
      const auto n = static_cast<std::ptrdiff_t>(num.size());
      const double* den = out.density.data();
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t i = 0; i < n; ++i) num[i] = den[i] > opt.rsf_floor ? num[i] / den[i] : 0.0;
    } else if (!opt.density) {
      out.density.clear();
    }
  });
}

/// Reconstructs at `targets.size()` points given by `targets.point(i)` (a Vec<D>).
template <int D, class Targets>
Reconstruction reconstruct(const ParticleStore<D>& particles, const Targets& targets,
                           const ReconstructionOptions<D>& opt) {
  Reconstruction out;
  reconstruct_into<D>(particles, targets, opt, out);
  return out;
}

}  // namespace partrans
