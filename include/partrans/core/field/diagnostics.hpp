#pragma once
// How divergent a field is, as partrans reports it: the relative divergence
//   div_rel_rms = h rms(div u) / rms(|u|)
// over a set of points, h a length scale (the grid or particle spacing): the relative change
// of a particle's volume while it crosses one spacing.
#include <cmath>
#include <vector>

#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/field/velocity_field.hpp"

namespace partrans {

/// Targets: the first `count` points of the Halton sequence (bases 2, 3, 5) in a box. Spread
/// evenly without lying on any grid, so statistics of an interpolant are not biased by
/// where its derivatives jump (the nodes) or vanish by construction (cell centres).
template <int D>
struct HaltonTargets {
  Box<D> box;
  std::size_t count = 4096;
  std::size_t size() const { return count; }
  Vec<D> point(std::size_t i) const {
    constexpr unsigned bases[3] = {2, 3, 5};
    Vec<D> x;
    for (int a = 0; a < D; ++a) {
      double f = 1, r = 0;
      for (std::size_t k = i + 1; k > 0; k /= bases[a]) {
        f /= bases[a];
        r += f * double(k % bases[a]);
      }
      x[a] = box.lower[a] + r * box.extent(a);
    }
    return x;
  }
};

struct DivergenceStats {
  double rms_divergence = 0;
  double max_divergence = 0;  ///< max |div u|
  double rms_speed = 0;
  double relative_rms = 0;    ///< h rms(div u) / rms(|u|)
};

template <int D, class Targets>
DivergenceStats divergence_stats(const VelocityField<D>& field, const Targets& targets, double t, double h) {
  const std::size_t n = targets.size();
  std::array<std::vector<double>, D> x, u;
  for (int a = 0; a < D; ++a) x[a].resize(n), u[a].resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto p = targets.point(i);
    for (int a = 0; a < D; ++a) x[a][i] = p[a];
  }
  std::vector<double> div(n);
  ConstPoints<D> in;
  MutablePoints<D> out;
  for (int a = 0; a < D; ++a) in.axis[a] = x[a].data(), out.axis[a] = u[a].data();
  in.size = out.size = n;
  field.evaluate(t, in, out, div.data());
  DivergenceStats s;
  double d2 = 0, u2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    d2 += div[i] * div[i];
    s.max_divergence = std::max(s.max_divergence, std::abs(div[i]));
    for (int a = 0; a < D; ++a) u2 += u[a][i] * u[a][i];
  }
  s.rms_divergence = std::sqrt(d2 / double(n));
  s.rms_speed = std::sqrt(u2 / double(n));
  s.relative_rms = s.rms_speed > 0 ? h * s.rms_divergence / s.rms_speed : 0.0;
  return s;
}

}  // namespace partrans

namespace partrans {

/// Divergence, vorticity and speed of a gridded field's interpolant at the centres of its
/// cells, at one snapshot's time: what `partrans inspect` reports. In 2D `vorticity` is
/// dv/dx - du/dy, in 3D the magnitude of the curl. Cells touching a node without data are
/// marked invalid and carry NaN.
template <int D>
struct CellDiagnostics {
  Grid<D> centres;  ///< the grid of cell centres
  std::vector<double> divergence, vorticity, speed;
  std::vector<unsigned char> valid;
};

template <int D>
CellDiagnostics<D> cell_diagnostics(const GridVelocityField<D>& field, double t) {
  const Grid<D>& g = field.grid();
  std::array<Axis, D> axes;
  for (int a = 0; a < D; ++a) {
    std::vector<double> mid(g.shape(a) - 1);
    for (std::size_t i = 0; i + 1 < g.shape(a); ++i) mid[i] = 0.5 * (g.axis(a).node(i) + g.axis(a).node(i + 1));
    axes[a] = mid.size() >= 2 ? Axis::from_nodes(mid) : Axis::uniform(mid[0], mid[0] + g.axis(a).spacing(), 2);
  }
  CellDiagnostics<D> d{Grid<D>(axes), {}, {}, {}, {}};
  const std::size_t n = d.centres.node_count();
  d.divergence.resize(n), d.vorticity.resize(n), d.speed.resize(n), d.valid.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    Vec<D> u;
    std::array<double, D * D> j;
    field.sample(t, d.centres.node(k), u, j);
    double div = 0;
    for (int a = 0; a < D; ++a) div += j[a * D + a];
    double vort;
    if constexpr (D == 2) {
      vort = j[1 * 2 + 0] - j[0 * 2 + 1];
    } else {
      const double wx = j[2 * 3 + 1] - j[1 * 3 + 2], wy = j[0 * 3 + 2] - j[2 * 3 + 0], wz = j[1 * 3 + 0] - j[0 * 3 + 1];
      vort = std::sqrt(wx * wx + wy * wy + wz * wz);
    }
    d.divergence[k] = div;
    d.vorticity[k] = vort;
    d.speed[k] = norm(u);
    d.valid[k] = std::isfinite(div) ? 1 : 0;
  }
  return d;
}

/// Summary of CellDiagnostics over the valid cells, `h` the mean grid spacing:
///   relative_rms = h rms(div) / rms(|u|),  relative_max = h max|div| / rms(|u|),
///   vorticity_rms_ratio = rms(div) / rms(vorticity), vorticity_max_ratio = max|div| / rms(vorticity).
struct DivergenceSummary {
  std::size_t cells = 0, valid_cells = 0;
  double rms_divergence = 0, max_divergence = 0, rms_vorticity = 0, rms_speed = 0;
  double relative_rms = 0, relative_max = 0, vorticity_rms_ratio = 0, vorticity_max_ratio = 0;
};

template <int D>
DivergenceSummary summarise(const CellDiagnostics<D>& d, double h) {
  DivergenceSummary s;
  s.cells = d.divergence.size();
  double d2 = 0, w2 = 0, u2 = 0;
  for (std::size_t k = 0; k < s.cells; ++k) {
    if (!d.valid[k]) continue;
    ++s.valid_cells;
    d2 += d.divergence[k] * d.divergence[k];
    w2 += d.vorticity[k] * d.vorticity[k];
    u2 += d.speed[k] * d.speed[k];
    s.max_divergence = std::max(s.max_divergence, std::abs(d.divergence[k]));
  }
  if (!s.valid_cells) return s;
  const double m = double(s.valid_cells);
  s.rms_divergence = std::sqrt(d2 / m), s.rms_vorticity = std::sqrt(w2 / m), s.rms_speed = std::sqrt(u2 / m);
  if (s.rms_speed > 0) s.relative_rms = h * s.rms_divergence / s.rms_speed, s.relative_max = h * s.max_divergence / s.rms_speed;
  if (s.rms_vorticity > 0)
    s.vorticity_rms_ratio = s.rms_divergence / s.rms_vorticity, s.vorticity_max_ratio = s.max_divergence / s.rms_vorticity;
  return s;
}

}  // namespace partrans
