// Velocity fields from VTK files of every mesh kind and from OpenFOAM cases, as
// VectorFieldData: structured grids read as they are, the others resampled
// (detail/vtk_resample.hpp).
#include "partrans/io/vtk_field_reader.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <vtkAbstractArray.h>
#include <vtkCellData.h>
#include <vtkCollection.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataArray.h>
#include <vtkDataArraySelection.h>
#include <vtkDataSet.h>
#include <vtkDataSetReader.h>
#include <vtkDoubleArray.h>
#include <vtkExecutive.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkLogger.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkOpenFOAMReader.h>
#include <vtkPointData.h>
#include <vtkRectilinearGrid.h>
#include <vtkRectilinearGridReader.h>
#include <vtkSmartPointer.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkStringArray.h>
#include <vtkStructuredGrid.h>
#include <vtkStructuredGridReader.h>
#include <vtkStructuredPointsReader.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkWeakPointer.h>
#include <vtkXMLStructuredGridReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "detail/file_checks.hpp"
#include "detail/metadata.hpp"
#include "detail/read_counts.hpp"
#include "detail/vtk_messages.hpp"
#include "detail/vtk_resample.hpp"
#include "detail/vtk_xml_header.hpp"
#include "partrans/core/error.hpp"
#include "partrans/io/vtk_reader.hpp"

namespace partrans::io {

namespace {

using detail::ends_with_closing_tag;
using detail::require_readable;

namespace fs = std::filesystem;

constexpr const char* supported_text =
    ".vti (VTK XML ImageData), .vtr (RectilinearGrid), .vts (StructuredGrid), .vtu (UnstructuredGrid), "
    ".vtk (VTK legacy), an OpenFOAM case (its folder, a .foam or .OpenFOAM file, or system/controlDict)";

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return s;
}

std::string component_text(int n) { return fmt::format("{} component{}", n, n == 1 ? "" : "s"); }

std::string source_text(const std::string& path, const std::string& array) {
  return fmt::format("{} (point array '{}')", path, array);
}

// --- files --------------------------------------------------------------------------------

/// The first `count` bytes of a file (fewer if it is shorter; empty if it cannot be read).
std::string head_of(const fs::path& path, std::size_t count) {
  std::ifstream in(path, std::ios::binary);
  std::string text(count, '\0');
  in.read(text.data(), static_cast<std::streamsize>(count));
  text.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
  return text;
}

/// Records the warnings and errors that VTK logs on this thread while it lives: those it
/// reports without an object to observe (vtkGenericWarningMacro, as the legacy readers'
/// "Error reading binary data!" on a truncated file), or on internal objects created and
/// dropped inside a call. VTK still prints them (vtkLogger writes to stderr before any
/// callback); the trap only makes them errors.
class ThreadLogTrap {
public:
  /// Records messages of `verbosity` and worse (VERBOSITY_WARNING or VERBOSITY_ERROR).
  explicit ThreadLogTrap(vtkLogger::Verbosity verbosity) : thread_(std::this_thread::get_id()) {
    static std::atomic<unsigned long> counter{0};
    id_ = fmt::format("partrans-io-trap-{}", counter++);
    vtkLogger::AddCallback(id_.c_str(), &ThreadLogTrap::on_message, this, verbosity);
  }
  ~ThreadLogTrap() { vtkLogger::RemoveCallback(id_.c_str()); }
  ThreadLogTrap(const ThreadLogTrap&) = delete;
  ThreadLogTrap& operator=(const ThreadLogTrap&) = delete;

  bool empty() const { return messages_.empty(); }
  /// "vtkDataReader: Error reading binary data!; ...", repeats dropped.
  std::string text() const {
    std::string joined;
    for (const auto& m : messages_) {
      if (joined.find(m) != std::string::npos) continue;
      joined += (joined.empty() ? "" : "; ") + m;
    }
    return joined;
  }

private:
  static void on_message(void* self, const vtkLogger::Message& message) {
    auto* trap = static_cast<ThreadLogTrap*>(self);
    if (std::this_thread::get_id() != trap->thread_ || !message.message) return;
    std::string text = message.message;
    text = text.substr(0, text.find('\n'));
    const std::string file = message.filename ? fs::path(message.filename).stem().string() : "";
    trap->messages_.push_back(file.empty() || text.rfind("vtk", 0) == 0 ? text : file + ": " + text);
  }

