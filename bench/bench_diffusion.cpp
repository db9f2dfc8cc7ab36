// Throughput of one random-walk step, in particle-steps per second.
//   build/bin/partrans_bench --benchmark_filter=RandomWalk
// 10^6 particles on a lattice in the unit cube, periodic along x and with walls along y and
// z, diffusivity and time step such that a step moves a particle by about a tenth of the cube
// (sigma = 0.1), so that the wrap and the reflection are taken now and then. The cost is the
// normals: the counter hash of four uniforms and, per particle, two logarithms, a sine and
// two cosines (glibc's, one lane at a time; diffusion.hpp).
#include <benchmark/benchmark.h>

#include <omp.h>

#include <cstdint>

#include "partrans/core/diffusion/diffusion.hpp"
#include "partrans/core/sources/seeding.hpp"

using namespace partrans;

namespace {

void RandomWalk(benchmark::State& state) {
  const auto per_axis = static_cast<std::size_t>(state.range(0));
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const Box<3> box{{0, 0, 0}, {1, 1, 1}};
  ParticleStore<3> particles;
  seed_lattice<3>(particles, box, 1.0 / double(per_axis), [](const Vec<3>&) { return 1.0; });
  const std::array<bool, 3> periodic{true, false, false};
  const double diffusivity = 0.005, dt = 1.0;  // sigma = sqrt(2 D dt) = 0.1
  std::uint64_t step = 0;
  for (auto _ : state) {
    random_walk<3>(particles, box, periodic, diffusivity, dt, 1, ++step);
    benchmark::DoNotOptimize(particles.position[0].data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(particles.size()));
  state.counters["particles"] = static_cast<double>(particles.size());
  state.counters["threads"] = static_cast<double>(state.range(1));
}

}  // namespace

BENCHMARK(RandomWalk)
    ->ArgNames({"per_axis", "threads"})->Args({100, 1})->Args({100, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
