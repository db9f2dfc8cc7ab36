#pragma once
// Divergence errors added to a field on purpose, reproducibly, to measure what each
// correction fixes (docs/method.md §6, case 5):
//   - GradientPerturbation: u_h = u + a g(t) grad(phi) with a known phi (analytic, so its
//     divergence a g lap(phi) is known exactly);
//   - add_noise: Gaussian noise of a given size relative to each snapshot's RMS speed,
//     seeded, optionally smoothed by a moving average over a window of nodes, as PIV
//     interrogation windows do.
// Sampling on a coarse grid, the third kind, is sample_on_grid (grid_field.hpp). The centred
// interrogation window, the vector spacing and the lost vectors of a synthetic PIV
// measurement are in synthetic_measurement.hpp.
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include <fmt/format.h>

#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/field/velocity_field.hpp"

namespace partrans {

/// u + a g(t) grad(phi) with phi(x) = (L / m pi) prod_a cos(m pi (x_a - lower_a) / L_a), L the
/// geometric mean of the domain's extents and m the mode. grad(phi) has peak magnitude
/// about 1 and no normal component on the domain's faces, so `amplitude` is the
/// perturbation's peak speed and no tracer is pushed through a wall. Its divergence is
///   a g(t) lap(phi) = -a g(t) (m pi)^2 sum_a (1 / L_a^2) phi,
/// so a higher mode gives more divergence for the same displacement of trajectories (the
/// small-scale divergence error of measured fields).
/// `time_factor` g(t) lets the error follow a time-reversing flow (g = 1: steady). The base
/// field is borrowed and must outlive this one.
template <int D>
class GradientPerturbation : public VelocityField<D> {
public:
  GradientPerturbation(const VelocityField<D>& base, double amplitude, int mode = 1,
                       std::function<double(double)> time_factor = [](double) { return 1.0; })
      : base_(base), amplitude_(amplitude), mode_(mode), time_factor_(std::move(time_factor)) {
    PARTRANS_REQUIRE(mode >= 1, ConfigError, "GradientPerturbation: the mode must be at least 1");
    const Box<D> box = base.domain();
    double volume = 1;
    for (int a = 0; a < D; ++a) volume *= box.extent(a);
    scale_ = std::pow(volume, 1.0 / D) / (mode * std::numbers::pi);
  }

  Box<D> domain() const override { return base_.domain(); }
  std::array<bool, D> periodic() const override { return base_.periodic(); }
  std::string describe() const override {
    return fmt::format("{} + {} grad(phi) perturbation of mode {}", base_.describe(), amplitude_, mode_);
  }

  /// phi at x (the potential of the perturbation, without a and g).
  double potential(const Vec<D>& x) const {
    double p = scale_;
    for (int a = 0; a < D; ++a) p *= std::cos(phase(x, a));
    return p;
  }

  void evaluate(double t, ConstPoints<D> x, MutablePoints<D> u, double* div) const override {
    base_.evaluate(t, x, u, div);
    const double ag = amplitude_ * time_factor_(t);
    if (ag == 0) return;
    const auto n = static_cast<std::ptrdiff_t>(x.size);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t p = 0; p < n; ++p) {
      Vec<D> xp, g;
      for (int a = 0; a < D; ++a) xp[a] = x.axis[a][p];
      double lap;
      gradient(xp, g, lap);
      for (int a = 0; a < D; ++a) u.axis[a][p] += ag * g[a];
      div[p] += ag * lap;
    }
  }

