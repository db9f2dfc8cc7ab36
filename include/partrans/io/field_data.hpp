#pragma once
// What every velocity reader returns: one snapshot of a vector field on a structured grid,
// with its validity mask and the units the file states, before the application converts
// units and turns snapshots into a GridVelocityField.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "partrans/core/grid/grid.hpp"

namespace partrans::io {

/// Why a node holds no valid vector.
struct InvalidCounts {
  std::size_t non_finite = 0;  ///< NaN or infinite in the file
  std::size_t fill_value = 0;  ///< equal to the file's fill value (NetCDF _FillValue, ...)
  std::size_t flagged = 0;     ///< a PIV status, mask or flag column marks it invalid
  std::size_t outside = 0;     ///< outside the source mesh when resampled (.vtu, OpenFOAM)
  std::size_t total() const { return non_finite + fill_value + flagged + outside; }
};

template <int D>
struct VectorFieldData {
  Grid<D> grid;
  /// values[node * D + c], node index x fastest (as Grid); NaN at every invalid node.
  std::vector<double> values;
  /// valid[node]: 1 when the node holds a measured/computed vector, 0 otherwise.
  std::vector<unsigned char> valid;
  InvalidCounts invalid;
  std::string length_unit;    ///< as the file states it ("mm", "m", "px"); empty if it does not
  std::string velocity_unit;  ///< ("m/s", "mm/s", "px/frame"); empty if it does not
  std::optional<double> time; ///< the snapshot's time when the file gives one, in `time_unit`
  std::string time_unit;
  std::string format;         ///< the format read, in words ("TSI Insight .vec")
  std::string source;         ///< the file (and variable or array) it came from
};

/// The snapshots of one file in the dimension it holds: `dimension` says which of the two
/// vectors is filled (the other is empty).
struct VelocitySnapshots {
  int dimension = 0;
  std::vector<VectorFieldData<2>> in_2d;
  std::vector<VectorFieldData<3>> in_3d;

  template <int D>
  std::vector<VectorFieldData<D>>& get() {
    if constexpr (D == 2) return in_2d;
    else return in_3d;
  }
  template <int D>
  const std::vector<VectorFieldData<D>>& get() const {
    if constexpr (D == 2) return in_2d;
    else return in_3d;
  }
};

}  // namespace partrans::io
