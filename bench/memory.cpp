// partrans_memory: what a large 3D run holds in memory, as JSON on stdout.
//   build/bin/partrans_memory [particles_per_axis=215] [field_nodes=128] [steps=3] [output_nodes=128]
// Seeds particles on a lattice over the periodic ABC domain (215 per axis: 9.9 x 10^6), takes
// `steps` RK4 steps in the ABC flow sampled on a field_nodes^3 grid (trilinear), reconstructs
// once (plain, M4, eps = 1.5 h) onto output_nodes^3 nodes, and reports
//   - the particle store's arrays: capacity bytes of each, and their sum per particle;
//   - the peak resident set size (getrusage ru_maxrss) after each phase: seeding, the
//     gridded field, the steps (integrator scratch), the reconstruction (cell list, output).
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/integrate/integrator.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/sources/seeding.hpp"

using namespace partrans;

namespace {

double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1024.0 * static_cast<double>(u.ru_maxrss);  // kilobytes on Linux
}

template <class V>
double capacity_bytes(const V& v) {
  return static_cast<double>(v.capacity() * sizeof(typename V::value_type));
}

std::size_t arg(int argc, char** argv, int i, std::size_t fallback) {
  return argc > i ? static_cast<std::size_t>(std::strtoull(argv[i], nullptr, 10)) : fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t per_axis = arg(argc, argv, 1, 215), field_nodes = arg(argc, argv, 2, 128),
                    steps = arg(argc, argv, 3, 3), output_nodes = arg(argc, argv, 4, 128);
  std::vector<std::pair<std::string, double>> peaks;
  peaks.emplace_back("start", peak_rss_bytes());

  const ABCFlow abc(1, std::sqrt(2.0 / 3.0), std::sqrt(1.0 / 3.0));
  const Box<3> box = abc.domain();
  const double h = box.extent(0) / double(per_axis);
  ParticleStore<3> particles;
  seed_lattice<3>(particles, box, h, [](const Vec<3>& x) { return 1 + 0.5 * std::sin(x[0]) * std::sin(x[1]); });
  peaks.emplace_back("seeded", peak_rss_bytes());

  const Grid<3> grid = Grid<3>::uniform(box, {field_nodes, field_nodes, field_nodes});
  const GridVelocityField<3> field(grid, sample_on_grid<3>(abc, grid, {0.0}), Interpolation::linear, {true, true, true});
  peaks.emplace_back("field", peak_rss_bytes());

  Integrator<3> rk4(TimeScheme::rk4);
  for (std::size_t s = 0; s < steps; ++s) rk4.step(field, particles, 1e-3 * double(s), 1e-3);
  peaks.emplace_back("steps", peak_rss_bytes());

  ReconstructionOptions<3> opt;
  opt.epsilon = 1.5 * h;
  opt.periodic = {true, true, true};
  opt.period = {box.extent(0), box.extent(1), box.extent(2)};
  const Grid<3> out = Grid<3>::uniform(box, {output_nodes, output_nodes, output_nodes});
  const auto rec = reconstruct<3>(particles, GridTargets<3>{out}, opt);
  peaks.emplace_back("reconstruction", peak_rss_bytes());

  std::vector<std::pair<std::string, double>> arrays;
  for (int a = 0; a < 3; ++a) arrays.emplace_back(fmt::format("position[{}]", a), capacity_bytes(particles.position[a]));
  arrays.emplace_back("nominal_volume", capacity_bytes(particles.nominal_volume));
  arrays.emplace_back("log_volume", capacity_bytes(particles.log_volume));
  arrays.emplace_back("concentration", capacity_bytes(particles.concentration));
  arrays.emplace_back("weight", capacity_bytes(particles.weight));
  arrays.emplace_back("id", capacity_bytes(particles.id));
  // The arrays listed are ParticleStore's members as of writing; say so if it has grown others.
  constexpr std::size_t listed = 8 * sizeof(std::vector<double>) + sizeof(std::uint64_t);
  if (sizeof(ParticleStore<3>) != listed)
    std::fprintf(stderr, "partrans_memory: ParticleStore<3> has members not listed here; update bench/memory.cpp\n");
  double store = 0;
  for (const auto& [name, bytes] : arrays) store += bytes;
  const double n = static_cast<double>(particles.size());

  std::string arrays_json, peaks_json;
  for (const auto& [name, bytes] : arrays)
    arrays_json += fmt::format("{}{{\"name\": \"{}\", \"bytes\": {:.0f}, \"bytes_per_particle\": {:.3f}}}",
                               arrays_json.empty() ? "" : ", ", name, bytes, bytes / n);
  for (const auto& [phase, bytes] : peaks)
    peaks_json += fmt::format("{}\"{}\": {:.0f}", peaks_json.empty() ? "" : ", ", phase, bytes);
  fmt::print("{{\"particles\": {}, \"field_nodes\": {}, \"steps\": {}, \"output_nodes\": {}, "
             "\"store_bytes\": {:.0f}, \"store_bytes_per_particle\": {:.3f}, \"arrays\": [{}], "
             "\"peak_rss_bytes\": {:.0f}, \"peak_rss_after\": {{{}}}, \"checksum\": {:.6g}}}\n",
             particles.size(), field_nodes, steps, output_nodes, store, store / n, arrays_json,
             peaks.back().second, peaks_json, rec.concentration[rec.concentration.size() / 2]);
  return 0;
}
