#include "partrans/io/vtk_reader.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <type_traits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkObject.h>
#include <vtkPointData.h>
#include <vtkRectilinearGrid.h>
#include <vtkStringArray.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLRectilinearGridWriter.h>

#include "partrans/core/error.hpp"
#include "partrans/io/vtk_writer.hpp"
#include "temp_folder.hpp"

namespace fs = std::filesystem;
using namespace partrans;
using partrans::io::GridData;
using partrans::io::NamedArray;
using partrans::io::read_vtk_grid;
using partrans::io::vtk_grid_dimension;
using partrans::io::vtk_point_arrays;
using partrans::io::write_grid;
using partrans::io::testing::TempFolder;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Pair;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

namespace {

/// Uniform grid with awkward (not exactly representable) bounds and spacing.
template <int D>
Grid<D> uniform_grid() {
  Box<D> box;
  std::array<std::size_t, D> shape{};
  for (int a = 0; a < D; ++a) {
    box.lower[a] = 0.1 * (a + 1);
    box.upper[a] = 0.7 + 1.0 / 3.0 * a;
    shape[a] = static_cast<std::size_t>(5 + 2 * a);
  }
  return Grid<D>::uniform(box, shape);
}

/// Stretched grid: node i along axis a at 0.3 a - 1 + 0.1 i + 0.05 i^2.
template <int D>
Grid<D> rectilinear_grid() {
  std::array<Axis, D> axes;
  for (int a = 0; a < D; ++a) {
    std::vector<double> nodes;
    for (int i = 0; i < 4 + a; ++i) nodes.push_back(0.3 * a - 1 + 0.1 * i + 0.05 * i * i);
    axes[a] = Axis::from_nodes(nodes);
  }
  return Grid<D>(axes);
}

std::vector<double> values(std::size_t count, double seed) {
  std::vector<double> v(count);
  for (std::size_t k = 0; k < count; ++k) v[k] = std::sin(seed + 0.37 * double(k)) * 1e3 + 1.0 / 3.0;
  return v;
}

template <int D>
void expect_same_grid(const Grid<D>& read, const Grid<D>& written, bool exact) {
  EXPECT_EQ(read.is_uniform(), written.is_uniform());
  for (int a = 0; a < D; ++a) {
    ASSERT_EQ(read.shape(a), written.shape(a)) << "axis " << a;
    for (std::size_t i = 0; i < written.shape(a); ++i) {
      if (exact)
        EXPECT_EQ(read.axis(a).node(i), written.axis(a).node(i)) << "axis " << a << " node " << i;
      else  // .vti stores origin and spacing: the last node is recomputed, within an ulp or two
        EXPECT_DOUBLE_EQ(read.axis(a).node(i), written.axis(a).node(i)) << "axis " << a << " node " << i;
    }
  }
}

/// vtkImageData 4x3(x1) with origin (1.5, -2), spacing (0.5, 0.25): U = (i, 10 + j, 100 + n),
/// p = n / 4 as floats.
vtkNew<vtkImageData> vtk_image_2d() {
  vtkNew<vtkImageData> image;
  image->SetDimensions(4, 3, 1);
  image->SetOrigin(1.5, -2, 0);
  image->SetSpacing(0.5, 0.25, 1);
  vtkNew<vtkDoubleArray> u;
  u->SetName("U");
  u->SetNumberOfComponents(3);
  u->SetNumberOfTuples(12);
  vtkNew<vtkFloatArray> p;
  p->SetName("p");
  p->SetNumberOfTuples(12);
  for (int n = 0; n < 12; ++n) {
    u->SetTuple3(n, n % 4, 10 + n / 4, 100 + n);
    p->SetValue(n, float(n) / 4);
  }
  image->GetPointData()->AddArray(u);
  image->GetPointData()->AddArray(p);
  return image;
}

void write_with_vtk(vtkXMLWriter* writer, vtkDataObject* data, const std::string& path) {
  writer->SetInputData(data);
  writer->SetFileName(path.c_str());
  ASSERT_EQ(writer->Write(), 1);
}

/// A valid 2D .vti with arrays a (3 components: a 2D vector) and b (1 component).
std::string two_array_file(const TempFolder& dir, const std::string& name = "two.vti") {
  const auto grid = uniform_grid<2>();
  const auto a = values(grid.node_count() * 2, 1), b = values(grid.node_count(), 2);
  const std::string path = dir.file(name);
  write_grid<2>(path, grid, {{"a", &a, 2}, {"b", &b, 1}});
  return path;
}

}  // namespace

