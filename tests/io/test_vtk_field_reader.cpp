#include "partrans/io/vtk_field_reader.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkObject.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkRectilinearGrid.h>
#include <vtkRectilinearGridWriter.h>
#include <vtkStructuredGrid.h>
#include <vtkStructuredGridWriter.h>
#include <vtkStructuredPointsWriter.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridWriter.h>
#include <vtkXMLStructuredGridWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "partrans/core/error.hpp"
#include "partrans/io/vtk_writer.hpp"
#include "foam_case.hpp"
#include "temp_folder.hpp"

#if defined(__SANITIZE_ADDRESS__)
// For the asan preset: VTK 9.1's legacy unstructured-grid reader leaks the arrays of a mesh
// it fails to read (vtkUnstructuredGridReader::ReadMeshSimple returns early on a short read
// without freeing them), and TruncatedFilesAreIoErrorsAndPrintNothing reads truncated files
// on purpose. VTK's libraries keep no frame pointers, so the allocations' stacks reach that
// frame only with the slow unwinder.
extern "C" const char* __asan_default_options() { return "fast_unwind_on_malloc=0"; }
extern "C" const char* __lsan_default_suppressions() { return "leak:vtkUnstructuredGridReader::ReadMeshSimple\n"; }
#endif

namespace fs = std::filesystem;
using namespace partrans;
using partrans::io::openfoam_times;
using partrans::io::read_vtk_field;
using partrans::io::ResampleGrid;
using partrans::io::VectorFieldData;
using partrans::io::write_grid;
using partrans::io::testing::FoamCase;
using partrans::io::testing::TempFolder;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

namespace {

using Point = std::array<double, 3>;
using Field = std::function<Point(const Point&)>;

/// A linear velocity: reproduced exactly by linear cells and parallelepiped hexahedra.
Point linear_u(const Point& x) {
  return {0.5 + 2 * x[0] - 0.25 * x[1] + 0.125 * x[2], -1 + 0.75 * x[0] + 1.5 * x[1] - 0.5 * x[2],
          0.25 - x[0] + 0.5 * x[1] + 2 * x[2]};
}

/// The same without z dependence, for 2D meshes probed on their mid-plane.
Point linear_u_2d(const Point& x) { return {0.5 + 2 * x[0] - 0.25 * x[1], -1 + 0.75 * x[0] + 1.5 * x[1], 7}; }

vtkNew<vtkDoubleArray> vector_array(const char* name, vtkPoints* points, const Field& u, int components = 3) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(points->GetNumberOfPoints());
  for (vtkIdType p = 0; p < points->GetNumberOfPoints(); ++p) {
    Point x;
    points->GetPoint(p, x.data());
    const Point v = u(x);
    for (int c = 0; c < components; ++c) a->SetComponent(p, c, v[std::size_t(c)]);
  }
  return a;
}

/// Structured grid of nx x ny x nz points at map(i, j, k), with arrays U (u at the points)
/// and p (a scalar).
vtkNew<vtkStructuredGrid> structured_grid(std::array<int, 3> n, const std::function<Point(int, int, int)>& map,
                                          const Field& u) {
  vtkNew<vtkStructuredGrid> sg;
  sg->SetDimensions(n[0], n[1], n[2]);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const Point x = map(i, j, k);
        points->InsertNextPoint(x.data());
      }
  sg->SetPoints(points);
  sg->GetPointData()->AddArray(vector_array("U", points, u));
  sg->GetPointData()->AddArray(vector_array("p", points, u, 1));
  return sg;
}

/// Hexahedra (or each split into 6 tetrahedra, conforming) filling box [lo, hi] with n cells
/// per axis (n[2] = 0: quadrilaterals or triangles in the plane z = lo[2]); arrays U and p.
vtkNew<vtkUnstructuredGrid> box_mesh(std::array<int, 3> n, Point lo, Point hi, bool tets, const Field& u) {
  const bool flat = n[2] == 0;
  const int pz = flat ? 1 : n[2] + 1;
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (int k = 0; k < pz; ++k)
    for (int j = 0; j <= n[1]; ++j)
      for (int i = 0; i <= n[0]; ++i)
        points->InsertNextPoint(lo[0] + (hi[0] - lo[0]) * i / n[0], lo[1] + (hi[1] - lo[1]) * j / n[1],
                                flat ? lo[2] : lo[2] + (hi[2] - lo[2]) * k / n[2]);
  const auto P = [&](int i, int j, int k) { return vtkIdType(i + (n[0] + 1) * (j + (n[1] + 1) * k)); };
  vtkNew<vtkUnstructuredGrid> ug;
  ug->SetPoints(points);
  for (int k = 0; k < std::max(1, n[2]); ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        if (flat) {
          if (tets) {
            const vtkIdType t1[3] = {P(i, j, 0), P(i + 1, j, 0), P(i + 1, j + 1, 0)};
            const vtkIdType t2[3] = {P(i, j, 0), P(i + 1, j + 1, 0), P(i, j + 1, 0)};
            ug->InsertNextCell(VTK_TRIANGLE, 3, t1);
            ug->InsertNextCell(VTK_TRIANGLE, 3, t2);
          } else {
            const vtkIdType q[4] = {P(i, j, 0), P(i + 1, j, 0), P(i + 1, j + 1, 0), P(i, j + 1, 0)};
            ug->InsertNextCell(VTK_QUAD, 4, q);
          }
          continue;
        }
        const auto corner = [&](int b) { return P(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1)); };
        if (!tets) {
          const vtkIdType h[8] = {corner(0), corner(1), corner(3), corner(2),
                                  corner(4), corner(5), corner(7), corner(6)};
          ug->InsertNextCell(VTK_HEXAHEDRON, 8, h);
          continue;
        }
        // Kuhn subdivision: one tetrahedron per order of the axes, from corner 000 to 111.
        const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
        for (const auto& order : orders) {
          vtkIdType t[4];
          int b = 0;
          t[0] = corner(b);
          for (int s = 0; s < 3; ++s) t[s + 1] = corner(b |= 1 << order[s]);
          ug->InsertNextCell(VTK_TETRA, 4, t);
        }
      }
  ug->GetPointData()->AddArray(vector_array("U", points, u));
  ug->GetPointData()->AddArray(vector_array("p", points, u, 1));
  return ug;
}

