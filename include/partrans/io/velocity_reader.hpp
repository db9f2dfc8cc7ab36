#pragma once
// One entry point for every velocity format partrans reads: VTK (.vti, .vtr, .vts, legacy
// .vtk, .vtu and OpenFOAM cases resampled onto a grid), NetCDF (CF), and PIV exports (TSI
// Insight .vec, LaVision DaVis text, OpenPIV, PIVlab, CSV with a header). The format comes
// from the extension and the first line, or is named explicitly when that is ambiguous.
// Every function here is a lookup in the table of formats (format_registry.hpp): each
// format's sniff, header probe and reader.
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "partrans/io/field_data.hpp"
#include "partrans/io/field_metadata.hpp"
#include "partrans/io/netcdf_reader.hpp"
#include "partrans/io/piv_reader.hpp"

namespace partrans::io {

/// Which snapshots of a file to read: `count` of them from index `first` (all by default).
/// NetCDF reads only those time steps; a one-snapshot format accepts first = 0.
struct SnapshotRange {
  static constexpr std::size_t all = std::numeric_limits<std::size_t>::max();
  std::size_t first = 0;
  std::size_t count = all;
};

struct ReadOptions {
  std::string format = "auto";  ///< one of velocity_formats(), or "auto"
  /// VTK point array / OpenFOAM field of the velocity; empty: chosen from the file
  /// (velocity_array), at the cost of one probe of its header or mesh before the read
  std::string array = "U";
  /// Nodes per axis of the grid an unstructured mesh (.vtu, OpenFOAM, curvilinear .vts) is
  /// resampled onto, over the mesh's bounding box; empty: a default derived from the mesh.
  std::vector<std::size_t> resample_shape;
  int dimension = 0;            ///< 2 or 3 to override the detection (e.g. a one-cell-thick 2D CFD mesh)
  // Per-format options, carried to the format's reader and probe.
  PivReadOptions piv;           ///< PIV exports (DaVis: davis_zero_is_invalid)
  NetcdfVariables netcdf;       ///< NetCDF: the names of the coordinate and velocity variables
  std::optional<double> time;   ///< OpenFOAM: the time step to read (the latest when absent)
  SnapshotRange snapshots;      ///< which snapshots read_velocity_file returns (the probe sees all)
};

/// The velocity array of a VTK file or OpenFOAM case, and why it is the one.
struct VelocityArray {
  std::string name;    ///< empty for the formats whose velocity is not a named array (PIV, NetCDF)
  std::string reason;  ///< "as asked", "the default 'U'", "the file's only vector point array"
  std::vector<ArrayInfo> arrays;  ///< the file's point arrays, when they were probed to choose
};

/// The array read_velocity_file takes as the velocity: options.array when given; else "U"
/// (OpenFOAM's name) where the file has it; else the file's only vector point array (2 or 3
/// components), from its header. IoError naming the file and listing the candidates when
/// there are several vector arrays and none is "U", or none at all.
VelocityArray velocity_array(const std::string& path, const ReadOptions& options);

/// The format names accepted by ReadOptions::format.
std::vector<std::string> velocity_formats();

/// The format `path` would be read as (resolving "auto"); IoError when unknown, listing the
/// known ones.
std::string resolve_format(const std::string& path, const ReadOptions& options);

/// 2 or 3: the dimension of the field in `path`: options.dimension when set, the format's
/// own when it has one (PIV exports are planes), else the probe's (a header, or a mesh's
/// points; never the velocity data).
int velocity_file_dimension(const std::string& path, const ReadOptions& options);

/// What `path` holds, from its format's probe: headers only where the format allows it (see
/// format_registry.hpp for what each probe reads). Describes every snapshot of the file
/// (options.snapshots does not apply). Throws IoError as resolve_format and as the format's
/// reader does for a file it cannot read.
FieldMetadata probe_velocity_file(const std::string& path, const ReadOptions& options);

/// Every snapshot in `path` (several for a NetCDF file with a time axis, else one), or those
/// of options.snapshots.
template <int D>
std::vector<VectorFieldData<D>> read_velocity_file(const std::string& path, const ReadOptions& options);

/// The snapshots of `path` in the dimension the file holds (options.dimension when set),
/// found and read in one pass: the dimension from the header (.vti, .vtr, NetCDF), the format
/// (PIV), or the mesh once it is in memory (.vts, .vtu, .vtk, OpenFOAM), which is not read
/// again.
VelocitySnapshots read_velocity_file_any(const std::string& path, const ReadOptions& options);

}  // namespace partrans::io
