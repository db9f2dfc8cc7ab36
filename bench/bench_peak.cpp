// The arithmetic rate the cores sustain on vectors of doubles, for scale beside the kernels'
// flop rates (as the STREAM triad is for their bytes):
//   build/bin/partrans_bench --benchmark_filter=PeakArithmetic
// Each thread runs independent chains of vector operations on values held in registers, with
// enough chains side by side to cover each operation's latency, so that only the issue rate
// of the floating-point units limits it. `fused:0` multiplies in half the chains and adds in
// the other half, the operations partrans's kernels are built from (they are compiled with
// -ffp-contract=off, so that no product and sum are fused and the bits stay those of the
// reference build); `fused:1` runs fused multiply-adds (2 flops each; only where the target
// has them), the rate usually quoted as a processor's peak, which the kernels cannot reach
// by construction.
// Counter flops_per_s: floating-point operations per second over all threads.
#include <benchmark/benchmark.h>

#include <omp.h>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include <cstdint>

#include "partrans/core/detail/lanes.hpp"
#include "vector_chains.hpp"

namespace {

using partrans::bench::Chains;
using partrans::bench::chains;
using partrans::lanes::Real;
constexpr std::int64_t rounds = 1 << 16;

/// A multiply in half the chains, an add in the other half, started from seed + c.
double separate_chains(double seed) {
  Chains v = partrans::bench::start_chains(seed);
  partrans::bench::multiply_add_rounds(v, rounds);
  return partrans::bench::total(v);
}

#if defined(__AVX512F__) || defined(__FMA__)
/// v * m + a, rounded once (one vector instruction; compilers do not vectorise std::fma
/// lane by lane reliably).
inline Real fused_multiply_add(const Real& v, const Real& m, const Real& a) {
#if defined(__AVX512F__)
  static_assert(partrans::lanes::width == 8);
  return reinterpret_cast<Real>(_mm512_fmadd_pd(reinterpret_cast<__m512d>(v), reinterpret_cast<__m512d>(m),
                                                reinterpret_cast<__m512d>(a)));
#else
  static_assert(partrans::lanes::width == 4);
  return reinterpret_cast<Real>(_mm256_fmadd_pd(reinterpret_cast<__m256d>(v), reinterpret_cast<__m256d>(m),
                                                reinterpret_cast<__m256d>(a)));
#endif
}

/// A fused multiply-add in every chain, started from seed + c.
double fused_chains(double seed) {
  const Real factor = partrans::lanes::splat(0.999999), increment = partrans::lanes::splat(1e-9);
  Chains v = partrans::bench::start_chains(seed);
  for (std::int64_t r = 0; r < rounds; ++r) {
#pragma GCC unroll 16
    for (int c = 0; c < chains; ++c) v[c] = fused_multiply_add(v[c], factor, increment);
    partrans::bench::keep_in_registers(v);
  }
  return partrans::bench::total(v);
}
constexpr bool has_fused = true;
#else
double fused_chains(double) { return 0; }
constexpr bool has_fused = false;  // the target has no fused multiply-add on vectors
#endif

/// Arguments: threads, fused (0: separate multiplies and adds, 1: fused multiply-adds).
void PeakArithmetic(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const bool fused = state.range(1) != 0;
  omp_set_num_threads(threads);
  double sink = 0;
  for (auto _ : state) {
#pragma omp parallel reduction(+ : sink)
    sink += fused ? fused_chains(omp_get_thread_num()) : separate_chains(omp_get_thread_num());
    benchmark::DoNotOptimize(sink);
  }
  const double ops = static_cast<double>(state.iterations()) * threads * static_cast<double>(rounds) * chains *
                     partrans::lanes::width;
  state.counters["flops_per_s"] = benchmark::Counter(fused ? 2 * ops : ops, benchmark::Counter::kIsRate);
  state.counters["threads"] = threads;
  state.counters["fused"] = fused ? 1 : 0;
  state.counters["lanes"] = partrans::lanes::width;
}

}  // namespace

void peak_arguments(benchmark::internal::Benchmark* b) {
  b->ArgNames({"threads", "fused"});
  for (int fused : {0, 1})
    if (fused == 0 || has_fused)
      for (int threads : {1, 2}) b->Args({threads, fused});
}

BENCHMARK(PeakArithmetic)->Apply(peak_arguments)->Unit(benchmark::kMillisecond)->UseRealTime();