  std::thread::id thread_;
  std::string id_;
  std::vector<std::string> messages_;  // written on the trap's own thread only
};

// --- arrays -------------------------------------------------------------------------------

std::string arrays_text(vtkFieldData* data) {
  std::string present;
  for (int i = 0; data && i < data->GetNumberOfArrays(); ++i) {
    vtkAbstractArray* a = data->GetAbstractArray(i);
    present += fmt::format("{}{} ({})", present.empty() ? "" : ", ", a->GetName() ? a->GetName() : "",
                           component_text(a->GetNumberOfComponents()));
  }
  return present.empty() ? std::string("none") : present;
}

[[noreturn]] void missing_array(const std::string& path, const std::string& array, vtkDataSet* data) {
  std::string cell_note;
  if (data && data->GetCellData()->GetAbstractArray(array.c_str()))
    cell_note = fmt::format(" ('{}' is cell data; a point array is needed)", array);
  throw IoError(fmt::format("{}: no point array '{}'; arrays present: {}{}", path, array,
                            arrays_text(data ? data->GetPointData() : nullptr), cell_note));
}

/// Point array `array` of `data`, numeric, with D components (or 3 in 2D), one tuple per point.
template <int D>
vtkDataArray* velocity_array(const std::string& path, const std::string& array, vtkDataSet* data) {
  vtkAbstractArray* abstract = data->GetPointData()->GetAbstractArray(array.c_str());
  if (!abstract) missing_array(path, array, data);
  auto* values = vtkDataArray::SafeDownCast(abstract);
  PARTRANS_REQUIRE(values, IoError,
                   fmt::format("{}: point array '{}' is of type {}; expected a numeric array", path, array,
                               abstract->GetClassName()));
  const int have = values->GetNumberOfComponents();
  PARTRANS_REQUIRE(have == D || (D == 2 && have == 3), IoError,
                   fmt::format("{}: point array '{}' has {}; expected {}{}", path, array, component_text(have), D,
                               D == 2 ? " (or 3, the third dropped)" : ""));
  PARTRANS_REQUIRE(values->GetNumberOfTuples() == data->GetNumberOfPoints(), IoError,
                   fmt::format("{}: point array '{}' has {} tuples for {} points; truncated?", path, array,
                               values->GetNumberOfTuples(), data->GetNumberOfPoints()));
  return values;
}

/// Marks every node with a non-finite component invalid (NaN, valid 0, non_finite).
template <int D>
void mark_non_finite(VectorFieldData<D>& out) {
  const std::size_t nodes = out.grid.node_count();
  out.valid.assign(nodes, 1);
  for (std::size_t n = 0; n < nodes; ++n) {
    double* v = out.values.data() + n * D;
    if (std::all_of(v, v + D, [](double x) { return std::isfinite(x); })) continue;
    std::fill(v, v + D, std::numeric_limits<double>::quiet_NaN());
    out.valid[n] = 0;
    ++out.invalid.non_finite;
  }
}

// --- structured grids -----------------------------------------------------------------------

std::string shape_text(const std::array<int, 3>& dims) { return fmt::format("{}x{}x{}", dims[0], dims[1], dims[2]); }

template <int D>
void require_structured_dimension(const std::string& path, const std::array<int, 3>& dims) {
  if constexpr (D == 2) {
    PARTRANS_REQUIRE(dims[2] == 1, IoError,
                     fmt::format("{}: the grid is 3D ({} nodes); expected a 2D grid (a single node along z)", path,
                                 shape_text(dims)));
    PARTRANS_REQUIRE(dims[0] >= 2 && dims[1] >= 2, IoError,
                     fmt::format("{}: the grid has {} nodes; expected at least 2 nodes along x and y", path,
                                 shape_text(dims)));
  } else {
    PARTRANS_REQUIRE(dims[0] >= 2 && dims[1] >= 2 && dims[2] >= 2, IoError,
                     fmt::format("{}: the grid has {} nodes; expected a 3D grid (at least 2 nodes on every axis){}",
                                 path, shape_text(dims), dims[2] == 1 ? ", it is 2D" : ""));
  }
}

/// The grid of a structured data set whose points form a tensor grid: every point within
/// 1e-9 (relative to the largest coordinate magnitude or extent) of the coordinates of its
/// row along each axis, which increase strictly. Empty otherwise (curvilinear).
template <int D>
std::optional<Grid<D>> tensor_grid(vtkDataSet* data, const std::array<int, 3>& dims) {
  double bounds[6];
  data->GetBounds(bounds);
  double scale = 0;
  for (int a = 0; a < 3; ++a)
    scale = std::max({scale, std::abs(bounds[2 * a]), std::abs(bounds[2 * a + 1]), bounds[2 * a + 1] - bounds[2 * a]});
  const double tol = 1e-9 * scale;
  const auto id = [&](int i, int j, int k) { return vtkIdType(i) + vtkIdType(dims[0]) * (j + vtkIdType(dims[1]) * k); };

  std::array<std::vector<double>, 3> coords;
  for (int a = 0; a < 3; ++a) {
    coords[a].resize(static_cast<std::size_t>(dims[a]));
    for (int i = 0; i < dims[a]; ++i) {
      double x[3];
      data->GetPoint(id(a == 0 ? i : 0, a == 1 ? i : 0, a == 2 ? i : 0), x);
      coords[a][static_cast<std::size_t>(i)] = x[a];
    }
  }
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        double x[3];
        data->GetPoint(id(i, j, k), x);
        const std::array<int, 3> ijk{i, j, k};
        for (int a = 0; a < 3; ++a)
          if (!(std::abs(x[a] - coords[a][static_cast<std::size_t>(ijk[a])]) <= tol)) return std::nullopt;
      }
  std::array<Axis, D> axes;
  for (int a = 0; a < D; ++a) {
    for (std::size_t i = 1; i < coords[a].size(); ++i)
      if (!(coords[a][i] > coords[a][i - 1])) return std::nullopt;
    axes[a] = Axis::from_nodes(coords[a]);
  }
  return Grid<D>(std::move(axes));
}

/// The uniform grid of an ImageData (legacy STRUCTURED_POINTS): as read_vtk_grid builds it.
template <int D>
Grid<D> image_grid(const std::string& path, vtkImageData* image) {
  int ext[6];
  image->GetExtent(ext);
  const double* origin = image->GetOrigin();
  const double* spacing = image->GetSpacing();
  std::array<Axis, D> axes;
  for (int a = 0; a < D; ++a) {
    PARTRANS_REQUIRE(spacing[a] > 0 && std::isfinite(spacing[a]) && std::isfinite(origin[a]), IoError,
                     fmt::format("{}: axis {} has origin {} and spacing {}; expected a finite origin and a positive "
                                 "spacing",
                                 path, "xyz"[a], origin[a], spacing[a]));
    axes[a] = Axis::uniform(origin[a] + ext[2 * a] * spacing[a], origin[a] + ext[2 * a + 1] * spacing[a],
                            static_cast<std::size_t>(ext[2 * a + 1] - ext[2 * a] + 1));
  }
  return Grid<D>(std::move(axes));
}

/// Values of a point array on the grid of its own structured data set, node order as VTK's.
template <int D>
VectorFieldData<D> on_own_grid(Grid<D> grid, vtkDataArray* values) {
  VectorFieldData<D> out;
  out.grid = std::move(grid);
  const std::size_t nodes = out.grid.node_count();
  out.values.resize(nodes * D);
  for (std::size_t n = 0; n < nodes; ++n)
    for (int c = 0; c < D; ++c) out.values[n * D + std::size_t(c)] = values->GetComponent(vtkIdType(n), c);
  mark_non_finite(out);
  return out;
}