template <class Writer>
std::string write_xml(vtkDataObject* data, const std::string& path, int mode = vtkXMLWriter::Appended) {
  vtkNew<Writer> writer;
  writer->SetDataMode(mode);
  writer->SetInputData(data);
  writer->SetFileName(path.c_str());
  EXPECT_EQ(writer->Write(), 1) << path;
  return path;
}

template <class Writer>
std::string write_legacy(vtkDataObject* data, const std::string& path, bool binary) {
  vtkNew<Writer> writer;
  writer->SetInputData(data);
  writer->SetFileName(path.c_str());
  if (binary)
    writer->SetFileTypeToBinary();
  else
    writer->SetFileTypeToASCII();
  EXPECT_EQ(writer->Write(), 1) << path;
  return path;
}

template <int D>
ResampleGrid<D> resample_grid(Point lo, Point hi, std::array<std::size_t, 3> shape) {
  ResampleGrid<D> g;
  for (int a = 0; a < D; ++a) {
    g.box.lower[a] = lo[std::size_t(a)];
    g.box.upper[a] = hi[std::size_t(a)];
    g.shape[a] = shape[std::size_t(a)];
  }
  return g;
}

Point node3(const Grid<3>& g, std::size_t n) {
  const auto x = g.node(n);
  return {x[0], x[1], x[2]};
}
Point node2(const Grid<2>& g, std::size_t n, double z = 0) {
  const auto x = g.node(n);
  return {x[0], x[1], z};
}

/// Every node valid with vector u(x) (to `tol`), nothing invalid.
template <int D>
void expect_field(const VectorFieldData<D>& d, const std::function<Point(std::size_t)>& where, const Field& u,
                  double tol) {
  ASSERT_EQ(d.values.size(), d.grid.node_count() * D);
  ASSERT_EQ(d.valid.size(), d.grid.node_count());
  for (std::size_t n = 0; n < d.grid.node_count(); ++n) {
    ASSERT_EQ(d.valid[n], 1) << "node " << n;
    const Point v = u(where(n));
    for (int c = 0; c < D; ++c) EXPECT_NEAR(d.values[n * D + std::size_t(c)], v[std::size_t(c)], tol) << "node " << n;
  }
  EXPECT_EQ(d.invalid.total(), 0u);
}

/// The nodes of a probed grid: inside the box [lo - margin, hi + margin] valid with u(x),
/// outside invalid and NaN; returns the number of invalid nodes.
template <int D>
std::size_t expect_inside_outside(const VectorFieldData<D>& d, Point lo, Point hi, const Field& u, double tol,
                                  double z = 0) {
  std::size_t outside = 0;
  for (std::size_t n = 0; n < d.grid.node_count(); ++n) {
    Point x;
    if constexpr (D == 3)
      x = node3(d.grid, n);
    else
      x = node2(d.grid, n, z);
    bool inside = true;
    for (int a = 0; a < D; ++a) inside = inside && x[std::size_t(a)] >= lo[std::size_t(a)] - 1e-9 &&
                                         x[std::size_t(a)] <= hi[std::size_t(a)] + 1e-9;
    if (!inside) {
      ++outside;
      EXPECT_EQ(d.valid[n], 0) << "node " << n << " at " << x[0] << " " << x[1] << " " << x[2];
      EXPECT_TRUE(std::isnan(d.values[n * D])) << "node " << n;
      continue;
    }
    EXPECT_EQ(d.valid[n], 1) << "node " << n << " at " << x[0] << " " << x[1] << " " << x[2];
    const Point v = u(x);
    for (int c = 0; c < D; ++c) EXPECT_NEAR(d.values[n * D + std::size_t(c)], v[std::size_t(c)], tol) << "node " << n;
  }
  return outside;
}

std::string stderr_of(const std::function<void()>& f) {
  ::testing::internal::CaptureStderr();
  f();
  return ::testing::internal::GetCapturedStderr();
}

}  // namespace

// --- grids read as they are ----------------------------------------------------------------

