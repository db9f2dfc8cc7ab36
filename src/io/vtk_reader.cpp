// Reading .vti / .vtr files with VTK's XML readers onto partrans grids.
#include "partrans/io/vtk_reader.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string_view>
#include <system_error>

#include <fmt/format.h>
#include <vtkAbstractArray.h>
#include <vtkDataArray.h>
#include <vtkDataArraySelection.h>
#include <vtkDataSet.h>
#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkMatrix3x3.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkRectilinearGrid.h>
#include <vtkSmartPointer.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLRectilinearGridReader.h>

#include "detail/file_checks.hpp"
#include "detail/metadata.hpp"
#include "detail/read_counts.hpp"
#include "detail/vtk_messages.hpp"
#include "detail/vtk_xml_header.hpp"
#include "partrans/core/error.hpp"

namespace partrans::io {

namespace {

using detail::ends_with_closing_tag;
using detail::require_readable;

namespace fs = std::filesystem;

enum class Format { image_data, rectilinear_grid };

const char* format_name(Format f) { return f == Format::image_data ? "ImageData" : "RectilinearGrid"; }

/// A VTK XML reader that also says whether it failed: VTK keeps that in protected flags and
/// leaves GetErrorCode() at 0.
template <class Reader>
class CheckedReader : public Reader {
public:
  static CheckedReader* New() { VTK_STANDARD_NEW_BODY(CheckedReader); }
  bool failed() const { return this->InformationError || this->DataError || this->ReadError; }
};

using CheckedImageReader = CheckedReader<vtkXMLImageDataReader>;
using CheckedRectilinearReader = CheckedReader<vtkXMLRectilinearGridReader>;

Format format_of(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (ext == ".vti") return Format::image_data;
  if (ext == ".vtr") return Format::rectilinear_grid;
  throw IoError(fmt::format("{}: unsupported file extension {}; supported: .vti (VTK XML ImageData), "
                            ".vtr (VTK XML RectilinearGrid)",
                            path, ext.empty() ? std::string("(none)") : "'" + ext + "'"));
}

/// One opened file: the reader, its messages and what it has read so far.
class VtkGridFile {
public:
  explicit VtkGridFile(std::string path) : path_(std::move(path)) {
    require_readable(path_);
    format_ = format_of(path_);
    if (format_ == Format::image_data) {
      auto r = vtkSmartPointer<CheckedImageReader>::New();
      failed_ = [p = r.Get()] { return p->failed(); };
      reader_ = r;
    } else {
      auto r = vtkSmartPointer<CheckedRectilinearReader>::New();
      failed_ = [p = r.Get()] { return p->failed(); };
      reader_ = r;
    }
    messages_.watch(reader_.Get());
    reader_->SetFileName(path_.c_str());
  }

  const std::string& path() const { return path_; }

  [[noreturn]] void invalid(const std::string& detail) const {
    throw IoError(fmt::format("{}: not a valid VTK {} file ({})", path_, format_name(format_), detail));
  }

  /// Reads the XML header (extent and array names, no data) and checks that the file is
  /// complete (ends_with_closing_tag; after VTK's parse, whose messages are more precise
  /// when it does notice the truncation itself).
  void read_information() {
    detail::count_read(detail::ReadKind::header);
    const int ok = reader_->GetExecutive()->UpdateInformation();
    check(ok, "could not read the file header");
    if (!ends_with_closing_tag(path_)) invalid("it does not end with </VTKFile>; truncated?");
  }

  /// The whole extent (i0 i1 j0 j1 k0 k1) after read_information().
  std::array<int, 6> whole_extent() const {
    std::array<int, 6> ext{0, -1, 0, -1, 0, -1};
    vtkInformation* info = reader_->GetOutputInformation(0);
    if (!info || !info->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
      invalid("no WholeExtent");
    info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), ext.data());
    return ext;
  }

  /// After read_information(): whether the file declares point array `name`.
  bool has_point_array(const std::string& name) const {
    return reader_->GetPointDataArraySelection()->ArrayExists(name.c_str()) != 0;
  }

  /// Restricts the next read() to the coordinates (no point or cell data).
  void select_none() {
    reader_->GetPointDataArraySelection()->DisableAllArrays();
    reader_->GetCellDataArraySelection()->DisableAllArrays();
  }

