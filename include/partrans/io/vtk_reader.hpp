#pragma once
// Reading gridded data from VTK XML files through the VTK library: ImageData (.vti) and
// RectilinearGrid (.vtr). A file whose third axis has a single node is a 2D grid.
#include <string>
#include <utility>
#include <vector>

#include "partrans/core/grid.hpp"

namespace partrans::io {

/// Point data of one array on a structured grid: `values[node * components + c]`.
template <int D>
struct GridData {
  Grid<D> grid;
  std::vector<double> values;
  int components = 0;
};

/// Number of dimensions of the grid in a .vti or .vtr file: 2 when the z axis has a single
/// node, else 3. Throws IoError naming the file when it cannot be read.
int vtk_grid_dimension(const std::string& path);

/// Reads point array `array` of a .vti or .vtr file onto a D-dimensional grid. `components`
/// is what the caller needs: D for a velocity (a 3-component array is accepted in 2D, its
/// third component dropped) or 1 for a scalar. Throws IoError naming the file and, when the
/// array is missing, listing the arrays present.
template <int D>
GridData<D> read_vtk_grid(const std::string& path, const std::string& array, int components);

/// Names of the point arrays of a .vti or .vtr file with their component counts.
std::vector<std::pair<std::string, int>> vtk_point_arrays(const std::string& path);

}  // namespace partrans::io
