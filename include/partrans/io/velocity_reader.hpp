#pragma once
// One entry point for every velocity format partrans reads: VTK (.vti, .vtr, .vts, legacy
// .vtk, .vtu and OpenFOAM cases resampled onto a grid), NetCDF (CF), and PIV exports (TSI
// Insight .vec, LaVision DaVis text, OpenPIV, PIVlab, CSV with a header). The format comes
// from the extension and the first line, or is named explicitly when that is ambiguous.
#include <string>
#include <vector>

#include "partrans/io/field_data.hpp"

namespace partrans::io {

struct ReadOptions {
  std::string format = "auto";  ///< one of velocity_formats(), or "auto"
  std::string array = "U";      ///< VTK point array / OpenFOAM field of the velocity
  /// Nodes per axis of the grid an unstructured mesh (.vtu, OpenFOAM, curvilinear .vts) is
  /// resampled onto, over the mesh's bounding box; empty: a default derived from the mesh.
  std::vector<std::size_t> resample_shape;
  int dimension = 0;            ///< 2 or 3 to override the detection (e.g. a one-cell-thick 2D CFD mesh)
};

/// The format names accepted by ReadOptions::format.
std::vector<std::string> velocity_formats();

/// The format `path` would be read as (resolving "auto"); IoError when unknown, listing the
/// known ones.
std::string resolve_format(const std::string& path, const ReadOptions& options);

/// 2 or 3: the dimension of the field in `path`.
int velocity_file_dimension(const std::string& path, const ReadOptions& options);

/// Every snapshot in `path` (several for a NetCDF file with a time axis, else one).
template <int D>
std::vector<VectorFieldData<D>> read_velocity_file(const std::string& path, const ReadOptions& options);

}  // namespace partrans::io
