#pragma once
// Tensor-product interpolation of node values on a structured grid, with the analytic
// gradient of the interpolant (so a divergence computed from it is the divergence of the
// field the particles actually move in).
//
// Two orders:
//  - linear: bilinear / trilinear, exact on fields linear in each coordinate.
//  - cubic: C1 piecewise-cubic Hermite whose node slopes are the three-point (non-uniform)
//    finite differences, one-sided at non-periodic ends; exact on quadratics, third order.
// A query outside the grid is clamped onto its boundary (value and gradient of the nearest
// boundary point): the transport removes particles that leave the domain, so this only
// affects intermediate Runge-Kutta stages of particles about to leave.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "partrans/core/choice.hpp"
#include "partrans/core/grid/grid.hpp"

namespace partrans {

enum class Interpolation { linear, cubic };

inline constexpr std::array<Choice<Interpolation>, 2> interpolation_choices = {{
    {"linear", Interpolation::linear, "bilinear / trilinear, second order"},
    {"cubic", Interpolation::cubic, "cubic Hermite with finite-difference slopes, fourth order on smooth fields"},
}};

/// Nodes along one axis and their weights for a value (`w`) and its derivative (`dw`).
/// Padded entries have zero weights and a valid node index.
template <int W>
struct Stencil {
  std::array<std::size_t, W> node{};
  std::array<double, W> w{};
  std::array<double, W> dw{};
};

/// The cell of x (inside the axis) for a linear stencil on an equispaced axis: the lower
/// node's index from a product by the inverse spacing. Next to a node it may be the cell
/// on the other side of Axis::cell's (a product is not a division); the stencil is the same
/// function there, to round-off.
inline std::size_t equispaced_cell(const Axis& axis, double x) {
  const double s = (x - axis.first()) * axis.inverse_spacing();
  if (!(s > 0)) return 0;  // also catches NaN
  return std::min(static_cast<std::size_t>(s), axis.size() - 2);
}

/// Linear stencil at x (inside the axis): weights 1 - s and s with s = (x - x_i) / (x_{i+1} - x_i)
/// computed as a product by the inverse width, derivative weights -1/h and 1/h. On an
/// equispaced axis (Axis::equispaced) x_i is fma(i, h, x_0) and 1/h the axis's inverse
/// spacing, so no node is looked up; elsewhere x_i is the node and `inverse_width(i)` gives
/// 1 / (x_{i+1} - x_i) (computed, or from a table with the same bits).
template <class InverseWidth>
inline Stencil<2> linear_stencil_inside(const Axis& axis, double x, const InverseWidth& inverse_width) {
  std::size_t i;
  double left, inv;
  if (axis.equispaced()) {
    i = equispaced_cell(axis, x);
    left = std::fma(double(i), axis.spacing(), axis.first());
    inv = axis.inverse_spacing();
  } else {
    i = axis.cell(x);
    left = axis.node(i);
    inv = inverse_width(i);
  }
  const double s = (x - left) * inv;
  return Stencil<2>{{i, i + 1}, {1 - s, s}, {-inv, inv}};
}

/// Linear stencil at x, clamped to the axis (linear_stencil_inside). GridVelocityField's step
/// computes the same stencil, with the same bits.
inline Stencil<2> linear_stencil(const Axis& axis, double x) {
  return linear_stencil_inside(axis, std::clamp(x, axis.first(), axis.last()),
                               [&axis](std::size_t i) { return 1 / (axis.node(i + 1) - axis.node(i)); });
}

namespace detail {

/// Coordinate of logical node j of an axis, wrapping by the period for periodic axes
/// (node n-1 is the same point as node 0, so the period in nodes is n-1).
struct AxisView {
  const Axis& axis;
  bool periodic;
  std::ptrdiff_t n() const { return static_cast<std::ptrdiff_t>(axis.size()); }
  std::size_t wrap(std::ptrdiff_t j) const {
    if (!periodic) return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(j, 0, n() - 1));
    const std::ptrdiff_t p = n() - 1;
    return static_cast<std::size_t>(((j % p) + p) % p);
  }
  double coord(std::ptrdiff_t j) const {
    if (!periodic) return axis.node(wrap(j));
    // Not wrap(j): on a periodic axis wrap(n-1) is node 0, whose coordinate is a period off.
    if (j >= 0 && j < n()) return axis.node(static_cast<std::size_t>(j));
    const std::ptrdiff_t p = n() - 1;
    const double period = axis.last() - axis.first();
    const std::ptrdiff_t turns = (j >= 0) ? j / p : -((-j + p - 1) / p);
    return axis.node(static_cast<std::size_t>(j - turns * p)) + double(turns) * period;
  }
};

/// Slope at logical node i as weights on nodes (i-1, i, i+1), or one-sided at the ends.
/// Returns the first logical node of the three and writes the weights.
inline std::ptrdiff_t slope_weights(const AxisView& v, std::ptrdiff_t i, double (&c)[3]) {
  std::ptrdiff_t a = i - 1;
  if (!v.periodic) a = std::clamp<std::ptrdiff_t>(a, 0, v.n() - 3);
  const double x0 = v.coord(a), x1 = v.coord(a + 1), x2 = v.coord(a + 2);
  const double xi = v.coord(i);
  // Derivative at xi of the quadratic through (x0, x1, x2): Lagrange basis derivatives.
  c[0] = ((xi - x1) + (xi - x2)) / ((x0 - x1) * (x0 - x2));
  c[1] = ((xi - x0) + (xi - x2)) / ((x1 - x0) * (x1 - x2));
  c[2] = ((xi - x0) + (xi - x1)) / ((x2 - x0) * (x2 - x1));
  return a;
}

}  // namespace detail

