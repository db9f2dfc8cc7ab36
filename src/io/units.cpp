// Parsing length and velocity units into factors to SI, and rescaling a VectorFieldData.
#include "partrans/io/units.hpp"

#include <array>
#include <span>
#include <cmath>
#include <string_view>
#include <utility>

#include <fmt/format.h>

#include "partrans/core/error.hpp"

namespace partrans::io {

namespace {

constexpr std::string_view known_lengths = "m, cm, mm, um (µm, micron), nm, km, px (pixel)";
constexpr std::string_view known_times =
    "s (sec, second), ms (millisecond), us (\xc2\xb5s, microsecond), ns (nanosecond), min (minute), h (hr, hour), "
    "d (day), their plurals; frame (frames, dt: per PIV frame pair, needs field.frame_interval)";
constexpr std::string_view known_velocities =
    "a length over a time (s, ms, us, ns, min, h, d, frame): m/s, cm/s, mm/s, um/s, px/frame, px/s, m/frame; "
    "also written 'm s-1'";

/// SI value = value * factor * metres_per_pixel^pixel * seconds_per_frame^frame.
struct Scale {
  double factor = 1;
  int pixel = 0;
  int frame = 0;
};

std::string normalised(std::string_view unit) {
  const auto first = unit.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = unit.find_last_not_of(" \t");
  std::string out(unit.substr(first, last - first + 1));
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

std::optional<Scale> length_of(const std::string& u) {
  struct Entry {
    std::string_view name;
    double factor;
    int pixel;
  };
  static constexpr std::array<Entry, 22> table{{
      {"m", 1, 0}, {"meter", 1, 0}, {"meters", 1, 0}, {"metre", 1, 0}, {"metres", 1, 0},
      {"cm", 1e-2, 0},
      {"mm", 1e-3, 0}, {"millimeter", 1e-3, 0}, {"millimetre", 1e-3, 0},
      {"um", 1e-6, 0}, {"\xc2\xb5m", 1e-6, 0} /* micro sign */, {"\xce\xbcm", 1e-6, 0} /* Greek mu */,
      {"micron", 1e-6, 0}, {"microns", 1e-6, 0}, {"micrometer", 1e-6, 0}, {"micrometre", 1e-6, 0},
      {"nm", 1e-9, 0},
      {"km", 1e3, 0},
      {"px", 1, 1}, {"pix", 1, 1}, {"pixel", 1, 1}, {"pixels", 1, 1},
  }};
  for (const auto& e : table)
    if (u == e.name) return Scale{e.factor, e.pixel, 0};
  return std::nullopt;
}

/// The one table of time units: velocity units' denominators and time_scale() both read it.
constexpr std::array<TimeUnitSpelling, 33> time_table{{
    {"s", 1, false}, {"sec", 1, false}, {"secs", 1, false}, {"second", 1, false}, {"seconds", 1, false},
    {"ms", 1e-3, false}, {"msec", 1e-3, false}, {"millisecond", 1e-3, false}, {"milliseconds", 1e-3, false},
    {"us", 1e-6, false}, {"\xc2\xb5s", 1e-6, false} /* micro sign */, {"\xce\xbcs", 1e-6, false} /* Greek mu */,
    {"usec", 1e-6, false}, {"microsecond", 1e-6, false}, {"microseconds", 1e-6, false},
    {"ns", 1e-9, false}, {"nsec", 1e-9, false}, {"nanosecond", 1e-9, false}, {"nanoseconds", 1e-9, false},
    {"min", 60, false}, {"mins", 60, false}, {"minute", 60, false}, {"minutes", 60, false},
    {"h", 3600, false}, {"hr", 3600, false}, {"hour", 3600, false}, {"hours", 3600, false},
    {"d", 86400, false}, {"day", 86400, false}, {"days", 86400, false},
    {"frame", 1, true}, {"frames", 1, true}, {"dt", 1, true} /* as in "pix/dt": per frame pair */,
}};

std::optional<Scale> time_of(const std::string& u) {
  for (const auto& e : time_table)
    if (u == e.name) return Scale{e.frame ? 1.0 : e.seconds, 0, e.frame ? 1 : 0};
  return std::nullopt;
}

std::string trimmed(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return std::string(s.substr(first, s.find_last_not_of(" \t") - first + 1));
}

/// Splits a velocity unit into its length and time parts: "m/s", "m s-1", "m s^-1", "m.s-1".
std::optional<std::pair<std::string, std::string>> velocity_parts(const std::string& u) {
  if (const auto slash = u.find('/'); slash != std::string::npos)
    return std::pair{trimmed(std::string_view(u).substr(0, slash)), trimmed(std::string_view(u).substr(slash + 1))};
  std::string_view s(u);
  if (!s.ends_with("-1")) return std::nullopt;
  s.remove_suffix(2);
  if (s.ends_with('^')) s.remove_suffix(1);
  const auto sep = s.find_last_of(" .*");
  if (sep == std::string_view::npos) return std::nullopt;
  return std::pair{trimmed(s.substr(0, sep)), trimmed(s.substr(sep + 1))};
}

Scale parse_length(const std::string& unit, std::string_view where) {
  const std::string u = normalised(unit);
  PARTRANS_REQUIRE(!u.empty(), ConfigError,
                   fmt::format("{}: no length unit (the file does not state one); expected one of: {}", where,
                               known_lengths));
  if (auto s = length_of(u)) return *s;
  throw ConfigError(fmt::format("{}: unknown length unit '{}'; known: {}", where, unit, known_lengths));
}

Scale parse_velocity(const std::string& unit, std::string_view where) {
  const std::string u = normalised(unit);
  PARTRANS_REQUIRE(!u.empty(), ConfigError,
                   fmt::format("{}: no velocity unit (the file does not state one); expected {}", where,
                               known_velocities));
  if (const auto parts = velocity_parts(u)) {
    const auto length = length_of(parts->first);
    const auto time = time_of(parts->second);
    if (length && time) return Scale{length->factor / time->factor, length->pixel, -time->frame};
  }
  throw ConfigError(fmt::format("{}: unknown velocity unit '{}'; known: {}", where, unit, known_velocities));
}

std::string_view what_it_is_in(const Scale& s) {
  if (s.pixel != 0 && s.frame != 0) return "is in pixels per frame";
  if (s.pixel != 0) return "is in pixels";
  return s.frame > 0 ? "is in frames" : "is per frame";
}

/// Factor from a unit of scale `from` to one of scale `to` (value_to = value_from * factor).
/// `quantity` and `from_unit`/`to_unit` only name things in the messages.
double ratio(const Scale& from, const Scale& to, const std::optional<PixelCalibration>& calibration,
             std::string_view where, std::string_view quantity, const std::string& from_unit,
             const std::string& to_unit) {
  const int pixel = from.pixel - to.pixel;
  const int frame = from.frame - to.frame;
  double f = from.factor / to.factor;
  if (pixel == 0 && frame == 0) return f;
  if (!calibration) {
    const bool blame_from = from.pixel != 0 || from.frame != 0;
    throw ConfigError(fmt::format("{}: {} unit '{}' {}; give field.pixel_size and field.frame_interval", where,
                                  quantity, blame_from ? from_unit : to_unit,
                                  what_it_is_in(blame_from ? from : to)));
  }
  if (pixel != 0) {
    const double mpp = calibration->metres_per_pixel;
    PARTRANS_REQUIRE(std::isfinite(mpp) && mpp > 0, ConfigError,
                     fmt::format("{}: field.pixel_size (metres per pixel) must be positive and finite, got {}",
                                 where, mpp));
    f *= std::pow(mpp, pixel);
  }
  if (frame != 0) {
    const double spf = calibration->seconds_per_frame;
    PARTRANS_REQUIRE(std::isfinite(spf) && spf > 0, ConfigError,
                     fmt::format("{}: field.frame_interval (seconds per frame) must be positive and finite, "
                                 "got {}",
                                 where, spf));
    f *= std::pow(spf, frame);
  }
  return f;
}

Axis scaled(const Axis& axis, double f) {
  if (axis.is_uniform()) return Axis::uniform(axis.first() * f, axis.last() * f, axis.size());
  std::vector<double> nodes = axis.nodes();
  for (double& x : nodes) x *= f;
  return Axis::from_nodes(std::move(nodes));
}

}  // namespace

double length_scale(const std::string& unit, std::optional<PixelCalibration> calibration) {
  constexpr std::string_view where = "length_scale";
  return ratio(parse_length(unit, where), Scale{}, calibration, where, "length", unit, "m");
}

double velocity_scale(const std::string& unit, std::optional<PixelCalibration> calibration) {
  constexpr std::string_view where = "velocity_scale";
  return ratio(parse_velocity(unit, where), Scale{}, calibration, where, "velocity", unit, "m/s");
}

bool is_pixel_based(const std::string& unit) {
  constexpr std::string_view where = "is_pixel_based";
  const std::string u = normalised(unit);
  if (auto s = length_of(u)) return s->pixel != 0;
  const Scale s = parse_velocity(unit, where);
  return s.pixel != 0 || s.frame != 0;
}

std::span<const TimeUnitSpelling> time_units() { return time_table; }

std::string time_units_text(bool frames) {
  if (frames) return std::string(known_times);
  const std::string_view t = known_times;
  return std::string(t.substr(0, t.find("; frame")));
}

std::optional<TimeUnitSpelling> find_time_unit(const std::string& unit) {
  const std::string u = normalised(unit);
  for (const auto& e : time_table)
    if (u == e.name) return e;
  return std::nullopt;
}

TimeUnit parse_time_unit(const std::string& unit, std::optional<PixelCalibration> calibration) {
  constexpr std::string_view where = "time_scale";
  const std::string text = trimmed(unit);
  const std::string low = normalised(text);  // ASCII lower case: the same byte offsets as `text`
  PARTRANS_REQUIRE(!low.empty(), ConfigError,
                   fmt::format("{}: no time unit (the file does not state one); expected one of: {}", where, known_times));
  // CF: "UNIT since EPOCH" (UDUNITS also writes "after", "from", "ref"; CF uses "since").
  std::string name = low;
  TimeUnit out;
  if (const auto space = low.find_first_of(" \t"); space != std::string::npos) {
    const auto word = low.find_first_not_of(" \t", space);
    const std::string_view rest = std::string_view(low).substr(word);
    if (rest.starts_with("since") && (rest.size() == 5 || rest[5] == ' ' || rest[5] == '\t')) {
      name = low.substr(0, space);
      out.epoch = trimmed(std::string_view(text).substr(word + 5));
      PARTRANS_REQUIRE(!out.epoch.empty(), ConfigError,
                       fmt::format("{}: '{}' names no epoch after 'since'; expected e.g. 'seconds since "
                                   "2000-01-01 00:00:00'",
                                   where, unit));
    }
  }
  const auto scale = time_of(name);
  if (!scale)
    throw ConfigError(fmt::format("{}: unknown time unit '{}'; known: {}; also 'UNIT since EPOCH' (CF)", where, unit,
                                  known_times));
  out.seconds = ratio(*scale, Scale{}, calibration, where, "time", unit, "s");
  return out;
}

double time_scale(const std::string& unit, std::optional<PixelCalibration> calibration) {
  return parse_time_unit(unit, calibration).seconds;
}

template <int D>
void convert_units(VectorFieldData<D>& data, const std::string& length_to, const std::string& velocity_to,
                   std::optional<PixelCalibration> calibration) {
  const std::string where = data.source.empty() ? std::string("convert_units") : data.source;
  const double fl = ratio(parse_length(data.length_unit, where), parse_length(length_to, where + " (target)"),
                          calibration, where, "length", data.length_unit, length_to);
  const double fv = ratio(parse_velocity(data.velocity_unit, where),
                          parse_velocity(velocity_to, where + " (target)"), calibration, where, "velocity",
                          data.velocity_unit, velocity_to);
  if (fl != 1) {
    std::array<Axis, D> axes;
    for (int a = 0; a < D; ++a) axes[a] = scaled(data.grid.axis(a), fl);
    data.grid = Grid<D>(std::move(axes));
  }
  if (fv != 1)
    for (double& x : data.values) x *= fv;
  data.length_unit = length_to;
  data.velocity_unit = velocity_to;
}

template void convert_units<2>(VectorFieldData<2>&, const std::string&, const std::string&,
                               std::optional<PixelCalibration>);
template void convert_units<3>(VectorFieldData<3>&, const std::string&, const std::string&,
                               std::optional<PixelCalibration>);

}  // namespace partrans::io
