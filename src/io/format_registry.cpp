// The table of velocity formats (format_registry.hpp): for each, how it is recognised,
// probed and read.
#include "partrans/io/format_registry.hpp"

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "partrans/core/error.hpp"
#include "partrans/io/netcdf_reader.hpp"
#include "partrans/io/piv_reader.hpp"
#include "partrans/io/vtk_field_reader.hpp"

namespace partrans::io {

namespace {

namespace fs = std::filesystem;

std::string lower_extension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e.empty() ? e : e.substr(1);
}

bool is_openfoam_path(const std::string& path) {
  const fs::path p(path);
  const std::string ext = lower_extension(path);
  if (ext == "foam" || ext == "openfoam") return true;
  if (p.filename() == "controlDict") return true;
  std::error_code ec;
  return fs::is_directory(p, ec) && fs::exists(p / "system" / "controlDict", ec);
}

/// The first bytes of a NetCDF file: classic (CDF-1, -2, -5) or NetCDF-4 (HDF5).
bool has_netcdf_signature(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  std::ifstream in(path, std::ios::binary);
  std::array<char, 8> head{};
  in.read(head.data(), head.size());
  const auto n = in.gcount();
  const std::string_view h(head.data(), static_cast<std::size_t>(std::max<std::streamsize>(0, n)));
  if (h.size() >= 4 && h.substr(0, 3) == "CDF" && (h[3] == 1 || h[3] == 2 || h[3] == 5)) return true;
  return h == std::string_view("\x89HDF\r\n\x1a\n", 8);
}

template <int D>
std::vector<VectorFieldData<D>> one(VectorFieldData<D>&& d) {
  std::vector<VectorFieldData<D>> v;
  v.push_back(std::move(d));
  return v;
}

/// The snapshots `range` selects of a file's `all`.
template <int D>
std::vector<VectorFieldData<D>> in_range(std::vector<VectorFieldData<D>> all, const SnapshotRange& range,
                                         const std::string& path) {
  PARTRANS_REQUIRE(range.first < all.size() && range.count > 0, ConfigError,
                   fmt::format("{}: snapshots from {} ({} of them) asked for; the file has {} (0 to {})", path,
                               range.first, range.count, all.size(), all.size() - 1));
  const std::size_t last = range.first + std::min(range.count, all.size() - range.first);
  all.erase(all.begin() + static_cast<std::ptrdiff_t>(last), all.end());
  all.erase(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(range.first));
  return all;
}

VelocitySnapshots in_range(VelocitySnapshots s, const SnapshotRange& range, const std::string& path) {
  if (s.dimension == 2)
    s.in_2d = in_range<2>(std::move(s.in_2d), range, path);
  else
    s.in_3d = in_range<3>(std::move(s.in_3d), range, path);
  return s;
}

// --- VTK and OpenFOAM ---------------------------------------------------------------------

VtkFieldOptions vtk_options_as_given(const ReadOptions& o);

/// The velocity among a VTK file's or OpenFOAM case's point arrays (velocity_array).
VelocityArray choose_among(const std::string& path, const std::vector<ArrayInfo>& arrays) {
  std::vector<const ArrayInfo*> vectors;
  std::string present;
  for (const ArrayInfo& a : arrays) {
    if (a.name == "U") return {"U", "the default 'U'", arrays};
    if (a.components == 2 || a.components == 3) vectors.push_back(&a);
    present += fmt::format("{}{} ({} component{})", present.empty() ? "" : ", ", a.name, a.components,
                           a.components == 1 ? "" : "s");
  }
  if (vectors.size() == 1) return {vectors.front()->name, "the file's only vector point array", arrays};
  if (vectors.empty())
    throw IoError(fmt::format("{}: no vector point array (2 or 3 components) to read as the velocity; arrays "
                              "present: {}",
                              path, present.empty() ? std::string("none") : present));
  std::string names;
  for (const ArrayInfo* a : vectors) names += fmt::format("{}'{}'", names.empty() ? "" : ", ", a->name);
  throw IoError(fmt::format("{}: which point array is the velocity? vector arrays present: {}; name one (the case's "
                            "field.array, inspect's --array)",
                            path, names));
}

/// velocity_array for a VTK file or OpenFOAM case: the arrays from the probe (headers, or the
/// mesh without its arrays).
VelocityArray choose_vtk_array(const std::string& path, const ReadOptions& o) {
  if (!o.array.empty()) return {o.array, "as asked", {}};
  return choose_among(path, probe_vtk_field(path, vtk_options_as_given(o)).arrays);
}

VtkFieldOptions vtk_options_as_given(const ReadOptions& o) {
  VtkFieldOptions v;
  v.array = o.array;
  v.resample_shape = o.resample_shape;
  v.dimension = o.dimension;
  v.time = o.time;
  return v;
}

/// The options with the velocity array chosen where none was asked for (velocity_array).
VtkFieldOptions vtk_options(const std::string& path, const ReadOptions& o) {
  VtkFieldOptions v = vtk_options_as_given(o);
  if (v.array.empty()) v.array = choose_vtk_array(path, o).name;
  return v;
}

VelocityFormat vtk_format(std::string name, std::vector<std::string> extensions, std::string doc) {
  VelocityFormat f;
  f.name = std::move(name);
  f.extensions = std::move(extensions);
  f.doc = std::move(doc);
  f.named_array = true;
  if (f.name == "openfoam") {
    f.sniff = is_openfoam_path;
  } else {
    f.sniff = [ext = f.extensions.front()](const std::string& path) {
      return lower_extension(path) == ext && !is_openfoam_path(path);
    };
  }
  f.probe = [](const std::string& path, const ReadOptions& o) {
    FieldMetadata m = probe_vtk_field(path, vtk_options_as_given(o));
    if (o.array.empty()) m.velocity = choose_among(path, m.arrays).name;  // from this probe: no second one
    return m;
  };
  f.probe_dimension = [](const std::string& path, const ReadOptions& o) {
    return vtk_field_dimension(path, vtk_options_as_given(o));  // the geometry: no array needed
  };
  f.read_2d = [](const std::string& path, const ReadOptions& o) {
    return in_range<2>(one(read_vtk_field<2>(path, vtk_options(path, o))), o.snapshots, path);
  };
  f.read_3d = [](const std::string& path, const ReadOptions& o) {
    return in_range<3>(one(read_vtk_field<3>(path, vtk_options(path, o))), o.snapshots, path);
  };
  f.read_any = [](const std::string& path, const ReadOptions& o) {
    return in_range(read_vtk_field_any(path, vtk_options(path, o)), o.snapshots, path);
  };
  return f;
}

// --- NetCDF -------------------------------------------------------------------------------

VelocityFormat netcdf_format() {
  VelocityFormat f;
  f.name = "netcdf";
  f.extensions = {"nc", "nc4", "netcdf", "cdf"};
  f.doc = "NetCDF (CF conventions) on a rectilinear grid, every time step a snapshot";
  f.sniff = [exts = f.extensions](const std::string& path) {
    const std::string ext = lower_extension(path);
    return std::find(exts.begin(), exts.end(), ext) != exts.end() || has_netcdf_signature(path);
  };
  f.probe = [](const std::string& path, const ReadOptions& o) { return probe_netcdf(path, o.netcdf, o.dimension); };
  f.probe_dimension = [](const std::string& path, const ReadOptions& o) {
    return o.dimension ? o.dimension : netcdf_dimension(path, o.netcdf);
  };
  f.read_2d = [](const std::string& path, const ReadOptions& o) {
    return read_netcdf<2>(path, o.netcdf, o.snapshots.first, o.snapshots.count);
  };
  f.read_3d = [](const std::string& path, const ReadOptions& o) {
    return read_netcdf<3>(path, o.netcdf, o.snapshots.first, o.snapshots.count);
  };
  f.read_any = [read_2d = f.read_2d, read_3d = f.read_3d](const std::string& path, const ReadOptions& o) {
    VelocitySnapshots s;
    s.dimension = o.dimension ? o.dimension : netcdf_dimension(path, o.netcdf);  // the header
    if (s.dimension == 2)
      s.in_2d = read_2d(path, o);
    else
      s.in_3d = read_3d(path, o);
    return s;
  };
  return f;
}

// --- PIV exports --------------------------------------------------------------------------

VelocityFormat piv_format(const std::string& name, std::string doc) {
  VelocityFormat f;
  f.name = name;
  f.doc = std::move(doc);
  f.dimension = 2;
  f.sniff = [name](const std::string& path) {
    std::error_code ec;
    return fs::is_regular_file(path, ec) && sniff_piv_format(path) == name;
  };
  f.probe = [name](const std::string& path, const ReadOptions& o) { return probe_piv(path, name, o.piv); };
  f.read_2d = [name](const std::string& path, const ReadOptions& o) {
    return in_range<2>(one(read_piv(path, name, o.piv)), o.snapshots, path);
  };
  f.read_3d = [name](const std::string& path, const ReadOptions&) -> std::vector<VectorFieldData<3>> {
    throw IoError(fmt::format("{}: a {} export is a 2D plane; expected case.dimension = 2", path, name));
  };
  f.read_any = [read_2d = f.read_2d](const std::string& path, const ReadOptions& o) {
    PARTRANS_REQUIRE(o.dimension == 0 || o.dimension == 2, IoError,
                     fmt::format("{}: a PIV export is a 2D plane; it cannot be read as {}D", path, o.dimension));
    VelocitySnapshots s;
    s.dimension = 2;
    s.in_2d = read_2d(path, o);
    return s;
  };
  return f;
}

std::vector<VelocityFormat> make_table() {
  std::vector<VelocityFormat> t;
  t.push_back(vtk_format("vti", {"vti"}, "VTK XML ImageData: a uniform grid, read as it is"));
  t.push_back(vtk_format("vtr", {"vtr"}, "VTK XML RectilinearGrid: a rectilinear grid, read as it is"));
  t.push_back(vtk_format("vts", {"vts"},
                         "VTK XML StructuredGrid: read as it is when its points form a tensor grid, else resampled"));
  t.push_back(vtk_format("vtk", {"vtk"},
                         "VTK legacy: STRUCTURED_POINTS, RECTILINEAR_GRID, STRUCTURED_GRID (as .vts), "
                         "UNSTRUCTURED_GRID (resampled)"));
  t.push_back(vtk_format("vtu", {"vtu"}, "VTK XML UnstructuredGrid: a mesh resampled onto a uniform grid"));
  t.push_back(vtk_format("openfoam", {"foam", "openfoam"},
                         "OpenFOAM case (its folder, a .foam or .OpenFOAM file, or system/controlDict): the "
                         "internal mesh's cell field resampled onto a uniform grid"));
  t.push_back(netcdf_format());
  const std::array<std::pair<const char*, const char*>, 5> piv = {{
      {"tsi", "TSI Insight .vec (Tecplot header, CHC status column)"},
      {"davis", "LaVision DaVis text export (#DaVis header; exact zero vectors invalid unless "
                "piv.davis_zero_is_invalid is false)"},
      {"openpiv", "OpenPIV text (x y u v [s2n | flags mask]), positions in px, velocities in px/frame"},
      {"pivlab", "PIVlab ASCII export (x [m], y [m], u [m/s], v [m/s], Vector type, ...)"},
      {"csv", "CSV with a header naming x, y, u, v (units in brackets), optional valid, mask, flags"},
  }};
  const auto& names = piv_formats();
  for (const auto& [name, doc] : piv) {
    PARTRANS_ASSERT(std::find(names.begin(), names.end(), name) != names.end());
    t.push_back(piv_format(name, doc));
  }
  (void)names;
  return t;
}

}  // namespace

