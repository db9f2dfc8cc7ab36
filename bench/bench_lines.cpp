// How fast a core gets cache lines from scattered addresses of an array larger than the
// caches, and whether that fetching overlaps with arithmetic: the bound for few particles in
// a large gridded field, whose corner rows each need lines of their own from main memory
// (the STREAM triad is the bound for lines read in order):
//   build/bin/partrans_bench --benchmark_filter='ScatteredLines|LinesBesideArithmetic'
// The array is a std::vector<double> of 64 MiB, allocated as a gridded field's values are
// (same page size). Every read takes one double from a line chosen at random beforehand, and
// the line `ahead` reads later is asked for with a prefetch, as the advection step asks for
// the next tile's corner rows.
//   ScatteredLines: reads only, on 1 or 2 threads (each its own lines).
//     Counters: lines_per_s, bytes_per_s (64 per line), over all threads.
//   LinesBesideArithmetic: one thread; items of 4 line reads and a fixed amount of
//     independent vector arithmetic (multiplies and adds in registers, as in PeakArithmetic:
//     vector_chains.hpp),
//     with mode 0: the arithmetic alone, 1: the reads alone, 2: both in the same loop.
//     Counter ns_per_item. When fetching overlaps fully with arithmetic, mode 2 takes as long
//     as the longer of modes 0 and 1; when not at all, as long as their sum.
#include <benchmark/benchmark.h>

#include <omp.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "partrans/core/detail/lanes.hpp"
#include "vector_chains.hpp"

namespace {

constexpr std::size_t array_doubles = std::size_t{8} << 20;  // 64 MiB
constexpr std::size_t doubles_per_line = 8;
constexpr std::size_t lines_in_array = array_doubles / doubles_per_line;
constexpr std::ptrdiff_t ahead = 64;  // reads between a line's prefetch and its read

const std::vector<double>& shared_array() {
  static const std::vector<double> a = [] {
    std::vector<double> v(array_doubles);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = 1e-9 * static_cast<double>(i % 1024);
    return v;
  }();
  return a;
}

/// `count` line indices, uniform over the array (xorshift64*, seeded per stream).
std::vector<std::uint32_t> random_lines(std::size_t count, std::uint64_t seed) {
  std::vector<std::uint32_t> lines(count);
  std::uint64_t s = 0x9E3779B97F4A7C15ULL * (seed + 1);
  for (auto& line : lines) {
    s ^= s >> 12, s ^= s << 25, s ^= s >> 27;
    line = static_cast<std::uint32_t>(((s * 0x2545F4914F6CDD1DULL) >> 32) % lines_in_array);
  }
  return lines;
}

/// The sum of the first double of each line, each prefetched `ahead` reads before.
double read_lines(const double* a, const std::vector<std::uint32_t>& lines) {
  const auto n = static_cast<std::ptrdiff_t>(lines.size());
  std::array<double, 4> sum{};
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    if (k + ahead < n) __builtin_prefetch(a + std::size_t{lines[k + ahead]} * doubles_per_line, 0, 3);
    sum[k % 4] += a[std::size_t{lines[k]} * doubles_per_line];
  }
  return sum[0] + sum[1] + sum[2] + sum[3];
}

void ScatteredLines(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  constexpr std::size_t reads_per_thread = std::size_t{1} << 21;
  const double* a = shared_array().data();
  std::vector<std::vector<std::uint32_t>> lines;
  for (int t = 0; t < threads; ++t) lines.push_back(random_lines(reads_per_thread, static_cast<std::uint64_t>(t)));
  omp_set_num_threads(threads);
  double sink = 0;
  for (auto _ : state) {
#pragma omp parallel reduction(+ : sink)
    sink += read_lines(a, lines[static_cast<std::size_t>(omp_get_thread_num())]);
    benchmark::DoNotOptimize(sink);
  }
  const double reads = static_cast<double>(state.iterations()) * threads * static_cast<double>(reads_per_thread);
  state.counters["lines_per_s"] = benchmark::Counter(reads, benchmark::Counter::kIsRate);
  state.counters["bytes_per_s"] = benchmark::Counter(64 * reads, benchmark::Counter::kIsRate);
  state.counters["array_bytes"] = 8.0 * static_cast<double>(array_doubles);
  state.counters["threads"] = threads;
}

using partrans::bench::Chains;
using partrans::bench::chains;
constexpr int rounds_per_item = 32;  // 512 vector operations: about twice the 4 reads' time here
constexpr int lines_per_item = 4;

/// Items of `lines_per_item` reads (when `reads`) and `rounds_per_item` rounds of the chains
/// (when `arithmetic`). The reads do not feed the chains, so nothing but the processor stops
/// the two from running at the same time.
double items(const double* a, const std::vector<std::uint32_t>& lines, bool reads, bool arithmetic) {
  Chains v = partrans::bench::start_chains(1.0);
  const auto n = static_cast<std::ptrdiff_t>(lines.size()) / lines_per_item;
  double sum = 0;
  for (std::ptrdiff_t item = 0; item < n; ++item) {
    if (reads) {
      const std::uint32_t* line = lines.data() + item * lines_per_item;
      if (item + ahead / lines_per_item < n)
        for (int l = 0; l < lines_per_item; ++l)
          __builtin_prefetch(a + std::size_t{line[ahead + l]} * doubles_per_line, 0, 3);
      for (int l = 0; l < lines_per_item; ++l) sum += a[std::size_t{line[l]} * doubles_per_line];
    }
    if (arithmetic) partrans::bench::multiply_add_rounds(v, rounds_per_item);
  }
  return sum + partrans::bench::total(v);
}

void LinesBesideArithmetic(benchmark::State& state) {
  const int mode = static_cast<int>(state.range(0));
  constexpr std::size_t item_count = std::size_t{1} << 18;
  const double* a = shared_array().data();
  const std::vector<std::uint32_t> lines = random_lines(item_count * lines_per_item, 7);
  omp_set_num_threads(1);
  double sink = 0;
  for (auto _ : state) {
    sink += items(a, lines, mode != 0, mode != 1);
    benchmark::DoNotOptimize(sink);
  }
  state.counters["ns_per_item"] = benchmark::Counter(
      1e-9 * static_cast<double>(item_count) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["mode"] = mode;
  state.counters["lines_per_item"] = lines_per_item;
  state.counters["flops_per_item"] = double(rounds_per_item) * chains * partrans::lanes::width;
  state.counters["array_bytes"] = 8.0 * static_cast<double>(array_doubles);
}

}  // namespace

BENCHMARK(ScatteredLines)->ArgNames({"threads"})->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
// Modes 0, 1, 2 one after the other, so that they meet the machine in the same state.
BENCHMARK(LinesBesideArithmetic)->ArgNames({"mode"})->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)
    ->UseRealTime();
