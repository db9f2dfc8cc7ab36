#pragma once
// The table of velocity file formats: one entry per format, with its name, the extensions
// that name it, a line of documentation, a cheap sniff, a probe that reads headers rather
// than data, and the reader. velocity_reader.hpp's functions are lookups in this table; a
// new format is a new entry.
//
// What each probe reads (FieldMetadata, field_metadata.hpp):
//   vti       the XML header: WholeExtent, Origin, Spacing, Direction, the declared point
//             arrays (names, NumberOfComponents); no data.
//   vtr       the XML header and the three coordinate arrays (no point data).
//   vts, vtu  the XML header, then points and cells with every point and cell array
//             deselected: a mesh's dimension and box need its points, its default resampling
//             grid its cells.
//   vtk       the whole file: VTK's legacy readers cannot leave the arrays out.
//   openfoam  the case's listing (times, fields), the internal mesh without fields, and the
//             header of the velocity field file (its dimensions give the unit).
//   netcdf    the header (nc_inq_*, attributes) and the 1D coordinate and time variables.
//   PIV       the whole file, put on its grid: most exports give their grid only through their
//             rows, and they are small.
// A probe throws the IoError the read would throw about the file, its grid and its dimension.
//
// Designed for partial reads: FieldMetadata says how many snapshots a file has, their times
// and the grid's shape before anything large is read, and ReadOptions::snapshots restricts a
// read to some of them (NetCDF reads only those time steps).
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "partrans/io/field_data.hpp"
#include "partrans/io/field_metadata.hpp"
#include "partrans/io/velocity_reader.hpp"

namespace partrans::io {

/// One format partrans reads velocity from.
struct VelocityFormat {
  std::string name;                     ///< what ReadOptions::format names ("vti")
  std::vector<std::string> extensions;  ///< lower case, without the dot, that decide the format by themselves
  std::string doc;                      ///< one line: what the format is
  /// 2 when every file of the format is 2D (PIV exports), 0 when the file says.
  int dimension = 0;
  /// Whether the velocity is a named point array (VTK, OpenFOAM), which velocity_array chooses
  /// where ReadOptions::array is empty.
  bool named_array = false;
  /// Whether `path` looks like this format: its extension, name or first bytes (cheap, never
  /// throws). "auto" takes the first format of the table whose sniff accepts the file.
  std::function<bool(const std::string& path)> sniff;
  /// What the file holds, from its header where the format allows it (the file comment).
  std::function<FieldMetadata(const std::string& path, const ReadOptions& options)> probe;
  /// The dimension alone, from less than probe reads (a header) where the format allows it;
  /// empty where probe's is the cheapest.
  std::function<int(const std::string& path, const ReadOptions& options)> probe_dimension;
  std::function<std::vector<VectorFieldData<2>>(const std::string& path, const ReadOptions& options)> read_2d;
  std::function<std::vector<VectorFieldData<3>>(const std::string& path, const ReadOptions& options)> read_3d;
  /// The snapshots in the file's dimension (options.dimension when set), the file read once.
  std::function<VelocitySnapshots(const std::string& path, const ReadOptions& options)> read_any;

  template <int D>
  std::vector<VectorFieldData<D>> read(const std::string& path, const ReadOptions& options) const {
    if constexpr (D == 2) return read_2d(path, options);
    else return read_3d(path, options);
  }
};

/// Every format, in the order velocity_formats() lists them: vti, vtr, vts, vtk, vtu,
/// openfoam, netcdf, tsi, davis, openpiv, pivlab, csv.
const std::vector<VelocityFormat>& velocity_format_table();

/// The entry named `name` (exactly, lower case), or null.
const VelocityFormat* find_velocity_format(std::string_view name);

/// The format options.format names (IoError for an unknown name, listing the known ones), or
/// for "auto" the first whose sniff accepts `path`; when none does, IoError: "cannot open
/// file" for a path that is not a readable file, else why the PIV detection refused it.
const VelocityFormat& format_of(const std::string& path, const ReadOptions& options);

namespace detail {

/// What the readers have read on this thread since it started, one count per pass over a
/// file: a hook for tests that check what a probe or a read touches (a mesh read once,
/// a probe that reads no data), without timing anything.
struct ReadCounts {
  std::size_t headers = 0;   ///< headers parsed (XML header, NetCDF header, first lines of a text export)
  std::size_t geometry = 0;  ///< points, cells or coordinates read without any point data
  std::size_t data = 0;      ///< reads of point data (velocities, all arrays of a legacy file, a whole text export)
};
ReadCounts read_counts();

}  // namespace detail

}  // namespace partrans::io
