#pragma once
// Reading gridded data from VTK XML files through the VTK library: ImageData (.vti) and
// RectilinearGrid (.vtr), chosen by the extension. A file whose third axis has a single node
// is a 2D grid. Every failure is an IoError whose message starts with the path: the file
// cannot be opened, has another extension, or is not a valid file of its kind (VTK's own
// messages are captured into the IoError, not printed). A file that does not end with
// </VTKFile> is refused as truncated, also where VTK would read it without complaint.
// ImageData must be axis-aligned (identity Direction). Each call opens and reads the file
// anew and keeps no state between calls.
#include <string>
#include <utility>
#include <vector>

#include "partrans/core/grid/grid.hpp"
#include "partrans/io/field_metadata.hpp"

namespace partrans::io {

/// Point data of one array on a structured grid: `values[node * components + c]`.
template <int D>
struct GridData {
  Grid<D> grid;
  std::vector<double> values;
  int components = 0;
};

/// Number of dimensions of the grid in a .vti or .vtr file: 2 when the z axis has a single
/// node, else 3. Reads only the XML header. Throws IoError naming the file when it cannot be
/// read.
int vtk_grid_dimension(const std::string& path);

/// What a .vti or .vtr file holds, without its point data: for ImageData the XML header only
/// (WholeExtent, Origin, Spacing, Direction and the declared point arrays with their
/// NumberOfComponents), for RectilinearGrid the header and the three coordinate arrays.
/// `dimension` 0 takes the file's (2 when the z axis has a single node), 2 or 3 describes the
/// grid read_vtk_grid<D> would read. format "vti" or "vtr"; one snapshot, no times or units.
/// Throws the IoError read_vtk_grid would throw for the header and grid (not for the arrays).
FieldMetadata vtk_grid_metadata(const std::string& path, int dimension = 0);

/// Reads point array `array` of a .vti or .vtr file onto a D-dimensional grid. `components`
/// is what the caller needs: D for a velocity (a 3-component array is accepted in 2D, its
/// third component dropped) or 1 for a scalar; any array type is converted to double. Only
/// that array is read. The grid is uniform (Axis::uniform from origin, spacing and extent)
/// for ImageData, Axis::from_nodes of the coordinates for RectilinearGrid. Throws IoError
/// naming the file and, when the array is missing, listing the arrays present; when the
/// file's dimension is not D (D = 3 needs at least 2 nodes on every axis); when the array has
/// another number of components; when holding the array would need more than the machine's
/// memory (a header claiming a huge extent fails before anything is allocated). ConfigError
/// when components < 1.
template <int D>
GridData<D> read_vtk_grid(const std::string& path, const std::string& array, int components);

/// Names of the point arrays of a .vti or .vtr file with their component counts, in the
/// file's order (reads the whole file).
std::vector<std::pair<std::string, int>> vtk_point_arrays(const std::string& path);

}  // namespace partrans::io