TEST(ReadVtkField, ImageDataAndRectilinearGridKeepTheirGridAndMarkNonFiniteNodes) {
  TempFolder dir;
  const auto uniform = Grid<2>::uniform({{0, -1}, {2, 1}}, {5, 3});
  const auto stretched = Grid<3>(std::array<Axis, 3>{Axis::from_nodes({0, 1, 3}), Axis::from_nodes({-1, 1}),
                                                     Axis::from_nodes({0, 0.5, 2})});
  std::vector<double> u2(uniform.node_count() * 2), u3(stretched.node_count() * 3);
  for (std::size_t k = 0; k < u2.size(); ++k) u2[k] = 0.25 * double(k);
  for (std::size_t k = 0; k < u3.size(); ++k) u3[k] = -0.5 * double(k);
  u2[2 * 4 + 1] = std::numeric_limits<double>::quiet_NaN();
  u3[3 * 7] = std::numeric_limits<double>::infinity();
  u3[3 * 9 + 2] = std::numeric_limits<double>::quiet_NaN();
  write_grid<2>(dir.file("u.vti"), uniform, {{"U", &u2, 2}});
  write_grid<3>(dir.file("u.vtr"), stretched, {{"U", &u3, 3}});

  const auto a = read_vtk_field<2>(dir.file("u.vti"), "U");
  EXPECT_EQ(a.format, "VTK ImageData");
  EXPECT_EQ(a.source, dir.file("u.vti") + " (point array 'U')");
  EXPECT_TRUE(a.grid.is_uniform());
  EXPECT_EQ(a.grid.shape(), (std::array<std::size_t, 2>{5, 3}));
  EXPECT_EQ(a.invalid.non_finite, 1u);
  EXPECT_EQ(a.invalid.total(), 1u);
  for (std::size_t n = 0; n < uniform.node_count(); ++n) {
    EXPECT_EQ(a.valid[n], n == 4 ? 0 : 1);
    for (std::size_t c = 0; c < 2; ++c) {
      if (n == 4)
        EXPECT_TRUE(std::isnan(a.values[2 * n + c]));  // both components, not only the NaN one
      else
        EXPECT_EQ(a.values[2 * n + c], u2[2 * n + c]);
    }
  }
  EXPECT_TRUE(a.length_unit.empty() && a.velocity_unit.empty() && !a.time);

  const auto b = read_vtk_field<3>(dir.file("u.vtr"), "U");
  EXPECT_EQ(b.format, "VTK RectilinearGrid");
  EXPECT_THAT(b.grid.axis(2).nodes(), ElementsAre(0.0, 0.5, 2.0));
  EXPECT_EQ(b.invalid.non_finite, 2u);
  EXPECT_EQ(b.valid[7], 0);
  EXPECT_EQ(b.valid[9], 0);
  EXPECT_EQ(b.values[3 * 8 + 1], u3[3 * 8 + 1]);
}

TEST(ReadVtkField, RectilinearStructuredGridIsReadExactlyOnItsOwnGrid) {
  TempFolder dir;
  const auto x = [](int i) { return -1 + 0.1 * i + 0.05 * i * i; };
  const auto sg = structured_grid({4, 3, 5}, [&](int i, int j, int k) { return Point{x(i), 2.0 + j, 0.3 * x(k)}; },
                                  [](const Point& p) { return Point{std::sin(p[0]), p[1] / 3, std::exp(p[2])}; });
  const std::string path = write_xml<vtkXMLStructuredGridWriter>(sg, dir.file("tensor.vts"));
  const auto d = read_vtk_field<3>(path, "U");  // no target needed
  EXPECT_EQ(d.format, "VTK StructuredGrid");
  EXPECT_FALSE(d.grid.axis(0).is_uniform());
  EXPECT_TRUE(d.grid.axis(1).is_uniform());
  EXPECT_THAT(d.grid.axis(0).nodes(), ElementsAre(x(0), x(1), x(2), x(3)));
  EXPECT_THAT(d.grid.axis(2).nodes(), ElementsAre(0.3 * x(0), 0.3 * x(1), 0.3 * x(2), 0.3 * x(3), 0.3 * x(4)));
  expect_field<3>(d, [&](std::size_t n) { return node3(d.grid, n); },
                  [](const Point& p) { return Point{std::sin(p[0]), p[1] / 3, std::exp(p[2])}; }, 0.0);

  // 2D: a single z node, the third component dropped.
  const auto flat = structured_grid({3, 4, 1}, [](int i, int j, int) { return Point{0.5 * i, 0.25 * j, 1.5}; },
                                    linear_u_2d);
  const std::string path2 = write_xml<vtkXMLStructuredGridWriter>(flat, dir.file("flat.vts"), vtkXMLWriter::Ascii);
  const auto e = read_vtk_field<2>(path2, "U");
  EXPECT_EQ(e.grid.shape(), (std::array<std::size_t, 2>{3, 4}));
  EXPECT_TRUE(e.grid.is_uniform());
  expect_field<2>(e, [&](std::size_t n) { return node2(e.grid, n); }, linear_u_2d, 1e-14);
}

TEST(ReadVtkField, CurvilinearStructuredGridIsResampledOntoTheTarget) {
  TempFolder dir;
  // A sheared grid (parallelepiped cells): x = 0.25 i + 0.1 j, y = 0.25 j, z = 0.5 k.
  const auto sheared = [](int i, int j, int k) { return Point{0.25 * i + 0.1 * j, 0.25 * j, 0.5 * k}; };
  const auto sg = structured_grid({5, 5, 3}, sheared, linear_u);
  const std::string path = write_xml<vtkXMLStructuredGridWriter>(sg, dir.file("sheared.vts"));
  const auto target = resample_grid<3>({-0.2, -0.2, 0}, {1.6, 1.2, 1}, {10, 8, 3});
  const auto d = read_vtk_field<3>(path, "U", &target);
  EXPECT_EQ(d.format, "VTK StructuredGrid resampled");
  EXPECT_EQ(d.grid.shape(), (std::array<std::size_t, 3>{10, 8, 3}));
  std::size_t outside = 0;
  for (std::size_t n = 0; n < d.grid.node_count(); ++n) {
    const Point x = node3(d.grid, n);
    const double j = x[1] / 0.25, i = (x[0] - 0.1 * j) / 0.25;  // inverse of the shear
    const bool inside = i >= -1e-9 && i <= 4 + 1e-9 && j >= -1e-9 && j <= 4 + 1e-9;
    if (!inside) {
      ++outside;
      EXPECT_EQ(d.valid[n], 0) << "node " << n;
      continue;
    }
    ASSERT_EQ(d.valid[n], 1) << "node " << n << " at " << x[0] << " " << x[1];
    const Point u = linear_u(x);
    for (std::size_t c = 0; c < 3; ++c) EXPECT_NEAR(d.values[3 * n + c], u[c], 1e-12) << "node " << n;
  }
  EXPECT_GT(outside, 0u);
  EXPECT_EQ(d.invalid.outside, outside);
  EXPECT_EQ(d.invalid.total(), outside);

  // Without a target, the default grid over the grid's bounds, as for a mesh.
  const auto own = read_vtk_field<3>(path, "U");
  EXPECT_EQ(own.format, "VTK StructuredGrid resampled");
  const auto bounds = own.grid.bounds();
  EXPECT_NEAR(bounds.lower[0], 0.0, 1e-12);
  EXPECT_NEAR(bounds.upper[0], 1.4, 1e-12);
  EXPECT_NEAR(bounds.upper[1], 1.0, 1e-12);
  EXPECT_NEAR(bounds.upper[2], 1.0, 1e-12);
  for (std::size_t n = 0; n < own.grid.node_count(); ++n) {
    if (!own.valid[n]) continue;
    for (std::size_t c = 0; c < 3; ++c) EXPECT_NEAR(own.values[3 * n + c], linear_u(node3(own.grid, n))[c], 1e-12);
  }
}

