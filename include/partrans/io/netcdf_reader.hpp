#pragma once
// Velocity fields in NetCDF files following the CF conventions on Cartesian rectilinear
// grids, read and written through the NetCDF C library (classic, 64-bit offset, CDF-5 and
// NetCDF-4 files are read; NetCDF-4 is written). Only the root group is read.
//
// What is read:
//  - Coordinates: 1D numeric coordinate variables x, y (and z in 3D), each with its own
//    dimension. A default name that is absent falls back on the CF attributes: axis = "X",
//    "Y", "Z" (any case), also a `positive` attribute for z; a name the caller set is never
//    replaced. Coordinates must be finite, not missing and strictly monotonic; a decreasing
//    axis is reversed together with the data, so the grid always increases. Their `units`
//    give length_unit (the axes must not state different units).
//  - Time: the variable `time`, else one with axis = "T" or standard_name = "time", 1D over
//    the velocities' leading dimension (one snapshot per value; time_unit is its `units`
//    as written, e.g. "s" or "seconds since 2000-01-01"). A leading dimension named as
//    NetcdfVariables::time without such a variable gives snapshots without time. Velocities
//    without a time dimension give one snapshot, timed by a time variable of one value.
//  - Velocities u, v (and w in 3D), any numeric type, dimensions in the CF order, slowest
//    first: (time, z, y, x) or (z, y, x) in 3D; (time, y, x) or (y, x) in 2D, where a z
//    dimension of length 1 may precede (y, x). A default name that is absent falls back on
//    standard_name (one match at most): x: x_velocity, sea_water_x_velocity, x_wind,
//    eastward_sea_water_velocity, eastward_wind; y: y_velocity, sea_water_y_velocity,
//    y_wind, northward_sea_water_velocity, northward_wind; z: z_velocity,
//    upward_sea_water_velocity, upward_air_velocity. Their `units` give velocity_unit (the
//    components must not state different units).
//  - Missing data, judged on the stored (packed) value: NaN or infinite -> non_finite;
//    equal to _FillValue (when absent: NetCDF's default fill of the type, except for bytes),
//    to one of the missing_value values, or outside valid_range / valid_min / valid_max ->
//    fill_value. A node is invalid when any component is (counted once, for the first
//    component's reason); its vector is NaN and valid[node] = 0.
//  - Packing: value = stored * scale_factor + add_offset where present (coordinates too).
//
// Errors are IoError naming the file: it cannot be opened or is not NetCDF; it is truncated
// (NetCDF-4: the HDF5 library notices; classic formats: checked against the variables'
// offsets in the header, as the library reads missing bytes as zeros); a variable is
// missing (the message lists the variables present) or ambiguous; dimensions in another
// order or not those of the coordinates; a coordinate not strictly monotonic; different
// units on the components or axes; a 3D field read as 2D or the reverse.
//
// The NetCDF C library is not thread-safe: calls from several threads are serialised by a
// process-wide lock (no two files are read or written at the same time).
#include <string>
#include <vector>

#include "partrans/io/field_data.hpp"
#include "partrans/io/field_metadata.hpp"

namespace partrans::io {

/// Names of the coordinate and velocity variables in a NetCDF file.
struct NetcdfVariables {
  std::string x = "x", y = "y", z = "z", time = "time", u = "u", v = "v", w = "w";
};

/// 3 when the file has a z coordinate of more than one value and a w velocity (found as
/// read_netcdf finds them), else 2. Reads only the header and the coordinates' dimensions.
int netcdf_dimension(const std::string& path, const NetcdfVariables& variables = {});

/// What read_netcdf<dimension> would return, without reading the velocities: the header
/// (nc_inq_*: dimensions, variables, attributes) and the 1D coordinate and time variables
/// (their values give the axes and the snapshots' times). `dimension` 0 takes
/// netcdf_dimension's. format "netcdf"; arrays: the numeric variables over the velocities'
/// spatial dimensions (coordinates left out), 1 component each; velocity: the velocity
/// variables' names ("u, v, w"); units and time unit as read_netcdf states them. Throws the
/// IoError read_netcdf would throw about the header, the coordinates and the layout.
FieldMetadata probe_netcdf(const std::string& path, const NetcdfVariables& variables = {}, int dimension = 0);

/// Every time step of the velocity field, in the file's order, each with the grid (the same
/// for all), values, validity, units, time and source ("PATH (variables 'u', 'v', time step
/// 2 of 10)"); format "NetCDF (CF)".
template <int D>
std::vector<VectorFieldData<D>> read_netcdf(const std::string& path, const NetcdfVariables& variables = {});

/// Time steps first .. first + count - 1 only (fewer when the file ends before): a partial
/// read, each step read with its own nc_get_vara. ConfigError when `first` is not a step of the
/// file or count is 0. IoError when the steps would not fit in the machine's memory.
template <int D>
std::vector<VectorFieldData<D>> read_netcdf(const std::string& path, const NetcdfVariables& variables,
                                            std::size_t first, std::size_t count);

/// Writes the snapshots (one grid, the same units) to a NetCDF-4 file following CF-1.8,
/// atomically (a temporary in the same folder, renamed when complete): dimensions time
/// (unlimited), z (3D), y, x; double coordinate variables x, y, z with `axis` and `units`
/// (length_unit, when not empty); `time` (axis "T", units time_unit) when the snapshots have
/// times; double velocities u, v, w (time, [z,] y, x), chunked per time step (up to 4 MiB)
/// and deflated (shuffle, level 1), with `units` (velocity_unit) and _FillValue =
/// NC_FILL_DOUBLE written at the nodes where valid == 0; global attributes
/// Conventions = "CF-1.8" and `title` when not empty. InputError (nothing written) for no
/// snapshot, different grids or units, values or valid of the wrong size, a valid node
/// with a non-finite value or the fill value, some snapshots timed and others not, times
/// not finite and strictly increasing. IoError naming the file when writing fails.
template <int D>
void write_netcdf(const std::string& path, const std::vector<VectorFieldData<D>>& snapshots,
                  const std::string& title = "");

}  // namespace partrans::io