  void sample(double t, const Vec<D>& x, Vec<D>& u, std::array<double, D * D>& grad) const override {
    base_.sample(t, x, u, grad);
    const double ag = amplitude_ * time_factor_(t);
    const Box<D> box = base_.domain();
    double c[D], s[D], k[D];
    for (int a = 0; a < D; ++a) {
      k[a] = mode_ * std::numbers::pi / box.extent(a);
      c[a] = std::cos(phase(x, a));
      s[a] = std::sin(phase(x, a));
    }
    // Hessian of phi: d2/dxa dxb.
    for (int a = 0; a < D; ++a) {
      double ga = -scale_ * k[a] * s[a];
      for (int b = 0; b < D; ++b)
        if (b != a) ga *= c[b];
      u[a] += ag * ga;
      for (int b = 0; b < D; ++b) {
        double h = scale_;
        for (int e = 0; e < D; ++e) {
          if (a == b) h *= e == a ? -k[a] * k[a] * c[a] : c[e];
          else h *= e == a ? -k[a] * s[a] : e == b ? -k[b] * s[b] : c[e];
        }
        grad[a * D + b] += ag * h;
      }
    }
  }

private:
  double phase(const Vec<D>& x, int a) const {
    const Box<D> box = base_.domain();
    return mode_ * std::numbers::pi * (x[a] - box.lower[a]) / box.extent(a);
  }
  void gradient(const Vec<D>& x, Vec<D>& g, double& lap) const {
    const Box<D> box = base_.domain();
    double c[D], s[D], k2 = 0;
    for (int a = 0; a < D; ++a) {
      c[a] = std::cos(phase(x, a));
      s[a] = std::sin(phase(x, a));
      const double k = mode_ * std::numbers::pi / box.extent(a);
      k2 += k * k;
    }
    double prod = scale_;
    for (int a = 0; a < D; ++a) prod *= c[a];
    lap = -k2 * prod;
    for (int a = 0; a < D; ++a) {
      double ga = -scale_ * (mode_ * std::numbers::pi / box.extent(a)) * s[a];
      for (int b = 0; b < D; ++b)
        if (b != a) ga *= c[b];
      g[a] = ga;
    }
  }

  const VelocityField<D>& base_;
  double amplitude_;
  int mode_;
  std::function<double(double)> time_factor_;
  double scale_ = 1;
};

/// Adds to every snapshot Gaussian noise of standard deviation `relative` times the
/// snapshot's RMS speed, per component and node, from a generator seeded with `seed` and
/// the snapshot index (reproducible on one platform). Then, if `window` > 1, replaces each
/// value by its moving average over `window` nodes along each axis (truncated at the
/// faces), as the interrogation windows of PIV average the true field and the noise.
template <int D>
void add_noise(const Grid<D>& grid, std::vector<Snapshot>& snapshots, double relative, std::uint64_t seed,
               std::size_t window = 1) {
  const std::size_t nodes = grid.node_count();
  for (std::size_t s = 0; s < snapshots.size(); ++s) {
    auto& v = snapshots[s].values;
    double sum2 = 0;
    for (double x : v) sum2 += x * x;
    const double rms_speed = std::sqrt(sum2 / double(nodes));
    std::mt19937_64 rng(seed + 0x9e3779b97f4a7c15ull * (s + 1));
    std::normal_distribution<double> normal(0.0, 1.0);
    for (double& x : v) x += relative * rms_speed * normal(rng);
    if (window <= 1) continue;
    // Separable moving average, one axis at a time.
    std::vector<double> out(v.size());
    const auto half_lo = static_cast<std::ptrdiff_t>((window - 1) / 2);
    const auto half_hi = static_cast<std::ptrdiff_t>(window / 2);
    for (int a = 0; a < D; ++a) {
      std::size_t stride = 1;
      for (int b = 0; b < a; ++b) stride *= grid.shape(b);
      const auto n = static_cast<std::ptrdiff_t>(grid.shape(a));
      for (std::size_t node = 0; node < nodes; ++node) {
        const auto i = static_cast<std::ptrdiff_t>((node / stride) % grid.shape(a));
        const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(0, i - half_lo), hi = std::min(n - 1, i + half_hi);
        for (int c = 0; c < D; ++c) {
          double acc = 0;
          for (std::ptrdiff_t j = lo; j <= hi; ++j)
            acc += v[(node + (j - i) * static_cast<std::ptrdiff_t>(stride)) * D + c];
          out[node * D + c] = acc / double(hi - lo + 1);
        }
      }
      v.swap(out);
    }
  }
}

}  // namespace partrans
