// The dispatch of velocity files to their readers (velocity_reader.hpp).
#include "partrans/io/velocity_reader.hpp"

#include <algorithm>
#include <filesystem>

#include <fmt/format.h>

#include "partrans/core/error.hpp"
#include "partrans/io/netcdf_reader.hpp"
#include "partrans/io/piv_reader.hpp"
#include "partrans/io/vtk_field_reader.hpp"
#include "partrans/io/vtk_reader.hpp"

namespace partrans::io {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kVtkFormats = {"vti", "vtr", "vts", "vtk", "vtu", "openfoam"};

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

bool is_vtk(const std::string& format) {
  return std::find(kVtkFormats.begin(), kVtkFormats.end(), format) != kVtkFormats.end();
}

template <int D>
std::optional<ResampleGrid<D>> resample_target(const std::string& path, const ReadOptions& o) {
  if (o.resample_shape.empty()) return std::nullopt;
  PARTRANS_REQUIRE(o.resample_shape.size() == std::size_t(D), ConfigError,
                   fmt::format("{}: resample shape has {} entries, expected {}", path, o.resample_shape.size(), D));
  // The box of the mesh: read once with the default grid, whose box is the mesh's bounds.
  const auto probe = read_vtk_field<D>(path, o.array);
  ResampleGrid<D> g;
  g.box = probe.grid.bounds();
  for (int a = 0; a < D; ++a) g.shape[a] = o.resample_shape[a];
  return g;
}

}  // namespace

std::vector<std::string> velocity_formats() {
  std::vector<std::string> f = kVtkFormats;
  f.push_back("netcdf");
  for (const auto& p : piv_formats()) f.push_back(p);
  return f;
}

std::string resolve_format(const std::string& path, const ReadOptions& options) {
  const auto known = velocity_formats();
  if (options.format != "auto") {
    if (std::find(known.begin(), known.end(), options.format) == known.end())
      throw IoError(fmt::format("{}: unknown format '{}'; known formats: {}, or auto", path, options.format,
                                fmt::join(known, ", ")));
    return options.format;
  }
  if (is_openfoam_path(path)) return "openfoam";
  const std::string ext = lower_extension(path);
  if (ext == "vti" || ext == "vtr" || ext == "vts" || ext == "vtk" || ext == "vtu") return ext;
  if (ext == "nc" || ext == "nc4" || ext == "netcdf" || ext == "cdf") return "netcdf";
  std::error_code ec;
  PARTRANS_REQUIRE(fs::is_regular_file(path, ec), IoError, fmt::format("{}: cannot open file", path));
  return detect_piv_format(path);  // text exports; IoError listing the known formats otherwise
}

int velocity_file_dimension(const std::string& path, const ReadOptions& options) {
  if (options.dimension) {
    PARTRANS_REQUIRE(options.dimension == 2 || options.dimension == 3, ConfigError,
                     fmt::format("{}: dimension must be 2 or 3, not {}", path, options.dimension));
    return options.dimension;
  }
  const std::string format = resolve_format(path, options);
  if (format == "vti" || format == "vtr") return vtk_grid_dimension(path);
  if (format == "netcdf") return netcdf_dimension(path);
  if (!is_vtk(format)) return 2;  // PIV exports are planes
  // Other VTK inputs: a mesh (or grid) that is flat in z is 2D; the readers say so when asked
  // for 3D.
  try {
    (void)read_vtk_field<3>(path, options.array);
    return 3;
  } catch (const IoError& e) {
    if (std::string(e.what()).find("is 2D") != std::string::npos) return 2;
    throw;
  }
}

template <int D>
std::vector<VectorFieldData<D>> read_velocity_file(const std::string& path, const ReadOptions& options) {
  const std::string format = resolve_format(path, options);
  if (format == "netcdf") return read_netcdf<D>(path);
  if (is_vtk(format)) {
    const auto target = resample_target<D>(path, options);
    return {read_vtk_field<D>(path, options.array, target ? &*target : nullptr)};
  }
  if constexpr (D == 2) {
    return {read_piv(path, format)};
  } else {
    throw IoError(fmt::format("{}: a {} export is a 2D plane; expected case.dimension = 2", path, format));
  }
}

template std::vector<VectorFieldData<2>> read_velocity_file<2>(const std::string&, const ReadOptions&);
template std::vector<VectorFieldData<3>> read_velocity_file<3>(const std::string&, const ReadOptions&);

}  // namespace partrans::io
