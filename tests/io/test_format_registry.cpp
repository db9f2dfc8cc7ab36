// The table of velocity formats (format_registry.hpp): its entries, the probes against full
// reads on every format, probes that read no data, per-format options reaching the readers,
// and meshes read once.
#include "partrans/io/format_registry.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkStructuredGrid.h>
#include <vtkStructuredPointsWriter.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridWriter.h>
#include <vtkXMLStructuredGridWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "foam_case.hpp"
#include "partrans/core/error.hpp"
#include "partrans/io/netcdf_reader.hpp"
#include "partrans/io/velocity_reader.hpp"
#include "partrans/io/vtk_reader.hpp"
#include "partrans/io/vtk_writer.hpp"
#include "temp_folder.hpp"

using namespace partrans;
using namespace partrans::io;
using partrans::io::testing::FoamCase;
using partrans::io::testing::TempFolder;
using ReadCounts = partrans::io::detail::ReadCounts;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

namespace {

namespace fs = std::filesystem;
using Point = std::array<double, 3>;

const std::string kPiv = std::string(PARTRANS_SOURCE_DIR) + "/tests/data/piv/";

Point linear_u(const Point& x) { return {1 + x[0] - 0.5 * x[1], 2 * x[1] + x[2], 0.25 - x[2]}; }

vtkNew<vtkDoubleArray> point_array(const char* name, vtkPoints* points, int components) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(points->GetNumberOfPoints());
  for (vtkIdType p = 0; p < points->GetNumberOfPoints(); ++p) {
    Point x;
    points->GetPoint(p, x.data());
    const Point v = linear_u(x);
    for (int c = 0; c < components; ++c) a->SetComponent(p, c, v[std::size_t(c)]);
  }
  return a;
}

/// Hexahedra filling [lo, hi] with n cells per axis (n[2] = 0: quadrilaterals in z = lo[2]),
/// point arrays U (3 components) and p (1).
vtkNew<vtkUnstructuredGrid> box_mesh(std::array<int, 3> n, Point lo, Point hi) {
  const bool flat = n[2] == 0;
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (int k = 0; k <= n[2]; ++k)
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
          const vtkIdType q[4] = {P(i, j, 0), P(i + 1, j, 0), P(i + 1, j + 1, 0), P(i, j + 1, 0)};
          ug->InsertNextCell(VTK_QUAD, 4, q);
        } else {
          const vtkIdType h[8] = {P(i, j, k),         P(i + 1, j, k),         P(i + 1, j + 1, k),
                                  P(i, j + 1, k),     P(i, j, k + 1),         P(i + 1, j, k + 1),
                                  P(i + 1, j + 1, k + 1), P(i, j + 1, k + 1)};
          ug->InsertNextCell(VTK_HEXAHEDRON, 8, h);
        }
      }
  ug->GetPointData()->AddArray(point_array("U", points, 3));
  ug->GetPointData()->AddArray(point_array("p", points, 1));
  return ug;
}

/// A structured grid of n points at map(i, j, k), arrays U and p.
vtkNew<vtkStructuredGrid> structured(std::array<int, 3> n, const std::function<Point(int, int, int)>& map) {
  vtkNew<vtkStructuredGrid> sg;
  sg->SetDimensions(n[0], n[1], n[2]);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) points->InsertNextPoint(map(i, j, k).data());
  sg->SetPoints(points);
  sg->GetPointData()->AddArray(point_array("U", points, 3));
  sg->GetPointData()->AddArray(point_array("p", points, 1));
  return sg;
}

template <class Writer>
std::string write_vtk(vtkDataObject* data, const std::string& path) {
  vtkNew<Writer> writer;
  writer->SetInputData(data);
  writer->SetFileName(path.c_str());
  EXPECT_EQ(writer->Write(), 1) << path;
  return path;
}