// --- round trips through write_grid ------------------------------------------------------

template <class Dim>
class VtkRoundTrip : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(VtkRoundTrip, Dims);

TYPED_TEST(VtkRoundTrip, ValuesAndCoordinatesSurviveBothFormatsAndComponentCounts) {
  constexpr int D = TypeParam::value;
  TempFolder dir;
  for (const bool uniform : {true, false}) {
    const Grid<D> grid = uniform ? uniform_grid<D>() : rectilinear_grid<D>();
    ASSERT_EQ(grid.is_uniform(), uniform);
    for (const int components : {1, D}) {
      SCOPED_TRACE(::testing::Message() << (uniform ? "vti" : "vtr") << ", " << components << " component(s)");
      const auto v = values(grid.node_count() * std::size_t(components), components);
      const auto other = values(grid.node_count(), 7);
      const std::string path = dir.file(std::string("f") + std::to_string(components) + (uniform ? ".vti" : ".vtr"));
      write_grid<D>(path, grid, {{"other", &other, 1}, {"field", &v, components}});

      EXPECT_EQ(vtk_grid_dimension(path), D);
      const GridData<D> back = read_vtk_grid<D>(path, "field", components);
      EXPECT_EQ(back.components, components);
      expect_same_grid(back.grid, grid, !uniform);
      EXPECT_EQ(back.values, v);  // exactly: binary doubles
      const int written_components = D == 2 && components == 2 ? 3 : components;
      EXPECT_THAT(vtk_point_arrays(path), ElementsAre(Pair("other", 1), Pair("field", written_components)));
    }
  }
}

TEST(VtkRoundTrip, ExactlyRepresentableUniformGridIsIdentical) {
  TempFolder dir;
  const auto grid = Grid<3>::uniform({{-1, 0, 2}, {1, 0.5, 4}}, {9, 3, 5});
  const auto v = values(grid.node_count() * 3, 0.5);
  const std::string path = dir.file("exact.vti");
  write_grid<3>(path, grid, {{"U", &v, 3}});
  const auto back = read_vtk_grid<3>(path, "U", 3);
  expect_same_grid(back.grid, grid, true);
  EXPECT_EQ(back.values, v);
}

TEST(VtkRoundTrip, TwoDimensionalVectorIsReadBackFromItsThreeComponents) {
  TempFolder dir;
  const auto grid = uniform_grid<2>();
  const auto v = values(grid.node_count() * 2, 3);
  const std::string path = dir.file("u.vti");
  write_grid<2>(path, grid, {{"U", &v, 2}});
  const auto as3 = read_vtk_grid<2>(path, "U", 3);  // the stored third component is zero
  ASSERT_EQ(as3.values.size(), grid.node_count() * 3);
  for (std::size_t n = 0; n < grid.node_count(); ++n) {
    EXPECT_EQ(as3.values[3 * n], v[2 * n]);
    EXPECT_EQ(as3.values[3 * n + 1], v[2 * n + 1]);
    EXPECT_EQ(as3.values[3 * n + 2], 0.0);
  }
}

// --- files written by VTK itself ----------------------------------------------------------

