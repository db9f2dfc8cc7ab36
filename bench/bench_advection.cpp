// Throughput of one RK4 step with volume tracking, in particle-steps per second.
//   build/bin/partrans_bench --benchmark_filter=Rk4
// Particles fill the periodic ABC domain on a lattice; the gridded cases sample the same flow
// on an N^3 grid and interpolate trilinearly, as a measured field would be, with the node
// values stored in double or in float (`precision` 64 or 32).
//
// Particle order: lattice order is the favourable case (neighbouring particles use
// neighbouring nodes). `Shuffled` puts the same particles in a random order, as after a long
// run; `Sorted` shuffles them and then sorts them once by the grid's cells
// (particle_sort.hpp). SortParticlesByCell is the cost of that sort, to set against the
// steps it speeds up. `Rectilinear` is lattice order on a grid whose y axis is stretched,
// where each stage finds the y cell by a search.
//
// Every benchmark reports the counters particles, threads, grid (nodes per axis) and, for
// the gridded ones, precision (bits per stored node value) and field_bytes (the node values'
// cache lines a step must read at least, counted before the timing).
#include <benchmark/benchmark.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/integrate/integrator.hpp"
#include "partrans/core/particles/particle_sort.hpp"
#include "partrans/core/sources/seeding.hpp"

using namespace partrans;