/// The probe of `path` says what the full read of it returns: dimension, grid, snapshots,
/// times, units, format.
template <int D>
void expect_probe_agrees(const std::string& path, const ReadOptions& options = {}) {
  SCOPED_TRACE(path);
  const FieldMetadata m = probe_velocity_file(path, options);
  const auto read = read_velocity_file<D>(path, options);
  ASSERT_FALSE(read.empty());
  EXPECT_EQ(m.path, path);
  EXPECT_EQ(m.format, resolve_format(path, options));
  EXPECT_EQ(m.dimension, D);
  EXPECT_EQ(velocity_file_dimension(path, options), D);
  EXPECT_EQ(m.snapshots, read.size());
  EXPECT_EQ(m.format_text, read[0].format);
  const Grid<D>& g = read[0].grid;
  EXPECT_EQ(m.node_count(), g.node_count());
  for (int a = 0; a < D; ++a) {
    SCOPED_TRACE(a);
    const AxisMetadata& x = m.axes[std::size_t(a)];
    EXPECT_EQ(x.size, g.shape(a));
    EXPECT_DOUBLE_EQ(x.first, g.axis(a).first());
    EXPECT_DOUBLE_EQ(x.last, g.axis(a).last());
    EXPECT_EQ(x.uniform, g.axis(a).is_uniform());
    if (!x.uniform) {
      EXPECT_EQ(x.nodes, g.axis(a).nodes());
    }
  }
  for (int a = D; a < 3; ++a) EXPECT_EQ(m.axes[std::size_t(a)].size, 0u);
  if (read[0].time) {
    ASSERT_EQ(m.times.size(), read.size());
    for (std::size_t k = 0; k < read.size(); ++k) EXPECT_EQ(m.times[k], *read[k].time);
  } else {
    EXPECT_TRUE(m.times.empty());
  }
  EXPECT_EQ(m.time_unit, read[0].time_unit);
  EXPECT_EQ(m.length_unit, read[0].length_unit);
  EXPECT_EQ(m.velocity_unit, read[0].velocity_unit);
  // One read of either dimension gives the same.
  const VelocitySnapshots any = read_velocity_file_any(path, options);
  EXPECT_EQ(any.dimension, D);
  ASSERT_EQ(any.get<D>().size(), read.size());
  EXPECT_EQ(any.get<D>()[0].values.size(), read[0].values.size());
}

ReadCounts operator-(const ReadCounts& a, const ReadCounts& b) {
  return {a.headers - b.headers, a.geometry - b.geometry, a.data - b.data};
}

/// What `f` read, by kind.
ReadCounts reads_of(const std::function<void()>& f) {
  const auto before = partrans::io::detail::read_counts();
  f();
  return partrans::io::detail::read_counts() - before;
}

long max_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

VectorFieldData<3> netcdf_snapshot(const Grid<3>& grid, double t) {
  VectorFieldData<3> d;
  d.grid = grid;
  d.values.resize(grid.node_count() * 3);
  for (std::size_t k = 0; k < d.values.size(); ++k) d.values[k] = t + 0.001 * double(k);
  d.valid.assign(grid.node_count(), 1);
  d.length_unit = "mm";
  d.velocity_unit = "m/s";
  d.time = t;
  d.time_unit = "hours since 2000-01-01 00:00:00";
  return d;
}

}  // namespace

// --- the table -----------------------------------------------------------------------------

TEST(FormatRegistry, EveryFormatIsCompleteAndNamedOnce) {
  const auto& table = velocity_format_table();
  ASSERT_EQ(table.size(), 12u);
  std::set<std::string> names;
  for (const auto& f : table) {
    SCOPED_TRACE(f.name);
    EXPECT_FALSE(f.name.empty());
    EXPECT_FALSE(f.doc.empty());
    EXPECT_TRUE(f.sniff);
    EXPECT_TRUE(f.probe);
    EXPECT_TRUE(f.read_2d);
    EXPECT_TRUE(f.read_3d);
    EXPECT_TRUE(f.read_any);
    EXPECT_TRUE(f.dimension == 0 || f.dimension == 2);
    EXPECT_TRUE(names.insert(f.name).second) << "named twice";
    EXPECT_EQ(find_velocity_format(f.name), &f);
    // Every name is a value of ReadOptions::format.
    ReadOptions o;
    o.format = f.name;
    EXPECT_EQ(resolve_format("whatever.dat", o), f.name);
  }
  EXPECT_EQ(find_velocity_format("tecplot"), nullptr);
  std::vector<std::string> listed;
  for (const auto& f : table) listed.push_back(f.name);
  EXPECT_EQ(velocity_formats(), listed);
  EXPECT_THAT(velocity_formats(), ElementsAre("vti", "vtr", "vts", "vtk", "vtu", "openfoam", "netcdf", "tsi", "davis",
                                              "openpiv", "pivlab", "csv"));
}

