#pragma once
// Reordering the particle store by cell, so that particles close in space are close in the
// arrays. After many steps particles that started as neighbours are scattered through the
// store and every field evaluation and cell-list visit touches cold memory; sorted by the
// cells of a bin grid laid out like the field's nodes (x fastest), a pass over the particles
// sweeps through the field in memory order instead.
//
// Counting sort by bin, stable (store order is kept inside a bin), in a fixed order: the
// result depends on the positions and the previous order only, not on the thread count. Ids
// travel with their particles, so anything keyed by id is unchanged; sums over particles in
// store order (the ledger's total, reconstruction, PSE) change by round-off only.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "partrans/core/error.hpp"
#include "partrans/core/particles/particles.hpp"

namespace partrans {

template <int D>
class ParticleSorter {
public:
  /// Bins of side `spacing` (> 0) over `box`, x fastest; when that would make more than
  /// `max_bins` bins, the side is doubled until it does not (the sorter keeps an offset per
  /// bin).
  static constexpr std::size_t max_bins = std::size_t(1) << 24;

  ParticleSorter(const Box<D>& box, double spacing) : lower_(box.lower) {
    PARTRANS_REQUIRE(spacing > 0 && std::isfinite(spacing), ConfigError,
                     "particle sort: the bin spacing must be positive and finite");
    for (;;) {
      std::size_t bins = 1;
      bool fits = true;
      for (int a = 0; a < D; ++a) {
        // A spacing that divides the extent (a grid's) gives exactly that many bins.
        const double cells = std::ceil(box.extent(a) / spacing * (1 - 1e-12));
        if (!(cells < double(max_bins))) fits = false;
        count_[a] = std::max<std::size_t>(1, fits ? static_cast<std::size_t>(cells) : 1);
        bins *= count_[a];
        if (bins > max_bins) fits = false;
      }
      if (fits) break;
      spacing *= 2;
    }
    spacing_ = spacing;
    inverse_ = 1 / spacing;
    std::size_t bins = 1;
    for (int a = 0; a < D; ++a) bins *= count_[a];
    start_.assign(bins + 1, 0);
  }

  double spacing() const { return spacing_; }
  std::size_t bin_count() const { return start_.size() - 1; }
  std::array<std::size_t, D> bins_per_axis() const { return count_; }

  /// Bin of a point, x fastest; along each axis a coordinate outside the box goes to the
  /// nearest bin, NaN to the first.
  std::size_t bin(const Vec<D>& x) const {
    std::size_t idx = 0;
    for (int a = D - 1; a >= 0; --a) idx = idx * count_[a] + axis_bin(a, x[a]);
    return idx;
  }

  /// Reorders every array of `particles` by bin. Scratch space (a bin, an index and a double
  /// per particle: 20 bytes) is kept here and reused, so sorting no more particles than
  /// before does not allocate.
  void sort(ParticleStore<D>& particles) {
    const std::size_t n = particles.size();
    if (n < 2) return;
    bin_.resize(std::max(bin_.size(), n));
    order_.resize(n);  // no allocation unless n exceeds the capacity of the last id array
    // Bins and their counts, serially: the fill order below must be the store order.
    std::fill(start_.begin(), start_.end(), 0);
    for (std::size_t p = 0; p < n; ++p) {
      Vec<D> x;
      for (int a = 0; a < D; ++a) x[a] = particles.position[a][p];
      bin_[p] = static_cast<std::uint32_t>(bin(x));
      ++start_[bin_[p] + 1];
    }
    for (std::size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
    // order_[k]: the particle that goes to place k. start_[b] advances to the end of bin b.
    for (std::size_t p = 0; p < n; ++p) order_[start_[bin_[p]]++] = p;
    for (auto& x : particles.position) permute(x, n);
    permute(particles.nominal_volume, n);
    permute(particles.log_volume, n);
    permute(particles.concentration, n);
    permute(particles.weight, n);
    // The ids are gathered into the index array itself, which then becomes the id array;
    // the old id array is the next index array.
    const auto np = static_cast<std::ptrdiff_t>(n);
    const std::uint64_t* id = particles.id.data();
    std::uint64_t* order = order_.data();
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < np; ++k) order[k] = id[order[k]];
    order_.swap(particles.id);
  }

private:
  std::size_t axis_bin(int a, double x) const {
    const double s = (x - lower_[a]) * inverse_;
    if (!(s > 0)) return 0;  // also NaN
    return std::min(static_cast<std::size_t>(std::min(s, double(count_[a]))), count_[a] - 1);
  }

  /// v[k] <- v[order_[k]] for the first n entries, through the scratch array (swapped in).
  void permute(std::vector<double>& v, std::size_t n) {
    const auto np = static_cast<std::ptrdiff_t>(n);
    const double* in = v.data();
    const std::uint64_t* order = order_.data();
    scratch_.resize(std::max(scratch_.size(), v.size()));
    double* out = scratch_.data();
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < np; ++k) out[k] = in[order[k]];
    scratch_.resize(v.size());
    v.swap(scratch_);
  }

  Vec<D> lower_{};
  double spacing_ = 1, inverse_ = 1;
  std::array<std::size_t, D> count_{};
  std::vector<std::size_t> start_;   ///< bin_count() + 1 offsets
  std::vector<std::uint32_t> bin_;   ///< per particle, scratch
  std::vector<std::uint64_t> order_; ///< per particle, scratch; becomes the id array
  std::vector<double> scratch_;      ///< per particle, scratch; becomes each double array
};

/// One sort with a sorter made for it (allocates its scratch space; keep a ParticleSorter to
/// sort repeatedly).
template <int D>
void sort_by_cell(ParticleStore<D>& particles, const Box<D>& box, double spacing) {
  ParticleSorter<D>(box, spacing).sort(particles);
}

}  // namespace partrans