  /// The point arrays the header declares (after read_information()).
  std::vector<ArrayInfo> declared_arrays() const { return detail::xml_point_arrays(reader_.Get(), format_name(format_)); }

  /// The data set element of the parsed header (after read_information()).
  vtkXMLDataElement* header_element() const { return detail::xml_data_set_element(reader_.Get(), format_name(format_)); }

  /// Restricts the next read() to point array `name` (no cell data).
  void select_only(const std::string& name) {
    reader_->GetPointDataArraySelection()->DisableAllArrays();
    reader_->GetPointDataArraySelection()->EnableArray(name.c_str());
    reader_->GetCellDataArraySelection()->DisableAllArrays();
  }

  /// Reads the data (`kind`: geometry when every array is deselected); the output is a grid
  /// with consistent point arrays.
  vtkDataSet* read(detail::ReadKind kind = detail::ReadKind::data) {
    detail::count_read(kind);
    const int ok = reader_->GetExecutive()->Update();
    check(ok, "could not read the data");
    auto* data = vtkDataSet::SafeDownCast(reader_->GetOutputDataObject(0));
    if (!data) invalid("the reader produced no data set");
    if (data->GetNumberOfPoints() == 0) invalid("no points");
    vtkPointData* pd = data->GetPointData();
    for (int i = 0; i < pd->GetNumberOfArrays(); ++i) {
      vtkAbstractArray* a = pd->GetAbstractArray(i);
      if (a->GetNumberOfTuples() != data->GetNumberOfPoints())
        invalid(fmt::format("point array '{}' has {} tuples for {} points", a->GetName() ? a->GetName() : "",
                            a->GetNumberOfTuples(), data->GetNumberOfPoints()));
    }
    return data;
  }

  Format format() const { return format_; }

private:
  void check(int ok, const char* fallback) const {
    if (!ok || failed_() || messages_.has_errors()) invalid(messages_.errors(fallback));
  }