/// Cubic Hermite stencil at x; falls back to linear weights on an axis of two nodes.
inline Stencil<4> cubic_stencil(const Axis& axis, double x, bool periodic) {
  Stencil<4> st;
  if (axis.size() < 3) {
    const Stencil<2> lin = linear_stencil(axis, x);
    st.node = {lin.node[0], lin.node[1], lin.node[1], lin.node[1]};
    st.w = {lin.w[0], lin.w[1], 0, 0};
    st.dw = {lin.dw[0], lin.dw[1], 0, 0};
    return st;
  }
  const detail::AxisView v{axis, periodic};
  x = std::clamp(x, axis.first(), axis.last());
  const auto i = static_cast<std::ptrdiff_t>(axis.cell(x));
  const double h = axis.node(i + 1) - axis.node(i);
  const double s = (x - axis.node(i)) / h;
  const double s2 = s * s, s3 = s2 * s;
  // Hermite basis and its derivative in s.
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s,
               d11 = 3 * s2 - 2 * s;

  // Logical nodes base .. base+3 hold every contribution.
  std::ptrdiff_t base = i - 1;
  if (!periodic) base = std::clamp<std::ptrdiff_t>(base, 0, std::max<std::ptrdiff_t>(v.n() - 4, 0));
  auto add = [&](std::ptrdiff_t j, double w, double dw) {
    const auto slot = static_cast<std::size_t>(j - base);
    st.w[slot] += w;
    st.dw[slot] += dw / h;
  };
  add(i, h00, d00);
  add(i + 1, h01, d01);
  double c[3];
  std::ptrdiff_t a = detail::slope_weights(v, i, c);
  for (int k = 0; k < 3; ++k) add(a + k, h * h10 * c[k], h * d10 * c[k]);
  a = detail::slope_weights(v, i + 1, c);
  for (int k = 0; k < 3; ++k) add(a + k, h * h11 * c[k], h * d11 * c[k]);
  for (int k = 0; k < 4; ++k) st.node[k] = v.wrap(base + k);
  return st;
}

