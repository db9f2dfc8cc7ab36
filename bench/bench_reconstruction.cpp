// Cost of one reconstruction (reconstruction.hpp) from particles onto the nodes of a 3D grid.
//   build/bin/partrans_bench --benchmark_filter=Reconstruct
// Particles on a lattice of spacing h filling [0, 2 pi]^3 (100 per axis: 10^6 particles;
// 215 per axis: 9.9 x 10^6), carrying a smooth concentration; output grid of `nodes` per axis
// over the same box (nodes on the faces), epsilon = 1.5 h, no periodic images. Each
// reconstruction goes into the same Reconstruction (reconstruct_into), as the repeated ones of
// a run do (time average, outputs); one untimed reconstruction first allocates its arrays.
// The mls families (10^6 particles only) are left out of `make bench`:
//   build/bin/partrans_bench --benchmark_filter='Reconstruct(RsfM4|Mls1M4|Mls2M4)/per_axis:100/'
//
// Counters:
//   kernel_evals_per_s   particle-node pairs within the kernel's support (|x_i - x_p| < 2 eps)
//                        per second, i.e. the useful work. The pairs are counted exactly, in an
//                        untimed pass over the node boxes the scatter visits (grid_scatter.hpp:
//                        per particle, the rows of its box that meet the support sphere, each
//                        row computed whole): `candidates` are the kernel evaluations the
//                        reconstruction computes, `kernel_evals` the nonzero ones.
//   s_per_reconstruction seconds per reconstruction (the real time per iteration).
#include <benchmark/benchmark.h>

#include <omp.h>

#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "partrans/core/reconstruct/grid_scatter.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/sources/seeding.hpp"

using namespace partrans;