/// What a mesh (or curvilinear grid) is resampled onto: `grid`; else `shape` nodes over the
/// mesh's bounding box; else (both empty) the default grid.
template <int D>
struct Target {
  const ResampleGrid<D>* grid = nullptr;
  std::optional<std::array<std::size_t, D>> shape;
};

/// The grid `target` stands for, over the bounds of `data` when it gives no box: the mesh in
/// memory, never read again for its box.
template <int D>
ResampleGrid<D> resample_grid_for(const Target<D>& target, vtkDataSet* data, const std::string& path) {
  if (target.grid) return *target.grid;
  if (target.shape) {
    ResampleGrid<D> g;
    g.box = detail::mesh_box<D>(data, path);
    g.shape = *target.shape;
    return g;
  }
  return detail::default_resample_grid<D>(data, path);
}

/// Nodes per axis of a structured data set (image, rectilinear or structured grid), checked
/// against its points.
std::array<int, 3> structured_dims(const std::string& path, vtkDataSet* data) {
  std::array<int, 3> dims{0, 0, 0};
  if (auto* image = vtkImageData::SafeDownCast(data))
    image->GetDimensions(dims.data());
  else if (auto* rg = vtkRectilinearGrid::SafeDownCast(data))
    rg->GetDimensions(dims.data());
  else if (auto* sg = vtkStructuredGrid::SafeDownCast(data))
    sg->GetDimensions(dims.data());
  else
    throw IoError(fmt::format("{}: unexpected data set type {}", path, data->GetClassName()));
  PARTRANS_REQUIRE(vtkIdType(dims[0]) * dims[1] * dims[2] == data->GetNumberOfPoints(), IoError,
                   fmt::format("{}: the grid declares {} nodes but has {} points; truncated?", path,
                               shape_text(dims), data->GetNumberOfPoints()));
  return dims;
}

/// The grid of a structured data set read as it is; empty when it is curvilinear (its points
/// do not form a rectilinear grid with increasing coordinates).
template <int D>
std::optional<Grid<D>> own_grid(const std::string& path, vtkDataSet* data, const std::array<int, 3>& dims) {
  if (auto* image = vtkImageData::SafeDownCast(data)) return image_grid<D>(path, image);
  return tensor_grid<D>(data, dims);
}

/// A structured data set read as it is when it is a tensor grid, else resampled onto
/// `target`.
template <int D>
VectorFieldData<D> from_structured(const std::string& path, const std::string& array, vtkDataSet* data,
                                   const Target<D>& target, const std::string& format) {
  const std::array<int, 3> dims = structured_dims(path, data);
  require_structured_dimension<D>(path, dims);
  vtkDataArray* values = velocity_array<D>(path, array, data);
  std::optional<Grid<D>> grid = own_grid<D>(path, data, dims);
  VectorFieldData<D> out;
  if (grid) {
    out = on_own_grid<D>(std::move(*grid), values);
    out.format = format;
  } else {
    out = detail::resample_point_array<D>(data, values, resample_grid_for<D>(target, data, path), path);
    out.format = format + " resampled";
  }
  out.source = source_text(path, array);
  return out;
}

/// A mesh resampled onto `target`.
template <int D>
VectorFieldData<D> from_mesh(const std::string& path, const std::string& array, vtkDataSet* data,
                             const Target<D>& target) {
  vtkDataArray* values = velocity_array<D>(path, array, data);
  detail::probe_plane_z<D>(data, path);  // the dimension error before any other
  return detail::resample_point_array<D>(data, values, resample_grid_for<D>(target, data, path), path);
}

// --- XML files ----------------------------------------------------------------------------

/// A VTK XML reader that also says whether it failed (VTK keeps that in protected flags).
template <class Reader>
class CheckedReader : public Reader {
public:
  static CheckedReader* New() { VTK_STANDARD_NEW_BODY(CheckedReader); }
  bool failed() const { return this->InformationError || this->DataError || this->ReadError; }
};

/// A .vts or .vtu as read: the data set, and the point arrays its header declares.
struct XmlData {
  vtkSmartPointer<vtkDataSet> data;
  std::vector<ArrayInfo> arrays;
};

/// Reads a .vts or .vtu with only point array `array` (all of them when it is missing, for
/// the message), or with `geometry_only` its points and cells without any point or cell
/// data. The result keeps the data set alive after the reader is gone.
template <class Reader>
XmlData read_xml(const std::string& path, const std::string& array, const char* kind, bool geometry_only) {
  require_readable(path);
  detail::VtkMessages messages;  // before the reader: outlives it
  auto reader = vtkSmartPointer<CheckedReader<Reader>>::New();
  messages.watch(static_cast<vtkXMLReader*>(reader.Get()));
  reader->SetFileName(path.c_str());
  const auto check = [&](int ok, const char* fallback) {
    if (!ok || reader->failed() || messages.has_errors())
      throw IoError(fmt::format("{}: not a valid VTK {} file ({})", path, kind, messages.errors(fallback)));
  };
  detail::count_read(detail::ReadKind::header);
  check(reader->GetExecutive()->UpdateInformation(), "could not read the file header");
  if (!ends_with_closing_tag(path))
    throw IoError(fmt::format("{}: not a valid VTK {} file (it does not end with </VTKFile>; truncated?)", path, kind));
  XmlData out;
  out.arrays = detail::xml_point_arrays(reader, kind);
  const bool present = reader->GetPointDataArraySelection()->ArrayExists(array.c_str()) != 0;
  if (geometry_only) {
    reader->GetPointDataArraySelection()->DisableAllArrays();
    reader->GetCellDataArraySelection()->DisableAllArrays();
  } else if (present) {
    reader->GetPointDataArraySelection()->DisableAllArrays();
    reader->GetPointDataArraySelection()->EnableArray(array.c_str());
    reader->GetCellDataArraySelection()->DisableAllArrays();
  }
  detail::count_read(geometry_only ? detail::ReadKind::geometry : detail::ReadKind::data);
  check(reader->GetExecutive()->Update(), "could not read the data");
  out.data = vtkDataSet::SafeDownCast(reader->GetOutputDataObject(0));
  if (!out.data || out.data->GetNumberOfPoints() == 0)
    throw IoError(fmt::format("{}: not a valid VTK {} file (no points)", path, kind));
  if (!present && !geometry_only) missing_array(path, array, out.data);
  return out;
}