TEST(ReadVtkGrid, ReadsImageDataWrittenByVtkInEveryDataMode) {
  TempFolder dir;
  auto image = vtk_image_2d();
  for (const int mode : {vtkXMLWriter::Ascii, vtkXMLWriter::Binary, vtkXMLWriter::Appended}) {
    SCOPED_TRACE(::testing::Message() << "data mode " << mode);
    const std::string path = dir.file("vtk" + std::to_string(mode) + ".vti");
    vtkNew<vtkXMLImageDataWriter> writer;
    writer->SetDataMode(mode);
    write_with_vtk(writer, image, path);

    EXPECT_EQ(vtk_grid_dimension(path), 2);
    EXPECT_THAT(vtk_point_arrays(path), ElementsAre(Pair("U", 3), Pair("p", 1)));

    const auto u = read_vtk_grid<2>(path, "U", 2);  // third component dropped
    ASSERT_EQ(u.grid.shape(), (std::array<std::size_t, 2>{4, 3}));
    EXPECT_TRUE(u.grid.is_uniform());
    EXPECT_THAT(u.grid.axis(0).nodes(), ElementsAre(1.5, 2.0, 2.5, 3.0));
    EXPECT_THAT(u.grid.axis(1).nodes(), ElementsAre(-2.0, -1.75, -1.5));
    ASSERT_EQ(u.values.size(), 24u);
    for (std::size_t n = 0; n < 12; ++n) {
      EXPECT_EQ(u.values[2 * n], double(n % 4));
      EXPECT_EQ(u.values[2 * n + 1], double(10 + n / 4));
    }
    const auto u3 = read_vtk_grid<2>(path, "U", 3);
    for (std::size_t n = 0; n < 12; ++n) EXPECT_EQ(u3.values[3 * n + 2], double(100 + n));

    const auto p = read_vtk_grid<2>(path, "p", 1);  // float array, converted
    for (std::size_t n = 0; n < 12; ++n) EXPECT_EQ(p.values[n], double(n) / 4);
  }
}

TEST(ReadVtkGrid, ImageExtentNotStartingAtZeroShiftsTheNodes) {
  TempFolder dir;
  vtkNew<vtkImageData> image;
  image->SetExtent(2, 5, -1, 1, 0, 0);
  image->SetOrigin(10, 0, 0);
  image->SetSpacing(0.5, 2, 1);
  vtkNew<vtkDoubleArray> s;
  s->SetName("s");
  s->SetNumberOfTuples(12);
  for (int n = 0; n < 12; ++n) s->SetValue(n, n);
  image->GetPointData()->AddArray(s);
  const std::string path = dir.file("extent.vti");
  vtkNew<vtkXMLImageDataWriter> writer;
  write_with_vtk(writer, image, path);

  const auto d = read_vtk_grid<2>(path, "s", 1);
  EXPECT_THAT(d.grid.axis(0).nodes(), ElementsAre(11.0, 11.5, 12.0, 12.5));
  EXPECT_THAT(d.grid.axis(1).nodes(), ElementsAre(-2.0, 0.0, 2.0));
  EXPECT_EQ(d.values[5], 5.0);
}

