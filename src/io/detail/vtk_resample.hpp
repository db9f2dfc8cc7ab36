#pragma once
// Private to partrans_io: a VTK mesh's point data probed at the nodes of a uniform grid, for
// the readers of unstructured and curvilinear meshes (vtk_field_reader.cpp).
#include <string>

#include "partrans/io/field_data.hpp"
#include "partrans/io/vtk_field_reader.hpp"

class vtkDataArray;
class vtkDataSet;

namespace partrans::io::detail {

/// The z of the plane a 2D grid probes (D = 2): (z_min + z_max) / 2 of the mesh's points,
/// which must lie on one or two z levels (within 1e-9 of the mesh's size); for D = 3 checks
/// that the mesh has a z extent and returns 0. IoError starting with `where` otherwise.
template <int D>
double probe_plane_z(vtkDataSet* mesh, const std::string& where);

/// 2 when the mesh's points all lie on one z (within 1e-9 of the mesh's size), else 3: the
/// dimension a mesh is read in unless told otherwise. IoError starting with `where` when the
/// mesh has no points or non-finite coordinates.
int mesh_dimension(vtkDataSet* mesh, const std::string& where);

/// The mesh's bounding box along the first D axes: the box of a resampling grid given by its
/// shape alone. IoError starting with `where` when the mesh is flat along one of them.
template <int D>
Box<D> mesh_box(vtkDataSet* mesh, const std::string& where);

/// The default grid of a mesh (vtk_field_reader.hpp): its bounding box along the first D
/// axes, spaced by the median cell edge projected onto them. IoError starting with `where`
/// when the mesh has no cells, no edge of non-zero length or a flat box, or when the grid
/// would exceed 2^27 nodes.
template <int D>
ResampleGrid<D> default_resample_grid(vtkDataSet* mesh, const std::string& where);

/// Probes point array `values` of `mesh` (D or, in 2D, 3 components; any numeric type) at
/// the nodes of `target`, in 2D on the plane probe_plane_z. Fills grid, values, valid,
/// invalid.outside (nodes outside the mesh) and invalid.non_finite (interpolated NaN or
/// infinity); the other fields are left for the caller. ConfigError when `target` is not a
/// valid grid (shape < 2 or a box that is not finite with upper > lower); IoError starting
/// with `where` when VTK fails (its messages included, not printed).
template <int D>
VectorFieldData<D> resample_point_array(vtkDataSet* mesh, vtkDataArray* values, const ResampleGrid<D>& target,
                                        const std::string& where);

}  // namespace partrans::io::detail