// --- legacy files -------------------------------------------------------------------------

struct LegacyData {
  vtkSmartPointer<vtkDataSet> data;
  int type = -1;  ///< VTK_STRUCTURED_POINTS, VTK_RECTILINEAR_GRID, ...
};

/// Reads a legacy .vtk with every attribute and field array of its point data.
LegacyData read_legacy(const std::string& path) {
  require_readable(path);
  int type = -1;
  ThreadLogTrap trap(vtkLogger::VERBOSITY_WARNING);
  detail::VtkMessages messages;  // before the readers: outlives them
  const auto invalid = [&](const std::string& detail) -> IoError {
    return IoError(fmt::format("{}: not a valid VTK legacy file ({})", path, detail));
  };
  {
    vtkNew<vtkDataSetReader> header;
    messages.watch(static_cast<vtkAlgorithm*>(header.Get()));
    header->SetFileName(path.c_str());
    detail::count_read(detail::ReadKind::header);
    type = header->ReadOutputType();
    if (type < 0 || messages.has_errors()) throw invalid(messages.errors("unrecognised header"));
  }
  vtkSmartPointer<vtkDataReader> reader;
  switch (type) {
    case VTK_STRUCTURED_POINTS: reader = vtkSmartPointer<vtkStructuredPointsReader>::New(); break;
    case VTK_RECTILINEAR_GRID: reader = vtkSmartPointer<vtkRectilinearGridReader>::New(); break;
    case VTK_STRUCTURED_GRID: reader = vtkSmartPointer<vtkStructuredGridReader>::New(); break;
    case VTK_UNSTRUCTURED_GRID: reader = vtkSmartPointer<vtkUnstructuredGridReader>::New(); break;
    default:
      throw IoError(fmt::format("{}: unsupported VTK legacy data set ({}); supported: STRUCTURED_POINTS, "
                                "RECTILINEAR_GRID, STRUCTURED_GRID, UNSTRUCTURED_GRID",
                                path, type == VTK_POLY_DATA ? "POLYDATA" : fmt::format("type {}", type)));
  }
  messages.watch(static_cast<vtkAlgorithm*>(reader.Get()));
  reader->SetFileName(path.c_str());
  reader->ReadAllScalarsOn();
  reader->ReadAllVectorsOn();
  reader->ReadAllNormalsOn();
  reader->ReadAllFieldsOn();
  detail::count_read(detail::ReadKind::data);  // the legacy readers read every array they pass
  const int ok = reader->GetExecutive()->Update();
  if (!ok || messages.has_errors()) throw invalid(messages.errors("could not read the data"));
  if (!trap.empty()) throw invalid(trap.text() + "; truncated?");
  vtkSmartPointer<vtkDataSet> data = vtkDataSet::SafeDownCast(reader->GetOutputDataObject(0));
  if (!data || data->GetNumberOfPoints() == 0) throw invalid("no points");
  vtkPointData* pd = data->GetPointData();
  for (int i = 0; i < pd->GetNumberOfArrays(); ++i) {
    vtkAbstractArray* a = pd->GetAbstractArray(i);
    if (a->GetNumberOfTuples() != data->GetNumberOfPoints())
      throw invalid(fmt::format("point array '{}' has {} tuples for {} points; truncated?",
                                a->GetName() ? a->GetName() : "", a->GetNumberOfTuples(), data->GetNumberOfPoints()));
  }
  return {data, type};
}

const char* legacy_name(int type) {
  switch (type) {
    case VTK_STRUCTURED_POINTS: return "STRUCTURED_POINTS";
    case VTK_RECTILINEAR_GRID: return "RECTILINEAR_GRID";
    case VTK_STRUCTURED_GRID: return "STRUCTURED_GRID";
    default: return "UNSTRUCTURED_GRID";
  }
}

// --- OpenFOAM -----------------------------------------------------------------------------

/// vtkOpenFOAMReader whose internal per-case readers (vtkOpenFOAMReaderPrivate, which read the
/// mesh and fields and report their errors on themselves) can be watched too. They exist
/// after the information pass; errors they report during it still reach VTK's output.
class WatchedFoamReader : public vtkOpenFOAMReader {
public:
  static WatchedFoamReader* New() { VTK_STANDARD_NEW_BODY(WatchedFoamReader); }
  /// Watches the internal readers not watched yet (`watched`: those already, null once gone).
  void watch_internal_readers(detail::VtkMessages& messages, std::vector<vtkWeakPointer<vtkObject>>& watched) {
    if (!this->Readers) return;
    this->Readers->InitTraversal();
    while (vtkObject* r = this->Readers->GetNextItemAsObject()) {
      if (std::any_of(watched.begin(), watched.end(), [r](const auto& w) { return w.GetPointer() == r; })) continue;
      watched.emplace_back(r);
      messages.watch(r);
    }
  }
};

/// Components of an OpenFOAM field from the class in its header: volScalarField 1,
/// volVectorField 3, volSymmTensorField 6, volTensorField 9, volSphericalTensorField 1; 0 when
/// the file (or its .gz) does not say.
int foam_components(const fs::path& field) {
  const std::string head = head_of(field, 4096);
  const auto key = head.find("class");
  if (key == std::string::npos) return 0;
  const auto end = head.find(';', key);
  const std::string cls = head.substr(key, end == std::string::npos ? std::string::npos : end - key);
  if (cls.find("SphericalTensorField") != std::string::npos) return 1;
  if (cls.find("SymmTensorField") != std::string::npos) return 6;
  if (cls.find("TensorField") != std::string::npos) return 9;
  if (cls.find("VectorField") != std::string::npos) return 3;
  if (cls.find("ScalarField") != std::string::npos) return 1;
  return 0;
}