// --- legacy files -----------------------------------------------------------------------------

TEST(ReadVtkField, LegacyFilesOfEveryKindAsciiAndBinary) {
  TempFolder dir;
  for (const bool binary : {false, true}) {
    SCOPED_TRACE(binary ? "binary" : "ascii");
    const std::string tag = binary ? "b" : "a";
    // STRUCTURED_POINTS: origin (1, -2, 0), spacing (0.5, 0.25, 0.125); U is not the active
    // vector (the writer makes it a FIELD array), W is.
    vtkNew<vtkImageData> image;
    image->SetDimensions(4, 3, 2);
    image->SetOrigin(1, -2, 0);
    image->SetSpacing(0.5, 0.25, 0.125);
    vtkNew<vtkPoints> image_points;
    for (vtkIdType p = 0; p < image->GetNumberOfPoints(); ++p) image_points->InsertNextPoint(image->GetPoint(p));
    image->GetPointData()->AddArray(vector_array("U", image_points, linear_u));
    auto w = vector_array("W", image_points, [](const Point&) { return Point{9, 9, 9}; });
    image->GetPointData()->SetVectors(w);
    const std::string sp = write_legacy<vtkStructuredPointsWriter>(image, dir.file(tag + "points.vtk"), binary);
    const auto a = read_vtk_field<3>(sp, "U");
    EXPECT_EQ(a.format, "VTK legacy STRUCTURED_POINTS");
    EXPECT_TRUE(a.grid.is_uniform());
    EXPECT_THAT(a.grid.axis(0).nodes(), ElementsAre(1.0, 1.5, 2.0, 2.5));
    EXPECT_THAT(a.grid.axis(2).nodes(), ElementsAre(0.0, 0.125));
    expect_field<3>(a, [&](std::size_t n) { return node3(a.grid, n); }, linear_u, 0.0);
    const auto aw = read_vtk_field<3>(sp, "W");
    EXPECT_EQ(aw.values[5], 9.0);

    // RECTILINEAR_GRID
    vtkNew<vtkRectilinearGrid> rg;
    rg->SetDimensions(3, 4, 1);
    vtkNew<vtkDoubleArray> xs, ys, zs;
    for (double v : {0.0, 0.5, 2.0}) xs->InsertNextValue(v);
    for (double v : {-1.0, 0.0, 0.25, 1.0}) ys->InsertNextValue(v);
    zs->InsertNextValue(0.75);
    rg->SetXCoordinates(xs);
    rg->SetYCoordinates(ys);
    rg->SetZCoordinates(zs);
    vtkNew<vtkPoints> rg_points;
    for (vtkIdType p = 0; p < rg->GetNumberOfPoints(); ++p) rg_points->InsertNextPoint(rg->GetPoint(p));
    rg->GetPointData()->AddArray(vector_array("U", rg_points, linear_u_2d));
    const std::string rp = write_legacy<vtkRectilinearGridWriter>(rg, dir.file(tag + "rect.vtk"), binary);
    const auto b = read_vtk_field<2>(rp, "U");
    EXPECT_EQ(b.format, "VTK legacy RECTILINEAR_GRID");
    EXPECT_THAT(b.grid.axis(1).nodes(), ElementsAre(-1.0, 0.0, 0.25, 1.0));
    expect_field<2>(b, [&](std::size_t n) { return node2(b.grid, n); }, linear_u_2d, 0.0);

    // STRUCTURED_GRID: tensor (read as it is) and curvilinear (resampled).
    const auto tensor = structured_grid({3, 3, 2}, [](int i, int j, int k) { return Point{0.5 * i, 0.25 * j * j, double(k)}; },
                                        linear_u);
    const std::string tp = write_legacy<vtkStructuredGridWriter>(tensor, dir.file(tag + "tensor.vtk"), binary);
    const auto c = read_vtk_field<3>(tp, "U");
    EXPECT_EQ(c.format, "VTK legacy STRUCTURED_GRID");
    EXPECT_THAT(c.grid.axis(1).nodes(), ElementsAre(0.0, 0.25, 1.0));
    expect_field<3>(c, [&](std::size_t n) { return node3(c.grid, n); }, linear_u, 0.0);

    const auto curved = structured_grid({3, 3, 2}, [](int i, int j, int k) { return Point{0.5 * i + 0.25 * j, 0.5 * j, double(k)}; },
                                        linear_u);
    const std::string cp = write_legacy<vtkStructuredGridWriter>(curved, dir.file(tag + "curved.vtk"), binary);
    const auto target = resample_grid<3>({0.5, 0, 0}, {1, 1, 1}, {3, 3, 2});  // inside the sheared block
    const auto e = read_vtk_field<3>(cp, "U", &target);
    EXPECT_EQ(e.format, "VTK legacy STRUCTURED_GRID resampled");
    expect_field<3>(e, [&](std::size_t n) { return node3(e.grid, n); }, linear_u, 1e-12);

    // UNSTRUCTURED_GRID
    const auto ug = box_mesh({2, 2, 2}, {0, 0, 0}, {1, 1, 1}, true, linear_u);
    const std::string up = write_legacy<vtkUnstructuredGridWriter>(ug, dir.file(tag + "mesh.vtk"), binary);
    const auto inner = resample_grid<3>({0, 0, 0}, {1, 1, 1}, {5, 3, 4});
    const auto f = read_vtk_field<3>(up, "U", &inner);
    EXPECT_EQ(f.format, "VTK legacy UNSTRUCTURED_GRID resampled");
    expect_field<3>(f, [&](std::size_t n) { return node3(f.grid, n); }, linear_u, 1e-12);
  }
}

