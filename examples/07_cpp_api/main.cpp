// 07 — partrans from C++: a sampled swirl, particles, a transport, a reconstruction.
//
//   cpp_api [OUTPUT_DIR]      (default: cpp_api_out; README.md says how to build it)
//
// LeVeque's swirl (u = sin²(πx) sin(2πy) cos(πt/T), T = 1.5) is sampled on a 33 × 33 grid at
// 17 times, as a measured field would be: the sampled field is not divergence-free. A cosine
// bell is seeded on a 100 × 100 lattice of particles, carried by RK4 to t = T, when the flow
// has brought it back, with the weight relaxation of docs/method.md §3 (`relax`), and
// reconstructed with `rsf+relax` onto a 101 × 101 grid. The program writes
// OUTPUT_DIR/concentration.vti (arrays concentration and exact, for ParaView) and prints the
// mass ledger and the error against the exact solution, the initial bell.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "partrans/core/field/grid_field.hpp"
#include "partrans/core/integrate/transport.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/sources/profiles.hpp"
#include "partrans/core/sources/seeding.hpp"
#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/verify/error_norms.hpp"
#include "partrans/io/vtk_writer.hpp"

using namespace partrans;

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "cpp_api_out";
  try {
    // The velocity: the swirl sampled on a grid at 17 times over [0, T], linear in space and time.
    const double period = 1.5;
    const Swirl swirl(period);
    const Grid<2> field_grid = Grid<2>::uniform(swirl.domain(), {33, 33});
    std::vector<double> times;
    for (int k = 0; k <= 16; ++k) times.push_back(period * k / 16);
    const GridVelocityField<2> field(field_grid, sample_on_grid<2>(swirl, field_grid, times), Interpolation::linear, {},
                                     "sampled swirl");

    // The tracer: a cosine bell of radius 0.15 at (0.5, 0.75), one particle per lattice cell.
    const Profile<2> bell{ProfileShape::cosine_bell, {0.5, 0.75}, 0.15, 1.0};
    const double h = 0.01;
    ParticleStore<2> particles;
    seed_lattice<2>(particles, swirl.domain(), h, bell);

    // RK4 (the default scheme) with relaxed weights, to t = T.
    TransportOptions options;
    options.method = Method::relax;
    Transport<2> transport(field, std::move(particles), options);
    const double dt = 0.005;
    const int steps = static_cast<int>(period / dt + 0.5);
    for (int n = 0; n < steps; ++n) transport.step(n * dt, dt);

    // The concentration on a grid, and the exact one (the flow reverses: the initial bell).
    const Grid<2> grid = Grid<2>::uniform(swirl.domain(), {101, 101});
    ReconstructionOptions<2> ropt;
    ropt.method = Method::rsf_relax;
    ropt.kernel = KernelType::m4;
    ropt.epsilon = 1.5 * h;
    const Reconstruction rec = reconstruct<2>(transport.particles(), GridTargets<2>{grid}, ropt);
    std::vector<double> exact(grid.node_count());
    for (std::size_t k = 0; k < grid.node_count(); ++k) exact[k] = bell(grid.node(k));

    std::filesystem::create_directories(out);
    const std::string file = (out / "concentration.vti").string();
    io::write_grid<2>(file, grid, {{"concentration", &rec.concentration, 1}, {"exact", &exact, 1}});

    const MassLedger& ledger = transport.ledger();
    std::printf("%s: %zu particles, %d steps of %g to t = %g\n", field.describe().c_str(), transport.particles().size(),
                steps, dt, period);
    std::printf("mass ledger\n");
    std::printf("  initial    %.12e\n", ledger.initial);
    std::printf("  injected   %.12e\n", ledger.injected.value());
    std::printf("  outflow    %.12e\n", ledger.outflow.value());
    std::printf("  invalid    %.12e\n", ledger.invalid.value());
    std::printf("  relax      %+.12e\n", ledger.relax.value());
    std::printf("  remesh     %+.12e\n", ledger.remesh.value());
    std::printf("  in domain  %.12e\n", ledger.in_domain);
    std::printf("  residual   %+.3e\n", ledger.residual());
    const ErrorNorms e = error_norms(rec.concentration, exact);
    std::printf("rsf+relax against the exact solution: L1 %.3e, L2 %.3e, Linf %.3e, mass %+.2e, peak ratio %.3f\n",
                e.l1, e.l2, e.linf, e.mass_error, e.peak_ratio);
    std::printf("wrote %s\n", file.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cpp_api: %s\n", e.what());
    return 1;
  }
  return 0;
}
