#pragma once
// Consistent reconstruction of order m = 1 or 2 (moving least squares, docs/method.md §3):
//   c(x) = e_0^T M(x)^-1 b(x),
//   M = sum_p V_p zeta(x - x_p) P(eta_p) P(eta_p)^T,   b = sum_p Gamma_p zeta(x - x_p) P(eta_p),
// with eta_p = (x_p - x) / (support eps) and P the monomials of eta up to degree m. Where the
// data are a polynomial of degree <= m (Gamma_p = c(x_p) V_p), b = M a for its coefficients a
// in this basis and c(x) = a_0: every such polynomial is reproduced exactly, on any particle
// set, as long as M can be inverted. Order 0 is rsf: c = b_0 / M_00.
//
// M is inverted where it is well conditioned only: its reciprocal condition number must be at
// least `min_conditioning` times that of M over a full regular lattice (the kernel's own
// moments). Otherwise (too few neighbours, particles on a line, the edge of the cloud) the
// next lower order is tried, whose M and b are the leading blocks of these, down to order 0.
// M_00 = sum V_p zeta is the density of the other methods; below `floor` the concentration is
// 0, as for rsf, and the order used is -1.
#include <array>
#include <cmath>
#include <cstddef>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "partrans/core/vec.hpp"

namespace partrans {

namespace detail {

/// The number of monomials of degree <= order in D variables.
constexpr int monomial_count(int dimension, int order) {
  return order == 0 ? 1 : order == 1 ? 1 + dimension : 1 + dimension + dimension * (dimension + 1) / 2;
}

/// The monomials up to degree Order: 1, eta_0..eta_{D-1}, then eta_i eta_j for i <= j; those
/// of a lower order come first, so that its moments are a leading block.
template <int D, int Order>
std::array<double, monomial_count(D, Order)> monomials(const Vec<D>& eta) {
  std::array<double, monomial_count(D, Order)> m{};
  m[0] = 1;
  if constexpr (Order >= 1)
    for (int i = 0; i < D; ++i) m[1 + i] = eta[i];
  if constexpr (Order >= 2) {
    int k = 1 + D;
    for (int i = 0; i < D; ++i)
      for (int j = i; j < D; ++j) m[k++] = eta[i] * eta[j];
  }
  return m;
}

}  // namespace detail

/// The value at one target: the concentration, the density M_00 and the order used (-1: the
/// density is below the floor and the concentration is 0).
struct MlsValue {
  double concentration = 0;
  double density = 0;
  int order = -1;
};

/// The sums M (lower triangle, packed by rows) and b at one target, and their solution.
template <int D, int Order>
class MomentSums {
public:
  static constexpr int size = detail::monomial_count(D, Order);

  /// Adds a particle at eta = (x_p - x) / (support eps) with weights a = Gamma_p zeta and
  /// b = V_p zeta.
  void add(const Vec<D>& eta, double a, double b) {
    const auto m = detail::monomials<D, Order>(eta);
    int k = 0;
    for (int i = 0; i < size; ++i) {
      const double bi = b * m[i];
      for (int j = 0; j <= i; ++j) matrix_[k++] += bi * m[j];
      rhs_[i] += a * m[i];
    }
  }

  double density() const { return matrix_[0]; }

  /// The reconstruction, falling back to lower orders where M is not well conditioned:
  /// `reference[o]` is the reciprocal condition number of the order-o matrix over a full
  /// lattice.
  MlsValue solve(double floor, double min_conditioning, const std::array<double, Order + 1>& reference) const {
    MlsValue v;
    v.density = matrix_[0];
    if (!(v.density > floor)) return v;
    if (try_order<Order>(min_conditioning, reference, v)) return v;
    v.concentration = rhs_[0] / v.density;
    v.order = 0;
    return v;
  }

  /// The reciprocal condition number (Eigen's 1-norm estimate) of the order-o block, 0 where
  /// it is not positive definite.
  template <int O>
  double conditioning() const {
    constexpr int n = detail::monomial_count(D, O);
    const Eigen::LLT<Eigen::Matrix<double, n, n>> llt(block<O>());
    return llt.info() == Eigen::Success ? llt.rcond() : 0.0;
  }

private:
  template <int O>
  Eigen::Matrix<double, detail::monomial_count(D, O), detail::monomial_count(D, O)> block() const {
    constexpr int n = detail::monomial_count(D, O);
    Eigen::Matrix<double, n, n> a;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) a(i, j) = a(j, i) = matrix_[i * (i + 1) / 2 + j];
    return a;
  }

  template <int O>
  bool try_order(double min_conditioning, const std::array<double, Order + 1>& reference, MlsValue& v) const {
    if constexpr (O == 0) {
      return false;
    } else {
      constexpr int n = detail::monomial_count(D, O);
      const Eigen::LLT<Eigen::Matrix<double, n, n>> llt(block<O>());
      if (llt.info() == Eigen::Success && llt.rcond() >= min_conditioning * reference[O]) {
        const Eigen::Map<const Eigen::Matrix<double, n, 1>> b(rhs_.data());
        const double c = llt.solve(b)(0);
        if (std::isfinite(c)) {
          v.concentration = c;
          v.order = O;
          return true;
        }
      }
      return try_order<O - 1>(min_conditioning, reference, v);
    }
  }

  std::array<double, size*(size + 1) / 2> matrix_{};
  std::array<double, size> rhs_{};
};

/// The reciprocal condition numbers of the moment matrices of orders 0..Order of kernel K over
/// a full regular lattice (spacing support eps / 8, volumes the lattice cell): the scale for
/// MomentSums::solve's test. They do not depend on eps.
template <int D, class K, int Order>
std::array<double, Order + 1> lattice_conditioning() {
  constexpr int per_side = 8;
  const double eps = 1, h = K::support * eps / per_side;
  double volume = 1;
  for (int d = 0; d < D; ++d) volume *= h;
  MomentSums<D, Order> sums;
  std::array<int, D> i{};
  for (int d = 0; d < D; ++d) i[d] = -per_side;
  for (;;) {
    Vec<D> dx, eta;
    for (int d = 0; d < D; ++d) {
      dx[d] = i[d] * h;
      eta[d] = -dx[d] / (K::support * eps);
    }
    const double w = K::template value<D>(dx, eps);
    if (w != 0) sums.add(eta, 0.0, volume * w);
    int d = 0;
    while (d < D && ++i[d] > per_side) i[d++] = -per_side;
    if (d == D) break;
  }
  std::array<double, Order + 1> r{};
  r[0] = 1;
  [&]<int... O>(std::integer_sequence<int, O...>) { ((r[O + 1] = sums.template conditioning<O + 1>()), ...); }
  (std::make_integer_sequence<int, Order>{});
  return r;
}

}  // namespace partrans
