#pragma once
// Inflow through patches of the domain's faces (docs/method.md §5). Each patch is covered by
// a regular lattice of emission points of spacing h; behind each point a column of particles
// of volume (point area) x h moves in with the normal velocity. The k-th particle of a point
// enters once the column has advanced by (k + 1/2) h, and is placed at the depth it has
// reached, so particles leave the patch on a regular lattice. The injected mass is the sum of
// the emitted weights, and follows the flux integral of c u.n dA within one particle per point.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "partrans/core/choice.hpp"
#include "partrans/core/error.hpp"
#include "partrans/core/integrate/mass_ledger.hpp"
#include "partrans/core/particles/particles.hpp"
#include "partrans/core/field/velocity_field.hpp"

namespace partrans {

enum class PatchShape { face, rectangle, disc };

inline constexpr std::array<Choice<PatchShape>, 3> patch_shape_choices = {{
    {"face", PatchShape::face, "the whole face"},
    {"rectangle", PatchShape::rectangle, "a rectangle of the face: center and size"},
    {"disc", PatchShape::disc, "a disc of the face (a segment in 2D): center and radius"},
}};

/// A patch on face `axis` at the lower (`upper_side` false) or upper end of the domain.
/// Tangential coordinates of `center` and `size` are used; the normal one is ignored.
template <int D>
struct InflowPatch {
  int axis = 0;
  bool upper_side = false;
  PatchShape shape = PatchShape::face;
  Vec<D> center{};
  Vec<D> size{};       ///< full side lengths of a rectangle
  double radius = 0;   ///< of a disc (a segment of half-length radius in 2D)
  double concentration = 0;
  double spacing = 0;  ///< lattice spacing h of the emission points and of the particles
  std::string label;   ///< its name in messages; empty: "inflow[k]", k its place in the list

  bool covers(const Vec<D>& x) const {
    switch (shape) {
      case PatchShape::face: return true;
      case PatchShape::rectangle:
        for (int a = 0; a < D; ++a)
          if (a != axis && std::abs(x[a] - center[a]) > 0.5 * size[a]) return false;
        return true;
      case PatchShape::disc: {
        double r2 = 0;
        for (int a = 0; a < D; ++a)
          if (a != axis) r2 += (x[a] - center[a]) * (x[a] - center[a]);
        return r2 <= radius * radius;
      }
    }
    return false;
  }
};

template <int D>
class Inflow {
public:
  /// Emission points of every patch on `domain`'s faces. A point inside an earlier patch of
  /// the same face is left to that patch (so an ambient fill listed last fills around jets).
  Inflow(const std::vector<InflowPatch<D>>& patches, const Box<D>& domain) {
    for (std::size_t k = 0; k < patches.size(); ++k) {
      const auto& patch = patches[k];
      labels_.push_back(patch.label.empty() ? fmt::format("inflow[{}]", k) : patch.label);
      PARTRANS_REQUIRE(patch.spacing > 0, ConfigError, fmt::format("{}: spacing must be positive", labels_[k]));
      add_patch(patch, k, patches, domain);
    }
  }

  std::size_t point_count() const { return points_.size(); }

  /// Area of the emission points of one patch (its share of the face).
  double patch_area(std::size_t patch) const {
    double a = 0;
    for (const auto& p : points_)
      if (p.patch == patch) a += p.area;
    return a;
  }

  /// Advances the columns from t to t + dt (Simpson's rule in time for the normal velocity)
  /// and appends the particles that entered, booking their mass in `ledger.injected`.
  void emit(const VelocityField<D>& field, double t, double dt, ParticleStore<D>& particles,
            MassLedger& ledger) {
    if (points_.empty()) return;
    const double times[3] = {t, t + 0.5 * dt, t + dt};
    const double simpson[3] = {1.0 / 6, 4.0 / 6, 1.0 / 6};
    for (int s = 0; s < 3; ++s) {
      MutablePoints<D> u;
      for (int a = 0; a < D; ++a) u.axis[a] = velocity_[a].data();
      u.size = points_.size();
      field.evaluate(times[s], positions(), u, divergence_.data());
      for (std::size_t j = 0; j < points_.size(); ++j) {
        const auto& pt = points_[j];
        const double un = pt.normal_sign * velocity_[pt.axis][j];
        advance_[j] = (s == 0 ? 0.0 : advance_[j]) + simpson[s] * dt * un;
      }
    }
    for (std::size_t j = 0; j < points_.size(); ++j) {
      auto& pt = points_[j];
      // A column pushed back out (u.n < 0) empties; nothing re-enters until it refills. The
      // floor is min(column, 0), not 0: right after an emission the column is legitimately
      // negative (down to -h/2), and clamping that to 0 would create mass.
      pt.column = std::max(std::min(pt.column, 0.0), pt.column + advance_[j]);
      // A velocity that fills a column by more than a million spacings in one step (or is not
      // finite) would emit without end: stop with the patch named instead.
      PARTRANS_REQUIRE(pt.column < 1e6 * pt.spacing, InputError,
                       fmt::format("{}: the normal velocity at its point {} carries {:.3g} spacings of fluid "
                                   "into the domain in one step of {}; expected a step that moves it by a few at most",
                                   labels_[pt.patch], fmt::format("({})", fmt::join(pt.x, ", ")), pt.column / pt.spacing,
                                   dt));
      while (pt.column >= (double(pt.emitted) + 0.5) * pt.spacing) {
        const double depth = pt.column - (double(pt.emitted) + 0.5) * pt.spacing;
        Vec<D> x = pt.x;
        x[pt.axis] += pt.normal_sign * depth;
        const double volume = pt.area * pt.spacing;
        particles.add(x, volume, pt.concentration);
        ledger.injected.add(pt.concentration * volume);
        ++pt.emitted;
      }
      // Keep the counters small: only the column beyond the emitted particles matters.
      const double used = double(pt.emitted) * pt.spacing;
      pt.column -= used;
      pt.emitted = 0;
    }
  }

private:
  struct Point {
    Vec<D> x;
    int axis;
    double normal_sign;  ///< +1 on a lower face (inward normal +axis), -1 on an upper face
    double area;
    double spacing;
    double concentration;
    std::size_t patch;
    double column = 0;   ///< length of the column that has entered, minus emitted particles
    std::size_t emitted = 0;
  };

