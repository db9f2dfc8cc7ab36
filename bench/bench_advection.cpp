// Throughput of one RK4 step with volume tracking, in particle-steps per second.
//   build/bin/partrans_bench --benchmark_filter=Rk4
// Particles fill the periodic ABC domain on a lattice; the gridded case samples the same
// flow on a 64^3 (or 128^3) grid and interpolates trilinearly, as a measured field would be.
#include <benchmark/benchmark.h>

#include <omp.h>

#include "partrans/core/analytic_flows.hpp"
#include "partrans/core/grid_field.hpp"
#include "partrans/core/integrator.hpp"
#include "partrans/core/seeding.hpp"

using namespace partrans;

namespace {

ParticleStore<3> lattice(std::size_t per_axis, const Box<3>& box) {
  ParticleStore<3> p;
  seed_lattice<3>(p, box, box.extent(0) / double(per_axis), [](const Vec<3>&) { return 1.0; });
  return p;
}

void run_steps(benchmark::State& state, const VelocityField<3>& field) {
  omp_set_num_threads(static_cast<int>(state.range(1)));
  auto particles = lattice(static_cast<std::size_t>(state.range(0)), field.domain());
  Integrator<3> rk4(TimeScheme::rk4);
  double t = 0;
  for (auto _ : state) {
    rk4.step(field, particles, t, 1e-3);
    t += 1e-3;
    benchmark::DoNotOptimize(particles.position[0].data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(particles.size()));
  state.counters["particles"] = static_cast<double>(particles.size());
  state.counters["threads"] = static_cast<double>(state.range(1));
}

void Rk4AnalyticAbc(benchmark::State& state) {
  const ABCFlow abc(1, std::sqrt(2.0 / 3.0), std::sqrt(1.0 / 3.0));
  run_steps(state, abc);
}

void Rk4GridTrilinear(benchmark::State& state) {
  const ABCFlow abc(1, std::sqrt(2.0 / 3.0), std::sqrt(1.0 / 3.0));
  const auto n = static_cast<std::size_t>(state.range(2));
  const Grid<3> grid = Grid<3>::uniform(abc.domain(), {n, n, n});
  const GridVelocityField<3> field(grid, sample_on_grid<3>(abc, grid, {0.0}), Interpolation::linear, {true, true, true});
  run_steps(state, field);
}

}  // namespace

// Arguments: particles per axis (100 -> 10^6 particles), threads, grid nodes per axis.
BENCHMARK(Rk4AnalyticAbc)->Args({100, 1})->Args({100, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Rk4GridTrilinear)
    ->Args({100, 1, 64})->Args({100, 2, 64})->Args({100, 1, 128})->Args({100, 2, 128})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