// --- unstructured grids ------------------------------------------------------------------------

TEST(ReadVtkField, UnstructuredLinearFieldIsReproducedInsideAndInvalidOutside) {
  TempFolder dir;
  const Point lo{0, 0, 0}, hi{1, 2, 1};
  // Nodes every 0.2 from -0.3 (x) and -0.2 (y): 4 x nodes and 2 y nodes outside, the y nodes
  // 0 and 2 on the boundary (inside).
  const auto target = resample_grid<3>({-0.3, -0.2, 0.1}, {1.3, 2.2, 0.9}, {9, 13, 5});
  for (const bool tets : {false, true}) {
    SCOPED_TRACE(tets ? "tetrahedra" : "hexahedra");
    const auto ug = box_mesh({4, 8, 4}, lo, hi, tets, linear_u);
    const std::string path = write_xml<vtkXMLUnstructuredGridWriter>(ug, dir.file(tets ? "tets.vtu" : "hexes.vtu"));
    const auto d = read_vtk_field<3>(path, "U", &target);
    EXPECT_EQ(d.format, "VTK UnstructuredGrid resampled");
    EXPECT_EQ(d.source, path + " (point array 'U')");
    EXPECT_EQ(d.grid.shape(), (std::array<std::size_t, 3>{9, 13, 5}));
    const std::size_t outside = expect_inside_outside<3>(d, lo, hi, linear_u, 1e-12);
    EXPECT_EQ(outside, 9u * 13u * 5u - 5u * 11u * 5u);
    EXPECT_EQ(d.invalid.outside, outside);
    EXPECT_EQ(d.invalid.total(), outside);
  }
}

TEST(ReadVtkField, FlatUnstructuredMeshIsTwoDimensional) {
  TempFolder dir;
  const Point lo{0, 0, 0.5}, hi{2, 1, 0.5};
  const auto target = resample_grid<2>({-0.5, 0}, {2, 1.5}, {6, 7});
  for (const bool triangles : {false, true}) {
    SCOPED_TRACE(triangles ? "triangles" : "quadrilaterals");
    const auto ug = box_mesh({4, 2, 0}, lo, hi, triangles, linear_u_2d);
    const std::string path = write_xml<vtkXMLUnstructuredGridWriter>(ug, dir.file(triangles ? "tri.vtu" : "quad.vtu"));
    const auto d = read_vtk_field<2>(path, "U", &target);  // 3 components: w dropped
    const std::size_t outside = expect_inside_outside<2>(d, lo, hi, linear_u_2d, 1e-12, 0.5);
    EXPECT_EQ(outside, 6u * 7u - 5u * 5u);  // x: 0 to 2 by 0.5, y: 0 to 1 by 0.25
    EXPECT_EQ(d.invalid.outside, outside);
    EXPECT_THAT([&] { read_vtk_field<3>(path, "U"); },
                ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("the mesh is 2D"))));
  }
}

// A cell naming a point the mesh does not have (a corrupt or hand-edited file) is an error
// before anything reads through it.
TEST(ReadVtkField, CellsNamingMissingPointsAreRefused) {
  TempFolder dir;
  const auto target = resample_grid<3>({0, 0, 0}, {1, 1, 1}, {3, 3, 3});
  for (const vtkIdType bad : {vtkIdType(-5), vtkIdType(99)}) {
    auto ug = box_mesh({2, 2, 2}, {0, 0, 0}, {1, 1, 1}, false, linear_u);
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    ug->GetCellPoints(0, npts, pts);
    std::vector<vtkIdType> ids(pts, pts + npts);
    ids[3] = bad;
    ug->GetCells()->ReplaceCellAtId(0, npts, ids.data());
    const std::string path = write_xml<vtkXMLUnstructuredGridWriter>(ug, dir.file("bad.vtu"), vtkXMLWriter::Ascii);
    EXPECT_THAT([&] { read_vtk_field<3>(path, "U", &target); },
                ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("the cells name points"),
                                             HasSubstr("but the mesh has points 0 to 26"))))
        << bad;
  }
}

