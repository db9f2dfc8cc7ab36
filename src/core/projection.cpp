// Projection onto discretely divergence-free fields (projection.hpp has the operators and
// why Div(u − Grad φ) vanishes). Pointwise kernels first, then the drivers; FFTW only here.
#include "partrans/core/correct/projection.hpp"

#include <fftw3.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstddef>
#include <mutex>
#include <numbers>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "partrans/core/error.hpp"

namespace partrans {
namespace {

/// Sizes of the node and cell arrays of a uniform grid and the stencil weights.
template <int D>
struct Layout {
  std::array<std::size_t, D> nodes_per_axis{};
  std::array<std::size_t, D> cells_per_axis{};
  std::array<double, D> spacing{};
  std::array<double, D> weight{};  ///< 1 / (h_a 2^(D-1)): δ_a times the mean over 2^(D-1) edges
  std::size_t nodes = 1, cells = 1;
};

/// Checks what every entry point needs and returns the layout.
template <int D>
Layout<D> checked_layout(const Grid<D>& grid, const std::vector<double>& values) {
  Layout<D> g;
  for (int a = 0; a < D; ++a) {
    const Axis& axis = grid.axis(a);
    PARTRANS_REQUIRE(axis.is_uniform(), ConfigError,
                     fmt::format("projection: the grid is rectilinear (axis {} not uniform); the "
                                 "cosine-transform solver needs uniform spacing; resample the "
                                 "field onto a uniform grid first",
                                 axis_name(a)));
    PARTRANS_REQUIRE(axis.size() >= 3, ConfigError,
                     fmt::format("projection: axis {} has {} nodes; expected at least 3 per axis",
                                 axis_name(a), axis.size()));
    PARTRANS_REQUIRE(axis.size() - 1 <= std::size_t(INT_MAX), ConfigError,
                     fmt::format("projection: axis {} has {} nodes, more than FFTW can index",
                                 axis_name(a), axis.size()));
    g.nodes_per_axis[a] = axis.size();
    g.cells_per_axis[a] = axis.size() - 1;
    g.spacing[a] = axis.spacing();
    g.weight[a] = 1.0 / (axis.spacing() * double(1 << (D - 1)));
    g.nodes *= g.nodes_per_axis[a];
    g.cells *= g.cells_per_axis[a];
  }
  PARTRANS_REQUIRE(values.size() == g.nodes * D, InputError,
                   fmt::format("projection: {} values given, expected {} ({} nodes x {})",
                               values.size(), g.nodes * D, g.nodes, D));
  for (std::size_t k = 0; k < values.size(); ++k)
    if (!std::isfinite(values[k])) {
      const auto x = grid.node(k / D);
      std::string where;
      for (int a = 0; a < D; ++a) where += fmt::format("{}{}", a ? ", " : "", x[a]);
      throw InputError(fmt::format("projection: non-finite velocity (component {}) at node {} = "
                                   "({}); expected finite values everywhere",
                                   axis_name(int(k % D)), k / D, where));
    }
  return g;
}

template <int D>
std::array<std::size_t, D> unravel(std::size_t idx, const std::array<std::size_t, D>& shape) {
  std::array<std::size_t, D> ijk{};
  for (int a = 0; a < D; ++a) {
    ijk[a] = idx % shape[a];
    idx /= shape[a];
  }
  return ijk;
}

constexpr bool corner_bit(int corner, int axis) { return ((corner >> axis) & 1) != 0; }

/// (Div u) at the centre of cell `c`: Σ_a δ_a Π_{b≠a} μ_b u_a over the cell's 2^D corners.
template <int D>
double cell_divergence(const Layout<D>& g, const double* u, const std::array<std::size_t, D>& c) {
  double div = 0;
  for (int corner = 0; corner < (1 << D); ++corner) {
    std::size_t node = 0;
    for (int a = D - 1; a >= 0; --a)
      node = node * g.nodes_per_axis[a] + c[a] + (corner_bit(corner, a) ? 1 : 0);
    for (int a = 0; a < D; ++a)
      div += (corner_bit(corner, a) ? g.weight[a] : -g.weight[a]) * u[node * D + a];
  }
  return div;
}

/// (Grad φ) at node `n` from the 2^D cells around it, ghost cells mirrored about the boundary
/// node plane (index −1 is cell 0, index m is cell m − 1): zero normal component there.
template <int D>
Vec<D> node_gradient(const Layout<D>& g, const double* phi, const std::array<std::size_t, D>& n) {
  Vec<D> grad{};
  for (int corner = 0; corner < (1 << D); ++corner) {
    std::size_t cell = 0;
    for (int a = D - 1; a >= 0; --a) {
      const std::size_t j = n[a] + (corner_bit(corner, a) ? 1 : 0);  // cell index + 1
      cell = cell * g.cells_per_axis[a] + std::clamp<std::size_t>(j, 1, g.cells_per_axis[a]) - 1;
    }
    for (int a = 0; a < D; ++a) grad[a] += (corner_bit(corner, a) ? g.weight[a] : -g.weight[a]) * phi[cell];
  }
  return grad;
}

template <int D>
void divergence_into(const Layout<D>& g, const std::vector<double>& values, std::vector<double>& div) {
  div.resize(g.cells);
  const auto cells = static_cast<std::ptrdiff_t>(g.cells);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t c = 0; c < cells; ++c)
    div[std::size_t(c)] = cell_divergence<D>(g, values.data(), unravel<D>(std::size_t(c), g.cells_per_axis));
}

/// FFTW's planner is not thread-safe (fftw_execute is): planning and destroying go through it.
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}

