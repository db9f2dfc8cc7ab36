// Uses each installed library and checks what it computes: a kernel value (partrans::core),
// the projection of a pure gradient field, which leaves no divergence (partrans::projection),
// and a .vti written and read back (partrans::io). Exit status 0 when all agree.
// Usage: fp [FOLDER]   (FOLDER, default ".": where the .vti is written)
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "partrans/core/grid/grid.hpp"
#include "partrans/core/kernels/kernels.hpp"
#if FP_PROJECTION
#include "partrans/core/correct/projection.hpp"
#endif
#if FP_IO
#include "partrans/io/velocity_reader.hpp"
#include "partrans/io/vtk_writer.hpp"
#endif

namespace {

int failures = 0;

void check(bool ok, const std::string& what) {
  std::printf("fp: %s %s\n", ok ? "ok    " : "FAILED", what.c_str());
  if (!ok) ++failures;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace partrans;
  try {
    check(M4Kernel::profile(0.0) == 1.0, "core: the M4' kernel is 1 at q = 0");

    // u = (x, 2 y) on [0, 1] x [0, 0.5]: the gradient of x^2 / 2 + y^2, divergence 3.
    const Grid<2> grid = Grid<2>::uniform(Box<2>{{0, 0}, {1, 0.5}}, {17, 9});
    std::vector<double> u(grid.node_count() * 2);
    for (std::size_t k = 0; k < grid.node_count(); ++k) {
      const Vec<2> x = grid.node(k);
      u[2 * k] = x[0];
      u[2 * k + 1] = 2 * x[1];
    }
#if FP_PROJECTION
    const GridVelocityField<2> field(grid, {Snapshot{0.0, u}}, Interpolation::linear);
    std::vector<ProjectionReport<2>> reports;
    const GridVelocityField<2> projected = project(field, &reports);
    check(reports.size() == 1 && projected.snapshots().size() == 1, "projection: one report per snapshot");
    check(std::abs(reports.at(0).divergence_max_before - 3) < 1e-9, "projection: divergence 3 before");
    check(reports.at(0).divergence_max_after < 1e-10, "projection: no divergence after");
#endif
#if FP_IO
    const std::filesystem::path folder = argc > 1 ? argv[1] : ".";
    const std::string path = (folder / "fp_field.vti").string();
    io::write_grid<2>(path, grid, {{"U", &u, 2}});
    const auto back = io::read_velocity_file<2>(path, io::ReadOptions{});
    check(back.size() == 1, "io: one snapshot read back");
    check(back.at(0).grid.node_count() == grid.node_count(), "io: the grid read back");
    check(back.at(0).values == u, "io: the values read back, bit for bit");
#else
    (void)argc, (void)argv;
#endif
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fp: %s\n", e.what());
    return 1;
  }
  return failures == 0 ? 0 : 1;
}