TEST(ReadVtkField, NaNInTheMeshIsNonFiniteAfterResampling) {
  TempFolder dir;
  auto ug = box_mesh({2, 2, 2}, {0, 0, 0}, {1, 1, 1}, false, linear_u);
  ug->GetPointData()->GetArray("U")->SetComponent(0, 1, std::numeric_limits<double>::quiet_NaN());  // corner (0,0,0)
  const std::string path = write_xml<vtkXMLUnstructuredGridWriter>(ug, dir.file("nan.vtu"));
  const auto target = resample_grid<3>({0, 0, 0}, {1, 1, 1}, {5, 5, 5});
  const auto d = read_vtk_field<3>(path, "U", &target);
  // Nodes inside the corner cell [0, 0.5]^3 see the NaN (with any weight, also 0); those on
  // its far faces may be found in it or in a neighbour; the others are valid.
  EXPECT_GE(d.invalid.non_finite, 8u);
  EXPECT_LE(d.invalid.non_finite, 27u);
  EXPECT_EQ(d.invalid.outside, 0u);
  for (std::size_t n = 0; n < d.grid.node_count(); ++n) {
    const auto ijk = d.grid.multi_index(n);
    const std::size_t far = std::max({ijk[0], ijk[1], ijk[2]});
    if (far <= 1) {
      EXPECT_EQ(d.valid[n], 0) << "node " << n;
      EXPECT_TRUE(std::isnan(d.values[3 * n]) && std::isnan(d.values[3 * n + 2])) << "node " << n;
    } else if (far >= 3) {
      EXPECT_EQ(d.valid[n], 1) << "node " << n;
    }
  }
}

// --- the default grid -------------------------------------------------------------------------

TEST(ReadVtkField, DefaultGridIsTheBoundingBoxSpacedByTheMedianEdge) {
  TempFolder dir;
  // Edges: 0.2 along x, 0.5 along y, 0.25 along z, as many of each: the median is 0.25.
  const Point lo{1, 0, -1}, hi{2, 1, 0};
  const auto ug = box_mesh({5, 2, 4}, lo, hi, false, linear_u);
  const std::string path = write_xml<vtkXMLUnstructuredGridWriter>(ug, dir.file("graded.vtu"));
  const auto d = read_vtk_field<3>(path, "U");
  EXPECT_EQ(d.grid.shape(), (std::array<std::size_t, 3>{5, 5, 5}));
  EXPECT_EQ(d.grid.bounds().lower, (Vec<3>{1, 0, -1}));
  EXPECT_EQ(d.grid.bounds().upper, (Vec<3>{2, 1, 0}));
  expect_field<3>(d, [&](std::size_t n) { return node3(d.grid, n); }, linear_u, 1e-12);  // all on the mesh

  // In 2D the edges along z drop out: 0.2 and 0.5 remain, the (upper) median is 0.5.
  const auto flat = box_mesh({5, 2, 0}, {0, 0, 0}, {1, 1, 0}, false, linear_u_2d);
  const std::string path2 = write_xml<vtkXMLUnstructuredGridWriter>(flat, dir.file("flat.vtu"));
  const auto e = read_vtk_field<2>(path2, "U");
  EXPECT_EQ(e.grid.shape(), (std::array<std::size_t, 2>{3, 3}));
  expect_field<2>(e, [&](std::size_t n) { return node2(e.grid, n); }, linear_u_2d, 1e-12);
}

// --- OpenFOAM ---------------------------------------------------------------------------------

TEST(ReadVtkField, OpenFoamCaseLatestTimeOrTheOneAskedFor) {
  TempFolder dir;
  const FoamCase foam(dir.path() / "cavity", {3, 2, 2}, {0, 0, 0}, {3, 2, 2}, false);
  foam.write_velocity("0", {1, 2, 3});
  foam.write_velocity("0.5", {4, -5, 0.25});
  foam.write_scalar("0.5", "p", 1);
  const std::string folder = foam.folder().string();
  std::ofstream(foam.folder() / "cavity.foam");

  EXPECT_THAT(openfoam_times(folder), ElementsAre(0.0, 0.5));
  for (const std::string& path : {folder, folder + "/cavity.foam", folder + "/other.OpenFOAM",
                                  folder + "/system/controlDict"}) {
    SCOPED_TRACE(path);
    const auto d = read_vtk_field<3>(path, "U");  // the default grid: 4 x 3 x 3 nodes on the unit cells
    EXPECT_EQ(d.format, "OpenFOAM (VTK reader) resampled");
    EXPECT_EQ(d.source, path + " (field 'U', time 0.5)");
    EXPECT_EQ(d.time, 0.5);
    EXPECT_EQ(d.time_unit, "s");
    EXPECT_EQ(d.length_unit, "m");
    EXPECT_EQ(d.velocity_unit, "m/s");
    EXPECT_EQ(d.grid.shape(), (std::array<std::size_t, 3>{4, 3, 3}));
    expect_field<3>(d, [&](std::size_t n) { return node3(d.grid, n); },
                    [](const Point&) { return Point{4, -5, 0.25}; }, 0.0);
  }
  const auto first = read_vtk_field<3>(folder, "U", nullptr, 0.0);
  EXPECT_EQ(first.time, 0.0);
  EXPECT_EQ(first.values[0], 1.0);
  EXPECT_EQ(first.values[2], 3.0);

  // On a grid that sticks out of the mesh.
  const auto target = resample_grid<3>({-1, 0.5, 0.5}, {4, 1.5, 1.5}, {6, 2, 2});
  const auto d = read_vtk_field<3>(folder, "U", &target, 0.5);
  EXPECT_EQ(expect_inside_outside<3>(d, {0, 0, 0}, {3, 2, 2}, [](const Point&) { return Point{4, -5, 0.25}; }, 0.0),
            2u * 2u * 2u);
  EXPECT_EQ(d.invalid.outside, 8u);

  EXPECT_THAT([&] { read_vtk_field<3>(folder, "U", nullptr, 0.25); },
              ThrowsMessage<IoError>(AllOf(StartsWith(folder + ": "), HasSubstr("no time 0.25"), HasSubstr("0, 0.5"))));
  EXPECT_THAT([&] { read_vtk_field<3>(folder, "V"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(folder + ": "), HasSubstr("no field 'V' at time 0.5"),
                                           HasSubstr("fields present: U, p"))));
  EXPECT_THAT([&] { read_vtk_field<3>(folder, "p"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(folder + ": "), HasSubstr("'p' has 1 component"))));
}

