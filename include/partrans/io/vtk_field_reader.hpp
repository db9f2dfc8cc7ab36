#pragma once
// Velocity fields from VTK files and OpenFOAM cases through the VTK library, as one
// VectorFieldData on a structured grid, whatever mesh the file holds.
//
// Chosen by the path (extension case-insensitive):
//  - .vti, .vtr (XML ImageData, RectilinearGrid): read as read_vtk_grid does (vtk_reader.hpp).
//  - .vts (XML StructuredGrid): read as it is when its points form a tensor grid (every point
//    within 1e-9 of the per-axis coordinates, relative to the largest coordinate magnitude
//    or extent, and the coordinates strictly increasing); otherwise (curvilinear) resampled
//    onto `target`, which it then needs.
//  - .vtk (legacy): STRUCTURED_POINTS and RECTILINEAR_GRID read as they are, STRUCTURED_GRID
//    as a .vts, UNSTRUCTURED_GRID as a .vtu. Every SCALARS, VECTORS, NORMALS and FIELD array
//    of the point data is visible by its name.
//  - .vtu (XML UnstructuredGrid): resampled.
//  - OpenFOAM: a case folder, its `.foam` / `.OpenFOAM` marker file (which need not exist) or
//    its `system/controlDict`. vtkOpenFOAMReader reads the internal mesh only (no patches,
//    zones or clouds; a reconstructed case, not processor* folders) and the cell field
//    `array` of one time folder, turned into point data by the reader's cell-to-point
//    interpolation (averages of the cells around each point; on the boundary VTK takes the
//    patch values), then resampled. The time folder is the one whose time equals `time`
//    (within 1e-9 relative), by default the latest; `0` counts as a time. VTK 9.1 keeps mesh
//    points and fields in single precision (about 7 digits). Units: length "m", time "s"
//    (OpenFOAM works in SI), velocity "m/s" when the field's `dimensions` are
//    [0 1 -1 0 0 0 0], else empty.
//
// Resampling (.vtu, OpenFOAM, curvilinear structured grids) probes the mesh's point data at
// the nodes of the uniform grid `target` with vtkProbeFilter (each node located by FindCell
// through a vtkStaticCellLocator, values interpolated by the cell's own shape functions, so a
// linear field is reproduced exactly by linear cells and by parallelepiped hexahedra). Nodes
// outside the mesh are invalid (NaN, valid 0, counted in invalid.outside); nodes within VTK's
// tolerance of the boundary (a small fraction of a cell) count as inside, so nodes on the
// boundary stay valid despite rounding. Default grid for .vtu and OpenFOAM when `target` is
// null: the mesh's bounding box (x, y in 2D) with, along each axis, round(extent / h) + 1
// nodes (at least 2), where h is the median length of the cell edges projected onto the
// grid's axes (the upper median of an even count; edges of up to 65 536 evenly spaced cells;
// edges of zero projected length, as those along z in 2D, left out); the grid used is the
// result's grid. IoError when that grid would exceed 2^27 nodes. Grids read as they are
// ignore `target`.
//
// Dimension: a mesh whose points all lie on one z (a 2D mesh, also a structured grid with a
// single z node) or on two (one cell thick, as OpenFOAM 2D cases are) is read with D = 2;
// resampling then probes the mid-plane z = (z_min + z_max) / 2. D = 3 needs a z extent. In
// 2D a 3-component vector is accepted, w dropped; otherwise `array` has D components.
//
// Validity: a node whose vector has a NaN or infinite component is invalid (NaN, valid 0,
// invalid.non_finite), from the file or interpolated from such values. format: "VTK
// ImageData", "VTK RectilinearGrid", "VTK StructuredGrid" (+ " resampled"), "VTK legacy
// STRUCTURED_POINTS" (RECTILINEAR_GRID, STRUCTURED_GRID, + " resampled"; "VTK legacy
// UNSTRUCTURED_GRID resampled"), "VTK UnstructuredGrid resampled", "OpenFOAM (VTK reader)
// resampled"; source: "PATH (point array 'U')", "CASE (field 'U', time 0.5)".
//
// Errors: IoError whose message starts with the path: it cannot be opened; an unknown
// extension (the message lists the supported ones); an OpenFOAM case that does not exist or
// has no constant/polyMesh; a file VTK cannot read, also a truncated one (VTK's messages are
// captured into the message; XML files must end with </VTKFile>); a missing array (the
// arrays present are listed), one with another number of components or not numeric; a time
// the case does not have (its times listed); a mesh of the wrong dimension; a curvilinear
// grid without `target` ("needs [field] resample_shape"). VTK prints nothing, except for two
// kinds of message that VTK 9.1 logs without an object to observe, which still reach stderr
// although they become IoErrors: the legacy readers' "Error reading binary data!" on a
// truncated binary file, and errors of the OpenFOAM reader's internal readers while it lists
// the case (errors while it reads the mesh and fields are captured). ConfigError for a
// `target` that is not a valid grid (shape < 2, box not finite or empty) and for `time` given
// for anything but an OpenFOAM case. Each call reads anew with its own VTK objects and keeps
// no state.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "partrans/core/vec.hpp"
#include "partrans/io/field_data.hpp"
#include "partrans/io/field_metadata.hpp"

