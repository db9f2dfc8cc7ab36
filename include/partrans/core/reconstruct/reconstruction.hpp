#pragma once
// From particles to a concentration field (docs/method.md §3), at any set of target points
// (the nodes of an output grid, or probes). Onto a grid the kernel sums of plain and rsf are
// scattered from the particles (grid_scatter.hpp); at other targets (probes, the particles
// themselves), and for the consistent orders everywhere, they are gathered per target from a
// cell list. Both add the terms in an order fixed by the data: the result is the same for
// any number of threads. The two agree to round-off.
//
//   plain      c(x) = sum Gamma_p zeta(x - x_p)
//   rsf        c(x) = sum Gamma_p zeta / sum v_p zeta      (v_p nominal volume; order 0)
//   mls1/mls2  the consistent reconstruction of order 1 or 2 with weights v_p zeta, exact on
//              polynomials of that degree on any particle set (moving_least_squares.hpp)
//   relax      weights relaxed towards c_p V_p during transport, then plain
//   rsf+relax, mls1+relax, mls2+relax   the same with relaxed weights and current volumes V_p
// The denominator ("density", sum of volume times kernel, about 1 where particles cover the
// space) is returned for every method; for the renormalised ones, where it is below
// `rsf_floor` there are too few particles to renormalise and the concentration is set to 0.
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
#include "partrans/core/detail/support_gather.hpp"
#include "partrans/core/kernels/kernels.hpp"
#include "partrans/core/reconstruct/moving_least_squares.hpp"
#include "partrans/core/particles/particles.hpp"

namespace partrans {

enum class Method { plain, rsf, mls1, mls2, relax, rsf_relax, mls1_relax, mls2_relax };

inline constexpr std::array<Choice<Method>, 8> method_choices = {{
    {"plain", Method::plain, "c = sum Gamma_p zeta: conserves mass, shows the spurious compression"},
    {"rsf", Method::rsf, "renormalised smoothing function: sum Gamma_p zeta / sum v_p zeta (consistent to order 0)"},
    {"mls1", Method::mls1, "consistent to order 1: exact on linear fields on any particle set"},
    {"mls2", Method::mls2, "consistent to order 2: exact on quadratic fields on any particle set"},
    {"relax", Method::relax, "weights relaxed towards c_p V_p during transport, then plain"},
    {"rsf+relax", Method::rsf_relax, "relaxed weights and rsf with the current volumes V_p"},
    {"mls1+relax", Method::mls1_relax, "relaxed weights and mls1 with the current volumes V_p"},
    {"mls2+relax", Method::mls2_relax, "relaxed weights and mls2 with the current volumes V_p"},
}};

/// The order of polynomials a method reproduces on any particle set: -1 (none: plain, relax),
/// 0 (rsf), 1 or 2 (mls).
constexpr int consistency_order(Method m) {
  switch (m) {
    case Method::plain:
    case Method::relax: return -1;
    case Method::rsf:
    case Method::rsf_relax: return 0;
    case Method::mls1:
    case Method::mls1_relax: return 1;
    case Method::mls2:
    case Method::mls2_relax: return 2;
  }
  return -1;
}
/// Whether a method divides by the density (rsf and the mls orders).
constexpr bool renormalises(Method m) { return consistency_order(m) >= 0; }
/// Whether transport relaxes the weights, and the reconstruction uses the current volumes.
constexpr bool uses_relax(Method m) {
  return m == Method::relax || m == Method::rsf_relax || m == Method::mls1_relax || m == Method::mls2_relax;
}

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
  double rsf_floor = 0.05; ///< minimum denominator for rsf and mls, relative to full coverage (1)
  /// mls: the least reciprocal condition number of the moment matrix, relative to a full
  /// lattice's, below which the next lower order is used (moving_least_squares.hpp).
  double mls_conditioning = 1e-3;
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
  /// mls only: the order used at each target (-1 where the density is below the floor).
  std::vector<double> order;
};