TEST(FormatRegistry, EachExtensionResolvesToItsFormat) {
  std::set<std::string> seen;
  for (const auto& f : velocity_format_table()) {
    for (const auto& ext : f.extensions) {
      SCOPED_TRACE(f.name + " ." + ext);
      EXPECT_TRUE(seen.insert(ext).second) << "extension of two formats";
      std::string upper = ext;
      std::transform(upper.begin(), upper.end(), upper.begin(), [](unsigned char c) { return char(std::toupper(c)); });
      // Decided by the name alone: the files need not exist.
      EXPECT_EQ(resolve_format("/nonexistent/field." + ext, ReadOptions{}), f.name);
      EXPECT_EQ(resolve_format("/nonexistent/field." + upper, ReadOptions{}), f.name);
      EXPECT_TRUE(f.sniff("/nonexistent/field." + ext));
    }
    // The PIV exports share .txt: their first lines decide.
    if (f.dimension == 2) {
      EXPECT_TRUE(f.extensions.empty()) << f.name;
    }
  }
}

TEST(FormatRegistry, SniffsLookAtNamesAndFirstBytes) {
  TempFolder dir;
  // NetCDF by its signature, whatever the extension.
  const Grid<3> grid(std::array<Axis, 3>{Axis::uniform(0, 1, 3), Axis::uniform(0, 1, 2), Axis::uniform(0, 2, 2)});
  write_netcdf<3>(dir.file("flow.dat"), {netcdf_snapshot(grid, 0)});
  EXPECT_EQ(resolve_format(dir.file("flow.dat"), ReadOptions{}), "netcdf");
  // PIV exports by their first lines, each sniff accepting its own only.
  const std::vector<std::pair<std::string, std::string>> piv = {
      {"insight_soapfilm.vec", "tsi"}, {"davis_B00001.txt", "davis"}, {"openpiv_exp1_001_b.txt", "openpiv"}};
  for (const auto& [file, name] : piv) {
    for (const auto& f : velocity_format_table())
      EXPECT_EQ(f.sniff(kPiv + file), f.name == name) << file << " " << f.name;
    EXPECT_EQ(resolve_format(kPiv + file, ReadOptions{}), name);
  }
  std::ofstream(dir.file("table.txt")) << "x [mm],y [mm],u [m/s],v [m/s]\n0,0,1,2\n1,0,1,2\n0,1,1,2\n1,1,1,2\n";
  EXPECT_EQ(resolve_format(dir.file("table.txt"), ReadOptions{}), "csv");
  // OpenFOAM by its folder, marker or controlDict.
  FoamCase foam(dir.path() / "cavity", {2, 2, 2}, {0, 0, 0}, {1, 1, 1}, false);
  EXPECT_EQ(resolve_format(foam.folder().string(), ReadOptions{}), "openfoam");
  EXPECT_EQ(resolve_format((foam.folder() / "system" / "controlDict").string(), ReadOptions{}), "openfoam");
  // Nothing: the PIV detection's reason, or the missing file.
  std::ofstream(dir.file("notes.txt")) << "just some words\n";
  EXPECT_THAT([&] { resolve_format(dir.file("notes.txt"), ReadOptions{}); },
              ThrowsMessage<IoError>(HasSubstr("cannot tell the PIV format")));
  EXPECT_THAT([] { resolve_format("/nonexistent/field.txt", ReadOptions{}); },
              ThrowsMessage<IoError>(HasSubstr("cannot open file")));
}

// --- probes against full reads -----------------------------------------------------------

TEST(ProbeAgreesWithRead, PivExportsInTestData) {
  expect_probe_agrees<2>(kPiv + "insight_soapfilm.vec");
  expect_probe_agrees<2>(kPiv + "davis_B00001.txt");
  expect_probe_agrees<2>(kPiv + "openpiv_exp1_001_b.txt");
  const FieldMetadata m = probe_velocity_file(kPiv + "davis_B00001.txt", ReadOptions{});
  EXPECT_EQ(m.format, "davis");
  EXPECT_EQ(m.file_shape, (std::array<std::size_t, 3>{64, 64, 1}));
  EXPECT_EQ(m.length_unit, "mm");
  EXPECT_THAT(m.arrays, ElementsAre(ArrayInfo{"velocity", 2}));
  // A PIV export is a plane: no probe needed for its dimension.
  EXPECT_EQ(reads_of([] { (void)velocity_file_dimension(kPiv + "davis_B00001.txt", ReadOptions{}); }).data, 0u);
}