  std::string path_;
  Format format_ = Format::image_data;
  detail::VtkMessages messages_;  // before the reader: outlives it
  vtkSmartPointer<vtkXMLReader> reader_;
  std::function<bool()> failed_;
};

std::string shape_text(const std::array<int, 3>& dims) {
  return fmt::format("{}x{}x{}", dims[0], dims[1], dims[2]);
}

std::array<int, 3> dimensions(const std::array<int, 6>& ext) {
  return {ext[1] - ext[0] + 1, ext[3] - ext[2] + 1, ext[5] - ext[4] + 1};
}

template <int D>
void require_dimension(const VtkGridFile& file, const std::array<int, 3>& dims) {
  for (int a = 0; a < 3; ++a)
    if (dims[a] < 1) file.invalid(fmt::format("empty extent along axis {}", a));
  if constexpr (D == 2) {
    PARTRANS_REQUIRE(dims[2] == 1, IoError,
                     fmt::format("{}: the grid is 3D ({} nodes); expected a 2D grid (a single node "
                                 "along z)",
                                 file.path(), shape_text(dims)));
    PARTRANS_REQUIRE(dims[0] >= 2 && dims[1] >= 2, IoError,
                     fmt::format("{}: the grid has {} nodes; expected at least 2 nodes along x and y",
                                 file.path(), shape_text(dims)));
  } else {
    PARTRANS_REQUIRE(dims[0] >= 2 && dims[1] >= 2 && dims[2] >= 2, IoError,
                     fmt::format("{}: the grid has {} nodes; expected a 3D grid (at least 2 nodes on "
                                 "every axis){}",
                                 file.path(), shape_text(dims), dims[2] == 1 ? ", it is 2D" : ""));
  }
}

/// VTK takes an Origin or Spacing attribute it cannot parse ("nan", "abc", two numbers) as
/// its default (0 and 1) without a word, which would silently move or scale the grid: the
/// attributes of the ImageData element are checked in the file's text (three finite numbers).
void check_image_attributes(const VtkGridFile& file) {
  std::ifstream in(file.path(), std::ios::binary);
  std::string head(1 << 16, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(std::size_t(in.gcount()));
  const std::size_t tag = head.find("<ImageData");
  if (tag == std::string::npos) return;
  const std::string element = head.substr(tag, head.find('>', tag) - tag);
  for (const char* name : {"Origin", "Spacing"}) {
    const std::string key = std::string(name) + "=\"";
    // The attribute, not a longer name ending in it: preceded by white space.
    std::size_t at = element.find(key);
    while (at != std::string::npos && !std::isspace(static_cast<unsigned char>(element[at - 1])))
      at = element.find(key, at + 1);
    if (at == std::string::npos) continue;  // absent: the format's default
    const std::size_t begin = at + key.size(), end = element.find('"', begin);
    const std::string text = element.substr(begin, end - begin);
    const char* p = text.c_str();
    int numbers = 0;
    bool ok = true;
    for (;;) {
      while (std::isspace(static_cast<unsigned char>(*p))) ++p;
      if (!*p) break;
      char* after = nullptr;
      const double v = std::strtod(p, &after);
      if (after == p || !std::isfinite(v)) ok = false;
      if (after == p) break;
      ++numbers, p = after;
    }
    if (!ok || numbers != 3)
      file.invalid(fmt::format("the ImageData {} is \"{}\"; expected three finite numbers", name, text));
  }
}

template <int D>
Grid<D> grid_of_image(const VtkGridFile& file, vtkImageData* image) {
  check_image_attributes(file);
  const double* direction = image->GetDirectionMatrix()->GetData();
  for (int k = 0; k < 9; ++k)
    if (direction[k] != (k % 4 == 0 ? 1.0 : 0.0))
      file.invalid("the Direction matrix is not the identity; rotated images are not supported");
  std::array<int, 6> ext{};
  image->GetExtent(ext.data());
  const double* origin = image->GetOrigin();
  const double* spacing = image->GetSpacing();
  std::array<Axis, D> axes;
  for (int a = 0; a < D; ++a) {
    if (!(spacing[a] > 0) || !std::isfinite(spacing[a]) || !std::isfinite(origin[a]))
      file.invalid(fmt::format("axis {} has origin {} and spacing {}; expected a finite origin and "
                               "a positive spacing",
                               "xyz"[a], origin[a], spacing[a]));
    const double first = origin[a] + ext[2 * a] * spacing[a];
    const double last = origin[a] + ext[2 * a + 1] * spacing[a];
    if (ext[2 * a + 1] > ext[2 * a] && !(last > first && std::isfinite(last) && std::isfinite(first)))
      file.invalid(fmt::format("axis {} has origin {} and spacing {}, whose nodes round to the same or to "
                               "non-finite coordinates",
                               "xyz"[a], origin[a], spacing[a]));
    axes[a] = Axis::uniform(first, last, static_cast<std::size_t>(ext[2 * a + 1] - ext[2 * a] + 1));
  }
  return Grid<D>(std::move(axes));
}

template <int D>
Grid<D> grid_of_rectilinear(const VtkGridFile& file, vtkRectilinearGrid* rg) {
  std::array<vtkDataArray*, 3> coords{rg->GetXCoordinates(), rg->GetYCoordinates(), rg->GetZCoordinates()};
  int dims[3];
  rg->GetDimensions(dims);
  std::array<Axis, D> axes;
  for (int a = 0; a < D; ++a) {
    if (!coords[a] || coords[a]->GetNumberOfTuples() != dims[a])
      file.invalid(fmt::format("{} coordinates: expected {} values, found {}", "xyz"[a], dims[a],
                               coords[a] ? coords[a]->GetNumberOfTuples() : 0));
    std::vector<double> nodes(static_cast<std::size_t>(dims[a]));
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      nodes[i] = coords[a]->GetComponent(static_cast<vtkIdType>(i), 0);
      if (!std::isfinite(nodes[i]) || (i > 0 && !(nodes[i] > nodes[i - 1])))
        file.invalid(fmt::format("{} coordinates must be finite and strictly increasing (node {} is "
                                 "{} after {})",
                                 "xyz"[a], i, nodes[i], i > 0 ? nodes[i - 1] : nodes[i]));
    }
    axes[a] = Axis::from_nodes(std::move(nodes));
  }
  return Grid<D>(std::move(axes));
}

std::string component_text(int n) { return fmt::format("{} component{}", n, n == 1 ? "" : "s"); }

std::vector<std::pair<std::string, int>> arrays_of(vtkPointData* pd) {
  std::vector<std::pair<std::string, int>> out;
  for (int i = 0; i < pd->GetNumberOfArrays(); ++i) {
    vtkAbstractArray* a = pd->GetAbstractArray(i);
    out.emplace_back(a->GetName() ? a->GetName() : "", a->GetNumberOfComponents());
  }
  return out;
}

}  // namespace