/// An in-place real-to-real transform of the cell array, the same kind on every axis.
class CellTransform {
public:
  template <int D>
  CellTransform(const Layout<D>& g, double* data, fftw_r2r_kind kind) {
    int n[D];
    fftw_r2r_kind kinds[D];
    for (int a = 0; a < D; ++a) {
      n[a] = static_cast<int>(g.cells_per_axis[D - 1 - a]);  // FFTW is row-major: x last
      kinds[a] = kind;
    }
    const std::lock_guard<std::mutex> lock(planner_mutex());
    plan_ = fftw_plan_r2r(D, n, data, data, kinds, FFTW_ESTIMATE);  // ESTIMATE leaves data alone
    PARTRANS_REQUIRE(plan_ != nullptr, Error, "projection: FFTW could not plan the cosine transform");
  }
  CellTransform(const CellTransform&) = delete;
  CellTransform& operator=(const CellTransform&) = delete;
  ~CellTransform() {
    const std::lock_guard<std::mutex> lock(planner_mutex());
    fftw_destroy_plan(plan_);
  }
  void execute() const { fftw_execute(plan_); }

private:
  fftw_plan plan_ = nullptr;
};

/// Overwrites `rhs` (cells) with φ solving L φ = rhs − mean(rhs), mean(φ) = 0.
template <int D>
void solve_neumann(const Layout<D>& g, std::vector<double>& rhs) {
  // Per-axis factors of λ_k = −Σ_a s_a(k_a) Π_{b≠a} c_b(k_b), and FFTW's scale Π 2 m_a of
  // REDFT10 followed by REDFT01.
  std::array<std::vector<double>, D> sine2, cosine2;
  double scale = 1;
  for (int a = 0; a < D; ++a) {
    const std::size_t m = g.cells_per_axis[a];
    sine2[a].resize(m);
    cosine2[a].resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      const double half = 0.5 * std::numbers::pi * double(k) / double(m);
      const double s = std::sin(half);
      sine2[a][k] = 4 * s * s / (g.spacing[a] * g.spacing[a]);
      cosine2[a][k] = 1 - s * s;
    }
    scale *= 2 * double(m);
  }
  const CellTransform forward(g, rhs.data(), FFTW_REDFT10);
  const CellTransform backward(g, rhs.data(), FFTW_REDFT01);
  forward.execute();
  const auto cells = static_cast<std::ptrdiff_t>(g.cells);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t c = 1; c < cells; ++c) {
    const auto k = unravel<D>(std::size_t(c), g.cells_per_axis);
    double lambda = 0;
    for (int a = 0; a < D; ++a) {
      double term = sine2[a][k[a]];
      for (int b = 0; b < D; ++b)
        if (b != a) term *= cosine2[b][k[b]];
      lambda -= term;
    }
    rhs[std::size_t(c)] /= lambda * scale;  // λ < 0 for every k ≠ 0 (projection.hpp)
  }
  rhs[0] = 0;  // the constant mode: zero-mean φ
  backward.execute();
}

struct Stats {
  double rms = 0, max = 0;
};

Stats stats(const std::vector<double>& v) {
  Stats s;
  double sum2 = 0;
  for (double x : v) {
    sum2 += x * x;
    s.max = std::max(s.max, std::abs(x));
  }
  s.rms = v.empty() ? 0 : std::sqrt(sum2 / double(v.size()));
  return s;
}

}  // namespace