namespace {

const Box<3> box{{0, 0, 0}, {2 * std::numbers::pi, 2 * std::numbers::pi, 2 * std::numbers::pi}};
constexpr double eps_over_h = 1.5;

/// The particle lattice, kept between runs of the same size (seeding 10^7 particles takes a while).
const ParticleStore<3>& lattice(std::size_t per_axis) {
  static std::size_t cached = 0;
  static ParticleStore<3> particles;
  if (cached != per_axis) {
    particles = ParticleStore<3>{};
    seed_lattice<3>(particles, box, box.extent(0) / double(per_axis), [](const Vec<3>& x) {
      return 1 + 0.5 * std::sin(x[0]) * std::sin(x[1]) * std::sin(x[2]);
    });
    cached = per_axis;
  }
  return particles;
}

struct PairCount {
  double candidates = 0, within = 0;
};

/// Candidates and pairs within the support, over the node boxes `scatter_to_grid` visits
/// (same widened reach, same rows). Both kernels measured have support 2 eps, so the count
/// depends only on the sizes.
PairCount count_pairs(const ParticleStore<3>& particles, const Grid<3>& grid, double eps) {
  static std::map<std::pair<std::size_t, std::size_t>, PairCount> cache;
  const auto key = std::make_pair(particles.size(), grid.node_count());
  if (const auto it = cache.find(key); it != cache.end()) return it->second;
  constexpr double support = M4Kernel::support;
  static_assert(WendlandC2Kernel::support == support);
  const double reach = support * eps * (1 + 1e-12);
  const auto n = static_cast<std::ptrdiff_t>(particles.size());
  double candidates = 0, within = 0;
#pragma omp parallel for schedule(dynamic, 4096) reduction(+ : candidates, within)
  for (std::ptrdiff_t p = 0; p < n; ++p) {
    std::array<std::pair<std::ptrdiff_t, std::ptrdiff_t>, 3> nodes_in_reach;
    for (int a = 0; a < 3; ++a) {
      const double x = particles.position[a][p];
      nodes_in_reach[a] = detail::nodes_between(grid.axis(a), x - reach, x + reach);
    }
    for (std::ptrdiff_t k = nodes_in_reach[2].first; k <= nodes_in_reach[2].second; ++k)
      for (std::ptrdiff_t j = nodes_in_reach[1].first; j <= nodes_in_reach[1].second; ++j) {
        const double d1 = grid.axis(1).node(std::size_t(j)) - particles.position[1][p];
        const double d2 = grid.axis(2).node(std::size_t(k)) - particles.position[2][p];
        if (d1 * d1 + d2 * d2 > reach * reach) continue;
        for (std::ptrdiff_t i = nodes_in_reach[0].first; i <= nodes_in_reach[0].second; ++i) {
          const Vec<3> dx{grid.axis(0).node(std::size_t(i)) - particles.position[0][p], d1, d2};
          candidates += 1;
          if (norm(dx) / eps < support) within += 1;  // the kernels' own test for a nonzero value
        }
      }
  }
  return cache[key] = PairCount{candidates, within};
}

void run(benchmark::State& state, Method method, KernelType kernel) {
  const auto per_axis = static_cast<std::size_t>(state.range(0));
  const auto nodes = static_cast<std::size_t>(state.range(1));
  omp_set_num_threads(static_cast<int>(state.range(2)));
  const auto& particles = lattice(per_axis);
  const Grid<3> grid = Grid<3>::uniform(box, {nodes, nodes, nodes});
  ReconstructionOptions<3> opt;
  opt.method = method;
  opt.kernel = kernel;
  opt.epsilon = eps_over_h * box.extent(0) / double(per_axis);
  const PairCount pairs = count_pairs(particles, grid, opt.epsilon);
  Reconstruction r;
  reconstruct_into<3>(particles, GridTargets<3>{grid}, opt, r);
  for (auto _ : state) {
    reconstruct_into<3>(particles, GridTargets<3>{grid}, opt, r);
    benchmark::DoNotOptimize(r.concentration.data());
  }
  using benchmark::Counter;
  const auto iters = static_cast<double>(state.iterations());
  state.counters["kernel_evals_per_s"] = Counter(iters * pairs.within, Counter::kIsRate);
  state.counters["s_per_reconstruction"] = Counter(iters, Counter::kIsRate | Counter::kInvert);
  state.counters["kernel_evals"] = pairs.within;
  state.counters["candidates"] = pairs.candidates;
  state.counters["particles"] = static_cast<double>(particles.size());
  state.counters["nodes"] = static_cast<double>(grid.node_count());
  state.counters["threads"] = static_cast<double>(state.range(2));
  state.counters["eps_over_h"] = eps_over_h;
}

void ReconstructPlainM4(benchmark::State& s) { run(s, Method::plain, KernelType::m4); }
void ReconstructRsfM4(benchmark::State& s) { run(s, Method::rsf, KernelType::m4); }
void ReconstructPlainWendlandC2(benchmark::State& s) { run(s, Method::plain, KernelType::wendland_c2); }
void ReconstructRsfWendlandC2(benchmark::State& s) { run(s, Method::rsf, KernelType::wendland_c2); }
// The consistent orders gather per node and solve a 4x4 or 10x10 system there.
void ReconstructMls1M4(benchmark::State& s) { run(s, Method::mls1, KernelType::m4); }
void ReconstructMls2M4(benchmark::State& s) { run(s, Method::mls2, KernelType::m4); }

/// Particles per axis (100: 10^6, 215: about 10^7), output nodes per axis (128 by default;
/// 32 makes a quick run), threads.
void sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"per_axis", "nodes", "threads"});
  for (int per_axis : {100, 215})
    for (int nodes : {32, 128})
      for (int threads : {1, 2}) b->Args({per_axis, nodes, threads});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

/// The mls sizes: 10^6 particles only (a reconstruction of 10^7 takes tens of seconds).
void mls_sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"per_axis", "nodes", "threads"});
  for (int nodes : {32, 128})
    for (int threads : {1, 2}) b->Args({100, nodes, threads});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

BENCHMARK(ReconstructPlainM4)->Apply(sizes);
BENCHMARK(ReconstructRsfM4)->Apply(sizes);
BENCHMARK(ReconstructPlainWendlandC2)->Apply(sizes);
BENCHMARK(ReconstructRsfWendlandC2)->Apply(sizes);
BENCHMARK(ReconstructMls1M4)->Apply(mls_sizes);
BENCHMARK(ReconstructMls2M4)->Apply(mls_sizes);