TEST(ReadVtkField, OpenFoamLinearFieldIsReproducedAwayFromTheBoundary) {
  TempFolder dir;
  const FoamCase foam(dir.path() / "linear", {4, 4, 4}, {0, 0, 0}, {1, 1, 1}, false);
  foam.write_velocity("2", {}, linear_u);
  // The cell-to-point average of the 8 cells around an interior point is exact for a linear
  // field; points on the boundary take patch values. So nodes in [0.25, 0.75]^3 are exact
  // (to the reader's single precision).
  const auto target = resample_grid<3>({0.25, 0.25, 0.25}, {0.75, 0.75, 0.75}, {5, 5, 5});
  const auto d = read_vtk_field<3>(foam.folder().string(), "U", &target);
  expect_field<3>(d, [&](std::size_t n) { return node3(d.grid, n); }, linear_u, 2e-6);
}

TEST(ReadVtkField, OpenFoamTwoDimensionalCaseIsProbedOnItsMidPlane) {
  TempFolder dir;
  const FoamCase foam(dir.path() / "flat", {4, 2, 1}, {0, 0, -0.05}, {2, 1, 0.05}, true);
  foam.write_velocity("0", {1.5, -0.5, 0});
  foam.write_velocity("10", {0.75, 0.25, 0});
  const std::string folder = foam.folder().string();
  const auto d = read_vtk_field<2>(folder, "U");  // default grid: edges along z drop out
  EXPECT_EQ(d.grid.shape(), (std::array<std::size_t, 2>{5, 3}));
  EXPECT_EQ(d.time, 10.0);
  expect_field<2>(d, [&](std::size_t n) { return node2(d.grid, n); },
                  [](const Point&) { return Point{0.75, 0.25, 0}; }, 0.0);
  // Read in 3D it is one cell thick.
  const auto e = read_vtk_field<3>(folder, "U", nullptr, 0.0);
  EXPECT_EQ(e.values[0], 1.5);

  const FoamCase thick(dir.path() / "thick", {2, 2, 2}, {0, 0, 0}, {1, 1, 1}, false);
  thick.write_velocity("0", {1, 2, 3});
  EXPECT_THAT([&] { read_vtk_field<2>(thick.folder().string(), "U"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(thick.folder().string() + ": "), HasSubstr("the mesh is 3D"))));
}

TEST(ReadVtkFieldErrors, OpenFoamCaseThatDoesNotExistOrIsBroken) {
  TempFolder dir;
  const std::string absent = dir.file("nowhere"), marker = dir.file("nowhere/case.foam");
  EXPECT_THAT([&] { read_vtk_field<3>(absent, "U"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(absent + ": "), HasSubstr("no such"))));
  EXPECT_THAT([&] { read_vtk_field<3>(marker, "U"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(marker + ": "), HasSubstr("no such OpenFOAM case"))));
  EXPECT_THAT([&] { openfoam_times(marker); }, ThrowsMessage<IoError>(StartsWith(marker + ": no such OpenFOAM case")));
  fs::create_directories(dir.path() / "empty" / "system");
  EXPECT_THAT([&] { read_vtk_field<3>(dir.file("empty"), "U"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(dir.file("empty") + ": "), HasSubstr("no constant/polyMesh"))));

  const FoamCase foam(dir.path() / "cut", {2, 2, 2}, {0, 0, 0}, {1, 1, 1}, false);
  foam.write_velocity("1", {1, 2, 3});
  const fs::path points = foam.folder() / "constant" / "polyMesh" / "points";
  fs::resize_file(points, fs::file_size(points) * 2 / 3);
  const std::string folder = foam.folder().string();
  const std::string printed = stderr_of([&] {
    EXPECT_THAT([&] { read_vtk_field<3>(folder, "U"); },
                ThrowsMessage<IoError>(AllOf(StartsWith(folder + ": VTK cannot read the OpenFOAM case ("),
                                             HasSubstr("points"))));
  });
  EXPECT_EQ(printed, "") << "VTK must not print";
}

// --- errors -------------------------------------------------------------------------------------

TEST(ReadVtkFieldErrors, UnknownExtensionListsTheSupportedOnes) {
  TempFolder dir;
  const std::string path = dir.file("field.csv");
  std::ofstream(path) << "x,y,u,v\n";
  EXPECT_THAT([&] { read_vtk_field<2>(path, "U"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": unsupported file extension '.csv'"), HasSubstr(".vti"),
                                           HasSubstr(".vtr"), HasSubstr(".vts"), HasSubstr(".vtu"), HasSubstr(".vtk"),
                                           HasSubstr("OpenFOAM"))));
}

TEST(ReadVtkFieldErrors, MissingArrayListsThosePresentInEveryFormat) {
  TempFolder dir;
  const auto ug = box_mesh({1, 1, 1}, {0, 0, 0}, {1, 1, 1}, false, linear_u);
  const auto sg = structured_grid({2, 2, 2}, [](int i, int j, int k) { return Point{double(i), double(j), double(k)}; },
                                  linear_u);
  const std::vector<std::string> paths{write_xml<vtkXMLUnstructuredGridWriter>(ug, dir.file("m.vtu")),
                                       write_xml<vtkXMLStructuredGridWriter>(sg, dir.file("s.vts")),
                                       write_legacy<vtkUnstructuredGridWriter>(ug, dir.file("m.vtk"), false),
                                       write_legacy<vtkStructuredGridWriter>(sg, dir.file("s.vtk"), true)};
  for (const auto& path : paths) {
    SCOPED_TRACE(path);
    EXPECT_THAT([&] { read_vtk_field<3>(path, "velocity"); },
                ThrowsMessage<IoError>(AllOf(StartsWith(path + ": no point array 'velocity'; arrays present: "),
                                             HasSubstr("U (3 components)"), HasSubstr("p (1 component)"))));
    EXPECT_THAT([&] { read_vtk_field<3>(path, "p"); },
                ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("'p' has 1 component"),
                                             HasSubstr("expected 3"))));
  }
}