struct FoamCase {
  fs::path folder;
  std::string reader_file;  ///< what vtkOpenFOAMReader is given
};

bool is_foam_path(const std::string& path) {
  const fs::path p(path);
  const std::string ext = lower(p.extension().string());
  std::error_code ec;
  return ext == ".foam" || ext == ".openfoam" || p.filename() == "controlDict" || fs::is_directory(p, ec);
}

FoamCase foam_case(const std::string& path) {
  const fs::path p(path);
  std::error_code ec;
  FoamCase c;
  if (fs::is_directory(p, ec)) {
    c.folder = p;
    c.reader_file = (p / "case.foam").string();  // a marker need not exist
  } else if (p.filename() == "controlDict") {
    c.folder = p.parent_path().parent_path();
    PARTRANS_REQUIRE(p.parent_path().filename() == "system", IoError,
                     path + ": not an OpenFOAM case (a controlDict outside a system folder)");
    c.reader_file = path;
  } else if (const std::string ext = lower(p.extension().string()); ext == ".foam" || ext == ".openfoam") {
    c.folder = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    c.reader_file = path;
  } else {
    PARTRANS_REQUIRE(!fs::exists(p, ec), IoError,
                     path + ": not an OpenFOAM case (expected its folder, a .foam or .OpenFOAM file, or "
                            "system/controlDict)");
    c.folder = p;
  }
  PARTRANS_REQUIRE(fs::is_directory(c.folder, ec), IoError,
                   fmt::format("{}: no such OpenFOAM case (the folder {} does not exist)", path, c.folder.string()));
  PARTRANS_REQUIRE(fs::is_directory(c.folder / "constant" / "polyMesh", ec), IoError,
                   fmt::format("{}: not an OpenFOAM case (no constant/polyMesh in {})", path, c.folder.string()));
  return c;
}

/// An opened case after the information pass: times listed, arrays and patches known.
class FoamReader {
public:
  explicit FoamReader(const std::string& path) : path_(path), case_(foam_case(path)) {
    messages_.watch(static_cast<vtkAlgorithm*>(reader_.Get()));
    reader_->SetFileName(case_.reader_file.c_str());
    reader_->SkipZeroTimeOff();
    reader_->CreateCellToPointOn();
    reader_->ReadZonesOff();
    reader_->CacheMeshOff();
    // Binary files are parsed by the sizes the mesh's header states (double by default).
    const std::string head = head_of(case_.folder / "constant" / "polyMesh" / "points", 4096);
    reader_->SetUse64BitLabels(head.find("label=64") != std::string::npos);
    reader_->SetUse64BitFloats(head.find("scalar=32") == std::string::npos);
    detail::count_read(detail::ReadKind::header);
    check(reader_->GetExecutive()->UpdateInformation(), "could not read the case");
    reader_->watch_internal_readers(messages_, watched_);
    vtkDoubleArray* values = reader_->GetTimeValues();
    vtkStringArray* names = reader_->GetTimeNames();
    if (!values || !names || values->GetNumberOfTuples() == 0 || names->GetNumberOfTuples() != values->GetNumberOfTuples())
      throw IoError(path_ + ": VTK cannot read the OpenFOAM case (no time folders)");
    for (vtkIdType i = 0; i < values->GetNumberOfTuples(); ++i) {
      times_.push_back(values->GetValue(i));
      time_names_.push_back(names->GetValue(i));
    }
  }

  const std::vector<double>& times() const { return times_; }

  /// Index of the time step equal to `time` (1e-9 relative), the latest when absent.
  std::size_t time_index(std::optional<double> time) const {
    if (!time) return static_cast<std::size_t>(std::max_element(times_.begin(), times_.end()) - times_.begin());
    for (std::size_t i = 0; i < times_.size(); ++i)
      if (std::abs(times_[i] - *time) <= 1e-9 * std::max(std::abs(times_[i]), std::abs(*time))) return i;
    std::string listed;
    for (const auto& n : time_names_) listed += (listed.empty() ? "" : ", ") + n;
    throw IoError(fmt::format("{}: the OpenFOAM case has no time {}; times: {}", path_, *time, listed));
  }

  /// The internal mesh with point array `array` (cell-to-point) at time step `index`; with
  /// `array` null the mesh alone (no field is read).
  vtkSmartPointer<vtkUnstructuredGrid> read(const std::string* array, std::size_t index) {
    const fs::path field = array ? case_.folder / time_names_[index] / *array : fs::path();
    std::error_code ec;
    if (array && !fs::is_regular_file(field, ec) && !fs::is_regular_file(field.string() + ".gz", ec))
      throw IoError(fmt::format("{}: no field '{}' at time {}; fields present: {}", path_, *array,
                                time_names_[index], fields_at(index)));
    for (int i = 0; i < reader_->GetNumberOfPatchArrays(); ++i) {
      const std::string name = reader_->GetPatchArrayName(i);
      reader_->SetPatchArrayStatus(name.c_str(), name == "internalMesh" ? 1 : 0);
    }
    for (int i = 0; i < reader_->GetNumberOfCellArrays(); ++i) {
      const std::string name = reader_->GetCellArrayName(i);
      reader_->SetCellArrayStatus(name.c_str(), array && name == *array ? 1 : 0);
    }
    for (int i = 0; i < reader_->GetNumberOfPointArrays(); ++i)
      reader_->SetPointArrayStatus(reader_->GetPointArrayName(i), 0);
    for (int i = 0; i < reader_->GetNumberOfLagrangianArrays(); ++i)
      reader_->SetLagrangianArrayStatus(reader_->GetLagrangianArrayName(i), 0);
    check(reader_->GetExecutive()->UpdateInformation(), "could not read the case");
    reader_->watch_internal_readers(messages_, watched_);
    detail::count_read(array ? detail::ReadKind::data : detail::ReadKind::geometry);
    check(reader_->UpdateTimeStep(times_[index]), "could not read the mesh or the field");
    reader_->watch_internal_readers(messages_, watched_);

    vtkMultiBlockDataSet* blocks = reader_->GetOutput();
    vtkSmartPointer<vtkUnstructuredGrid> mesh;
    for (unsigned b = 0; blocks && b < blocks->GetNumberOfBlocks(); ++b) {
      vtkInformation* meta = blocks->HasMetaData(b) ? blocks->GetMetaData(b) : nullptr;
      const char* name = meta ? meta->Get(vtkCompositeDataSet::NAME()) : nullptr;
      if (name && std::string_view(name) == "internalMesh") mesh = vtkUnstructuredGrid::SafeDownCast(blocks->GetBlock(b));
    }
    if (!mesh || mesh->GetNumberOfCells() == 0)
      throw IoError(fmt::format("{}: VTK cannot read the OpenFOAM case ({})", path_,
                                errors("no internal mesh was read")));
    if (array && !mesh->GetPointData()->GetArray(array->c_str()))
      throw IoError(fmt::format("{}: VTK cannot read field '{}' at time {} ({})", path_, *array, time_names_[index],
                                errors(fmt::format("{} gave no data; truncated, or not a vol field?",
                                                   field.string()))));
    return mesh;
  }

