#pragma once
// Length and velocity units as PIV, VTK and NetCDF files state them, and the conversion of a
// VectorFieldData to the units the application computes in.
//
// Units are parsed case-insensitively (ASCII), with surrounding spaces ignored:
//   lengths   m (meter, metre, ...), cm, mm, um (also µm, μm, micron), nm, km,
//             px (also pixel, pixels, pix): needs a PixelCalibration;
//   times     s (sec, second), ms, us (µs, μs), ns, min, h,
//             frame (also frames, dt): the interval between the two images of a pair, needs a
//             PixelCalibration;
//   velocities a length over a time: "m/s", "mm/s", "px/frame", "px/s", "m/frame", also written
//             "m s-1", "m s^-1", "m.s-1" (CF conventions).
// A unit in pixels or frames is converted with the calibration: metres = px * metres_per_pixel,
// seconds = frames * seconds_per_frame. All functions are pure and thread safe.
#include <optional>
#include <string>

#include "partrans/io/field_data.hpp"

namespace partrans::io {

/// How pixels and frames relate to metres and seconds for one PIV recording.
struct PixelCalibration {
  double metres_per_pixel = 0;   ///< size of one image pixel in the light sheet (field.pixel_size)
  double seconds_per_frame = 0;  ///< time between the two frames of a pair (field.frame_interval)
};

/// Factor to metres of a length unit: length_scale("mm") == 1e-3. Throws ConfigError for an
/// unknown unit (listing the known ones), for a pixel unit without `calibration` ("... is in
/// pixels; give field.pixel_size and field.frame_interval"), and for a calibration whose
/// metres_per_pixel is not positive and finite.
double length_scale(const std::string& unit, std::optional<PixelCalibration> calibration = std::nullopt);

/// Factor to metres per second of a velocity unit: velocity_scale("mm/s") == 1e-3,
/// velocity_scale("px/frame", PixelCalibration{1e-5, 1e-3}) == 1e-2. Throws ConfigError as
/// length_scale does, also for a frame-based unit without calibration.
double velocity_scale(const std::string& unit, std::optional<PixelCalibration> calibration = std::nullopt);

/// Whether a known length or velocity unit involves pixels or frames (and so needs a
/// PixelCalibration to become SI). Throws ConfigError for an unknown unit.
bool is_pixel_based(const std::string& unit);

/// Rescales `data` in place from its stated units (data.length_unit, data.velocity_unit) to
/// `length_to` and `velocity_to`: the grid axes (a uniform axis stays uniform) and every value
/// (NaN stays NaN), then records the new units. Needs `calibration` only when the pixel or
/// frame parts of the two units do not cancel ("px" to "px" needs none, "px/frame" to "px/s"
/// needs seconds_per_frame only). Throws ConfigError, its message starting with data.source,
/// when a unit is empty (the file did not state it) or unknown, or when a needed calibration is
/// missing or not positive. On a throw `data` is unchanged.
template <int D>
void convert_units(VectorFieldData<D>& data, const std::string& length_to, const std::string& velocity_to,
                   std::optional<PixelCalibration> calibration = std::nullopt);

}  // namespace partrans::io
