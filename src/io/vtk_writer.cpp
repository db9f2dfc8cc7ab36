// Writing particles (.vtp), grids (.vti / .vtr) and collections (.pvd).
#include "partrans/io/vtk_writer.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <set>

#include <fmt/format.h>
#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkRectilinearGrid.h>
#include <vtkTypeUInt64Array.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLRectilinearGridWriter.h>

#include "detail/vtk_messages.hpp"
#include "partrans/core/error.hpp"
#include "partrans/io/atomic_file.hpp"

namespace partrans::io {

namespace {

std::string extension_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return ext;
}

/// Writes `data` with `writer` to `path` through a temporary file: binary appended data, zlib
/// compressed, 64-bit headers (arrays over 4 GiB).
void write_xml(const std::string& path, vtkXMLWriter* writer, vtkDataObject* data) {
  write_atomically(path, [&](const std::string& temporary) {
    detail::VtkMessages messages;
    messages.watch(static_cast<vtkAlgorithm*>(writer));
    writer->SetInputData(data);
    writer->SetFileName(temporary.c_str());
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    writer->SetCompressorTypeToZLib();
    writer->SetHeaderTypeToUInt64();
    const int ok = writer->Write();
    if (ok != 1 || messages.has_errors())
      throw IoError(fmt::format("{}: VTK could not write the file ({})", path,
                                messages.errors("vtkXMLWriter::Write returned " + std::to_string(ok))));
  });
}

vtkNew<vtkDoubleArray> double_array(const char* name, std::size_t tuples, int components) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(static_cast<vtkIdType>(tuples));
  return a;
}

/// Checks the arrays against the grid: named, distinct, 1 or D components, the right length.
template <int D>
void check_arrays(const std::string& path, std::size_t nodes, const std::vector<NamedArray>& arrays) {
  std::set<std::string> names;
  for (const auto& a : arrays) {
    PARTRANS_REQUIRE(!a.name.empty(), InputError, path + ": expected a name for every array");
    PARTRANS_REQUIRE(names.insert(a.name).second, InputError,
                     fmt::format("{}: array '{}' given twice; expected distinct names", path, a.name));
    PARTRANS_REQUIRE(a.values, InputError, fmt::format("{}: array '{}' has no values (null)", path, a.name));
    PARTRANS_REQUIRE(a.components == 1 || a.components == D, InputError,
                     fmt::format("{}: array '{}' has {} components; expected 1 or {}", path, a.name,
                                 a.components, D));
    const std::size_t expected = nodes * static_cast<std::size_t>(a.components);
    PARTRANS_REQUIRE(a.values->size() == expected, InputError,
                     fmt::format("{}: array '{}' has {} values; expected {} ({} nodes x {})", path, a.name,
                                 a.values->size(), expected, nodes, a.components));
  }
}

/// A D-component array goes out with 3 components in 2D (third 0), so ParaView sees vectors.
template <int D>
void add_arrays(vtkPointData* pd, std::size_t nodes, const std::vector<NamedArray>& arrays) {
  for (const auto& a : arrays) {
    const int in = a.components;
    const int out = (D == 2 && in == 2) ? 3 : in;
    auto vtk = double_array(a.name.c_str(), nodes, out);
    double* dst = vtk->GetPointer(0);
    const double* src = a.values->data();
    for (std::size_t n = 0; n < nodes; ++n)
      for (int c = 0; c < out; ++c)
        dst[n * std::size_t(out) + std::size_t(c)] = c < in ? src[n * std::size_t(in) + std::size_t(c)] : 0.0;
    pd->AddArray(vtk);
  }
}

}  // namespace