  /// The fields of time step `index` as the reader lists them, with the component count of
  /// their class (volScalarField 1, volVectorField 3, ...; 0 when the file does not say).
  std::vector<ArrayInfo> fields(std::size_t index) const {
    std::vector<ArrayInfo> out;
    for (int i = 0; i < reader_->GetNumberOfCellArrays(); ++i) {
      const std::string name = reader_->GetCellArrayName(i);
      out.push_back({name, foam_components(case_.folder / time_names_[index] / name)});
    }
    return out;
  }

  const std::string& time_name(std::size_t index) const { return time_names_[index]; }
  const fs::path& folder() const { return case_.folder; }

private:
  void check(int ok, const char* fallback) const {
    if (!ok || messages_.has_errors() || !trap_.empty())
      throw IoError(fmt::format("{}: VTK cannot read the OpenFOAM case ({})", path_, errors(fallback)));
  }

  /// VTK's messages (watched objects, then the others on this thread), or `fallback`.
  std::string errors(const std::string& fallback) const {
    std::string text = messages_.has_errors() ? messages_.errors(fallback) : "";
    if (!trap_.empty()) text += (text.empty() ? "" : "; ") + trap_.text();
    return text.empty() ? fallback : text;
  }

  /// The files of a time folder (compression suffix dropped), sorted.
  std::string fields_at(std::size_t index) const {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(case_.folder / time_names_[index], ec)) {
      if (!e.is_regular_file(ec)) continue;
      std::string name = e.path().filename().string();
      if (name.size() > 3 && name.ends_with(".gz")) name.resize(name.size() - 3);
      names.push_back(name);
    }
    std::sort(names.begin(), names.end());
    std::string text;
    for (const auto& n : names) text += (text.empty() ? "" : ", ") + n;
    return text.empty() ? std::string("none") : text;
  }

  std::string path_;
  FoamCase case_;
  ThreadLogTrap trap_{vtkLogger::VERBOSITY_ERROR};  // errors of internal readers not yet watched
  detail::VtkMessages messages_;  // before the reader: outlives it
  vtkNew<WatchedFoamReader> reader_;
  std::vector<vtkWeakPointer<vtkObject>> watched_;
  std::vector<double> times_;
  std::vector<std::string> time_names_;
};

/// "m/s" when the field file states dimensions [0 1 -1 0 0 0 0] (or its 5-entry form).
std::string foam_velocity_unit(const fs::path& field) {
  const std::string head = head_of(field, 8192);
  const auto key = head.find("dimensions");
  if (key == std::string::npos) return "";
  const auto open = head.find('[', key), close = head.find(']', key);
  if (open == std::string::npos || close == std::string::npos || close < open) return "";
  std::vector<double> dims;
  std::string_view inside(head.data() + open + 1, close - open - 1);
  std::string token;
  for (std::size_t i = 0; i <= inside.size(); ++i) {
    if (i < inside.size() && !std::isspace(static_cast<unsigned char>(inside[i]))) {
      token += inside[i];
    } else if (!token.empty()) {
      char* end = nullptr;
      dims.push_back(std::strtod(token.c_str(), &end));
      if (end != token.c_str() + token.size()) return "";
      token.clear();
    }
  }
  const bool velocity = (dims.size() == 7 || dims.size() == 5) && dims[0] == 0 && dims[1] == 1 && dims[2] == -1 &&
                        std::all_of(dims.begin() + 3, dims.end(), [](double d) { return d == 0; });
  return velocity ? "m/s" : "";
}

// --- one input, read once --------------------------------------------------------------

/// A .vts, .vtu, legacy .vtk or OpenFOAM case in memory: its data set (or internal mesh),
/// with the velocity array unless it was read for its geometry only.
struct Loaded {
  std::string path;
  std::string array;
  vtkSmartPointer<vtkDataSet> data;
  bool structured = false;       ///< image, rectilinear or structured grid: read as it is when a tensor grid
  std::string format;            ///< "VTK StructuredGrid", "VTK legacy UNSTRUCTURED_GRID", ...
  std::string format_name;       ///< the registry's name: "vts", "vtk", "vtu", "openfoam"
  std::string source;
  std::vector<ArrayInfo> arrays;  ///< the point arrays (OpenFOAM: the fields) the file declares
  // OpenFOAM
  bool foam = false;
  std::string velocity_unit;
  std::optional<double> time;
};

bool has_extension(const std::string& path, std::string_view ext) {
  return lower(fs::path(path).extension().string()) == ext;
}

