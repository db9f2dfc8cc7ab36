#pragma once
// Length and velocity units as PIV, VTK and NetCDF files state them, and the conversion of a
// VectorFieldData to the units the application computes in.
//
// Units are parsed case-insensitively (ASCII), with surrounding spaces ignored:
//   lengths   m (meter, metre, ...), cm, mm, um (also µm, μm, micron), nm, km,
//             px (also pixel, pixels, pix): needs a PixelCalibration;
//   times     s (sec, secs, second, seconds), ms (msec, millisecond), us (µs, μs, usec,
//             microsecond), ns (nsec, nanosecond), min (mins, minute), h (hr, hour),
//             d (day), the long names also in the plural; frame (also frames, dt): the interval
//             between the two images of a pair, needs a PixelCalibration. time_units() lists
//             them: the one table for the denominators of velocities, time_scale() and the case
//             file's [case] time_unit;
//   velocities a length over a time: "m/s", "mm/s", "px/frame", "px/s", "m/frame", also written
//             "m s-1", "m s^-1", "m.s-1" (CF conventions).
// A unit in pixels or frames is converted with the calibration: metres = px * metres_per_pixel,
// seconds = frames * seconds_per_frame. All functions are pure and thread safe.
#include <optional>
#include <span>
#include <string>
#include <string_view>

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

/// One spelling of a time unit (normalised: ASCII lower case) and its length in seconds; a
/// `frame` unit is one PIV frame interval (`seconds` is 1 frame), converted with a
/// PixelCalibration.
struct TimeUnitSpelling {
  std::string_view name;
  double seconds;
  bool frame;
};

/// Every time unit spelling time_scale() accepts, in the order of the table.
std::span<const TimeUnitSpelling> time_units();

/// The accepted time units in words, for messages ("s (sec, second), ms (millisecond), ...");
/// without the frame units when `frames` is false.
std::string time_units_text(bool frames = true);

/// The entry of time_units() that `unit` spells (case-insensitive, spaces around ignored; no
/// epoch), or nullopt. The case file's [case] time_unit must be one that is not a frame.
std::optional<TimeUnitSpelling> find_time_unit(const std::string& unit);

/// A time unit as a file or case states it: its length in seconds and, for a CF time
/// "UNIT since EPOCH" ("hours since 2000-01-01 00:00:00"), the epoch as written.
struct TimeUnit {
  double seconds = 0;  ///< seconds per unit
  std::string epoch;   ///< the text after "since" (case kept), empty when there is none
};

/// Parses a time unit: one of time_units() (case-insensitive, spaces around ignored),
/// optionally followed by "since EPOCH" (CF). A frame unit needs `calibration` (its
/// seconds_per_frame positive and finite). Throws ConfigError "time_scale: unknown time unit
/// 'X'; known: ..." listing the accepted units, "time_scale: no time unit ..." for an empty
/// one, and ConfigError as velocity_scale does for a frame unit without calibration.
TimeUnit parse_time_unit(const std::string& unit, std::optional<PixelCalibration> calibration = std::nullopt);

/// Seconds per `unit`: time_scale("ms") == 1e-3, time_scale("hours since 2000-01-01") == 3600,
/// time_scale("frame", PixelCalibration{0, 2e-3}) == 2e-3. Throws as parse_time_unit.
double time_scale(const std::string& unit, std::optional<PixelCalibration> calibration = std::nullopt);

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