TEST(ReadVtkGrid, ReadsRectilinearGridWrittenByVtk) {
  TempFolder dir;
  vtkNew<vtkRectilinearGrid> rg;
  rg->SetDimensions(3, 2, 4);
  vtkNew<vtkFloatArray> x, y, z;
  for (float v : {0.0f, 1.0f, 3.0f}) x->InsertNextValue(v);
  for (float v : {-1.0f, 1.0f}) y->InsertNextValue(v);
  for (float v : {0.0f, 0.5f, 0.75f, 2.0f}) z->InsertNextValue(v);
  rg->SetXCoordinates(x);
  rg->SetYCoordinates(y);
  rg->SetZCoordinates(z);
  vtkNew<vtkIntArray> t;
  t->SetName("T");
  t->SetNumberOfTuples(24);
  for (int n = 0; n < 24; ++n) t->SetValue(n, 7 * n);
  rg->GetPointData()->AddArray(t);
  const std::string path = dir.file("vtk.vtr");
  vtkNew<vtkXMLRectilinearGridWriter> writer;
  write_with_vtk(writer, rg, path);

  EXPECT_EQ(vtk_grid_dimension(path), 3);
  const auto d = read_vtk_grid<3>(path, "T", 1);
  EXPECT_FALSE(d.grid.is_uniform());
  EXPECT_THAT(d.grid.axis(0).nodes(), ElementsAre(0.0, 1.0, 3.0));
  EXPECT_THAT(d.grid.axis(1).nodes(), ElementsAre(-1.0, 1.0));
  EXPECT_THAT(d.grid.axis(2).nodes(), ElementsAre(0.0, 0.5, 0.75, 2.0));
  ASSERT_EQ(d.values.size(), 24u);
  // node (i, j, k) = i + 3 (j + 2 k): x fastest
  EXPECT_EQ(d.values[d.grid.linear_index({2, 1, 3})], 7.0 * (2 + 3 * (1 + 2 * 3)));
}

// --- errors ---------------------------------------------------------------------------------

TEST(ReadVtkGridErrors, MissingFileCannotBeOpened) {
  TempFolder dir;
  const std::string path = dir.file("absent.vti");
  EXPECT_THAT([&] { read_vtk_grid<2>(path, "U", 2); },
              ThrowsMessage<IoError>(StartsWith(path + ": cannot open file")));
  EXPECT_THAT([&] { vtk_grid_dimension(path); }, ThrowsMessage<IoError>(StartsWith(path + ": cannot open file")));
  EXPECT_THAT([&] { vtk_point_arrays(path); }, ThrowsMessage<IoError>(StartsWith(path + ": cannot open file")));
}

TEST(ReadVtkGridErrors, FolderIsNotAFile) {
  TempFolder dir;
  EXPECT_THAT([&] { vtk_grid_dimension(dir.path().string()); },
              ThrowsMessage<IoError>(StartsWith(dir.path().string() + ": cannot open file")));
}

TEST(ReadVtkGridErrors, UnknownExtensionListsTheSupportedOnes) {
  TempFolder dir;
  const std::string path = dir.file("field.vtk");
  std::ofstream(path) << "# vtk DataFile Version 3.0\n";
  EXPECT_THAT([&] { read_vtk_grid<2>(path, "U", 2); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": unsupported file extension '.vtk'"),
                                           HasSubstr(".vti"), HasSubstr(".vtr"))));
}

TEST(ReadVtkGridErrors, MissingArrayListsTheArraysPresent) {
  TempFolder dir;
  const std::string path = two_array_file(dir);
  EXPECT_THAT([&] { read_vtk_grid<2>(path, "U", 2); },
              ThrowsMessage<IoError>(path + ": no point array 'U'; arrays present: a (3 components), "
                                            "b (1 component)"));
  EXPECT_THAT([&] { read_vtk_grid<2>(path, "U", 2); },
              ThrowsMessage<IoError>(HasSubstr("arrays present: a (3 components), b (1 component)")));
}

TEST(ReadVtkGridErrors, WrongComponentCountNamesArrayAndBothCounts) {
  TempFolder dir;
  const std::string path = two_array_file(dir);
  EXPECT_THAT([&] { read_vtk_grid<2>(path, "b", 2); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("'b'"), HasSubstr("has 1 component"),
                                           HasSubstr("expected 2"))));
  EXPECT_THAT([&] { read_vtk_grid<2>(path, "a", 1); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("'a'"), HasSubstr("has 3 components"),
                                           HasSubstr("expected 1"))));
}

