#pragma once
// The particle store: structure of arrays, one entry per particle, no per-particle objects.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "partrans/core/field/velocity_field.hpp"

namespace partrans {

/// Particles of a tracer. For particle p:
///   position[a][p]   coordinate a                                   (length)
///   nominal_volume[p] v_p, its share of the lattice it was made on   (length^D)
///   log_volume[p]    ln V_p, V_p the current volume; starts at ln v_p
///   concentration[p] c_p, the carried concentration                  (tracer per length^D)
///   weight[p]        Gamma_p, the mass; c_p v_p at creation           (tracer)
///   id[p]            unique label, stable across removal and sorting
/// Every array has the same length; the order of particles is part of the state (sums over
/// particles are taken in this order so results do not depend on the thread count).
template <int D>
struct ParticleStore {
  std::array<std::vector<double>, D> position;
  std::vector<double> nominal_volume;
  std::vector<double> log_volume;
  std::vector<double> concentration;
  std::vector<double> weight;
  std::vector<std::uint64_t> id;
  std::uint64_t next_id = 0;

  std::size_t size() const { return weight.size(); }
  bool empty() const { return weight.empty(); }

  void reserve(std::size_t n) {
    for (auto& x : position) x.reserve(n);
    nominal_volume.reserve(n);
    log_volume.reserve(n);
    concentration.reserve(n);
    weight.reserve(n);
    id.reserve(n);
  }

  /// Appends a particle of volume `volume` carrying concentration `c` (weight c * volume).
  void add(const Vec<D>& x, double volume, double c) {
    for (int a = 0; a < D; ++a) position[a].push_back(x[a]);
    nominal_volume.push_back(volume);
    log_volume.push_back(std::log(volume));
    concentration.push_back(c);
    weight.push_back(c * volume);
    id.push_back(next_id++);
  }

  Vec<D> point(std::size_t p) const {
    Vec<D> x;
    for (int a = 0; a < D; ++a) x[a] = position[a][p];
    return x;
  }
  double volume(std::size_t p) const { return std::exp(log_volume[p]); }

  ConstPoints<D> positions() const {
    ConstPoints<D> v;
    for (int a = 0; a < D; ++a) v.axis[a] = position[a].data();
    v.size = size();
    return v;
  }

  /// Keeps the particles for which keep[p] is true, in their order.
  void compact(const std::vector<char>& keep) {
    std::size_t out = 0;
    for (std::size_t p = 0; p < size(); ++p) {
      if (!keep[p]) continue;
      if (out != p) {
        for (auto& x : position) x[out] = x[p];
        nominal_volume[out] = nominal_volume[p];
        log_volume[out] = log_volume[p];
        concentration[out] = concentration[p];
        weight[out] = weight[p];
        id[out] = id[p];
      }
      ++out;
    }
    for (auto& x : position) x.resize(out);
    nominal_volume.resize(out);
    log_volume.resize(out);
    concentration.resize(out);
    weight.resize(out);
    id.resize(out);
  }
};

}  // namespace partrans
