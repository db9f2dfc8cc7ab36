#include "partrans/io/vtk_writer.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkRectilinearGrid.h>
#include <vtkAOSDataArrayTemplate.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLRectilinearGridReader.h>

#include "partrans/core/error.hpp"
#include "temp_folder.hpp"

namespace fs = std::filesystem;
using namespace partrans;
using partrans::io::NamedArray;
using partrans::io::PvdCollection;
using partrans::io::write_grid;
using partrans::io::write_particles_vtp;
using partrans::io::testing::TempFolder;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

namespace {

template <int D>
ParticleStore<D> some_particles(std::size_t n) {
  ParticleStore<D> ps;
  for (std::size_t p = 0; p < n; ++p) {
    Vec<D> x;
    for (int a = 0; a < D; ++a) x[a] = 0.1 * double(p) + a + 1.0 / 3.0;
    ps.add(x, 1e-3 * double(p + 1), 2.0 - 0.01 * double(p));
  }
  ps.log_volume[0] += 0.25;  // a deformed particle: volume != nominal volume
  ps.id[1] = 1ull << 60;     // ids beyond 32 bits survive
  return ps;
}

vtkDataArray* point_array(vtkDataSet* data, const char* name) {
  vtkDataArray* a = data->GetPointData()->GetArray(name);
  EXPECT_NE(a, nullptr) << "no point array " << name;
  return a;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

// --- particles ------------------------------------------------------------------------------

template <class Dim>
class WriteVtkParticles : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(WriteVtkParticles, Dims);

TYPED_TEST(WriteVtkParticles, ReadBackByVtkAsVerticesWithAllArrays) {
  constexpr int D = TypeParam::value;
  TempFolder dir;
  const auto ps = some_particles<D>(37);
  const std::string path = dir.file("particles.vtp");
  write_particles_vtp<D>(path, ps);
  EXPECT_THAT(dir.entries(), ElementsAre("particles.vtp"));

  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  ASSERT_EQ(poly->GetNumberOfPoints(), 37);
  EXPECT_EQ(poly->GetNumberOfVerts(), 37);
  EXPECT_EQ(poly->GetNumberOfCells(), 37);
  EXPECT_EQ(poly->GetPointData()->GetNumberOfArrays(), 5);
  for (vtkIdType p = 0; p < 37; ++p) {
    double x[3];
    poly->GetPoint(p, x);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(x[a], a < D ? ps.position[a][std::size_t(p)] : 0.0);
  }
  vtkCellArray* verts = poly->GetVerts();
  for (vtkIdType c = 0; c < 37; ++c) {
    ASSERT_EQ(verts->GetCellSize(c), 1);
    vtkIdType npts;
    const vtkIdType* ids;
    verts->GetCellAtId(c, npts, ids);
    EXPECT_EQ(ids[0], c);
  }
  auto* concentration = point_array(poly, "concentration");
  auto* weight = point_array(poly, "weight");
  auto* volume = point_array(poly, "volume");
  auto* nominal = point_array(poly, "nominal_volume");
  // The reader makes a vtkUnsignedLongArray (not the vtkTypeUInt64Array subclass written).
  vtkAbstractArray* id_array = poly->GetPointData()->GetAbstractArray("id");
  ASSERT_NE(id_array, nullptr);
  EXPECT_EQ(id_array->GetDataType(), VTK_TYPE_UINT64);
  auto* id = vtkArrayDownCast<vtkAOSDataArrayTemplate<vtkTypeUInt64>>(id_array);
  ASSERT_TRUE(concentration && weight && volume && nominal && id);
  for (vtkIdType p = 0; p < 37; ++p) {
    const auto q = std::size_t(p);
    EXPECT_EQ(concentration->GetComponent(p, 0), ps.concentration[q]);
    EXPECT_EQ(weight->GetComponent(p, 0), ps.weight[q]);
    EXPECT_EQ(volume->GetComponent(p, 0), std::exp(ps.log_volume[q]));
    EXPECT_EQ(nominal->GetComponent(p, 0), ps.nominal_volume[q]);
    EXPECT_EQ(id->GetValue(p), ps.id[q]);
  }
  EXPECT_NE(volume->GetComponent(0, 0), nominal->GetComponent(0, 0));
  EXPECT_EQ(id->GetValue(1), 1ull << 60);
}

TEST(WriteVtkParticles, EmptyStoreWritesAValidFile) {
  TempFolder dir;
  const std::string path = dir.file("none.vtp");
  write_particles_vtp<2>(path, ParticleStore<2>{});
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  EXPECT_EQ(reader->GetOutput()->GetNumberOfPoints(), 0);
}

TEST(WriteVtkParticles, OverwritesAtomically) {
  TempFolder dir;
  const std::string path = dir.file("p.vtp");
  write_particles_vtp<2>(path, some_particles<2>(5));
  write_particles_vtp<2>(path, some_particles<2>(8));
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  EXPECT_EQ(reader->GetOutput()->GetNumberOfPoints(), 8);
  EXPECT_THAT(dir.entries(), ElementsAre("p.vtp"));
}

TEST(WriteVtkParticles, WrongExtensionOrMissingFolderIsAnIoError) {
  TempFolder dir;
  const auto ps = some_particles<2>(3);
  const std::string vtu = dir.file("p.vtu"), lost = dir.file("missing/p.vtp");
  EXPECT_THAT([&] { write_particles_vtp<2>(vtu, ps); },
              ThrowsMessage<IoError>(AllOf(StartsWith(vtu + ": "), HasSubstr(".vtp"))));
  EXPECT_THAT([&] { write_particles_vtp<2>(lost, ps); },
              ThrowsMessage<IoError>(AllOf(StartsWith(lost + ": "), HasSubstr("does not exist"))));
  EXPECT_TRUE(dir.entries().empty());
}

TEST(WriteVtkParticles, InconsistentStoreIsAnInputError) {
  TempFolder dir;
  auto ps = some_particles<3>(4);
  ps.concentration.pop_back();
  const std::string path = dir.file("bad.vtp");
  EXPECT_THAT([&] { write_particles_vtp<3>(path, ps); },
              ThrowsMessage<InputError>(AllOf(StartsWith(path + ": "), HasSubstr("lengths"))));
  EXPECT_TRUE(dir.entries().empty());
}

// --- grids ----------------------------------------------------------------------------------

TEST(WriteVtkGrid, TwoDimensionalVectorsGetAZeroThirdComponent) {
  TempFolder dir;
  const auto grid = Grid<2>::uniform({{0, 0}, {2, 1}}, {5, 3});
  std::vector<double> u(grid.node_count() * 2), s(grid.node_count());
  for (std::size_t n = 0; n < grid.node_count(); ++n) {
    u[2 * n] = double(n);
    u[2 * n + 1] = -double(n);
    s[n] = 0.5 * double(n);
  }
  const std::string path = dir.file("u.vti");
  write_grid<2>(path, grid, {{"U", &u, 2}, {"s", &s, 1}});
  EXPECT_THAT(dir.entries(), ElementsAre("u.vti"));

  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  int dims[3];
  image->GetDimensions(dims);
  EXPECT_THAT(dims, ElementsAre(5, 3, 1));
  EXPECT_THAT(std::vector<double>(image->GetSpacing(), image->GetSpacing() + 2), ElementsAre(0.5, 0.5));
  vtkDataArray* U = point_array(image, "U");
  ASSERT_EQ(U->GetNumberOfComponents(), 3);
  for (vtkIdType n = 0; n < 15; ++n) {
    EXPECT_EQ(U->GetComponent(n, 0), double(n));
    EXPECT_EQ(U->GetComponent(n, 1), -double(n));
    EXPECT_EQ(U->GetComponent(n, 2), 0.0);
  }
  EXPECT_EQ(point_array(image, "s")->GetNumberOfComponents(), 1);
}

TEST(WriteVtkGrid, RectilinearGridKeepsItsCoordinates) {
  TempFolder dir;
  const Grid<3> grid({Axis::from_nodes({0, 1, 3}), Axis::from_nodes({-1, 1}), Axis::from_nodes({0, 0.1, 0.3})});
  const std::vector<double> s(grid.node_count(), 4.0);
  const std::string path = dir.file("r.vtr");
  write_grid<3>(path, grid, {{"s", &s, 1}});
  vtkNew<vtkXMLRectilinearGridReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkRectilinearGrid* rg = reader->GetOutput();
  ASSERT_EQ(rg->GetNumberOfPoints(), 18);
  EXPECT_EQ(rg->GetXCoordinates()->GetComponent(2, 0), 3.0);
  EXPECT_EQ(rg->GetZCoordinates()->GetComponent(1, 0), 0.1);
}

TEST(WriteVtkGrid, ExtensionMustMatchTheGridKind) {
  TempFolder dir;
  const auto uniform = Grid<2>::uniform({{0, 0}, {1, 1}}, {3, 3});
  const Grid<2> stretched({Axis::from_nodes({0, 1, 3}), Axis::from_nodes({0, 1, 2})});
  const std::vector<double> s(9, 1.0);
  const std::string vtr = dir.file("u.vtr"), vti = dir.file("s.vti");
  EXPECT_THAT([&] { write_grid<2>(vtr, uniform, {{"s", &s, 1}}); },
              ThrowsMessage<IoError>(AllOf(StartsWith(vtr + ": "), HasSubstr("uniform"), HasSubstr(".vti"))));
  EXPECT_THAT([&] { write_grid<2>(vti, stretched, {{"s", &s, 1}}); },
              ThrowsMessage<IoError>(AllOf(StartsWith(vti + ": "), HasSubstr("rectilinear"), HasSubstr(".vtr"))));
  EXPECT_TRUE(dir.entries().empty());
}

TEST(WriteVtkGrid, BadArraysAreInputErrors) {
  TempFolder dir;
  const auto grid = Grid<2>::uniform({{0, 0}, {1, 1}}, {3, 3});
  const std::vector<double> nine(9, 1.0), ten(10, 1.0);
  const std::string path = dir.file("bad.vti");
  EXPECT_THAT([&] { write_grid<2>(path, grid, {{"s", &ten, 1}}); },
              ThrowsMessage<InputError>(AllOf(StartsWith(path + ": "), HasSubstr("'s' has 10 values; expected 9"))));
  EXPECT_THAT([&] { write_grid<2>(path, grid, {{"v", &nine, 3}}); },
              ThrowsMessage<InputError>(AllOf(StartsWith(path + ": "), HasSubstr("expected 1 or 2"))));
  EXPECT_THAT([&] { write_grid<2>(path, grid, {{"s", &nine, 1}, {"s", &nine, 1}}); },
              ThrowsMessage<InputError>(HasSubstr("given twice")));
  EXPECT_THAT([&] { write_grid<2>(path, grid, {{"s", nullptr, 1}}); }, ThrowsMessage<InputError>(HasSubstr("null")));
  EXPECT_TRUE(dir.entries().empty());
}

// A folder where nobody, root included, can create files: VTK's failure to open the output
// becomes an IoError naming the destination, and VTK prints nothing.
TEST(WriteVtkGrid, FailedVtkWriteIsAnIoErrorAndPrintsNothing) {
  if (!fs::is_directory("/proc/self")) GTEST_SKIP() << "needs Linux /proc";
  const auto grid = Grid<2>::uniform({{0, 0}, {1, 1}}, {3, 3});
  const std::vector<double> s(9, 1.0);
  ::testing::internal::CaptureStderr();
  EXPECT_THAT([&] { write_grid<2>("/proc/field.vti", grid, {{"s", &s, 1}}); },
              ThrowsMessage<IoError>(AllOf(StartsWith("/proc/field.vti: VTK could not write the file ("),
                                           HasSubstr("Error opening output file"))));
  EXPECT_THAT([&] { write_particles_vtp<2>("/proc/p.vtp", ParticleStore<2>{}); },
              ThrowsMessage<IoError>(StartsWith("/proc/p.vtp: VTK could not write the file (")));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

// --- collections ----------------------------------------------------------------------------

TEST(VtkPvdCollection, ListsTheEntriesWithFullPrecisionTimes) {
  TempFolder dir;
  PvdCollection pvd;
  EXPECT_TRUE(pvd.empty());
  pvd.add(0.0, "particles_0000.vtp");
  pvd.add(0.1, "particles_0001.vtp");
  pvd.add(1.0 / 3.0, "odd & <name>.vtp");
  EXPECT_FALSE(pvd.empty());
  const std::string path = dir.file("particles.pvd");
  pvd.write(path);
  EXPECT_THAT(dir.entries(), ElementsAre("particles.pvd"));

  const std::string text = slurp(path);
  EXPECT_THAT(text, StartsWith("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\""));
  EXPECT_THAT(text, HasSubstr("<DataSet timestep=\"0\" group=\"\" part=\"0\" file=\"particles_0000.vtp\"/>"));
  EXPECT_THAT(text, HasSubstr("timestep=\"0.10000000000000001\""));
  EXPECT_THAT(text, HasSubstr("timestep=\"0.33333333333333331\""));
  EXPECT_THAT(text, HasSubstr("file=\"odd &amp; &lt;name&gt;.vtp\""));

  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(path.c_str());
  ASSERT_EQ(parser->Parse(), 1);
  vtkXMLDataElement* root = parser->GetRootElement();
  ASSERT_NE(root, nullptr);
  EXPECT_STREQ(root->GetName(), "VTKFile");
  EXPECT_STREQ(root->GetAttribute("type"), "Collection");
  vtkXMLDataElement* collection = root->FindNestedElementWithName("Collection");
  ASSERT_NE(collection, nullptr);
  ASSERT_EQ(collection->GetNumberOfNestedElements(), 3);
  double t = -1;
  collection->GetNestedElement(1)->GetScalarAttribute("timestep", t);
  EXPECT_EQ(t, 0.1);
  collection->GetNestedElement(2)->GetScalarAttribute("timestep", t);
  EXPECT_EQ(t, 1.0 / 3.0);
  EXPECT_STREQ(collection->GetNestedElement(2)->GetAttribute("file"), "odd & <name>.vtp");
}

TEST(VtkPvdCollection, NonFiniteTimeIsAnInputError) {
  TempFolder dir;
  PvdCollection pvd;
  pvd.add(std::nan(""), "a.vtp");
  const std::string path = dir.file("bad.pvd");
  EXPECT_THAT([&] { pvd.write(path); }, ThrowsMessage<InputError>(AllOf(StartsWith(path + ": "), HasSubstr("finite"))));
  EXPECT_TRUE(dir.entries().empty());
}
