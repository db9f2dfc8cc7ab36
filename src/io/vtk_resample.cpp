// Probing VTK meshes at the nodes of uniform grids (vtkProbeFilter), with the default grid
// rule and the 2D mid-plane.
#include "detail/vtk_resample.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <fmt/format.h>
#include <vtkCell.h>
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkDataSet.h>
#include <vtkExecutive.h>
#include <vtkGenericCell.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkProbeFilter.h>
#include <vtkSmartPointer.h>
#include <vtkStaticCellLocator.h>
#include <vtkUnstructuredGrid.h>

#include "detail/vtk_messages.hpp"
#include "partrans/core/error.hpp"
#include "partrans/core/grid/grid.hpp"

namespace partrans::io::detail {

namespace {

constexpr std::size_t max_default_nodes = std::size_t(1) << 27;
constexpr vtkIdType max_edge_cells = 65536;

/// Bounds (x0 x1 y0 y1 z0 z1) of the mesh's points and a length scale for tolerances: the
/// largest coordinate magnitude or extent.
struct MeshBounds {
  std::array<double, 6> b{};
  double scale = 0;
};

MeshBounds bounds_of(vtkDataSet* mesh, const std::string& where) {
  PARTRANS_REQUIRE(mesh->GetNumberOfPoints() > 0, IoError, where + ": the mesh has no points");
  MeshBounds m;
  mesh->GetBounds(m.b.data());
  for (int k = 0; k < 6; ++k) {
    PARTRANS_REQUIRE(std::isfinite(m.b[k]), IoError, where + ": the mesh has non-finite point coordinates");
    m.scale = std::max(m.scale, std::abs(m.b[k]));
  }
  for (int a = 0; a < 3; ++a) m.scale = std::max(m.scale, m.b[2 * a + 1] - m.b[2 * a]);
  return m;
}

}  // namespace

template <int D>
double probe_plane_z(vtkDataSet* mesh, const std::string& where) {
  const MeshBounds m = bounds_of(mesh, where);
  const double z0 = m.b[4], z1 = m.b[5], tol = 1e-9 * m.scale;
  if constexpr (D == 3) {
    PARTRANS_REQUIRE(z1 - z0 > tol, IoError,
                     fmt::format("{}: the mesh is 2D (every point at z = {}); expected a 3D mesh", where, z0));
    return 0;
  } else {
    const vtkIdType n = mesh->GetNumberOfPoints();
    for (vtkIdType p = 0; p < n; ++p) {
      double x[3];
      mesh->GetPoint(p, x);
      PARTRANS_REQUIRE(std::abs(x[2] - z0) <= tol || std::abs(x[2] - z1) <= tol, IoError,
                       fmt::format("{}: the mesh is 3D (point {} at z = {} between z = {} and {}); expected a 2D "
                                   "mesh (a single z, or one cell thick)",
                                   where, p, x[2], z0, z1));
    }
    return 0.5 * (z0 + z1);
  }
}

int mesh_dimension(vtkDataSet* mesh, const std::string& where) {
  const MeshBounds m = bounds_of(mesh, where);
  return m.b[5] - m.b[4] > 1e-9 * m.scale ? 3 : 2;
}

template <int D>
Box<D> mesh_box(vtkDataSet* mesh, const std::string& where) {
  const MeshBounds m = bounds_of(mesh, where);
  const double tol = 1e-9 * m.scale;
  Box<D> box;
  for (int a = 0; a < D; ++a) {
    const double extent = m.b[2 * a + 1] - m.b[2 * a];
    PARTRANS_REQUIRE(extent > tol, IoError,
                     fmt::format("{}: the mesh is flat along {} (extent {}); cannot resample it", where, "xyz"[a],
                                 extent));
    box.lower[a] = m.b[2 * a];
    box.upper[a] = m.b[2 * a + 1];
  }
  return box;
}

template <int D>
ResampleGrid<D> default_resample_grid(vtkDataSet* mesh, const std::string& where) {
  const MeshBounds m = bounds_of(mesh, where);
  const vtkIdType cells = mesh->GetNumberOfCells();
  PARTRANS_REQUIRE(cells > 0, IoError, where + ": the mesh has no cells");
  const double tol = 1e-9 * m.scale;

  std::vector<double> lengths;
  const vtkIdType stride = std::max<vtkIdType>(1, (cells + max_edge_cells - 1) / max_edge_cells);
  vtkNew<vtkGenericCell> cell;
  for (vtkIdType c = 0; c < cells; c += stride) {
    mesh->GetCell(c, cell);
    for (int e = 0; e < cell->GetNumberOfEdges(); ++e) {
      vtkCell* edge = cell->GetEdge(e);
      const vtkIdType n = edge->GetNumberOfPoints();
      if (n < 2) continue;
      double x0[3], x1[3];
      mesh->GetPoint(edge->GetPointId(0), x0);
      mesh->GetPoint(edge->GetPointId(static_cast<int>(n - 1)), x1);
      double l2 = 0;
      for (int a = 0; a < D; ++a) l2 += (x1[a] - x0[a]) * (x1[a] - x0[a]);
      if (std::sqrt(l2) > tol) lengths.push_back(std::sqrt(l2));
    }
  }
  PARTRANS_REQUIRE(!lengths.empty(), IoError,
                   where + ": cannot derive a default resampling grid: the mesh's cells have no edges of "
                           "non-zero length in the grid's plane; give [field] resample_shape");
  const auto mid = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
  std::nth_element(lengths.begin(), mid, lengths.end());
  const double h = *mid;

  ResampleGrid<D> grid;
  std::size_t nodes = 1;
  for (int a = 0; a < D; ++a) {
    const double extent = m.b[2 * a + 1] - m.b[2 * a];
    PARTRANS_REQUIRE(extent > tol, IoError,
                     fmt::format("{}: the mesh is flat along {} (extent {}); cannot resample it", where, "xyz"[a],
                                 extent));
    grid.box.lower[a] = m.b[2 * a];
    grid.box.upper[a] = m.b[2 * a + 1];
    const double count = std::round(extent / h) + 1;
    PARTRANS_REQUIRE(count <= double(max_default_nodes), IoError,
                     fmt::format("{}: the default resampling grid (spacing {}, the median cell edge) would have more "
                                 "than {} nodes; give [field] resample_shape",
                                 where, h, max_default_nodes));
    grid.shape[a] = std::max<std::size_t>(2, static_cast<std::size_t>(count));
    nodes *= grid.shape[a];
    PARTRANS_REQUIRE(nodes <= max_default_nodes, IoError,
                     fmt::format("{}: the default resampling grid (spacing {}, the median cell edge) would have more "
                                 "than {} nodes; give [field] resample_shape",
                                 where, h, max_default_nodes));
  }
  return grid;
}

template <int D>
VectorFieldData<D> resample_point_array(vtkDataSet* mesh, vtkDataArray* values, const ResampleGrid<D>& target,
                                        const std::string& where) {
  for (int a = 0; a < D; ++a) {
    PARTRANS_REQUIRE(target.shape[a] >= 2, ConfigError,
                     fmt::format("{}: resampling grid: expected at least 2 nodes along {}, got {}",
                                 where, "xyz"[a], target.shape[a]));
    PARTRANS_REQUIRE(std::isfinite(target.box.lower[a]) && std::isfinite(target.box.upper[a]) &&
                         target.box.upper[a] > target.box.lower[a],
                     ConfigError,
                     fmt::format("{}: resampling grid: expected a finite box with upper > lower "
                                 "along {}, got [{}, {}]",
                                 where, "xyz"[a], target.box.lower[a], target.box.upper[a]));
    PARTRANS_REQUIRE(target.shape[a] <= std::size_t(std::numeric_limits<int>::max()), ConfigError,
                     fmt::format("{}: resampling grid: {} nodes along {} is too many", where,
                                 target.shape[a], "xyz"[a]));
  }
  // A cell naming a point the mesh does not have would be read out of bounds by the probe.
  if (auto* ugrid = vtkUnstructuredGrid::SafeDownCast(mesh); ugrid && ugrid->GetCells()) {
    vtkDataArray* ids = ugrid->GetCells()->GetConnectivityArray();
    if (ids && ids->GetNumberOfTuples() > 0) {
      double range[2];
      ids->GetRange(range, 0);
      const auto points = double(mesh->GetNumberOfPoints());
      PARTRANS_REQUIRE(range[0] >= 0 && range[1] < points, IoError,
                       fmt::format("{}: the cells name points {} to {}, but the mesh has points 0 to {}", where,
                                   range[0], range[1], points - 1));
    }
  }
  const double z = probe_plane_z<D>(mesh, where);
  const int have = values->GetNumberOfComponents();
  PARTRANS_ASSERT(have == D || (D == 2 && have == 3));
  (void)have;

  VectorFieldData<D> out;
  out.grid = Grid<D>::uniform(target.box, target.shape);

  // The nodes as points: vtkProbeFilter's fast path for ImageData input takes only the nodes
  // within each cell's bounding box, without tolerance, and so loses nodes on the mesh's
  // boundary to rounding; points go through FindCell with its tolerance.
  const std::size_t nodes = out.grid.node_count();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(nodes));
  for (std::size_t n = 0; n < nodes; ++n) {
    const Vec<D> x = out.grid.node(n);
    points->SetPoint(static_cast<vtkIdType>(n), x[0], x[1], D == 3 ? x[D - 1] : z);
  }
  vtkNew<vtkPolyData> probe_points;
  probe_points->SetPoints(points);

