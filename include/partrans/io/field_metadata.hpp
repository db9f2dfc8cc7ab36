#pragma once
// What a velocity file holds, as its format's probe finds it without reading the velocity
// data (format_registry.hpp): the dimension, the grid the reader would return, the arrays,
// the snapshots and their times, and the units the file states. Plain values: the metadata
// of a file can be handed around (to another process, to a scheduler of partial reads)
// without the file.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace partrans::io {

/// A point array of a VTK file, a field of an OpenFOAM case, a data variable of a NetCDF
/// file, or the vector of a PIV export.
struct ArrayInfo {
  std::string name;
  int components = 0;  ///< 0: the file does not say without reading the array
  friend bool operator==(const ArrayInfo&, const ArrayInfo&) = default;
};

/// One axis of the grid a reader returns.
struct AxisMetadata {
  std::size_t size = 0;  ///< nodes along the axis
  double first = 0;      ///< the first and last node
  double last = 0;
  /// Equally spaced nodes from first to last (as Axis::uniform); else `nodes` holds them.
  bool uniform = false;
  std::vector<double> nodes;  ///< the nodes of a non-uniform axis; empty for a uniform one
};

/// Everything a probe can tell about a velocity file. `dimension` is what
/// read_velocity_file reads it as (2 or 3); `axes[a]` for a < dimension is the grid read
/// returns for that dimension (after resampling for meshes: then uniform); the unused axes
/// have size 0 (the z extent of a 2D grid is not reported).
struct FieldMetadata {
  std::string path;
  std::string format;       ///< the registry's name of the format ("vti", "netcdf", "davis")
  std::string format_text;  ///< the reader's words, as VectorFieldData::format ("VTK ImageData")
  int dimension = 0;
  std::array<AxisMetadata, 3> axes;
  /// The file's own nodes (as the header gives them: x, y, z, 1 along an absent axis): a mesh's
  /// point count in mesh_points instead.
  std::array<std::size_t, 3> file_shape{};
  bool resampled = false;        ///< a mesh (or curvilinear grid) resampled onto `axes`
  std::size_t mesh_points = 0;   ///< of the mesh that is resampled (0 when not resampled)
  std::size_t mesh_cells = 0;
  /// The mesh's (or grid's) bounding box, x, y, z: lower then upper; for a mesh the box the
  /// default resampling grid spans.
  std::array<double, 3> lower{};
  std::array<double, 3> upper{};
  std::vector<ArrayInfo> arrays;  ///< in the file's order
  std::string velocity;           ///< the array (or variables, "u, v, w") read as the velocity
  std::size_t snapshots = 0;      ///< snapshots read_velocity_file returns
  /// The snapshots' times when the file gives them (one per snapshot), in `time_unit`; empty
  /// when it does not.
  std::vector<double> times;
  std::string time_unit;      ///< as written ("s", "hours since 2000-01-01"); time_scale() parses it
  std::string length_unit;    ///< as the file states it; empty when it does not (VTK)
  std::string velocity_unit;

  /// Nodes of the grid read returns (the product of the first `dimension` axis sizes).
  std::size_t node_count() const {
    std::size_t n = dimension > 0 ? 1 : 0;
    for (int a = 0; a < dimension; ++a) n *= axes[static_cast<std::size_t>(a)].size;
    return n;
  }
};

}  // namespace partrans::io
