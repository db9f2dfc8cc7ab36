// The corner-row fetch of the gridded RK4 step on its own: 6 consecutive doubles per lane
// (a row's two x corners, 3 components each) for 8 lanes, turned into 6 vectors of 8, with
// the start of each lane's row near the previous block's as in lattice order.
//   build/bin/partrans_bench --benchmark_filter=CornerRows
// RowsGatherRows is lanes::gather_rows, what the step uses: each lane's first four values in
// one load and the last two as a pair. RowsInPairs is the fetch before it (three pairs per
// lane), and RowsMaskedTranspose the one before that (one masked load of the 6 values per
// lane, then the 8 x 6 transpose in registers, 22 shuffles), kept here only to be timed
// beside it. Fields of 64^3 nodes (6.3 MB of values) and 128^3 (50 MB).
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "partrans/core/detail/lanes.hpp"

namespace {

using partrans::lanes::Index;
using partrans::lanes::Real;

#if defined(__AVX512F__)
std::array<Real, 6> rows_masked_transpose(const double* base, const Index& at) {
  std::array<Real, 8> row, t, u;
  for (int q = 0; q < 8; ++q) {
    const __m512d r = _mm512_maskz_loadu_pd(0x3f, base + at[q]);
    std::memcpy(&row[q], &r, sizeof r);
  }
  for (int q = 0; q < 8; q += 2) {
    t[q] = __builtin_shufflevector(row[q], row[q + 1], 0, 8, 2, 10, 4, 12, 6, 14);
    t[q + 1] = __builtin_shufflevector(row[q], row[q + 1], 1, 9, 3, 11, 5, 13, 7, 15);
  }
  for (int h = 0; h < 8; h += 4)
    for (int r = 0; r < 2; ++r) {
      u[h + r] = __builtin_shufflevector(t[h + r], t[h + r + 2], 0, 1, 8, 9, 4, 5, 12, 13);
      u[h + r + 2] = __builtin_shufflevector(t[h + r], t[h + r + 2], 2, 3, 10, 11, 6, 7, 14, 15);
    }
  std::array<Real, 6> out;
  for (int e = 0; e < 6; ++e) {
    const int k = e % 4;
    out[e] = e < 4 ? __builtin_shufflevector(u[k], u[k + 4], 0, 1, 2, 3, 8, 9, 10, 11)
                   : __builtin_shufflevector(u[k], u[k + 4], 4, 5, 6, 7, 12, 13, 14, 15);
  }
  return out;
}
#endif

template <class Fetch>
void run_rows(benchmark::State& state, Fetch fetch) {
  const auto per_axis = static_cast<std::size_t>(state.range(0));
  const std::size_t nodes = per_axis * per_axis * per_axis;
  std::vector<double> values(nodes * 3);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = 1e-9 * double(i);
  // Row starts 1.25 nodes apart on average, wrapping through the whole field.
  constexpr std::size_t rows = std::size_t(1) << 20;
  std::vector<std::int64_t> start(rows);
  std::mt19937_64 random(1);
  for (std::size_t i = 0; i < rows; ++i)
    start[i] = static_cast<std::int64_t>(((i * 5 / 4 + random() % 2) % (nodes - 2)) * 3);
  for (auto _ : state) {
    Real sum{};
    for (std::size_t i = 0; i < rows; i += partrans::lanes::width) {
      Index at;
      std::memcpy(&at, &start[i], sizeof at);
      const auto f = fetch(values.data(), at);
      for (int e = 0; e < 6; ++e) sum += f[e];
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["lane_rows_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * double(rows), benchmark::Counter::kIsRate);
  state.counters["field_bytes"] = 8.0 * double(values.size());
}

void CornerRowsGatherRows(benchmark::State& state) {
  run_rows(state, [](const double* base, const Index& at) { return partrans::lanes::gather_rows<6>(base, at); });
}
BENCHMARK(CornerRowsGatherRows)->ArgName("per_axis")->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond)->UseRealTime();

#if defined(__AVX512F__) && defined(__AVX512DQ__)
void CornerRowsInPairs(benchmark::State& state) {
  run_rows(state, [](const double* base, const Index& at) {
    std::array<Real, 6> out;
    for (int p = 0; p < 3; ++p) {
      const auto two = partrans::lanes::gather_pair(base + 2 * p, at);
      out[2 * p] = two[0], out[2 * p + 1] = two[1];
    }
    return out;
  });
}
BENCHMARK(CornerRowsInPairs)->ArgName("per_axis")->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

#if defined(__AVX512F__)
void CornerRowsMaskedTranspose(benchmark::State& state) { run_rows(state, rows_masked_transpose); }
BENCHMARK(CornerRowsMaskedTranspose)->ArgName("per_axis")->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

}  // namespace
