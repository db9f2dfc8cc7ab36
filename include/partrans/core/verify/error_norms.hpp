#pragma once
// Errors of a reconstructed concentration against the exact one on the same nodes
// (docs/method.md §6), each relative to the exact solution's own norm.
#include <algorithm>
#include <cmath>
#include <vector>

#include "partrans/core/error.hpp"

namespace partrans {

struct ErrorNorms {
  double l1 = 0;          ///< sum |c - e| / sum |e|
  double l2 = 0;          ///< sqrt(sum (c - e)^2 / sum e^2)
  double linf = 0;        ///< max |c - e| / max |e|
  double mass_error = 0;  ///< (sum c - sum e) / sum e: the mass on the grid, relative
  double peak_ratio = 0;  ///< max c / max e
};

/// Norms over the nodes of a uniform grid (equal weights). Throws if the sizes differ or the
/// exact solution is zero everywhere.
inline ErrorNorms error_norms(const std::vector<double>& c, const std::vector<double>& exact) {
  PARTRANS_REQUIRE(c.size() == exact.size() && !c.empty(), InputError, "error_norms: sizes differ or are zero");
  double d1 = 0, d2 = 0, dmax = 0, e1 = 0, e2 = 0, emax = 0, mc = 0, me = 0, cmax = -INFINITY;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double d = c[i] - exact[i];
    d1 += std::abs(d), d2 += d * d, dmax = std::max(dmax, std::abs(d));
    e1 += std::abs(exact[i]), e2 += exact[i] * exact[i], emax = std::max(emax, std::abs(exact[i]));
    mc += c[i], me += exact[i], cmax = std::max(cmax, c[i]);
  }
  PARTRANS_REQUIRE(emax > 0, InputError, "error_norms: the exact solution is zero everywhere");
  return {d1 / e1, std::sqrt(d2 / e2), dmax / emax, (mc - me) / me, cmax / emax};
}

}  // namespace partrans