/// Unknown extensions and a time for anything but an OpenFOAM case, as read_vtk_field refuses them.
void require_vtk_path(const std::string& path, std::optional<double> time) {
  if (is_foam_path(path)) return;
  const std::string ext = lower(fs::path(path).extension().string());
  const bool known = ext == ".vti" || ext == ".vtr" || ext == ".vts" || ext == ".vtu" || ext == ".vtk";
  if (!known) {
    std::error_code ec;
    if (ext.empty() && !fs::exists(path, ec))
      throw IoError(fmt::format("{}: no such file or OpenFOAM case folder", path));
    throw IoError(fmt::format("{}: unsupported file extension {}; supported: {}", path,
                              ext.empty() ? std::string("(none)") : "'" + ext + "'", supported_text));
  }
  PARTRANS_REQUIRE(!time, ConfigError,
                   fmt::format("read_vtk_field: {}: a time ({}) selects a time step of an OpenFOAM case; a {} file "
                               "holds one snapshot",
                               path, time.value_or(0), ext));
}

bool is_grid_file(const std::string& path) {
  return !is_foam_path(path) && (has_extension(path, ".vti") || has_extension(path, ".vtr"));
}

/// Reads a .vts, .vtu, .vtk or OpenFOAM case once: with point array `array`, or with
/// `geometry_only` its points and cells alone (a legacy file is read whole either way).
Loaded load(const std::string& path, const std::string& array, std::optional<double> time, bool geometry_only) {
  Loaded in;
  in.path = path;
  in.array = array;
  in.source = source_text(path, array);
  if (is_foam_path(path)) {
    FoamReader foam(path);
    const std::size_t index = foam.time_index(time);
    in.data = foam.read(geometry_only ? nullptr : &array, index);
    in.format = "OpenFOAM (VTK reader)";
    in.format_name = "openfoam";
    in.source = fmt::format("{} (field '{}', time {})", path, array, foam.time_name(index));
    in.arrays = foam.fields(index);
    in.foam = true;
    in.velocity_unit = foam_velocity_unit(foam.folder() / foam.time_name(index) / array);
    in.time = foam.times()[index];
    return in;
  }
  if (has_extension(path, ".vts")) {
    XmlData x = read_xml<vtkXMLStructuredGridReader>(path, array, "StructuredGrid", geometry_only);
    in.data = x.data;
    in.arrays = std::move(x.arrays);
    in.structured = true;
    in.format = "VTK StructuredGrid";
    in.format_name = "vts";
  } else if (has_extension(path, ".vtu")) {
    XmlData x = read_xml<vtkXMLUnstructuredGridReader>(path, array, "UnstructuredGrid", geometry_only);
    in.data = x.data;
    in.arrays = std::move(x.arrays);
    in.format = "VTK UnstructuredGrid";
    in.format_name = "vtu";
  } else {
    const LegacyData legacy = read_legacy(path);
    in.data = legacy.data;
    in.structured = legacy.type != VTK_UNSTRUCTURED_GRID;
    in.format = std::string("VTK legacy ") + legacy_name(legacy.type);
    in.format_name = "vtk";
    vtkPointData* pd = legacy.data->GetPointData();
    for (int i = 0; i < pd->GetNumberOfArrays(); ++i) {
      vtkAbstractArray* a = pd->GetAbstractArray(i);
      in.arrays.push_back({a->GetName() ? a->GetName() : "", a->GetNumberOfComponents()});
    }
  }
  return in;
}

/// 2 or 3: a structured grid with a single node along z, a mesh whose points all lie on one z
/// (within 1e-9 of its size) are 2D.
int dimension_of(const Loaded& in) {
  if (in.structured) return structured_dims(in.path, in.data)[2] == 1 ? 2 : 3;
  return detail::mesh_dimension(in.data, in.path);
}

template <int D>
Target<D> target_of(const std::string& path, const std::vector<std::size_t>& shape) {
  Target<D> t;
  if (shape.empty()) return t;
  PARTRANS_REQUIRE(shape.size() == std::size_t(D), ConfigError,
                   fmt::format("{}: resample shape has {} entries, expected {}", path, shape.size(), D));
  std::array<std::size_t, D> s{};
  for (int a = 0; a < D; ++a) s[a] = shape[std::size_t(a)];
  t.shape = s;
  return t;
}

/// The velocity of a loaded input on its own grid or resampled onto `target`.
template <int D>
VectorFieldData<D> field_of(const Loaded& in, const Target<D>& target) {
  VectorFieldData<D> out;
  if (in.structured) {
    out = from_structured<D>(in.path, in.array, in.data, target, in.format);
  } else {
    out = from_mesh<D>(in.path, in.array, in.data, target);
    out.format = in.format + " resampled";
  }
  out.source = in.source;
  if (in.foam) {
    out.length_unit = "m";
    out.velocity_unit = in.velocity_unit;
    out.time = in.time;
    out.time_unit = "s";
  }
  return out;
}

/// What field_of<D> would return, from the geometry alone.
template <int D>
FieldMetadata metadata_of(const Loaded& in, const Target<D>& target) {
  FieldMetadata m;
  m.path = in.path;
  m.format = in.format_name;
  m.format_text = in.format;
  m.dimension = D;
  m.arrays = in.arrays;
  m.velocity = in.array;
  m.snapshots = 1;
  std::optional<ResampleGrid<D>> onto;
  if (in.structured) {
    const std::array<int, 3> dims = structured_dims(in.path, in.data);
    require_structured_dimension<D>(in.path, dims);
    for (std::size_t a = 0; a < 3; ++a) m.file_shape[a] = std::size_t(dims[a]);
    if (auto grid = own_grid<D>(in.path, in.data, dims))
      detail::set_grid<D>(m, *grid);
    else
      onto = resample_grid_for<D>(target, in.data, in.path);
  } else {
    detail::probe_plane_z<D>(in.data, in.path);  // the dimension error field_of gives
    onto = resample_grid_for<D>(target, in.data, in.path);
  }
  if (onto) {
    m.resampled = true;
    m.format_text += " resampled";
    m.mesh_points = static_cast<std::size_t>(in.data->GetNumberOfPoints());
    m.mesh_cells = static_cast<std::size_t>(in.data->GetNumberOfCells());
    for (int a = 0; a < D; ++a)
      m.axes[std::size_t(a)] = detail::uniform_axis_metadata(onto->box.lower[a], onto->box.upper[a], onto->shape[a]);
  }
  double b[6];
  in.data->GetBounds(b);
  for (std::size_t a = 0; a < 3; ++a) m.lower[a] = b[2 * a], m.upper[a] = b[2 * a + 1];
  if (in.foam) {
    m.times = {*in.time};
    m.time_unit = "s";
    m.length_unit = "m";
    m.velocity_unit = in.velocity_unit;
  }
  return m;
}

}  // namespace