TEST(ProbeAgreesWithRead, ImageDataAndRectilinearGridFromTheirHeaders) {
  TempFolder dir;
  const auto uniform = Grid<2>::uniform({{0, -1}, {2, 1}}, {5, 3});
  const Grid<3> stretched(std::array<Axis, 3>{Axis::from_nodes({0, 1, 3}), Axis::uniform(-1, 1, 3),
                                              Axis::from_nodes({0, 0.5, 2, 2.25})});
  const Grid<3> cube = Grid<3>::uniform({{0, 0, 0}, {1, 2, 3}}, {3, 4, 5});
  std::vector<double> u2(uniform.node_count() * 2, 1.0), u3(stretched.node_count() * 3, 2.0),
      c3(cube.node_count() * 3, 3.0), s(cube.node_count(), 4.0);
  write_grid<2>(dir.file("plane.vti"), uniform, {{"U", &u2, 2}});
  write_grid<3>(dir.file("stretched.vtr"), stretched, {{"U", &u3, 3}});
  write_grid<3>(dir.file("cube.vti"), cube, {{"p", &s, 1}, {"U", &c3, 3}});
  expect_probe_agrees<2>(dir.file("plane.vti"));
  expect_probe_agrees<3>(dir.file("stretched.vtr"));
  expect_probe_agrees<3>(dir.file("cube.vti"));

  // The arrays are those of the file, with their components, as a full read lists them.
  const FieldMetadata m = probe_velocity_file(dir.file("cube.vti"), ReadOptions{});
  EXPECT_THAT(m.arrays, ElementsAre(ArrayInfo{"p", 1}, ArrayInfo{"U", 3}));
  std::vector<ArrayInfo> listed;
  for (const auto& [name, n] : vtk_point_arrays(dir.file("cube.vti"))) listed.push_back({name, n});
  EXPECT_EQ(m.arrays, listed);
  EXPECT_EQ(m.file_shape, (std::array<std::size_t, 3>{3, 4, 5}));
  EXPECT_EQ(m.upper, (std::array<double, 3>{1, 2, 3}));
  // 2-component arrays are written with 3 (write_grid); the z extent of a plane is one node.
  const FieldMetadata p = probe_velocity_file(dir.file("plane.vti"), ReadOptions{});
  EXPECT_THAT(p.arrays, ElementsAre(ArrayInfo{"U", 3}));
  EXPECT_EQ(p.file_shape, (std::array<std::size_t, 3>{5, 3, 1}));

  // What they read: the header (and a .vtr's coordinates), never the point data.
  const auto vti = reads_of([&] { (void)probe_velocity_file(dir.file("cube.vti"), ReadOptions{}); });
  EXPECT_EQ(vti.data, 0u);
  EXPECT_EQ(vti.geometry, 0u);
  EXPECT_GE(vti.headers, 1u);
  const auto vtr = reads_of([&] { (void)probe_velocity_file(dir.file("stretched.vtr"), ReadOptions{}); });
  EXPECT_EQ(vtr.data, 0u);
  EXPECT_EQ(vtr.geometry, 1u);
  const auto dim = reads_of([&] { (void)velocity_file_dimension(dir.file("stretched.vtr"), ReadOptions{}); });
  EXPECT_EQ(dim.data + dim.geometry, 0u);
}

