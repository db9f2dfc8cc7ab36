#pragma once
// The mass ledger of docs/method.md §5. Every change of the tracer mass in the domain is
// booked in one account, with compensated sums, so that
//   initial + injected - outflow - invalid + relax + remesh - in_domain
// closes to round-off at every step.
#include <algorithm>
#include <cmath>
#include <vector>

namespace partrans {

/// Neumaier's compensated sum: error independent of the number of terms to first order.
class CompensatedSum {
public:
  void add(double x) {
    const double t = sum_ + x;
    comp_ += std::abs(sum_) >= std::abs(x) ? (sum_ - t) + x : (x - t) + sum_;
    sum_ = t;
  }
  double value() const { return sum_ + comp_; }

private:
  double sum_ = 0, comp_ = 0;
};

/// Compensated sum of a vector in index order.
inline double compensated_total(const std::vector<double>& v) {
  CompensatedSum s;
  for (double x : v) s.add(x);
  return s.value();
}

struct MassLedger {
  double initial = 0;    ///< mass seeded at t = 0
  CompensatedSum injected;  ///< through inflow patches and releases (release.hpp)
  CompensatedSum outflow;   ///< removed with particles leaving the domain
  CompensatedSum invalid;   ///< removed with particles that reached a region without data
  CompensatedSum relax;     ///< changed by the weight relaxation (docs/method.md §3)
  CompensatedSum remesh;    ///< changed by remeshing
  double in_domain = 0;  ///< sum of the weights of the particles present

  /// initial + injected - outflow - invalid + relax + remesh - in_domain; zero up to round-off.
  double residual() const {
    CompensatedSum s;
    s.add(initial);
    s.add(injected.value());
    s.add(-outflow.value());
    s.add(-invalid.value());
    s.add(relax.value());
    s.add(remesh.value());
    s.add(-in_domain);
    return s.value();
  }
  /// Largest account, the scale for judging the residual.
  double scale() const {
    return std::max({std::abs(initial), std::abs(injected.value()), std::abs(outflow.value()), std::abs(invalid.value()),
                     std::abs(relax.value()), std::abs(remesh.value()), std::abs(in_domain)});
  }
};

}  // namespace partrans