  // The source: the mesh's structure with only the probed array.
  vtkSmartPointer<vtkDataSet> source;
  source.TakeReference(mesh->NewInstance());
  source->CopyStructure(mesh);
  source->GetPointData()->AddArray(values);

  VtkMessages messages;  // before the filter: outlives it
  vtkNew<vtkProbeFilter> probe;
  messages.watch(static_cast<vtkAlgorithm*>(probe.Get()));
  vtkNew<vtkStaticCellLocator> locator;
  probe->SetCellLocatorPrototype(locator);
  probe->SetInputData(probe_points);
  probe->SetSourceData(source);
  probe->PassPointArraysOff();
  probe->PassCellArraysOff();
  probe->PassFieldArraysOff();
  const int ok = probe->GetExecutive()->Update();
  if (!ok || messages.has_errors())
    throw IoError(fmt::format("{}: resampling with vtkProbeFilter failed ({})", where,
                              messages.errors("the VTK pipeline reported a failure")));

  vtkDataSet* probed = probe->GetOutput();
  vtkDataArray* result = probed ? probed->GetPointData()->GetArray(values->GetName()) : nullptr;
  vtkDataArray* mask = probed ? probed->GetPointData()->GetArray(probe->GetValidPointMaskArrayName()) : nullptr;
  if (!result || !mask || static_cast<std::size_t>(result->GetNumberOfTuples()) != nodes ||
      static_cast<std::size_t>(mask->GetNumberOfTuples()) != nodes)
    throw IoError(fmt::format("{}: resampling with vtkProbeFilter failed (no interpolated array '{}' or no {})",
                              where, values->GetName() ? values->GetName() : "", probe->GetValidPointMaskArrayName()));

  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.values.assign(nodes * D, nan);
  out.valid.assign(nodes, 0);
  for (std::size_t n = 0; n < nodes; ++n) {
    const auto id = static_cast<vtkIdType>(n);
    if (mask->GetComponent(id, 0) == 0) {
      ++out.invalid.outside;
      continue;
    }
    std::array<double, D> v{};
    bool finite = true;
    for (int c = 0; c < D; ++c) {
      v[c] = result->GetComponent(id, c);
      finite = finite && std::isfinite(v[c]);
    }
    if (!finite) {
      ++out.invalid.non_finite;
      continue;
    }
    std::copy(v.begin(), v.end(), out.values.begin() + static_cast<std::ptrdiff_t>(n * D));
    out.valid[n] = 1;
  }
  return out;
}

template double probe_plane_z<2>(vtkDataSet*, const std::string&);
template double probe_plane_z<3>(vtkDataSet*, const std::string&);
template Box<2> mesh_box<2>(vtkDataSet*, const std::string&);
template Box<3> mesh_box<3>(vtkDataSet*, const std::string&);
template ResampleGrid<2> default_resample_grid<2>(vtkDataSet*, const std::string&);
template ResampleGrid<3> default_resample_grid<3>(vtkDataSet*, const std::string&);
template VectorFieldData<2> resample_point_array<2>(vtkDataSet*, vtkDataArray*, const ResampleGrid<2>&,
                                                    const std::string&);
template VectorFieldData<3> resample_point_array<3>(vtkDataSet*, vtkDataArray*, const ResampleGrid<3>&,
                                                    const std::string&);

}  // namespace partrans::io::detail