TEST(ProbeAgreesWithRead, StructuredGridsTensorAndCurvilinear) {
  TempFolder dir;
  const auto x = [](int i) { return -1 + 0.1 * i + 0.05 * i * i; };
  const auto tensor = structured({4, 3, 5}, [&](int i, int j, int k) { return Point{x(i), 2.0 + j, 0.3 * k}; });
  const std::string t = write_vtk<vtkXMLStructuredGridWriter>(tensor, dir.file("tensor.vts"));
  expect_probe_agrees<3>(t);
  EXPECT_FALSE(probe_velocity_file(t, ReadOptions{}).resampled);

  // Sheared: resampled, onto the default grid or one of resample_shape over its box.
  const auto sheared = structured({5, 4, 3}, [](int i, int j, int k) { return Point{i + 0.3 * j, 1.0 * j, 0.5 * k}; });
  const std::string c = write_vtk<vtkXMLStructuredGridWriter>(sheared, dir.file("sheared.vts"));
  expect_probe_agrees<3>(c);
  ReadOptions shaped;
  shaped.resample_shape = {7, 5, 3};
  expect_probe_agrees<3>(c, shaped);
  const FieldMetadata m = probe_velocity_file(c, shaped);
  EXPECT_TRUE(m.resampled);
  EXPECT_EQ(m.mesh_points, 60u);
  EXPECT_EQ(m.axes[0].size, 7u);
  EXPECT_DOUBLE_EQ(m.axes[0].last, 4 + 0.3 * 3);
  EXPECT_THAT(m.arrays, ElementsAre(ArrayInfo{"U", 3}, ArrayInfo{"p", 1}));

  // A plane of structured points: 2D from the header alone.
  const auto flat = structured({3, 4, 1}, [](int i, int j, int) { return Point{0.5 * i, 0.25 * j, 1.5}; });
  const std::string f = write_vtk<vtkXMLStructuredGridWriter>(flat, dir.file("flat.vts"));
  expect_probe_agrees<2>(f);
  const auto dim = reads_of([&] { EXPECT_EQ(velocity_file_dimension(f, ReadOptions{}), 2); });
  EXPECT_EQ(dim.data + dim.geometry, 0u);
  // The probe reads the points, not the arrays.
  const auto probe = reads_of([&] { (void)probe_velocity_file(c, ReadOptions{}); });
  EXPECT_EQ(probe.data, 0u);
  EXPECT_EQ(probe.geometry, 1u);
}

TEST(ProbeAgreesWithRead, UnstructuredMeshesTwoAndThreeDimensional) {
  TempFolder dir;
  const auto cube = box_mesh({4, 3, 2}, {0, 0, 0}, {2, 1.5, 1});
  const auto plane = box_mesh({5, 4, 0}, {-1, 0, 0.5}, {1, 2, 0.5});
  const std::string c = write_vtk<vtkXMLUnstructuredGridWriter>(cube, dir.file("cube.vtu"));
  const std::string p = write_vtk<vtkXMLUnstructuredGridWriter>(plane, dir.file("plane.vtu"));
  expect_probe_agrees<3>(c);
  expect_probe_agrees<2>(p);
  ReadOptions shaped;
  shaped.resample_shape = {9, 5, 3};
  expect_probe_agrees<3>(c, shaped);
  const FieldMetadata m = probe_velocity_file(c, shaped);
  EXPECT_TRUE(m.resampled);
  EXPECT_EQ(m.mesh_points, 5u * 4u * 3u);
  EXPECT_EQ(m.mesh_cells, 24u);
  EXPECT_EQ(m.format_text, "VTK UnstructuredGrid resampled");
  EXPECT_THAT(m.arrays, ElementsAre(ArrayInfo{"U", 3}, ArrayInfo{"p", 1}));
  EXPECT_EQ(m.upper, (std::array<double, 3>{2, 1.5, 1}));
  // A flat mesh read as 2D; told, a one-cell-thick one too.
  ReadOptions as_2d;
  as_2d.dimension = 2;
  const auto thin = box_mesh({4, 4, 1}, {0, 0, 0}, {1, 1, 0.1});
  const std::string t = write_vtk<vtkXMLUnstructuredGridWriter>(thin, dir.file("thin.vtu"));
  EXPECT_EQ(velocity_file_dimension(t, ReadOptions{}), 3);
  expect_probe_agrees<2>(t, as_2d);
}