int vtk_grid_dimension(const std::string& path) {
  VtkGridFile file(path);
  file.read_information();
  const auto dims = dimensions(file.whole_extent());
  if (dims[0] < 1 || dims[1] < 1 || dims[2] < 1) file.invalid("empty WholeExtent");
  return dims[2] == 1 ? 2 : 3;
}

std::vector<std::pair<std::string, int>> vtk_point_arrays(const std::string& path) {
  VtkGridFile file(path);
  file.read_information();
  return arrays_of(file.read()->GetPointData());
}

FieldMetadata vtk_grid_metadata(const std::string& path, int dimension) {
  PARTRANS_REQUIRE(dimension == 0 || dimension == 2 || dimension == 3, ConfigError,
                   fmt::format("vtk_grid_metadata: {}: dimension must be 0 (the file's), 2 or 3, not {}", path,
                               dimension));
  VtkGridFile file(path);
  file.read_information();
  const std::array<int, 6> ext = file.whole_extent();
  const auto dims = dimensions(ext);
  if (dims[0] < 1 || dims[1] < 1 || dims[2] < 1) file.invalid("empty WholeExtent");
  const int d = dimension ? dimension : (dims[2] == 1 ? 2 : 3);
  if (d == 2)
    require_dimension<2>(file, dims);
  else
    require_dimension<3>(file, dims);

  FieldMetadata m;
  m.path = path;
  m.dimension = d;
  m.file_shape = {std::size_t(dims[0]), std::size_t(dims[1]), std::size_t(dims[2])};
  m.arrays = file.declared_arrays();
  m.snapshots = 1;
  if (file.format() == Format::image_data) {
    m.format = "vti";
    m.format_text = "VTK ImageData";
    check_image_attributes(file);
    double origin[3] = {0, 0, 0}, spacing[3] = {1, 1, 1};
    double direction[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (vtkXMLDataElement* e = file.header_element()) {
      e->GetVectorAttribute("Origin", 3, origin);
      e->GetVectorAttribute("Spacing", 3, spacing);
      e->GetVectorAttribute("Direction", 9, direction);
    }
    for (int k = 0; k < 9; ++k)
      if (direction[k] != (k % 4 == 0 ? 1.0 : 0.0))
        file.invalid("the Direction matrix is not the identity; rotated images are not supported");
    for (int a = 0; a < 3; ++a) {
      const auto i = static_cast<std::size_t>(a);
      const double first = origin[a] + ext[2 * i] * spacing[a];
      const double last = origin[a] + ext[2 * i + 1] * spacing[a];
      m.lower[i] = first;
      m.upper[i] = last;
      if (a >= d) continue;
      if (!(spacing[a] > 0) || !std::isfinite(spacing[a]) || !std::isfinite(origin[a]))
        file.invalid(fmt::format("axis {} has origin {} and spacing {}; expected a finite origin and "
                                 "a positive spacing",
                                 "xyz"[a], origin[a], spacing[a]));
      if (!(last > first && std::isfinite(last) && std::isfinite(first)))
        file.invalid(fmt::format("axis {} has origin {} and spacing {}, whose nodes round to the same or to "
                                 "non-finite coordinates",
                                 "xyz"[a], origin[a], spacing[a]));
      m.axes[i] = detail::uniform_axis_metadata(first, last, m.file_shape[i]);
    }
  } else {
    // The coordinates only: three short arrays, no point data.
    m.format = "vtr";
    m.format_text = "VTK RectilinearGrid";
    file.select_none();
    vtkDataSet* data = file.read(detail::ReadKind::geometry);
    auto* rg = vtkRectilinearGrid::SafeDownCast(data);
    if (!rg) file.invalid(fmt::format("unexpected data set type {}", data->GetClassName()));
    if (d == 2)
      detail::set_grid<2>(m, grid_of_rectilinear<2>(file, rg));
    else
      detail::set_grid<3>(m, grid_of_rectilinear<3>(file, rg));
    double b[6];
    rg->GetBounds(b);
    for (std::size_t a = 0; a < 3; ++a) m.lower[a] = b[2 * a], m.upper[a] = b[2 * a + 1];
  }
  return m;
}

template <int D>
GridData<D> read_vtk_grid(const std::string& path, const std::string& array, int components) {
  PARTRANS_REQUIRE(components >= 1, ConfigError,
                   fmt::format("read_vtk_grid: {}: expected components >= 1, got {}", path, components));
  VtkGridFile file(path);
  file.read_information();
  require_dimension<D>(file, dimensions(file.whole_extent()));

  if (!file.has_point_array(array)) {
    std::string present;
    for (const auto& [name, n] : arrays_of(file.read()->GetPointData()))
      present += fmt::format("{}{} ({})", present.empty() ? "" : ", ", name, component_text(n));
    throw IoError(fmt::format("{}: no point array '{}'; arrays present: {}", path, array,
                              present.empty() ? std::string("none") : present));
  }
  const auto whole = dimensions(file.whole_extent());
  detail::require_memory_for(path, double(whole[0]) * double(whole[1]) * double(whole[2]) * components,
                             fmt::format("point array '{}' on a grid of {} nodes", array, shape_text(whole)));
  file.select_only(array);
  vtkDataSet* data = file.read();

  GridData<D> out;
  int dims[3] = {0, 0, 0};
  if (auto* image = vtkImageData::SafeDownCast(data)) {
    image->GetDimensions(dims);
    require_dimension<D>(file, {dims[0], dims[1], dims[2]});
    out.grid = grid_of_image<D>(file, image);
  } else if (auto* rg = vtkRectilinearGrid::SafeDownCast(data)) {
    rg->GetDimensions(dims);
    require_dimension<D>(file, {dims[0], dims[1], dims[2]});
    out.grid = grid_of_rectilinear<D>(file, rg);
  } else {
    file.invalid(fmt::format("unexpected data set type {}", data->GetClassName()));
  }

  vtkAbstractArray* abstract = data->GetPointData()->GetAbstractArray(array.c_str());
  if (!abstract) file.invalid(fmt::format("point array '{}' is declared but was not read", array));
  vtkDataArray* values = vtkDataArray::SafeDownCast(abstract);
  PARTRANS_REQUIRE(values, IoError,
                   fmt::format("{}: point array '{}' is of type {}; expected a numeric array", path, array,
                               abstract->GetClassName()));
  const int have = values->GetNumberOfComponents();
  const bool drop_z = D == 2 && components == 2 && have == 3;
  PARTRANS_REQUIRE(have == components || drop_z, IoError,
                   fmt::format("{}: point array '{}' has {}; expected {}{}", path, array,
                               component_text(have), components,
                               D == 2 && components == 2 ? " (or 3, the third dropped)" : ""));

  const std::size_t nodes = out.grid.node_count();
  PARTRANS_REQUIRE(static_cast<std::size_t>(values->GetNumberOfTuples()) == nodes, IoError,
                   fmt::format("{}: not a valid VTK {} file (point array '{}' has {} tuples for {} nodes)",
                               path, format_name(file.format()), array, values->GetNumberOfTuples(), nodes));
  out.components = components;
  out.values.resize(nodes * static_cast<std::size_t>(components));
  if (auto* doubles = vtkDoubleArray::SafeDownCast(values); doubles && !drop_z) {
    const double* src = doubles->GetPointer(0);
    std::copy(src, src + out.values.size(), out.values.begin());
  } else {
    for (std::size_t n = 0; n < nodes; ++n)
      for (int c = 0; c < components; ++c)
        out.values[n * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)] =
            values->GetComponent(static_cast<vtkIdType>(n), c);
  }
  return out;
}

template GridData<2> read_vtk_grid<2>(const std::string&, const std::string&, int);
template GridData<3> read_vtk_grid<3>(const std::string&, const std::string&, int);

}  // namespace partrans::io