TEST(ReadVtkFieldErrors, TruncatedFilesAreIoErrorsAndPrintNothing) {
  TempFolder dir;
  const auto ug = box_mesh({3, 3, 3}, {0, 0, 0}, {1, 1, 1}, true, linear_u);
  const auto sg = structured_grid({4, 4, 4}, [](int i, int j, int k) { return Point{i + 0.1 * j, double(j), double(k)}; },
                                  linear_u);
  const std::vector<std::string> wholes{write_xml<vtkXMLUnstructuredGridWriter>(ug, dir.file("m.vtu")),
                                        write_xml<vtkXMLStructuredGridWriter>(sg, dir.file("s.vts"), vtkXMLWriter::Ascii),
                                        write_legacy<vtkUnstructuredGridWriter>(ug, dir.file("ma.vtk"), false),
                                        write_legacy<vtkUnstructuredGridWriter>(ug, dir.file("mb.vtk"), true),
                                        write_legacy<vtkStructuredGridWriter>(sg, dir.file("sb.vtk"), true)};
  const auto target = resample_grid<3>({0, 0, 0}, {1, 1, 1}, {3, 3, 3});
  for (const auto& whole : wholes) {
    const auto size = fs::file_size(whole);
    for (const double fraction : {0.02, 0.3, 0.6, 0.9, 0.99}) {
      SCOPED_TRACE(::testing::Message() << whole << " cut to " << fraction);
      const std::string path = dir.file("cut" + fs::path(whole).extension().string());
      fs::copy_file(whole, path, fs::copy_options::overwrite_existing);
      fs::resize_file(path, static_cast<std::uintmax_t>(double(size) * fraction));
      const bool legacy = fs::path(path).extension() == ".vtk";
      const std::string printed = stderr_of([&] {
        try {
          read_vtk_field<3>(path, "U", &target);
          ADD_FAILURE() << "no exception";
        } catch (const IoError& e) {
          EXPECT_THAT(e.what(), StartsWith(path + ": not a valid VTK "));
        }
      });
      // VTK 9.1's legacy readers report a short binary read with a generic warning (no
      // object to observe), which vtkLogger prints before anyone can catch it; they then
      // return the data set with uninitialised values. The reader turns it into an error.
      if (!legacy) {
        EXPECT_EQ(printed, "") << "VTK must not print";
      }
    }
  }
  EXPECT_EQ(vtkObject::GetGlobalWarningDisplay(), 1);
}

TEST(ReadVtkFieldErrors, MissingFileGarbageAndWrongDimension) {
  TempFolder dir;
  EXPECT_THAT([&] { read_vtk_field<3>(dir.file("absent.vtu"), "U"); },
              ThrowsMessage<IoError>(StartsWith(dir.file("absent.vtu") + ": cannot open file")));
  const std::string garbage = dir.file("garbage.vtk");
  std::ofstream(garbage) << "not a vtk file\n";
  EXPECT_THAT([&] { read_vtk_field<3>(garbage, "U"); },
              ThrowsMessage<IoError>(StartsWith(garbage + ": not a valid VTK legacy file (")));
  const std::string xml = dir.file("garbage.vts");
  std::ofstream(xml) << "<VTKFile type=\"StructuredGrid\"></VTKFile>\n";
  EXPECT_THAT([&] { read_vtk_field<3>(xml, "U"); },
              ThrowsMessage<IoError>(StartsWith(xml + ": not a valid VTK StructuredGrid file (")));

  const auto sg = structured_grid({3, 3, 3}, [](int i, int j, int k) { return Point{double(i), double(j), double(k)}; },
                                  linear_u);
  const std::string path = write_xml<vtkXMLStructuredGridWriter>(sg, dir.file("cube.vts"));
  EXPECT_THAT([&] { read_vtk_field<2>(path, "U"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("is 3D"), HasSubstr("3x3x3"))));

  // Polydata is not a mesh to resample.
  const std::string poly = dir.file("poly.vtk");
  std::ofstream(poly) << "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\nPOINTS 1 float\n0 0 0\n";
  EXPECT_THAT([&] { read_vtk_field<3>(poly, "U"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(poly + ": unsupported VTK legacy data set (POLYDATA)"),
                                           HasSubstr("UNSTRUCTURED_GRID"))));
}

TEST(ReadVtkFieldErrors, BadTargetOrTimeIsAConfigError) {
  TempFolder dir;
  const auto ug = box_mesh({1, 1, 1}, {0, 0, 0}, {1, 1, 1}, false, linear_u);
  const std::string path = write_xml<vtkXMLUnstructuredGridWriter>(ug, dir.file("m.vtu"));
  const auto one_node = resample_grid<3>({0, 0, 0}, {1, 1, 1}, {2, 1, 2});
  const auto empty_box = resample_grid<3>({0, 0, 0}, {1, 0, 1}, {2, 2, 2});
  EXPECT_THAT([&] { read_vtk_field<3>(path, "U", &one_node); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr(path), HasSubstr("at least 2 nodes along y"))));
  EXPECT_THAT([&] { read_vtk_field<3>(path, "U", &empty_box); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr(path), HasSubstr("upper > lower"))));
  EXPECT_THAT([&] { read_vtk_field<3>(path, "U", nullptr, 1.0); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr(path), HasSubstr("OpenFOAM"))));
}