TEST(ProbeAgreesWithRead, LegacyFiles) {
  TempFolder dir;
  vtkNew<vtkImageData> image;
  image->SetDimensions(4, 3, 2);
  image->SetOrigin(1, 2, 3);
  image->SetSpacing(0.5, 0.25, 1);
  vtkNew<vtkPoints> image_points;
  for (vtkIdType n = 0; n < image->GetNumberOfPoints(); ++n) image_points->InsertNextPoint(image->GetPoint(n));
  image->GetPointData()->AddArray(point_array("U", image_points, 3));
  const std::string sp = write_vtk<vtkStructuredPointsWriter>(image, dir.file("points.vtk"));
  expect_probe_agrees<3>(sp);
  EXPECT_THAT(probe_velocity_file(sp, ReadOptions{}).arrays, ElementsAre(ArrayInfo{"U", 3}));
  const auto mesh = box_mesh({3, 3, 2}, {0, 0, 0}, {1, 1, 1});
  const std::string ug = write_vtk<vtkUnstructuredGridWriter>(mesh, dir.file("mesh.vtk"));
  expect_probe_agrees<3>(ug);
  EXPECT_EQ(probe_velocity_file(ug, ReadOptions{}).format_text, "VTK legacy UNSTRUCTURED_GRID resampled");
}

TEST(ProbeAgreesWithRead, OpenFoamCase) {
  TempFolder dir;
  FoamCase foam(dir.path() / "box", {4, 3, 2}, {0, 0, 0}, {2, 1.5, 1}, false);
  foam.write_velocity("0", {1, 0, 0});
  foam.write_velocity("0.5", {0, 1, 0}, [](const Point& x) { return linear_u(x); });
  foam.write_scalar("0.5", "p", 1.0);
  const std::string path = foam.folder().string();
  expect_probe_agrees<3>(path);
  const FieldMetadata m = probe_velocity_file(path, ReadOptions{});
  EXPECT_EQ(m.format, "openfoam");
  EXPECT_THAT(m.times, ElementsAre(0.5));
  EXPECT_EQ(m.time_unit, "s");
  EXPECT_EQ(m.velocity_unit, "m/s");
  EXPECT_THAT(m.arrays, ::testing::UnorderedElementsAre(ArrayInfo{"U", 3}, ArrayInfo{"p", 1}));
  ReadOptions first;
  first.time = 0.0;
  expect_probe_agrees<3>(path, first);
  EXPECT_THAT(probe_velocity_file(path, first).times, ElementsAre(0.0));
  // The probe reads the mesh without the field; a read reads the mesh once, with it.
  const auto probe = reads_of([&] { (void)probe_velocity_file(path, ReadOptions{}); });
  EXPECT_EQ(probe.data, 0u);
  EXPECT_EQ(probe.geometry, 1u);
  const auto read = reads_of([&] { (void)read_velocity_file_any(path, ReadOptions{}); });
  EXPECT_EQ(read.data, 1u);
  EXPECT_EQ(read.geometry, 0u);
}

TEST(ProbeAgreesWithRead, NetcdfWithTimesAndWithout) {
  TempFolder dir;
  const Grid<3> grid(std::array<Axis, 3>{Axis::from_nodes({0, 0.1, 0.3}), Axis::uniform(0, 1, 3),
                                         Axis::uniform(0, 2, 4)});
  std::vector<VectorFieldData<3>> steps;
  for (double t : {0.5, 1.0, 1.5, 4.0}) steps.push_back(netcdf_snapshot(grid, t));
  const std::string nc = dir.file("steps.nc");
  write_netcdf<3>(nc, steps);
  expect_probe_agrees<3>(nc);
  const FieldMetadata m = probe_velocity_file(nc, ReadOptions{});
  EXPECT_EQ(m.snapshots, 4u);
  EXPECT_THAT(m.times, ElementsAre(0.5, 1.0, 1.5, 4.0));
  EXPECT_EQ(m.time_unit, "hours since 2000-01-01 00:00:00");
  EXPECT_EQ(m.length_unit, "mm");
  EXPECT_EQ(m.velocity, "u, v, w");
  EXPECT_THAT(m.arrays, ElementsAre(ArrayInfo{"u", 1}, ArrayInfo{"v", 1}, ArrayInfo{"w", 1}));
  const auto probe = reads_of([&] { (void)probe_velocity_file(nc, ReadOptions{}); });
  EXPECT_EQ(probe.data, 0u);

  VectorFieldData<2> plane;
  plane.grid = Grid<2>::uniform({{0, 0}, {1, 2}}, {4, 3});
  plane.values.assign(plane.grid.node_count() * 2, 0.5);
  plane.valid.assign(plane.grid.node_count(), 1);
  const std::string nc2 = dir.file("plane.nc");
  write_netcdf<2>(nc2, {plane});
  expect_probe_agrees<2>(nc2);
  EXPECT_TRUE(probe_velocity_file(nc2, ReadOptions{}).times.empty());
}

