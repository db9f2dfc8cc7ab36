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

#include <array>
#include <cstdint>

#include "partrans/core/lanes.hpp"

namespace {

using partrans::lanes::Real;
constexpr int chains = 16;  // 2 units x 4 cycles latency x 2 kinds of operation, with room
constexpr std::int64_t rounds = 1 << 16;

/// An empty instruction that claims to change every chain, so that the compiler keeps them
/// in registers and cannot fold the rounds together ("v": any vector register, x86 only;
/// elsewhere the chains go through memory, which understates the rate).
inline void keep_in_registers(std::array<Real, chains>& v) {
#if defined(__x86_64__) || defined(__i386__)
  asm volatile("" : "+v"(v[0]), "+v"(v[1]), "+v"(v[2]), "+v"(v[3]), "+v"(v[4]), "+v"(v[5]), "+v"(v[6]), "+v"(v[7]));
  asm volatile("" : "+v"(v[8]), "+v"(v[9]), "+v"(v[10]), "+v"(v[11]), "+v"(v[12]), "+v"(v[13]), "+v"(v[14]),
               "+v"(v[15]));
#else
  benchmark::DoNotOptimize(v);
#endif
}

/// The sum of every lane of every chain (the chains are indexed by constants only, so that
/// the compiler can keep them in registers).
inline double total(const std::array<Real, chains>& v) {
  Real sum{};
#pragma GCC unroll 16
  for (int c = 0; c < chains; ++c) sum += v[c];
  double s = 0;
  for (int q = 0; q < partrans::lanes::width; ++q) s += sum[q];
  return s;
}

/// The chains, started from seed + c, after `rounds` applications of round(v); the values
/// stay finite and normal through all of them (multiplies by a number just below 1, adds of a
/// small one).
template <class Round>
double run_chains(double seed, Round round) {
  std::array<Real, chains> v;
#pragma GCC unroll 16
  for (int c = 0; c < chains; ++c) v[c] = partrans::lanes::splat(seed + c);
  for (std::int64_t r = 0; r < rounds; ++r) {
    round(v);
    keep_in_registers(v);
  }
  return total(v);
}
const Real factor = partrans::lanes::splat(0.999999), increment = partrans::lanes::splat(1e-9);

/// A multiply in half the chains, an add in the other half.
double separate_chains(double seed) {
  return run_chains(seed, [](std::array<Real, chains>& v) {
#pragma GCC unroll 16
    for (int c = 0; c < chains; c += 2) {
      v[c] = v[c] * factor;
      v[c + 1] = v[c + 1] + increment;
    }
  });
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

/// A fused multiply-add in every chain.
double fused_chains(double seed) {
  return run_chains(seed, [](std::array<Real, chains>& v) {
#pragma GCC unroll 16
    for (int c = 0; c < chains; ++c) v[c] = fused_multiply_add(v[c], factor, increment);
  });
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
