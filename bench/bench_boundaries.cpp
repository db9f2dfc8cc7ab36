// Cost of the boundary pass of a transport step (apply_boundaries, boundaries.hpp): periodic
// wrap, flags for the particles that left or met a region without data, their weights into
// the ledger, and the compaction of the store that removes them.
//   build/bin/partrans_bench --benchmark_filter=ApplyBoundaries
// Particles on a lattice in the unit cube, periodic along x, walls along y and z; before each
// pass (untimed) 0.7 % of them, every 143rd, are moved past the upper y wall, about the share
// the jet in crossflow loses per step, and the store is restored to its full size.
#include <benchmark/benchmark.h>

#include <omp.h>

#include <cstdint>
#include <vector>

#include "partrans/core/particles/boundaries.hpp"
#include "partrans/core/sources/seeding.hpp"

using namespace partrans;

namespace {

void ApplyBoundaries(benchmark::State& state) {
  const auto per_axis = static_cast<std::size_t>(state.range(0));
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const Box<3> box{{0, 0, 0}, {1, 1, 1}};
  ParticleStore<3> full;
  seed_lattice<3>(full, box, 1.0 / double(per_axis), [](const Vec<3>&) { return 1.0; });
  constexpr std::size_t every = 143;  // 0.7 % leave
  for (std::size_t p = 0; p < full.size(); p += every) full.position[1][p] = 1.5;
  const std::array<bool, 3> periodic{true, false, false};
  ParticleStore<3> particles = full;
  std::vector<char> keep;
  MassLedger ledger;
  std::size_t removed = 0;
  for (auto _ : state) {
    state.PauseTiming();
    particles = full;  // the same sizes again: no allocation
    state.ResumeTiming();
    removed = apply_boundaries<3>(particles, box, periodic, ledger, keep);
    benchmark::DoNotOptimize(particles.position[0].data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(full.size()));
  state.counters["particles"] = static_cast<double>(full.size());
  state.counters["removed"] = static_cast<double>(removed);
  state.counters["threads"] = static_cast<double>(state.range(1));
}

}  // namespace

BENCHMARK(ApplyBoundaries)
    ->ArgNames({"per_axis", "threads"})->Args({100, 1})->Args({100, 2})->Args({215, 1})->Args({215, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