const std::vector<VelocityFormat>& velocity_format_table() {
  static const std::vector<VelocityFormat> table = make_table();
  return table;
}

const VelocityFormat* find_velocity_format(std::string_view name) {
  for (const auto& f : velocity_format_table())
    if (f.name == name) return &f;
  return nullptr;
}

const VelocityFormat& format_of(const std::string& path, const ReadOptions& options) {
  if (options.format != "auto") {
    if (const VelocityFormat* f = find_velocity_format(options.format)) return *f;
    throw IoError(fmt::format("{}: unknown format '{}'; known formats: {}, or auto", path, options.format,
                              fmt::join(velocity_formats(), ", ")));
  }
  for (const auto& f : velocity_format_table())
    if (f.sniff(path)) return f;
  std::error_code ec;
  PARTRANS_REQUIRE(fs::is_regular_file(path, ec), IoError, fmt::format("{}: cannot open file", path));
  // No format's first lines: the PIV detection over the whole file says why (IoError), or
  // finds a header beyond the sniffs' reach.
  const std::string piv = detect_piv_format(path);
  const VelocityFormat* f = find_velocity_format(piv);
  PARTRANS_REQUIRE(f, IoError, fmt::format("{}: PIV format '{}' has no reader", path, piv));
  return *f;
}

VelocityArray velocity_array(const std::string& path, const ReadOptions& options) {
  if (!format_of(path, options).named_array) return {};
  return choose_vtk_array(path, options);
}

}  // namespace partrans::io