namespace {

const ABCFlow& abc() {
  static const ABCFlow flow(1, std::sqrt(2.0 / 3.0), std::sqrt(1.0 / 3.0));
  return flow;
}

ParticleStore<3> lattice(std::size_t per_axis, const Box<3>& box) {
  ParticleStore<3> p;
  seed_lattice<3>(p, box, box.extent(0) / double(per_axis), [](const Vec<3>&) { return 1.0; });
  return p;
}

/// The same particles in a random order (fixed seed).
ParticleStore<3> shuffled(const ParticleStore<3>& in) {
  std::vector<std::size_t> perm(in.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937_64(12345));
  ParticleStore<3> out = in;
  for (std::size_t k = 0; k < perm.size(); ++k) {
    const std::size_t p = perm[k];
    for (int a = 0; a < 3; ++a) out.position[a][k] = in.position[a][p];
    out.nominal_volume[k] = in.nominal_volume[p];
    out.log_volume[k] = in.log_volume[p];
    out.concentration[k] = in.concentration[p];
    out.weight[k] = in.weight[p];
    out.id[k] = in.id[p];
  }
  return out;
}

/// N^3 nodes over the domain; `stretched`: the y nodes at y_i = L (i / (N - 1))^1.2, a
/// rectilinear axis (spacing growing from 0.4 to 1.2 times the uniform one).
template <class T>
GridVelocityField<3, T> gridded(std::size_t n, bool stretched = false) {
  const Box<3> box = abc().domain();
  Grid<3> grid = Grid<3>::uniform(box, {n, n, n});
  if (stretched) {
    std::vector<double> y(n);
    for (std::size_t i = 0; i < n; ++i)
      y[i] = box.lower[1] + box.extent(1) * std::pow(double(i) / double(n - 1), 1.2);
    grid = Grid<3>({grid.axis(0), Axis::from_nodes(y), grid.axis(2)});
  }
  return GridVelocityField<3, T>(grid, sample_on_grid<3>(abc(), grid, {0.0}), Interpolation::linear,
                                 {true, true, true});
}

/// The bytes of node values a step must bring in at least: the distinct 64-byte lines of the
/// two x corners of the four corner rows of each particle's cell (trilinear stencils, from
/// the particles' positions at the start). A lower bound: later stages move the particles by
/// a few per cent of a cell, and a line evicted before its last use is read again.
template <class T>
double compulsory_field_bytes(const GridVelocityField<3, T>& field, const ParticleStore<3>& particles) {
  const Grid<3>& grid = field.grid();
  const T* values = field.snapshots().front().values.data();
  // Lines of the memory, counted from the one holding the first value (the array need not
  // start on a line).
  const auto line_of = [&](std::size_t value) {
    return reinterpret_cast<std::uintptr_t>(values + value) / 64 - reinterpret_cast<std::uintptr_t>(values) / 64;
  };
  const std::size_t nx = grid.shape(0), ny = grid.shape(1);
  std::vector<bool> touched(line_of(grid.node_count() * 3) + 2, false);
  for (std::size_t p = 0; p < particles.size(); ++p) {
    std::array<std::size_t, 3> cell;
    for (int a = 0; a < 3; ++a) cell[a] = grid.axis(a).cell(particles.position[a][p]);
    for (std::size_t k = 0; k < 2; ++k)
      for (std::size_t j = 0; j < 2; ++j) {
        const std::size_t first = (((cell[2] + k) * ny + cell[1] + j) * nx + cell[0]) * 3;
        touched[line_of(first)] = touched[line_of(first + 5)] = true;
      }
  }
  return 64.0 * static_cast<double>(std::count(touched.begin(), touched.end(), true));
}

void run_steps(benchmark::State& state, const VelocityField<3>& field, ParticleStore<3> particles) {
  Integrator<3> rk4(TimeScheme::rk4);
  double t = 0;
  for (auto _ : state) {
    rk4.step(field, particles, t, 1e-3);
    t += 1e-3;
    benchmark::DoNotOptimize(particles.position[0].data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(particles.size()));
  state.counters["particles"] = static_cast<double>(particles.size());
}

enum class Order { lattice, shuffled, sorted, lattice_on_rectilinear };

/// Arguments: particles per axis, threads, grid nodes per axis, precision (64 or 32).
void grid_trilinear(benchmark::State& state, Order order) {
  const auto per_axis = static_cast<std::size_t>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const auto n = static_cast<std::size_t>(state.range(2));
  const bool single = state.range(3) == 32;
  omp_set_num_threads(threads);
  auto run = [&](const auto& field) {
    ParticleStore<3> particles = lattice(per_axis, field.domain());
    if (order == Order::shuffled || order == Order::sorted) particles = shuffled(particles);
    if (order == Order::sorted) ParticleSorter<3>(field.domain(), field.grid().axis(0).spacing()).sort(particles);
    state.counters["field_bytes"] = compulsory_field_bytes(field, particles);
    run_steps(state, field, std::move(particles));
  };
  const bool stretched = order == Order::lattice_on_rectilinear;
  if (single)
    run(gridded<float>(n, stretched));
  else
    run(gridded<double>(n, stretched));
  state.counters["threads"] = threads;
  state.counters["grid"] = static_cast<double>(n);
  state.counters["precision"] = single ? 32 : 64;
}

void Rk4AnalyticAbc(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(1));
  omp_set_num_threads(threads);
  run_steps(state, abc(), lattice(static_cast<std::size_t>(state.range(0)), abc().domain()));
  state.counters["threads"] = threads;
}

void Rk4GridTrilinear(benchmark::State& state) { grid_trilinear(state, Order::lattice); }
void Rk4GridTrilinearShuffled(benchmark::State& state) { grid_trilinear(state, Order::shuffled); }
void Rk4GridTrilinearSorted(benchmark::State& state) { grid_trilinear(state, Order::sorted); }
void Rk4GridTrilinearRectilinear(benchmark::State& state) { grid_trilinear(state, Order::lattice_on_rectilinear); }

/// Sorting a shuffled store by the cells of an N^3 grid over the domain (each iteration
/// sorts a fresh shuffled copy; the copy is not timed). Arguments: particles per axis,
/// threads, grid nodes per axis.
void SortParticlesByCell(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(1));
  const auto n = static_cast<std::size_t>(state.range(2));
  omp_set_num_threads(threads);
  const Box<3> box = abc().domain();
  const ParticleStore<3> start = shuffled(lattice(static_cast<std::size_t>(state.range(0)), box));
  ParticleSorter<3> sorter(box, box.extent(0) / double(n - 1));
  ParticleStore<3> particles = start;
  sorter.sort(particles);  // scratch space allocated once, as in a run
  for (auto _ : state) {
    state.PauseTiming();
    particles = start;
    state.ResumeTiming();
    sorter.sort(particles);
    benchmark::DoNotOptimize(particles.id.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(start.size()));
  state.counters["particles"] = static_cast<double>(start.size());
  state.counters["threads"] = threads;
  state.counters["grid"] = static_cast<double>(n);
}

/// 46^3 ~ 10^5, 100^3 = 10^6, 215^3 ~ 10^7 particles.
void grid_sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"per_axis", "threads", "grid", "precision"});
  for (int precision : {64, 32})
    for (int per_axis : {46, 100, 215})
      for (int threads : {1, 2}) b->Args({per_axis, threads, 128, precision});
  for (int threads : {1, 2}) b->Args({100, threads, 64, 64});
  // The 10^5 particles again in fields that fit in cache: 32^3 (0.8 MB, the second level),
  // their rate without the field's memory traffic, and 64^3 (6.3 MB, the third level).
  for (int grid : {32, 64})
    for (int threads : {1, 2}) b->Args({46, threads, grid, 64});
}

void order_sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"per_axis", "threads", "grid", "precision"});
  for (int precision : {64, 32})
    for (int threads : {1, 2}) b->Args({100, threads, 128, precision});
}

}  // namespace

BENCHMARK(Rk4AnalyticAbc)
    ->ArgNames({"per_axis", "threads"})->Args({100, 1})->Args({100, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Rk4GridTrilinear)->Apply(grid_sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Rk4GridTrilinearShuffled)->Apply(order_sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Rk4GridTrilinearSorted)->Apply(order_sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Rk4GridTrilinearRectilinear)
    ->ArgNames({"per_axis", "threads", "grid", "precision"})->Args({100, 1, 128, 64})->Args({100, 2, 128, 64})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(SortParticlesByCell)
    ->ArgNames({"per_axis", "threads", "grid"})->Args({100, 1, 128})->Args({100, 2, 128})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