template <int D>
VectorFieldData<D> read_vtk_field(const std::string& path, const std::string& array, const ResampleGrid<D>* target,
                                  std::optional<double> time) {
  require_vtk_path(path, time);
  if (is_grid_file(path)) {
    GridData<D> g = read_vtk_grid<D>(path, array, D);
    VectorFieldData<D> out;
    out.grid = std::move(g.grid);
    out.values = std::move(g.values);
    mark_non_finite(out);
    out.format = has_extension(path, ".vti") ? "VTK ImageData" : "VTK RectilinearGrid";
    out.source = source_text(path, array);
    return out;
  }
  Target<D> t;
  t.grid = target;
  return field_of<D>(load(path, array, time, false), t);
}

template <int D>
VectorFieldData<D> read_vtk_field(const std::string& path, const VtkFieldOptions& options) {
  require_vtk_path(path, options.time);
  const Target<D> target = target_of<D>(path, options.resample_shape);
  if (is_grid_file(path)) return read_vtk_field<D>(path, options.array, nullptr, options.time);
  return field_of<D>(load(path, options.array, options.time, false), target);
}

VelocitySnapshots read_vtk_field_any(const std::string& path, const VtkFieldOptions& options) {
  PARTRANS_REQUIRE(options.dimension == 0 || options.dimension == 2 || options.dimension == 3, ConfigError,
                   fmt::format("{}: dimension must be 2 or 3, not {}", path, options.dimension));
  require_vtk_path(path, options.time);
  VelocitySnapshots out;
  if (is_grid_file(path)) {
    out.dimension = options.dimension ? options.dimension : vtk_grid_dimension(path);  // the header only
    if (out.dimension == 2)
      out.in_2d.push_back(read_vtk_field<2>(path, options));
    else
      out.in_3d.push_back(read_vtk_field<3>(path, options));
    return out;
  }
  const Loaded in = load(path, options.array, options.time, false);
  out.dimension = options.dimension ? options.dimension : dimension_of(in);
  if (out.dimension == 2)
    out.in_2d.push_back(field_of<2>(in, target_of<2>(path, options.resample_shape)));
  else
    out.in_3d.push_back(field_of<3>(in, target_of<3>(path, options.resample_shape)));
  return out;
}

int vtk_field_dimension(const std::string& path, const VtkFieldOptions& options) {
  PARTRANS_REQUIRE(options.dimension == 0 || options.dimension == 2 || options.dimension == 3, ConfigError,
                   fmt::format("{}: dimension must be 2 or 3, not {}", path, options.dimension));
  if (options.dimension) return options.dimension;
  require_vtk_path(path, options.time);
  if (is_grid_file(path)) return vtk_grid_dimension(path);
  if (has_extension(path, ".vts") && !is_foam_path(path)) {
    // The header's WholeExtent: a single node along z is 2D, as dimension_of finds it.
    require_readable(path);
    detail::VtkMessages messages;  // before the reader: outlives it
    auto reader = vtkSmartPointer<CheckedReader<vtkXMLStructuredGridReader>>::New();
    messages.watch(static_cast<vtkXMLReader*>(reader.Get()));
    reader->SetFileName(path.c_str());
    detail::count_read(detail::ReadKind::header);
    const int ok = reader->GetExecutive()->UpdateInformation();
    vtkInformation* info = reader->GetOutputInformation(0);
    if (!ok || reader->failed() || messages.has_errors() || !info ||
        !info->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
      throw IoError(fmt::format("{}: not a valid VTK StructuredGrid file ({})", path,
                                messages.errors("could not read the file header")));
    int ext[6];
    info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), ext);
    return ext[5] == ext[4] ? 2 : 3;
  }
  return dimension_of(load(path, options.array, options.time, true));  // a mesh: its points say
}

FieldMetadata probe_vtk_field(const std::string& path, const VtkFieldOptions& options) {
  PARTRANS_REQUIRE(options.dimension == 0 || options.dimension == 2 || options.dimension == 3, ConfigError,
                   fmt::format("{}: dimension must be 2 or 3, not {}", path, options.dimension));
  require_vtk_path(path, options.time);
  if (is_grid_file(path)) {
    FieldMetadata m = vtk_grid_metadata(path, options.dimension);
    if (!options.resample_shape.empty()) {
      if (m.dimension == 2)
        (void)target_of<2>(path, options.resample_shape);
      else
        (void)target_of<3>(path, options.resample_shape);
    }
    m.velocity = options.array;
    return m;
  }
  const Loaded in = load(path, options.array, options.time, true);
  const int d = options.dimension ? options.dimension : dimension_of(in);
  if (d == 2) return metadata_of<2>(in, target_of<2>(path, options.resample_shape));
  return metadata_of<3>(in, target_of<3>(path, options.resample_shape));
}

std::vector<double> openfoam_times(const std::string& case_path) {
  FoamReader foam(case_path);
  std::vector<double> times = foam.times();
  std::sort(times.begin(), times.end());
  return times;
}

template VectorFieldData<2> read_vtk_field<2>(const std::string&, const std::string&, const ResampleGrid<2>*,
                                              std::optional<double>);
template VectorFieldData<3> read_vtk_field<3>(const std::string&, const std::string&, const ResampleGrid<3>*,
                                              std::optional<double>);
template VectorFieldData<2> read_vtk_field<2>(const std::string&, const VtkFieldOptions&);
template VectorFieldData<3> read_vtk_field<3>(const std::string&, const VtkFieldOptions&);

}  // namespace partrans::io