namespace detail {

/// num[i] = sum_p a(p) zeta(x_i - x_p), den[i] = sum_p b(p) zeta(x_i - x_p) at every target,
/// gathering per target in the cell list's fixed order (thread-count independent).
template <int D, class K, class Targets, class A, class B>
void gather(const ParticleStore<D>& particles, const CellList<D>& cells, const Targets& targets,
            const ReconstructionOptions<D>& opt, A&& a, B&& b, std::vector<double>& num, std::vector<double>& den) {
  const auto n = static_cast<std::ptrdiff_t>(targets.size());
  num.resize(targets.size());  // every value is assigned below
  den.resize(targets.size());
  const PeriodicImages<D> images(opt.periodic);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    double sn = 0, sd = 0;
    for_each_in_support<D, K>(particles, cells, targets.point(static_cast<std::size_t>(i)), opt.epsilon, images,
                              opt.period, [&](std::size_t p, const Vec<D>&, double w) {
                                sn += a(p) * w;
                                sd += b(p) * w;
                              });
    num[i] = sn;
    den[i] = sd;
  }
}

/// The consistent reconstruction of order Order at every target (moving_least_squares.hpp),
/// into out.concentration, out.density and out.order.
template <int D, class K, int Order, class Targets, class A, class B>
void gather_consistent(const ParticleStore<D>& particles, const CellList<D>& cells, const Targets& targets,
                       const ReconstructionOptions<D>& opt, A&& a, B&& b, Reconstruction& out) {
  const auto n = static_cast<std::ptrdiff_t>(targets.size());
  out.concentration.resize(targets.size());
  out.density.resize(targets.size());
  out.order.resize(targets.size());
  const PeriodicImages<D> images(opt.periodic);
  const std::array<double, Order + 1> reference = lattice_conditioning<D, K, Order>();
  const double scale = 1 / (K::support * opt.epsilon);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    MomentSums<D, Order> sums;
    for_each_in_support<D, K>(particles, cells, targets.point(static_cast<std::size_t>(i)), opt.epsilon, images,
                              opt.period, [&](std::size_t p, const Vec<D>& dx, double w) {
                                Vec<D> eta;
                                for (int k = 0; k < D; ++k) eta[k] = -dx[k] * scale;
                                sums.add(eta, a(p) * w, b(p) * w);
                              });
    const MlsValue v = sums.solve(opt.rsf_floor, opt.mls_conditioning, reference);
    out.concentration[i] = v.concentration;
    out.density[i] = v.density;
    out.order[i] = v.order;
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
  PARTRANS_REQUIRE(consistency_order(opt.method) < 1 || is_non_negative(opt.kernel), ConfigError,
                   "reconstruct: the mls methods need a kernel without negative values (not m4prime)");
  with_kernel(opt.kernel, [&](auto kernel) {
    using K = decltype(kernel);
    std::optional<CellList<D>> cells;  // built only for gathers
    auto cell_list = [&]() -> const CellList<D>& {
      if (!cells) cells.emplace(particles.positions(), K::support * opt.epsilon);
      return *cells;
    };
    const int order = consistency_order(opt.method);
    // The sums of the chosen method with numerator weights a(p) and volumes b(p).
    auto sums = [&](auto&& a, auto&& b, std::vector<double>& num, std::vector<double>& den) {
      if (order >= 1) {
        if (order == 1)
          detail::gather_consistent<D, K, 1>(particles, cell_list(), targets, opt, a, b, out);
        else
          detail::gather_consistent<D, K, 2>(particles, cell_list(), targets, opt, a, b, out);
      } else if constexpr (detail::is_grid_targets<Targets>::value) {
        scatter_to_grid<D, K>(particles, targets.grid, opt.epsilon, opt.periodic, opt.period, a, b, num, den);
      } else {
        detail::gather<D, K>(particles, cell_list(), targets, opt, a, b, num, den);
      }
    };
    const bool renormalise = renormalises(opt.method);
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
    if (order < 1) out.order.clear();
    if (order == 0) {
      const auto n = static_cast<std::ptrdiff_t>(num.size());
      const double* den = out.density.data();
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t i = 0; i < n; ++i) num[i] = den[i] > opt.rsf_floor ? num[i] / den[i] : 0.0;
    } else if (!renormalise && !opt.density) {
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