// VTK would take an Origin or Spacing it cannot parse as its default (0, 1) and say nothing;
// the reader refuses them, and a spacing whose nodes round together.
TEST(ReadVtkGridErrors, UnreadableOriginOrSpacingIsRefused) {
  TempFolder dir;
  const auto grid = uniform_grid<2>();
  const auto v = values(grid.node_count() * 2, 1);
  const std::string good = dir.file("good.vti");
  write_grid<2>(good, grid, {{"U", &v, 2}});
  std::ifstream in(good);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find("Spacing=\"");
  ASSERT_NE(at, std::string::npos);
  const std::size_t end = text.find('"', at + 9);
  for (const std::string spacing : {"nan 0.1 1", "abc 0.1 1", "0.1 0.1", "inf 0.1 1"}) {
    const std::string path = dir.file("bad.vti");
    std::ofstream(path) << text.substr(0, at + 9) << spacing << text.substr(end);
    EXPECT_THAT([&] { read_vtk_grid<2>(path, "U", 2); },
                ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("the ImageData Spacing is \"" + spacing + "\""),
                                             HasSubstr("expected three finite numbers"))))
        << spacing;
  }
  const std::string huge = dir.file("huge.vti");
  std::ofstream(huge) << text.substr(0, at + 9) << "1e308 1e308 1" << text.substr(end);
  EXPECT_THAT([&] { read_vtk_grid<2>(huge, "U", 2); },
              ThrowsMessage<IoError>(AllOf(StartsWith(huge + ": "), HasSubstr("round to the same or to non-finite"))));
}

TEST(ReadVtkGridErrors, ThreeDimensionalFileReadAsTwoDimensional) {
  TempFolder dir;
  const auto grid = uniform_grid<3>();
  const auto v = values(grid.node_count() * 3, 1);
  const std::string path = dir.file("three.vti");
  write_grid<3>(path, grid, {{"U", &v, 3}});
  EXPECT_THAT([&] { read_vtk_grid<2>(path, "U", 2); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("is 3D"), HasSubstr("5x7x9"))));
}

TEST(ReadVtkGridErrors, TwoDimensionalFileReadAsThreeDimensional) {
  TempFolder dir;
  const std::string path = two_array_file(dir);
  EXPECT_THAT([&] { read_vtk_grid<3>(path, "a", 3); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("expected a 3D grid"),
                                           HasSubstr("it is 2D"))));
}

TEST(ReadVtkGridErrors, TruncatedFilesAreInvalidNotCrashesAndPrintNothing) {
  TempFolder dir;
  const auto grid2 = uniform_grid<2>();
  const auto grid3 = rectilinear_grid<3>();
  const auto v2 = values(grid2.node_count() * 2, 1), v3 = values(grid3.node_count() * 3, 1);
  const std::string vti = dir.file("whole.vti"), vtr = dir.file("whole.vtr");
  write_grid<2>(vti, grid2, {{"U", &v2, 2}});
  write_grid<3>(vtr, grid3, {{"U", &v3, 3}});
  for (const auto& [whole, kind] : {std::pair{vti, "ImageData"}, std::pair{vtr, "RectilinearGrid"}}) {
    const auto size = fs::file_size(whole);
    for (const double fraction : {0.5, 0.02, 0.2, 0.8, 0.97}) {
      SCOPED_TRACE(::testing::Message() << whole << " cut to " << fraction);
      const std::string path = dir.file("cut" + fs::path(whole).extension().string());
      fs::copy_file(whole, path, fs::copy_options::overwrite_existing);
      fs::resize_file(path, static_cast<std::uintmax_t>(double(size) * fraction));
      ::testing::internal::CaptureStderr();
      try {
        if (kind == std::string("ImageData"))
          read_vtk_grid<2>(path, "U", 2);
        else
          read_vtk_grid<3>(path, "U", 3);
        ADD_FAILURE() << "no exception";
      } catch (const IoError& e) {
        EXPECT_THAT(e.what(), StartsWith(path + ": "));
        EXPECT_THAT(e.what(), HasSubstr(std::string("not a valid VTK ") + kind + " file ("));
      }
      EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "VTK must not print";
    }
  }
  EXPECT_EQ(vtkObject::GetGlobalWarningDisplay(), 1) << "the warning display is restored";
}

