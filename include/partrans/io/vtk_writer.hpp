#pragma once
// Writing results as VTK XML files through the VTK library: particles as PolyData (.vtp),
// fields on uniform grids as ImageData (.vti) and on rectilinear grids as RectilinearGrid
// (.vtr), and a ParaView collection (.pvd) for time series. Every file is written to a
// temporary name in the same folder and renamed, so a killed run leaves no half-written file.
// Data are binary, appended and zlib-compressed, with 64-bit headers. Errors: IoError naming
// the file for a wrong extension or a failed write (VTK's messages included, not printed),
// InputError for inconsistent input.
#include <string>
#include <utility>
#include <vector>

#include "partrans/core/grid/grid.hpp"
#include "partrans/core/particles/particles.hpp"

namespace partrans::io {

/// A named point array: `values[node * components + c]`.
struct NamedArray {
  std::string name;
  const std::vector<double>* values = nullptr;
  int components = 1;
};

/// Particles as points (z = 0 in 2D) with one vertex cell each, so that ParaView shows them,
/// and point arrays concentration, weight, volume (exp of log_volume), nominal_volume (all
/// double) and id (UInt64). `path` must end in .vtp.
template <int D>
void write_particles_vtp(const std::string& path, const ParticleStore<D>& particles);

/// Arrays on the nodes of a grid: .vti if the grid is uniform, .vtr otherwise; the extension
/// of `path` must match (IoError otherwise). 2D grids are written with one z node. Each array
/// has 1 or D components and node_count() * components values, names distinct (InputError
/// otherwise); a 2-component array in 2D is written with 3 components (the third 0) so that
/// ParaView sees vectors.
template <int D>
void write_grid(const std::string& path, const Grid<D>& grid, const std::vector<NamedArray>& arrays);

/// A ParaView collection of (time, file) entries; file names relative to the .pvd's folder.
class PvdCollection {
public:
  void add(double time, std::string file) { entries_.emplace_back(time, std::move(file)); }
  bool empty() const { return entries_.empty(); }
  /// Writes (atomically) the collection file, times with 17 significant digits, file names
  /// XML-escaped. InputError for a non-finite time.
  void write(const std::string& path) const;

private:
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace partrans::io