template <int D>
std::vector<double> discrete_divergence(const Grid<D>& grid, const std::vector<double>& values) {
  const Layout<D> g = checked_layout(grid, values);
  std::vector<double> div;
  divergence_into(g, values, div);
  return div;
}

template <int D>
ProjectionReport<D> project_divergence_free(const Grid<D>& grid, std::vector<double>& values) {
  const Layout<D> g = checked_layout(grid, values);
  const std::vector<double> input = values;
  ProjectionReport<D> report;

  std::vector<double> field;  // Div, then φ
  divergence_into(g, values, field);
  const Stats before = stats(field);
  report.divergence_rms_before = before.rms;
  report.divergence_max_before = before.max;

  // The constant mode: net outflow = mean(Div) × volume, removed by a uniform offset of the
  // outward normal velocity on the boundary nodes (the trapezoidal flux of the offset is
  // offset × area, so the new net outflow is zero).
  double mean = 0;
  for (double d : field) mean += d;
  mean /= double(g.cells);
  double volume = 1, area = 0;
  for (int a = 0; a < D; ++a) {
    volume *= double(g.cells_per_axis[a]) * g.spacing[a];
    double face = 1;
    for (int b = 0; b < D; ++b)
      if (b != a) face *= double(g.cells_per_axis[b]) * g.spacing[b];
    area += 2 * face;
  }
  report.net_outflow = mean * volume;
  report.boundary_offset = report.net_outflow / area;
  if (report.boundary_offset != 0) {
    for (std::size_t node = 0; node < g.nodes; ++node) {
      const auto n = unravel<D>(node, g.nodes_per_axis);
      for (int a = 0; a < D; ++a) {
        if (n[a] == 0) values[node * D + a] += report.boundary_offset;
        if (n[a] + 1 == g.nodes_per_axis[a]) values[node * D + a] -= report.boundary_offset;
      }
    }
    divergence_into(g, values, field);
  }

  solve_neumann(g, field);
  report.potential_rms = stats(field).rms;

  const auto nodes = static_cast<std::ptrdiff_t>(g.nodes);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t node = 0; node < nodes; ++node) {
    const Vec<D> grad = node_gradient<D>(g, field.data(), unravel<D>(std::size_t(node), g.nodes_per_axis));
    for (int a = 0; a < D; ++a) values[std::size_t(node) * D + a] -= grad[a];
  }

  double change2 = 0;
  for (std::size_t k = 0; k < values.size(); ++k) change2 += (values[k] - input[k]) * (values[k] - input[k]);
  report.correction_rms = std::sqrt(change2 / double(g.nodes));
  divergence_into(g, values, field);
  const Stats after = stats(field);
  report.divergence_rms_after = after.rms;
  report.divergence_max_after = after.max;
  return report;
}

template <int D>
GridVelocityField<D> project(const GridVelocityField<D>& field, std::vector<ProjectionReport<D>>* reports) {
  for (int a = 0; a < D; ++a)
    PARTRANS_REQUIRE(!field.periodic()[a], ConfigError,
                     fmt::format("projection: axis {} is periodic; the cosine-transform solver "
                                 "assumes walls (dphi/dn = 0) on every axis",
                                 axis_name(a)));
  std::vector<Snapshot> snapshots = field.snapshots();
  std::vector<ProjectionReport<D>> out;
  out.reserve(snapshots.size());
  for (Snapshot& s : snapshots) out.push_back(project_divergence_free(field.grid(), s.values));
  if (reports) *reports = std::move(out);
  return GridVelocityField<D>(field.grid(), std::move(snapshots), field.order(), field.periodic(),
                              field.origin());
}

template std::vector<double> discrete_divergence<2>(const Grid<2>&, const std::vector<double>&);
template std::vector<double> discrete_divergence<3>(const Grid<3>&, const std::vector<double>&);
template ProjectionReport<2> project_divergence_free<2>(const Grid<2>&, std::vector<double>&);
template ProjectionReport<3> project_divergence_free<3>(const Grid<3>&, std::vector<double>&);
template GridVelocityField<2> project<2>(const GridVelocityField<2>&, std::vector<ProjectionReport<2>>*);
template GridVelocityField<3> project<3>(const GridVelocityField<3>&, std::vector<ProjectionReport<3>>*);

}  // namespace partrans