// VTK 9.1 itself reads a RectilinearGrid cut inside its (last) coordinate array without an
// error, leaving the missing coordinates uninitialised; the reader must still refuse it.
TEST(ReadVtkGridErrors, RectilinearGridCutInsideItsCoordinates) {
  TempFolder dir;
  const auto grid = rectilinear_grid<3>();
  const auto v = values(grid.node_count(), 1);
  const std::string path = dir.file("coords.vtr");
  write_grid<3>(path, grid, {{"s", &v, 1}});
  fs::resize_file(path, fs::file_size(path) - 40);  // "</AppendedData></VTKFile>" and some data
  EXPECT_THAT([&] { read_vtk_grid<3>(path, "s", 1); },
              ThrowsMessage<IoError>(StartsWith(path + ": not a valid VTK RectilinearGrid file (")));
  EXPECT_THAT([&] { vtk_grid_dimension(path); },
              ThrowsMessage<IoError>(StartsWith(path + ": not a valid VTK RectilinearGrid file (")));
}

TEST(ReadVtkGridErrors, HalfAFileIsAnIoErrorNamingTheFile) {
  TempFolder dir;
  const std::string path = two_array_file(dir, "half.vti");
  fs::resize_file(path, fs::file_size(path) / 2);
  EXPECT_THAT([&] { read_vtk_grid<2>(path, "a", 2); },
              ThrowsMessage<IoError>(StartsWith(path + ": not a valid VTK ImageData file (")));
}

TEST(ReadVtkGridErrors, GarbageAndEmptyFiles) {
  TempFolder dir;
  const std::string garbage = dir.file("garbage.vtr"), empty = dir.file("empty.vti");
  std::ofstream(garbage) << "this is not XML at all\n";
  std::ofstream{empty};
  EXPECT_THAT([&] { vtk_grid_dimension(garbage); },
              ThrowsMessage<IoError>(StartsWith(garbage + ": not a valid VTK RectilinearGrid file (")));
  EXPECT_THAT([&] { read_vtk_grid<2>(empty, "U", 2); },
              ThrowsMessage<IoError>(StartsWith(empty + ": not a valid VTK ImageData file (")));
}

TEST(ReadVtkGridErrors, RectilinearContentUnderAVtiName) {
  TempFolder dir;
  const auto grid = rectilinear_grid<2>();
  const auto v = values(grid.node_count(), 1);
  const std::string vtr = dir.file("r.vtr"), vti = dir.file("r.vti");
  write_grid<2>(vtr, grid, {{"s", &v, 1}});
  fs::rename(vtr, vti);
  EXPECT_THAT([&] { read_vtk_grid<2>(vti, "s", 1); },
              ThrowsMessage<IoError>(StartsWith(vti + ": not a valid VTK ImageData file (")));
}

TEST(ReadVtkGridErrors, NonNumericArray) {
  TempFolder dir;
  auto image = vtk_image_2d();
  vtkNew<vtkStringArray> names;
  names->SetName("names");
  names->SetNumberOfValues(12);
  for (int n = 0; n < 12; ++n) names->SetValue(n, "node" + std::to_string(n));
  image->GetPointData()->AddArray(names);
  const std::string path = dir.file("strings.vti");
  vtkNew<vtkXMLImageDataWriter> writer;
  write_with_vtk(writer, image, path);
  EXPECT_THAT(vtk_point_arrays(path), ElementsAre(Pair("U", 3), Pair("p", 1), Pair("names", 1)));
  EXPECT_THAT([&] { read_vtk_grid<2>(path, "names", 1); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("'names'"), HasSubstr("numeric"))));
}

TEST(ReadVtkGridErrors, NonPositiveComponentCountIsAConfigError) {
  TempFolder dir;
  const std::string path = two_array_file(dir);
  EXPECT_THROW(read_vtk_grid<2>(path, "a", 0), ConfigError);
}
