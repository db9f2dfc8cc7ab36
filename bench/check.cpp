// partrans_bench_check: small reference results that the peer scripts (bench/peers/) compare
// with before they are timed, so that both sides compute the same thing.
//
//   partrans_bench_check advect PER_AXIS FIELD_NODES STEPS DT OUT
//     Particles on the PER_AXIS^3 lattice of the periodic ABC domain, STEPS RK4 steps of DT in
//     the ABC flow sampled on FIELD_NODES^3 nodes, trilinear (as Rk4GridTrilinear in
//     bench_advection.cpp). Writes one line per particle: x y z.
//
//   partrans_bench_check reconstruct PER_AXIS OUTPUT_NODES KERNEL METHOD OUT
//     Particles as in bench_reconstruction.cpp (lattice over [0, 2 pi]^3, eps = 1.5 h, no
//     periodic images), KERNEL m4 | wendland_c2, METHOD plain | rsf. Writes one line per
//     output node (x fastest): x y z concentration.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/integrate/integrator.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/sources/seeding.hpp"

using namespace partrans;

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

std::unique_ptr<std::FILE, FileCloser> open_out(const char* path) {
  std::FILE* f = std::fopen(path, "w");
  if (!f) {
    std::fprintf(stderr, "partrans_bench_check: cannot write %s\n", path);
    std::exit(1);
  }
  return std::unique_ptr<std::FILE, FileCloser>(f);
}

ParticleStore<3> lattice(std::size_t per_axis, const Box<3>& box) {
  ParticleStore<3> p;
  seed_lattice<3>(p, box, box.extent(0) / double(per_axis), [](const Vec<3>& x) {
    return 1 + 0.5 * std::sin(x[0]) * std::sin(x[1]) * std::sin(x[2]);
  });
  return p;
}

int advect(std::size_t per_axis, std::size_t nodes, std::size_t steps, double dt, const char* out) {
  const ABCFlow abc(1, std::sqrt(2.0 / 3.0), std::sqrt(1.0 / 3.0));
  const Grid<3> grid = Grid<3>::uniform(abc.domain(), {nodes, nodes, nodes});
  const GridVelocityField<3> field(grid, sample_on_grid<3>(abc, grid, {0.0}), Interpolation::linear, {true, true, true});
  auto particles = lattice(per_axis, abc.domain());
  Integrator<3> rk4(TimeScheme::rk4);
  for (std::size_t s = 0; s < steps; ++s) rk4.step(field, particles, dt * double(s), dt);
  auto f = open_out(out);
  for (std::size_t p = 0; p < particles.size(); ++p)
    std::fprintf(f.get(), "%.17g %.17g %.17g\n", particles.position[0][p], particles.position[1][p],
                 particles.position[2][p]);
  return 0;
}

int reconstruct_grid(std::size_t per_axis, std::size_t nodes, const std::string& kernel, const std::string& method,
                     const char* out) {
  const ABCFlow abc(1, 1, 1);  // only for its domain, [0, 2 pi]^3
  const Box<3> box = abc.domain();
  const auto particles = lattice(per_axis, box);
  const Grid<3> grid = Grid<3>::uniform(box, {nodes, nodes, nodes});
  ReconstructionOptions<3> opt;
  // Names from the core's tables: a name not in them is refused, never taken as a default.
  const auto m = find_choice(method_choices, method);
  const auto k = find_choice(kernel_choices, kernel);
  if (!m || !k) {
    std::fprintf(stderr, "partrans_bench_check: method '%s' or kernel '%s' unknown; methods: %s; kernels: %s\n",
                 method.c_str(), kernel.c_str(), choice_names(method_choices).c_str(),
                 choice_names(kernel_choices).c_str());
    return 2;
  }
  opt.method = *m;
  opt.kernel = *k;
  opt.epsilon = 1.5 * box.extent(0) / double(per_axis);
  const auto r = reconstruct<3>(particles, GridTargets<3>{grid}, opt);
  auto f = open_out(out);
  for (std::size_t i = 0; i < grid.node_count(); ++i) {
    const Vec<3> x = grid.node(i);
    std::fprintf(f.get(), "%.17g %.17g %.17g %.17g\n", x[0], x[1], x[2], r.concentration[i]);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "advect" && argc == 7)
    return advect(std::strtoull(argv[2], nullptr, 10), std::strtoull(argv[3], nullptr, 10),
                  std::strtoull(argv[4], nullptr, 10), std::strtod(argv[5], nullptr), argv[6]);
  if (mode == "reconstruct" && argc == 7)
    return reconstruct_grid(std::strtoull(argv[2], nullptr, 10), std::strtoull(argv[3], nullptr, 10), argv[4],
                            argv[5], argv[6]);
  std::fprintf(stderr,
               "usage: partrans_bench_check advect PER_AXIS FIELD_NODES STEPS DT OUT\n"
               "       partrans_bench_check reconstruct PER_AXIS OUTPUT_NODES m4|wendland_c2 plain|rsf OUT\n");
  return 2;
}
