#pragma once
// Independent chains of vector multiplies and adds held in registers, for the benchmarks that
// time arithmetic alone (bench_peak.cpp) or beside memory reads (bench_lines.cpp). With
// enough chains side by side to cover each operation's latency, only the issue rate of the
// floating-point units limits them.
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>

#include "partrans/core/detail/lanes.hpp"

namespace partrans::bench {

using partrans::lanes::Real;
inline constexpr int chains = 16;  // 2 units x 4 cycles latency x 2 kinds of operation, with room
using Chains = std::array<Real, chains>;

/// An empty instruction that claims to change every chain, so that the compiler keeps them
/// in registers and cannot fold the rounds together ("v": any vector register, x86 only;
/// elsewhere the chains go through memory, which understates the rate).
inline void keep_in_registers(Chains& v) {
#if defined(__x86_64__) || defined(__i386__)
  asm volatile("" : "+v"(v[0]), "+v"(v[1]), "+v"(v[2]), "+v"(v[3]), "+v"(v[4]), "+v"(v[5]), "+v"(v[6]), "+v"(v[7]));
  asm volatile("" : "+v"(v[8]), "+v"(v[9]), "+v"(v[10]), "+v"(v[11]), "+v"(v[12]), "+v"(v[13]), "+v"(v[14]),
               "+v"(v[15]));
#else
  benchmark::DoNotOptimize(v);
#endif
}

/// Chain c started from seed + c.
inline Chains start_chains(double seed) {
  Chains v;
#pragma GCC unroll 16
  for (int c = 0; c < chains; ++c) v[c] = partrans::lanes::splat(seed + c);
  return v;
}

/// `rounds` rounds of a multiply in half the chains and an add in the other half, on a copy
/// that the compiler keeps in registers (written back once, not after every round). The
/// values stay finite and normal through any number of rounds (multiplies by a number just
/// below 1, adds of a small one).
[[gnu::always_inline]] inline void multiply_add_rounds(Chains& chains_in_memory, std::int64_t rounds) {
  const Real factor = partrans::lanes::splat(0.999999), increment = partrans::lanes::splat(1e-9);
  Chains v = chains_in_memory;
  for (std::int64_t r = 0; r < rounds; ++r) {
#pragma GCC unroll 16
    for (int c = 0; c < chains; c += 2) {
      v[c] = v[c] * factor;
      v[c + 1] = v[c + 1] + increment;
    }
    keep_in_registers(v);
  }
  chains_in_memory = v;
}

/// The sum of every lane of every chain (the chains are indexed by constants only, so that
/// the compiler can keep them in registers).
inline double total(const Chains& v) {
  Real sum{};
#pragma GCC unroll 16
  for (int c = 0; c < chains; ++c) sum += v[c];
  double s = 0;
  for (int q = 0; q < partrans::lanes::width; ++q) s += sum[q];
  return s;
}

}  // namespace partrans::bench
