#pragma once
// Releases of tracer inside the domain (docs/method.md §5): at a point, in a box or in a
// sphere, at a rate (tracer per time) that follows a schedule, or holding a concentration.
//
// A rate release adds its amount over a step, A = integral of the rate over [t, t + dt], to
// the particles already there (the tracer is released into the fluid; no fluid is added), in
// proportion to w_p = V_p zeta_sigma(x_p - x_s) for a point (M4, sigma its `width`) and to
// w_p = V_p inside a box or a sphere: Gamma_p += A w_p / sum_q w_q, and c_p += that over V_p.
// The amount goes exactly into the particles and is booked as injected; where no particle is
// in reach, nothing is released and the step reports the amount left unreleased. A
// concentration release sets c_p = c and Gamma_p = c V_p for the particles inside while it is
// active, and books the change. Sums are in store order: the same bits for any thread count.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "partrans/core/choice.hpp"
#include "partrans/core/error.hpp"
#include "partrans/core/integrate/mass_ledger.hpp"
#include "partrans/core/kernels/kernels.hpp"
#include "partrans/core/particles/particles.hpp"

namespace partrans {

enum class ReleaseShape { point, box, sphere };

inline constexpr std::array<Choice<ReleaseShape>, 3> release_shape_choices = {{
    {"point", ReleaseShape::point, "at a point, spread over the particles within 2 width of it (M4)"},
    {"box", ReleaseShape::box, "uniformly over the particles in a box: center and size"},
    {"sphere", ReleaseShape::sphere, "uniformly over the particles in a sphere (a disc in 2D): center and radius"},
}};

/// A piecewise-constant rate: rates[k] from times[k] to times[k + 1], rates.back() from
/// times.back() on, 0 before times.front(). A start and stop time are {start, stop}, {rate, 0}.
struct ReleaseSchedule {
  std::vector<double> times{0.0};
  std::vector<double> rates{0.0};

  static ReleaseSchedule between(double start, double stop, double rate) {
    return ReleaseSchedule{{start, stop}, {rate, 0.0}};
  }
  /// `rate` from `start` on, without end.
  static ReleaseSchedule from(double start, double rate) { return ReleaseSchedule{{start}, {rate}}; }

  /// Checks the schedule; `what` names it in messages.
  void check(const std::string& what) const {
    PARTRANS_REQUIRE(!times.empty() && times.size() == rates.size(), ConfigError,
                     what + ": the schedule needs as many rates as times, at least one");
    for (std::size_t k = 0; k < times.size(); ++k) {
      PARTRANS_REQUIRE(std::isfinite(times[k]), ConfigError, what + ": schedule times must be finite");
      PARTRANS_REQUIRE(std::isfinite(rates[k]) && rates[k] >= 0, ConfigError, what + ": rates must be finite and >= 0");
      PARTRANS_REQUIRE(k == 0 || times[k] > times[k - 1], ConfigError, what + ": schedule times must increase");
    }
  }

  double rate_at(double t) const {
    if (t < times.front()) return 0;
    const auto k = std::size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
    return rates[k];
  }

  /// The integral of the rate over [t0, t1], exact for the piecewise-constant rate.
  double amount(double t0, double t1) const {
    double a = 0;
    for (std::size_t k = 0; k < times.size(); ++k) {
      const double lo = std::max(t0, times[k]);
      const double hi = std::min(t1, k + 1 < times.size() ? times[k + 1] : t1);
      if (hi > lo) a += rates[k] * (hi - lo);
    }
    return a;
  }

  /// Whether the rate is positive somewhere in [t0, t1).
  bool active(double t0, double t1) const {
    for (std::size_t k = 0; k < times.size(); ++k) {
      const double hi = k + 1 < times.size() ? times[k + 1] : INFINITY;
      if (rates[k] > 0 && times[k] < t1 && hi > t0) return true;
    }
    return false;
  }
};

template <int D>
struct Release {
  ReleaseShape shape = ReleaseShape::point;
  Vec<D> center{};
  Vec<D> size{};      ///< box: full side lengths
  double radius = 0;  ///< sphere: radius; point: the width sigma of its spread (> 0)
  /// A rate release: tracer per time (per unit length in 2D) on this schedule. For a
  /// concentration release, the rates only say when it is active (> 0).
  ReleaseSchedule schedule;
  bool holds_concentration = false;  ///< a concentration release
  double concentration = 0;
  std::string label;  ///< its name in messages