  ConstPoints<D> positions() const {
    ConstPoints<D> v;
    for (int a = 0; a < D; ++a) v.axis[a] = coords_[a].data();
    v.size = points_.size();
    return v;
  }

  void add_patch(const InflowPatch<D>& patch, std::size_t index,
                 const std::vector<InflowPatch<D>>& all, const Box<D>& domain) {
    const int n_axis = patch.axis;
    // Lattice over the face's tangential extent (or the patch's bounding box).
    Box<D> box = domain;
    if (patch.shape == PatchShape::rectangle)
      for (int a = 0; a < D; ++a) {
        box.lower[a] = patch.center[a] - 0.5 * patch.size[a];
        box.upper[a] = patch.center[a] + 0.5 * patch.size[a];
      }
    if (patch.shape == PatchShape::disc)
      for (int a = 0; a < D; ++a) {
        box.lower[a] = patch.center[a] - patch.radius;
        box.upper[a] = patch.center[a] + patch.radius;
      }
    std::array<std::size_t, D> n{};
    Vec<D> h{};
    std::size_t total = 1;
    double cell_area = 1;
    for (int a = 0; a < D; ++a) {
      if (a == n_axis) {
        n[a] = 1;
        continue;
      }
      PARTRANS_REQUIRE(box.extent(a) > 0, ConfigError,
                       fmt::format("{}: the patch has no extent along {} (a rectangle's size must be positive)",
                                   labels_[index], axis_name(a)));
      PARTRANS_REQUIRE(box.lower[a] >= domain.lower[a] - 1e-12 && box.upper[a] <= domain.upper[a] + 1e-12,
                       ConfigError,
                       fmt::format("{}: patch extends beyond the domain face along {}", labels_[index], axis_name(a)));
      // A spacing wider than the patch puts a single point on it: almost certainly not what
      // was meant.
      PARTRANS_REQUIRE(patch.spacing <= box.extent(a) * (1 + 1e-12), ConfigError,
                       fmt::format("{}: spacing {} is larger than the patch ({:.6g} along {})", labels_[index],
                                   patch.spacing, box.extent(a), axis_name(a)));
      n[a] = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(box.extent(a) / patch.spacing)));
      h[a] = box.extent(a) / double(n[a]);
      total *= n[a];
      cell_area *= h[a];
    }
    const std::size_t first = points_.size();
    bool overlapped = false;  // some of this patch's points belong to an earlier patch
    for (std::size_t k = 0; k < total; ++k) {
      std::size_t rest = k;
      Vec<D> x{};
      for (int a = 0; a < D; ++a) {
        if (a == n_axis) {
          x[a] = patch.upper_side ? domain.upper[a] : domain.lower[a];
          continue;
        }
        x[a] = box.lower[a] + (double(rest % n[a]) + 0.5) * h[a];
        rest /= n[a];
      }
      if (!patch.covers(x)) continue;
      bool taken = false;
      for (std::size_t e = 0; e < index; ++e)
        if (all[e].axis == n_axis && all[e].upper_side == patch.upper_side && all[e].covers(x)) taken = true;
      if (taken) {
        overlapped = true;
        continue;
      }
      points_.push_back({x, n_axis, patch.upper_side ? -1.0 : 1.0, cell_area, patch.spacing,
                         patch.concentration, index});
    }
    PARTRANS_REQUIRE(points_.size() > first, ConfigError,
                     fmt::format("{}: the patch holds no emission point at spacing {}{}", labels_[index], patch.spacing,
                                 overlapped ? " (the patches listed before it cover it)" : ""));
    // A disc's lattice misses its exact area by the staircase error: scale the point areas
    // so the patch area is exact, and with it the flux of a uniform inflow.
    if (patch.shape == PatchShape::disc && !overlapped) {
      const double exact = D == 2 ? 2 * patch.radius
                           : D == 3 ? std::numbers::pi * patch.radius * patch.radius : 1.0;
      double lattice = 0;
      for (std::size_t j = first; j < points_.size(); ++j) lattice += points_[j].area;
      for (std::size_t j = first; j < points_.size(); ++j) points_[j].area *= exact / lattice;
    }
    for (int a = 0; a < D; ++a) {
      coords_[a].resize(points_.size());
      velocity_[a].resize(points_.size());
      for (std::size_t j = 0; j < points_.size(); ++j) coords_[a][j] = points_[j].x[a];
    }
    divergence_.resize(points_.size());
    advance_.resize(points_.size());
  }

  std::vector<Point> points_;
  std::vector<std::string> labels_;  ///< per patch, for messages
  std::array<std::vector<double>, D> coords_, velocity_;
  std::vector<double> divergence_, advance_;
};

}  // namespace partrans