/// Interpolates C interleaved components (`values[node * C + c]`, double or float; the
/// arithmetic is in double) with per-axis stencils, each corner's term added by a fused
/// multiply-add (one rounding instead of two, and half the instructions).
/// Writes `value[C]` and, when `grad` is not null, `grad[c * D + axis]` = d value_c / d x_axis.
/// Nested loops over the axes (x innermost, as the nodes are stored) with the products of
/// the other axes' weights hoisted out, so the compiler unrolls them for a fixed width.
template <int D, int W, int C, class T>
void interpolate(const Grid<D>& grid, const T* values, const std::array<Stencil<W>, D>& st,
                 double* value, double* grad) {
  static_assert(D >= 1 && D <= 3, "interpolate: 1, 2 or 3 dimensions");
  for (int c = 0; c < C; ++c) value[c] = 0;
  if (grad)
    for (int k = 0; k < C * D; ++k) grad[k] = 0;
  const std::size_t nx = grid.shape(0);
  const std::size_t ny = D > 1 ? grid.shape(1) : 1;
  constexpr int WY = D > 1 ? W : 1, WZ = D > 2 ? W : 1;
  for (int k = 0; k < WZ; ++k) {
    const double wz = D > 2 ? st[D > 2 ? 2 : 0].w[k] : 1.0, dwz = D > 2 ? st[D > 2 ? 2 : 0].dw[k] : 0.0;
    const std::size_t kz = D > 2 ? st[D > 2 ? 2 : 0].node[k] : 0;
    for (int j = 0; j < WY; ++j) {
      const double wy = D > 1 ? st[D > 1 ? 1 : 0].w[j] : 1.0, dwy = D > 1 ? st[D > 1 ? 1 : 0].dw[j] : 0.0;
      const std::size_t jy = D > 1 ? st[D > 1 ? 1 : 0].node[j] : 0;
      const double wyz = wy * wz;
      const std::size_t row = (jy + ny * kz) * nx;
      for (int i = 0; i < W; ++i) {
        const T* f = values + (row + st[0].node[i]) * C;
        const double w = st[0].w[i] * wyz;
        for (int c = 0; c < C; ++c) value[c] = std::fma(w, double(f[c]), value[c]);
        if (grad) {
          const double gx = st[0].dw[i] * wyz;
          const double gy = st[0].w[i] * dwy * wz;
          const double gz = st[0].w[i] * wy * dwz;
          for (int c = 0; c < C; ++c) {
            grad[c * D + 0] = std::fma(gx, double(f[c]), grad[c * D + 0]);
            if constexpr (D > 1) grad[c * D + 1] = std::fma(gy, double(f[c]), grad[c * D + 1]);
            if constexpr (D > 2) grad[c * D + 2] = std::fma(gz, double(f[c]), grad[c * D + 2]);
          }
        }
      }
    }
  }
}

/// With linear stencils: the D interleaved components (`values[node * D + c]`) and the
/// diagonal of their Jacobian, `diag[a]` = d value_a / d x_a, which is all a divergence
/// needs. Each entry is computed with the arithmetic of interpolate<D, 2, D>, in the same
/// order, so it has the same bits; the off-diagonal entries are skipped (half of the
/// products), the two nodes of an x stencil are taken as adjacent, as linear_stencil makes
/// them, and the sums stay in registers (the outputs could alias the values for all the
/// compiler knows).
template <int D, class T>
inline void linear_value_and_diagonal(const Grid<D>& grid, const T* values, const std::array<Stencil<2>, D>& st,
                                      double* value, double* diag) {
  static_assert(D >= 1 && D <= 3, "linear_value_and_diagonal: 1, 2 or 3 dimensions");
  std::array<double, D> v{}, g{};
  const std::size_t nx = grid.shape(0);
  const std::size_t ny = D > 1 ? grid.shape(1) : 1;
  constexpr int WY = D > 1 ? 2 : 1, WZ = D > 2 ? 2 : 1;
  for (int k = 0; k < WZ; ++k) {
    const double wz = D > 2 ? st[D > 2 ? 2 : 0].w[k] : 1.0, dwz = D > 2 ? st[D > 2 ? 2 : 0].dw[k] : 0.0;
    const std::size_t kz = D > 2 ? st[D > 2 ? 2 : 0].node[k] : 0;
    for (int j = 0; j < WY; ++j) {
      const double wy = D > 1 ? st[D > 1 ? 1 : 0].w[j] : 1.0, dwy = D > 1 ? st[D > 1 ? 1 : 0].dw[j] : 0.0;
      const std::size_t jy = D > 1 ? st[D > 1 ? 1 : 0].node[j] : 0;
      const double wyz = wy * wz;
      const T* row = values + ((jy + ny * kz) * nx + st[0].node[0]) * D;
      for (int i = 0; i < 2; ++i) {
        const T* f = row + i * D;
        const double w = st[0].w[i] * wyz;
        for (int c = 0; c < D; ++c) v[c] = std::fma(w, double(f[c]), v[c]);
        g[0] = std::fma(st[0].dw[i] * wyz, double(f[0]), g[0]);
        if constexpr (D > 1) g[1] = std::fma(st[0].w[i] * dwy * wz, double(f[1]), g[1]);
        if constexpr (D > 2) g[2] = std::fma(st[0].w[i] * wy * dwz, double(f[2]), g[2]);
      }
    }
  }
  for (int c = 0; c < D; ++c) value[c] = v[c], diag[c] = g[c];
}

}  // namespace partrans
