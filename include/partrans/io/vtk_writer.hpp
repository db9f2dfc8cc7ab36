#pragma once
// Writing results as VTK XML files through the VTK library: particles as PolyData (.vtp),
// fields on uniform grids as ImageData (.vti) and on rectilinear grids as RectilinearGrid
// (.vtr), and a ParaView collection (.pvd) for time series. Every file is written to a
// temporary name in the same folder and renamed, so a killed run leaves no half-written file.
#include <string>
#include <utility>
#include <vector>

#include "partrans/core/grid.hpp"
#include "partrans/core/particles.hpp"

namespace partrans::io {

/// A named point array: `values[node * components + c]`.
struct NamedArray {
  std::string name;
  const std::vector<double>* values = nullptr;
  int components = 1;
};

/// Particles as vertices with point arrays concentration, weight, volume, nominal_volume, id.
template <int D>
void write_particles_vtp(const std::string& path, const ParticleStore<D>& particles);

/// Arrays on the nodes of a grid: .vti if the grid is uniform, .vtr otherwise; the extension
/// of `path` must match (IoError otherwise). 2D grids are written with one z node.
template <int D>
void write_grid(const std::string& path, const Grid<D>& grid, const std::vector<NamedArray>& arrays);

/// A ParaView collection of (time, file) entries; file names relative to the .pvd's folder.
class PvdCollection {
public:
  void add(double time, std::string file) { entries_.emplace_back(time, std::move(file)); }
  bool empty() const { return entries_.empty(); }
  /// Writes (atomically) the collection file.
  void write(const std::string& path) const;

private:
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace partrans::io