template <int D>
void write_particles_vtp(const std::string& path, const ParticleStore<D>& particles) {
  PARTRANS_REQUIRE(extension_of(path) == ".vtp", IoError,
                   fmt::format("{}: expected a .vtp file name for particles (VTK XML PolyData)", path));
  const std::size_t n = particles.size();
  bool consistent = particles.nominal_volume.size() == n && particles.log_volume.size() == n &&
                    particles.concentration.size() == n && particles.id.size() == n;
  for (const auto& x : particles.position) consistent = consistent && x.size() == n;
  PARTRANS_REQUIRE(consistent, InputError,
                   fmt::format("{}: particle arrays have different lengths; expected {} entries each", path, n));

  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(n));
  for (std::size_t p = 0; p < n; ++p) {
    double x[3] = {0, 0, 0};
    for (int a = 0; a < D; ++a) x[a] = particles.position[a][p];
    points->SetPoint(static_cast<vtkIdType>(p), x);
  }

  // One vertex cell per particle, so that ParaView renders them without a Glyph filter.
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfValues(static_cast<vtkIdType>(n + 1));
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(n));
  for (std::size_t p = 0; p <= n; ++p) offsets->SetValue(static_cast<vtkIdType>(p), static_cast<vtkIdType>(p));
  for (std::size_t p = 0; p < n; ++p)
    connectivity->SetValue(static_cast<vtkIdType>(p), static_cast<vtkIdType>(p));
  vtkNew<vtkCellArray> vertices;
  vertices->SetData(offsets, connectivity);

  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetVerts(vertices);

  vtkPointData* pd = poly->GetPointData();
  auto add = [&](const char* name, auto value_of) {
    auto a = double_array(name, n, 1);
    for (std::size_t p = 0; p < n; ++p) a->SetValue(static_cast<vtkIdType>(p), value_of(p));
    pd->AddArray(a);
  };
  add("concentration", [&](std::size_t p) { return particles.concentration[p]; });
  add("weight", [&](std::size_t p) { return particles.weight[p]; });
  add("volume", [&](std::size_t p) { return std::exp(particles.log_volume[p]); });
  add("nominal_volume", [&](std::size_t p) { return particles.nominal_volume[p]; });
  vtkNew<vtkTypeUInt64Array> ids;
  ids->SetName("id");
  ids->SetNumberOfValues(static_cast<vtkIdType>(n));
  for (std::size_t p = 0; p < n; ++p) ids->SetValue(static_cast<vtkIdType>(p), particles.id[p]);
  pd->AddArray(ids);
  pd->SetActiveScalars("concentration");

  vtkNew<vtkXMLPolyDataWriter> writer;
  write_xml(path, writer, poly);
}

template <int D>
void write_grid(const std::string& path, const Grid<D>& grid, const std::vector<NamedArray>& arrays) {
  const bool uniform = grid.is_uniform();
  const std::string ext = extension_of(path);
  PARTRANS_REQUIRE(ext == (uniform ? ".vti" : ".vtr"), IoError,
                   uniform ? fmt::format("{}: the grid is uniform; expected a .vti file name (VTK XML "
                                         "ImageData)",
                                         path)
                           : fmt::format("{}: the grid is rectilinear (not uniformly spaced); expected a "
                                         ".vtr file name (VTK XML RectilinearGrid)",
                                         path));
  const std::size_t nodes = grid.node_count();
  check_arrays<D>(path, nodes, arrays);

  int dims[3] = {1, 1, 1};
  for (int a = 0; a < D; ++a) dims[a] = static_cast<int>(grid.shape(a));

  if (uniform) {
    vtkNew<vtkImageData> image;
    image->SetDimensions(dims);
    double origin[3] = {0, 0, 0}, spacing[3] = {1, 1, 1};
    for (int a = 0; a < D; ++a) {
      origin[a] = grid.axis(a).first();
      spacing[a] = grid.axis(a).spacing();
    }
    image->SetOrigin(origin);
    image->SetSpacing(spacing);
    add_arrays<D>(image->GetPointData(), nodes, arrays);
    vtkNew<vtkXMLImageDataWriter> writer;
    write_xml(path, writer, image);
  } else {
    vtkNew<vtkRectilinearGrid> rg;
    rg->SetDimensions(dims);
    std::array<vtkNew<vtkDoubleArray>, 3> coords;
    for (int a = 0; a < 3; ++a) {
      coords[a]->SetNumberOfValues(dims[a]);
      for (int i = 0; i < dims[a]; ++i) coords[a]->SetValue(i, a < D ? grid.axis(a).node(std::size_t(i)) : 0.0);
    }
    rg->SetXCoordinates(coords[0]);
    rg->SetYCoordinates(coords[1]);
    rg->SetZCoordinates(coords[2]);
    add_arrays<D>(rg->GetPointData(), nodes, arrays);
    vtkNew<vtkXMLRectilinearGridWriter> writer;
    write_xml(path, writer, rg);
  }
}

namespace {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += ch;
    }
  }
  return out;
}

}  // namespace

void PvdCollection::write(const std::string& path) const {
  std::string text =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (std::size_t k = 0; k < entries_.size(); ++k) {
    const auto& [time, file] = entries_[k];
    PARTRANS_REQUIRE(std::isfinite(time), InputError,
                     fmt::format("{}: entry {} ({}) has time {}; expected a finite time", path, k, file, time));
    text += fmt::format("    <DataSet timestep=\"{:.17g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", time,
                        xml_escape(file));
  }
  text += "  </Collection>\n</VTKFile>\n";
  write_text_atomically(path, text);
}

template void write_particles_vtp<2>(const std::string&, const ParticleStore<2>&);
template void write_particles_vtp<3>(const std::string&, const ParticleStore<3>&);
template void write_grid<2>(const std::string&, const Grid<2>&, const std::vector<NamedArray>&);
template void write_grid<3>(const std::string&, const Grid<3>&, const std::vector<NamedArray>&);

}  // namespace partrans::io