namespace partrans::io {

/// A uniform grid to resample onto: shape[a] nodes from box.lower[a] to box.upper[a].
template <int D>
struct ResampleGrid {
  Box<D> box;
  std::array<std::size_t, D> shape{};
};

/// Point array `array` (a velocity with D components, or 3 in 2D) of the VTK file or
/// OpenFOAM case at `path`, on its own grid (.vti, .vtr, tensor .vts, legacy structured
/// points or rectilinear grid) or resampled onto `target` (see the file comment for the
/// formats, the default grid, the 2D rule and the errors). `time` selects an OpenFOAM time
/// step (the latest when absent).
template <int D>
VectorFieldData<D> read_vtk_field(const std::string& path, const std::string& array,
                                  const ResampleGrid<D>* target = nullptr,
                                  std::optional<double> time = std::nullopt);

/// How the functions below read a VTK file or OpenFOAM case.
struct VtkFieldOptions {
  std::string array = "U";  ///< the point array (OpenFOAM: the field) of the velocity
  /// Nodes per axis (one entry per dimension) of the uniform grid over the mesh's bounding box
  /// (x, y in 2D) that a mesh or curvilinear grid is resampled onto; empty: the default grid.
  /// The box is taken from the mesh in memory: the mesh is read once.
  std::vector<std::size_t> resample_shape;
  int dimension = 0;           ///< 2 or 3 to read as (probe_vtk_field, read_vtk_field_any); 0: the file's
  std::optional<double> time;  ///< OpenFOAM: the time step (the latest when absent)
};

/// As read_vtk_field above, with a resampling grid of options.resample_shape nodes over the
/// mesh's own bounding box (ConfigError when it has other than D entries).
template <int D>
VectorFieldData<D> read_vtk_field(const std::string& path, const VtkFieldOptions& options);

/// The field of `path` read once, in the dimension its grid or mesh has (options.dimension
/// when nonzero): 2 for a grid with a single node along z (.vti, .vtr: known from the XML
/// header before the data is read) and for a mesh whose points all lie on one z, else 3.
/// One snapshot. Throws as read_vtk_field.
VelocitySnapshots read_vtk_field_any(const std::string& path, const VtkFieldOptions& options);

/// What read_vtk_field_any would return, without reading the velocity: format (vti, vtr, vts,
/// vtk, vtu, openfoam) and its words, dimension, the grid (the resampling grid for a mesh or
/// curvilinear grid, with the mesh's point and cell counts), the bounding box, the point
/// arrays (OpenFOAM: the fields of the time step, components from their class), one
/// snapshot (OpenFOAM: its time in s, lengths in m, velocity unit from the field's
/// dimensions). What it reads: .vti the XML header only; .vtr the header and the coordinate
/// arrays; .vts and .vtu the header, then points and cells with every point and cell array
/// deselected; OpenFOAM the case's listing and the internal mesh without fields; legacy .vtk
/// the whole file (VTK's legacy readers cannot leave the arrays out). Throws the IoError the
/// read would throw about the file, its grid or its dimension (not those about the array).
FieldMetadata probe_vtk_field(const std::string& path, const VtkFieldOptions& options);

/// The dimension read_vtk_field_any reads `path` in, from as little as it takes: the XML
/// header of a .vti, .vtr or .vts (a single node along z is 2D), the points of a mesh
/// (read without point data) otherwise; options.dimension when nonzero.
int vtk_field_dimension(const std::string& path, const VtkFieldOptions& options);

/// The times of the OpenFOAM case at `path` (a folder, marker file or system/controlDict)
/// as vtkOpenFOAMReader lists its time folders, `0` included, in increasing order. IoError
/// naming the case when it does not exist or VTK cannot read it.
std::vector<double> openfoam_times(const std::string& case_path);

}  // namespace partrans::io