// --- headers claiming more than is there -----------------------------------------------------

TEST(ProbeReadsNoData, HugeImageDataHeaderIsProbedAndItsReadFailsCleanly) {
  TempFolder dir;
  const std::string path = dir.file("huge.vti");
  std::ofstream(path) << R"(<?xml version="1.0"?>
<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <ImageData WholeExtent="0 99999 0 99999 0 99999" Origin="0 0 0" Spacing="0.001 0.001 0.001" Direction="1 0 0 0 1 0 0 0 1">
    <Piece Extent="0 99999 0 99999 0 99999">
      <PointData Vectors="U">
        <DataArray type="Float64" Name="U" NumberOfComponents="3" format="appended" offset="0"/>
      </PointData>
      <CellData>
      </CellData>
    </Piece>
  </ImageData>
  <AppendedData encoding="raw">
   _
  </AppendedData>
</VTKFile>
)";
  const long rss_before = max_rss_kib();
  FieldMetadata m;
  const auto reads = reads_of([&] { m = probe_velocity_file(path, ReadOptions{}); });
  EXPECT_LT(max_rss_kib() - rss_before, 64 * 1024) << "KiB more at the peak";
  EXPECT_EQ(reads.data + reads.geometry, 0u);
  EXPECT_EQ(m.dimension, 3);
  EXPECT_EQ(m.file_shape, (std::array<std::size_t, 3>{100000, 100000, 100000}));
  EXPECT_EQ(m.node_count(), std::size_t{1000000000000000});
  EXPECT_DOUBLE_EQ(m.axes[2].last, 99.999);
  EXPECT_THAT(m.arrays, ElementsAre(ArrayInfo{"U", 3}));
  EXPECT_THAT([&] { (void)read_velocity_file<3>(path, ReadOptions{}); },
              ThrowsMessage<IoError>(AllOf(HasSubstr(path), HasSubstr("100000x100000x100000"),
                                           HasSubstr("more than the"))));
}

// --- per-format options, partial reads, one read per mesh ----------------------------------

TEST(ReadOptionsReachTheReaders, DavisZeroVectors) {
  const std::string davis = kPiv + "davis_B00001.txt";
  const auto flagged = read_velocity_file<2>(davis, ReadOptions{});
  EXPECT_EQ(flagged.at(0).invalid.flagged, 2530u);
  ReadOptions keep;
  keep.piv.davis_zero_is_invalid = false;
  const auto kept = read_velocity_file<2>(davis, keep);
  EXPECT_EQ(kept.at(0).invalid.total(), 0u);
  keep.format = "davis";
  EXPECT_EQ(read_velocity_file_any(davis, keep).in_2d.at(0).invalid.total(), 0u);
}

TEST(ReadOptionsReachTheReaders, SnapshotRangeReadsSomeTimeSteps) {
  TempFolder dir;
  const Grid<3> grid = Grid<3>::uniform({{0, 0, 0}, {1, 1, 1}}, {2, 3, 2});
  std::vector<VectorFieldData<3>> steps;
  for (double t : {1.0, 2.0, 3.0, 4.0}) steps.push_back(netcdf_snapshot(grid, t));
  const std::string nc = dir.file("steps.nc");
  write_netcdf<3>(nc, steps);
  ReadOptions o;
  o.snapshots = {1, 2};
  const auto middle = read_velocity_file<3>(nc, o);
  ASSERT_EQ(middle.size(), 2u);
  EXPECT_EQ(*middle[0].time, 2.0);
  EXPECT_EQ(*middle[1].time, 3.0);
  EXPECT_EQ(middle[1].values, steps[2].values);
  o.snapshots = {3, SnapshotRange::all};
  EXPECT_EQ(read_velocity_file_any(nc, o).in_3d.size(), 1u);
  o.snapshots = {4, 1};
  EXPECT_THAT([&] { (void)read_velocity_file<3>(nc, o); }, ThrowsMessage<ConfigError>(HasSubstr("the file has 4")));
  o.snapshots = {1, 1};
  EXPECT_THAT([&] { (void)read_velocity_file<2>(kPiv + "davis_B00001.txt", o); },
              ThrowsMessage<ConfigError>(HasSubstr("the file has 1")));
}

