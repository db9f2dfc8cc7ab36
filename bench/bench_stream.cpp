// Memory bandwidth the machine sustains, as a STREAM-like triad a[i] = b[i] + s c[i] over
// three arrays of 10^7 doubles (80 MB each, far larger than any cache):
//   build/bin/partrans_bench --benchmark_filter=StreamTriad
// Counters: bytes_per_s counts 24 bytes per element (read b and c, write a: the STREAM
// convention); bytes_per_s_write_allocate counts 32, for caches that read a's line before
// writing it (the usual case without non-temporal stores). The figures the particle kernels
// are compared with are the 24-byte ones.
#include <benchmark/benchmark.h>

#include <omp.h>

#include <cstddef>
#include <memory>

namespace {

void StreamTriad(benchmark::State& state) {
  const auto n = static_cast<std::ptrdiff_t>(state.range(0));
  omp_set_num_threads(static_cast<int>(state.range(1)));
  // Uninitialised storage, first touched by the same static schedule as the triad, so each
  // thread's pages sit on its own memory node.
  std::unique_ptr<double[]> a(new double[static_cast<std::size_t>(n)]), b(new double[static_cast<std::size_t>(n)]),
      c(new double[static_cast<std::size_t>(n)]);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) a[i] = 0, b[i] = 1, c[i] = 2;
  const double s = 3;
  for (auto _ : state) {
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
    benchmark::DoNotOptimize(a.get());
    benchmark::ClobberMemory();
  }
  using benchmark::Counter;
  const double elements = static_cast<double>(state.iterations()) * static_cast<double>(n);
  state.counters["bytes_per_s"] = Counter(24 * elements, Counter::kIsRate);
  state.counters["bytes_per_s_write_allocate"] = Counter(32 * elements, Counter::kIsRate);
  state.counters["array_bytes"] = 8.0 * static_cast<double>(n);
  state.counters["threads"] = static_cast<double>(state.range(1));
}

}  // namespace

// Arguments: elements per array, threads.
BENCHMARK(StreamTriad)->ArgNames({"elements", "threads"})
    ->Args({10'000'000, 1})->Args({10'000'000, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