  /// Whether x is inside a box or sphere; a point's reach is 2 sigma.
  bool reaches(const Vec<D>& x) const {
    switch (shape) {
      case ReleaseShape::point: return norm(x - center) < M4Kernel::support * radius;
      case ReleaseShape::box:
        for (int a = 0; a < D; ++a)
          if (std::abs(x[a] - center[a]) > 0.5 * size[a]) return false;
        return true;
      case ReleaseShape::sphere: return norm(x - center) <= radius;
    }
    return false;
  }

  /// The share weight of a particle at x with current volume v (0 outside).
  double share(const Vec<D>& x, double v) const {
    if (shape == ReleaseShape::point) return v * M4Kernel::value<D>(x - center, radius);
    return reaches(x) ? v : 0.0;
  }

  void check() const {
    PARTRANS_REQUIRE(shape == ReleaseShape::box || (radius > 0 && std::isfinite(radius)), ConfigError,
                     label + ": the radius (width of a point) must be positive");
    if (shape == ReleaseShape::box)
      for (int a = 0; a < D; ++a)
        PARTRANS_REQUIRE(size[a] > 0 && std::isfinite(size[a]), ConfigError, label + ": size must be positive");
    for (int a = 0; a < D; ++a)
      PARTRANS_REQUIRE(std::isfinite(center[a]), ConfigError, label + ": center must be finite");
    PARTRANS_REQUIRE(!holds_concentration || (std::isfinite(concentration) && concentration >= 0), ConfigError,
                     label + ": concentration must be finite and >= 0");
    schedule.check(label);
  }
};

/// What the releases did over one step: the mass added (booked as injected) and the amount
/// a rate release could not place, with the first release that left some.
struct ReleaseReport {
  double released = 0;
  double unreleased = 0;
  std::string first_unreleased;
};

/// Applies every release over [t, t + dt] to `particles`, booking the change in `ledger`.
template <int D>
ReleaseReport apply_releases(const std::vector<Release<D>>& releases, double t, double dt, ParticleStore<D>& particles,
                             MassLedger& ledger) {
  ReleaseReport report;
  for (const auto& r : releases) {
    if (!r.schedule.active(t, t + dt)) continue;
    if (r.holds_concentration) {
      CompensatedSum change;
      for (std::size_t p = 0; p < particles.size(); ++p) {
        if (!r.reaches(particles.point(p))) continue;
        const double target = r.concentration * particles.volume(p);
        change.add(target - particles.weight[p]);
        particles.weight[p] = target;
        particles.concentration[p] = r.concentration;
      }
      ledger.injected.add(change.value());
      report.released += change.value();
      continue;
    }
    const double amount = r.schedule.amount(t, t + dt);
    if (amount == 0) continue;
    CompensatedSum total;
    for (std::size_t p = 0; p < particles.size(); ++p) total.add(r.share(particles.point(p), particles.volume(p)));
    const double sum = total.value();
    if (!(sum > 0)) {
      if (report.unreleased == 0) report.first_unreleased = r.label;
      report.unreleased += amount;
      continue;
    }
    CompensatedSum added;
    for (std::size_t p = 0; p < particles.size(); ++p) {
      const double w = r.share(particles.point(p), particles.volume(p));
      if (w == 0) continue;
      const double dm = amount * (w / sum);
      particles.weight[p] += dm;
      particles.concentration[p] += dm / particles.volume(p);
      added.add(dm);
    }
    ledger.injected.add(added.value());
    report.released += added.value();
  }
  return report;
}

}  // namespace partrans