TEST(MeshReadOnce, ResampleShapeTakesTheBoxFromTheMeshInMemory) {
  TempFolder dir;
  const auto cube = box_mesh({4, 3, 2}, {0, 0, 0}, {2, 1.5, 1});
  const std::string path = write_vtk<vtkXMLUnstructuredGridWriter>(cube, dir.file("cube.vtu"));
  ReadOptions o;
  o.resample_shape = {5, 4, 3};
  std::vector<VectorFieldData<3>> read;
  const auto counts = reads_of([&] { read = read_velocity_file<3>(path, o); });
  EXPECT_EQ(counts.data, 1u);
  EXPECT_EQ(counts.geometry, 0u);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].grid.shape(), (std::array<std::size_t, 3>{5, 4, 3}));
  EXPECT_EQ(read[0].grid.axis(0).last(), 2.0);
  EXPECT_EQ(read[0].grid.axis(1).last(), 1.5);
  EXPECT_EQ(read[0].invalid.total(), 0u);
  // The linear field is reproduced at the nodes.
  for (std::size_t n = 0; n < read[0].grid.node_count(); ++n) {
    const auto x = read[0].grid.node(n);
    const Point u = linear_u({x[0], x[1], x[2]});
    for (std::size_t c = 0; c < 3; ++c) EXPECT_NEAR(read[0].values[n * 3 + c], u[c], 1e-12);
  }
  // Dimension and data in one read, as an application that does not know the dimension needs.
  const auto any = reads_of([&] { EXPECT_EQ(read_velocity_file_any(path, o).dimension, 3); });
  EXPECT_EQ(any.data, 1u);
  EXPECT_EQ(any.geometry, 0u);
  // A legacy mesh too.
  const std::string legacy = write_vtk<vtkUnstructuredGridWriter>(cube, dir.file("cube.vtk"));
  EXPECT_EQ(reads_of([&] { (void)read_velocity_file<3>(legacy, o); }).data, 1u);
  // The wrong number of entries is a ConfigError, before anything is read.
  o.resample_shape = {5, 4};
  EXPECT_THAT([&] { (void)read_velocity_file<3>(path, o); },
              ThrowsMessage<ConfigError>(HasSubstr("resample shape has 2 entries, expected 3")));
}

TEST(VelocityArray, ChosenFromTheFileWhenNoneIsAsked) {
  TempFolder dir;
  const auto grid = Grid<2>::uniform({{0, 0}, {1, 1}}, {4, 3});
  std::vector<double> u(grid.node_count() * 2, 1.5), p(grid.node_count(), 3.0);
  write_grid<2>(dir.file("flow.vti"), grid, {{"p", &p, 1}, {"velocity", &u, 2}});
  ReadOptions chosen;
  chosen.array.clear();
  const VelocityArray a = velocity_array(dir.file("flow.vti"), chosen);
  EXPECT_EQ(a.name, "velocity");
  EXPECT_EQ(a.reason, "the file's only vector point array");
  EXPECT_THAT(a.arrays, ElementsAre(ArrayInfo{"p", 1}, ArrayInfo{"velocity", 3}));
  // The probe names it from its own look at the header (one probe, not two), and the read takes it.
  const auto probed = reads_of([&] { EXPECT_EQ(probe_velocity_file(dir.file("flow.vti"), chosen).velocity, "velocity"); });
  EXPECT_EQ(probed.data, 0u);
  const auto read = read_velocity_file<2>(dir.file("flow.vti"), chosen);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_DOUBLE_EQ(read[0].values[0], 1.5);
  EXPECT_THAT(read[0].source, HasSubstr("'velocity'"));
  // Asked for: as asked, nothing probed. The library's default is still U.
  EXPECT_EQ(velocity_array(dir.file("flow.vti"), ReadOptions{}).reason, "as asked");
  EXPECT_EQ(ReadOptions{}.array, "U");
  // PIV exports have no named array.
  EXPECT_TRUE(velocity_array(kPiv + "insight_soapfilm.vec", chosen).name.empty());
}
