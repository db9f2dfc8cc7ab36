#include "partrans/io/units.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <string_view>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "partrans/core/error.hpp"
#include "partrans/io/piv_reader.hpp"

using namespace partrans;
using partrans::io::convert_units;
using partrans::io::find_time_unit;
using partrans::io::parse_time_unit;
using partrans::io::time_scale;
using partrans::io::time_units;
using partrans::io::time_units_text;
using partrans::io::is_pixel_based;
using partrans::io::length_scale;
using partrans::io::PixelCalibration;
using partrans::io::velocity_scale;
using partrans::io::VectorFieldData;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

namespace {

const std::string piv_dir = PARTRANS_SOURCE_DIR "/tests/data/piv/";
constexpr double not_a_number_value = std::numeric_limits<double>::quiet_NaN();

/// A 3x2 field: uniform x, rectilinear y, one invalid node.
VectorFieldData<2> small_field(const std::string& length_unit, const std::string& velocity_unit) {
  VectorFieldData<2> d;
  d.grid = Grid<2>({Axis::uniform(1.0, 3.0, 3), Axis::from_nodes({10.0, 15.0})});
  d.values = {1, 2, 3, 4, not_a_number_value, not_a_number_value, 5, 6, 7, 8, 9, 10};
  d.valid = {1, 1, 0, 1, 1, 1};
  d.invalid.flagged = 1;
  d.length_unit = length_unit;
  d.velocity_unit = velocity_unit;
  d.source = "field.csv";
  return d;
}

}  // namespace

TEST(LengthScale, KnownUnitsToMetres) {
  EXPECT_DOUBLE_EQ(length_scale("m"), 1.0);
  EXPECT_DOUBLE_EQ(length_scale("cm"), 1e-2);
  EXPECT_DOUBLE_EQ(length_scale("mm"), 1e-3);
  EXPECT_DOUBLE_EQ(length_scale("um"), 1e-6);
  EXPECT_DOUBLE_EQ(length_scale("\xc2\xb5m"), 1e-6);  // micro sign
  EXPECT_DOUBLE_EQ(length_scale("\xce\xbcm"), 1e-6);  // Greek mu
  EXPECT_DOUBLE_EQ(length_scale("micron"), 1e-6);
  EXPECT_DOUBLE_EQ(length_scale(" MM "), 1e-3);
  EXPECT_DOUBLE_EQ(length_scale("metres"), 1.0);
}

TEST(LengthScale, PixelsNeedACalibration) {
  const PixelCalibration cal{19.53e-6, 2e-3};
  EXPECT_DOUBLE_EQ(length_scale("px", cal), 19.53e-6);
  EXPECT_DOUBLE_EQ(length_scale("pixel", cal), 19.53e-6);
  EXPECT_THAT([] { length_scale("px"); },
              ThrowsMessage<ConfigError>(AllOf(StartsWith("length_scale: "), HasSubstr("'px' is in pixels"),
                                               HasSubstr("give field.pixel_size and field.frame_interval"))));
  const PixelCalibration negative{-1, 1};
  const PixelCalibration not_a_number{not_a_number_value, 1};
  EXPECT_THAT([&] { length_scale("px", negative); },
              ThrowsMessage<ConfigError>(HasSubstr("field.pixel_size (metres per pixel) must be positive")));
  EXPECT_THAT([&] { length_scale("px", not_a_number); },
              ThrowsMessage<ConfigError>(HasSubstr("must be positive and finite")));
}

TEST(LengthScale, UnknownUnitListsTheKnownOnes) {
  EXPECT_THAT([] { length_scale("furlong"); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr("unknown length unit 'furlong'"), HasSubstr("m, cm, mm"),
                                               HasSubstr("px (pixel)"))));
  EXPECT_THAT([] { length_scale(""); }, ThrowsMessage<ConfigError>(HasSubstr("no length unit")));
  EXPECT_THAT([] { length_scale("m/s"); }, ThrowsMessage<ConfigError>(HasSubstr("unknown length unit 'm/s'")));
}

TEST(VelocityScale, KnownUnitsToMetresPerSecond) {
  EXPECT_DOUBLE_EQ(velocity_scale("m/s"), 1.0);
  EXPECT_DOUBLE_EQ(velocity_scale("cm/s"), 1e-2);
  EXPECT_DOUBLE_EQ(velocity_scale("mm/s"), 1e-3);
  EXPECT_DOUBLE_EQ(velocity_scale("um/s"), 1e-6);
  EXPECT_DOUBLE_EQ(velocity_scale("\xc2\xb5m/s"), 1e-6);
  EXPECT_DOUBLE_EQ(velocity_scale("mm/ms"), 1.0);
  EXPECT_DOUBLE_EQ(velocity_scale("m/min"), 1.0 / 60);
  EXPECT_DOUBLE_EQ(velocity_scale(" M / S "), 1.0);
  // CF spellings (NetCDF).
  EXPECT_DOUBLE_EQ(velocity_scale("m s-1"), 1.0);
  EXPECT_DOUBLE_EQ(velocity_scale("m s^-1"), 1.0);
  EXPECT_DOUBLE_EQ(velocity_scale("cm.s-1"), 1e-2);
}

TEST(VelocityScale, PixelAndFrameUnitsNeedACalibration) {
  const PixelCalibration cal{1e-5, 2e-3};
  EXPECT_DOUBLE_EQ(velocity_scale("px/frame", cal), 1e-5 / 2e-3);
  EXPECT_DOUBLE_EQ(velocity_scale("pixel/frame", cal), 1e-5 / 2e-3);
  EXPECT_DOUBLE_EQ(velocity_scale("px/s", cal), 1e-5);
  EXPECT_DOUBLE_EQ(velocity_scale("m/frame", cal), 1 / 2e-3);
  EXPECT_DOUBLE_EQ(velocity_scale("mm/frame", cal), 1e-3 / 2e-3);
  EXPECT_THAT([] { velocity_scale("px/frame"); },
              ThrowsMessage<ConfigError>(AllOf(StartsWith("velocity_scale: "),
                                               HasSubstr("'px/frame' is in pixels per frame"),
                                               HasSubstr("give field.pixel_size and field.frame_interval"))));
  EXPECT_THAT([] { velocity_scale("m/frame"); }, ThrowsMessage<ConfigError>(HasSubstr("'m/frame' is per frame")));
  const PixelCalibration no_interval{1e-5, 0};
  EXPECT_THAT([&] { velocity_scale("px/frame", no_interval); },
              ThrowsMessage<ConfigError>(HasSubstr("field.frame_interval (seconds per frame) must be positive")));
  // px/s needs no frame interval, m/frame no pixel size.
  EXPECT_DOUBLE_EQ(velocity_scale("px/s", PixelCalibration{1e-5, 0}), 1e-5);
  EXPECT_DOUBLE_EQ(velocity_scale("m/frame", PixelCalibration{0, 0.5}), 2.0);
}

TEST(VelocityScale, UnknownUnitListsTheKnownOnes) {
  EXPECT_THAT([] { velocity_scale("knots"); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr("unknown velocity unit 'knots'"), HasSubstr("m/s"),
                                               HasSubstr("px/frame"))));
  EXPECT_THAT([] { velocity_scale("mm"); }, ThrowsMessage<ConfigError>(HasSubstr("unknown velocity unit 'mm'")));
  EXPECT_THAT([] { velocity_scale("m/parsec"); }, ThrowsMessage<ConfigError>(HasSubstr("unknown velocity unit")));
  EXPECT_THAT([] { velocity_scale(""); }, ThrowsMessage<ConfigError>(HasSubstr("no velocity unit")));
}

TEST(IsPixelBased, LengthsAndVelocities) {
  EXPECT_TRUE(is_pixel_based("px"));
  EXPECT_TRUE(is_pixel_based("px/frame"));
  EXPECT_TRUE(is_pixel_based("m/frame"));
  EXPECT_TRUE(is_pixel_based("px/s"));
  EXPECT_FALSE(is_pixel_based("mm"));
  EXPECT_FALSE(is_pixel_based("m/s"));
  EXPECT_THROW(is_pixel_based("parsec"), ConfigError);
}

TEST(ConvertUnits, MillimetresToMetres) {
  auto d = small_field("mm", "mm/s");
  convert_units(d, "m", "m/s");
  EXPECT_EQ(d.length_unit, "m");
  EXPECT_EQ(d.velocity_unit, "m/s");
  ASSERT_TRUE(d.grid.axis(0).is_uniform());
  EXPECT_DOUBLE_EQ(d.grid.axis(0).first(), 1e-3);
  EXPECT_DOUBLE_EQ(d.grid.axis(0).last(), 3e-3);
  EXPECT_DOUBLE_EQ(d.grid.axis(0).spacing(), 1e-3);
  EXPECT_DOUBLE_EQ(d.grid.axis(1).node(1), 15e-3);
  const std::vector<double> before = small_field("mm", "mm/s").values;
  for (std::size_t k = 0; k < before.size(); ++k) {
    if (std::isnan(before[k])) {
      EXPECT_TRUE(std::isnan(d.values[k])) << k;
    } else {
      EXPECT_DOUBLE_EQ(d.values[k], before[k] * 1e-3) << k;
    }
  }
  EXPECT_EQ(d.valid, small_field("mm", "mm/s").valid);
  EXPECT_EQ(d.invalid.flagged, 1u);
}

TEST(ConvertUnits, PixelsToMetresWithACalibration) {
  auto d = small_field("px", "px/frame");
  const PixelCalibration cal{2e-5, 1e-3};
  convert_units(d, "m", "m/s", cal);
  EXPECT_DOUBLE_EQ(d.grid.axis(0).first(), 2e-5);
  EXPECT_DOUBLE_EQ(d.grid.axis(1).node(0), 10 * 2e-5);
  EXPECT_DOUBLE_EQ(d.values[0], 1 * 2e-5 / 1e-3);
  EXPECT_DOUBLE_EQ(d.values[11], 10 * 2e-5 / 1e-3);
  EXPECT_TRUE(std::isnan(d.values[4]));
  // And back to pixels.
  convert_units(d, "px", "px/frame", cal);
  EXPECT_NEAR(d.grid.axis(0).last(), 3.0, 1e-12);
  EXPECT_NEAR(d.values[11], 10.0, 1e-12);
}

TEST(ConvertUnits, PixelsToPixelsNeedNoCalibration) {
  auto d = small_field("px", "px/frame");
  convert_units(d, "pixel", "px/frame");
  EXPECT_EQ(d.length_unit, "pixel");
  EXPECT_DOUBLE_EQ(d.grid.axis(0).last(), 3.0);
  EXPECT_DOUBLE_EQ(d.values[0], 1.0);
}

TEST(ConvertUnits, MissingCalibrationLeavesTheDataUnchanged) {
  auto d = small_field("px", "px/frame");
  EXPECT_THAT([&] { convert_units(d, "m", "m/s"); },
              ThrowsMessage<ConfigError>(AllOf(StartsWith("field.csv: "), HasSubstr("length unit 'px' is in pixels"),
                                               HasSubstr("give field.pixel_size and field.frame_interval"))));
  EXPECT_EQ(d.length_unit, "px");
  EXPECT_DOUBLE_EQ(d.grid.axis(0).last(), 3.0);
  EXPECT_DOUBLE_EQ(d.values[0], 1.0);
  // Metres in the file, pixels per frame for the velocity only.
  auto e = small_field("mm", "px/frame");
  EXPECT_THAT([&] { convert_units(e, "m", "m/s"); },
              ThrowsMessage<ConfigError>(HasSubstr("velocity unit 'px/frame' is in pixels per frame")));
  EXPECT_EQ(e.length_unit, "mm");
  EXPECT_DOUBLE_EQ(e.grid.axis(0).last(), 3.0);
}

TEST(ConvertUnits, UnstatedOrUnknownUnits) {
  auto d = small_field("", "m/s");
  EXPECT_THAT([&] { convert_units(d, "m", "m/s"); },
              ThrowsMessage<ConfigError>(AllOf(StartsWith("field.csv: "), HasSubstr("no length unit"))));
  auto e = small_field("mm", "m/s");
  EXPECT_THAT([&] { convert_units(e, "furlong", "m/s"); },
              ThrowsMessage<ConfigError>(HasSubstr("unknown length unit 'furlong'")));
  EXPECT_EQ(e.length_unit, "mm");
}

TEST(ConvertUnits, ThreeDimensions) {
  VectorFieldData<3> d;
  d.grid = Grid<3>({Axis::uniform(0, 1, 2), Axis::uniform(0, 2, 2), Axis::from_nodes({0, 1, 4})});
  d.values.assign(3 * d.grid.node_count(), 2.0);
  d.valid.assign(d.grid.node_count(), 1);
  d.length_unit = "cm";
  d.velocity_unit = "cm/s";
  convert_units(d, "mm", "mm/s");
  EXPECT_DOUBLE_EQ(d.grid.axis(2).last(), 40.0);
  EXPECT_FALSE(d.grid.axis(2).is_uniform());
  EXPECT_DOUBLE_EQ(d.grid.axis(1).spacing(), 20.0);
  EXPECT_DOUBLE_EQ(d.values.back(), 20.0);
}

TEST(ConvertUnits, RealTsiFileMillimetresToMetres) {
  auto d = io::read_piv(piv_dir + "insight_soapfilm.vec");
  ASSERT_EQ(d.length_unit, "mm");
  const auto before = d;
  convert_units(d, "m", "m/s");
  for (int a = 0; a < 2; ++a) {
    EXPECT_NEAR(d.grid.axis(a).first(), before.grid.axis(a).first() * 1e-3, 1e-15);
    EXPECT_NEAR(d.grid.axis(a).last(), before.grid.axis(a).last() * 1e-3, 1e-15);
    EXPECT_NEAR(d.grid.axis(a).spacing(), 0.31248e-3, 1e-9);
  }
  ASSERT_EQ(d.values.size(), before.values.size());
  for (std::size_t k = 0; k < d.values.size(); ++k)
    if (!std::isnan(before.values[k])) {
      ASSERT_EQ(d.values[k], before.values[k]) << k;  // m/s already
    }
}

TEST(ConvertUnits, RealOpenPivFilePixelsToMetres) {
  auto d = io::read_piv(piv_dir + "openpiv_exp1_001_b.txt");
  ASSERT_EQ(d.length_unit, "px");
  ASSERT_EQ(d.velocity_unit, "px/frame");
  EXPECT_THROW(convert_units(d, "m", "m/s"), ConfigError);
  const auto before = d;
  const PixelCalibration cal{1.5e-5, 0.02};
  convert_units(d, "m", "m/s", cal);
  EXPECT_NEAR(d.grid.axis(0).first(), 16 * cal.metres_per_pixel, 1e-15);
  EXPECT_NEAR(d.grid.axis(0).last(), 480 * cal.metres_per_pixel, 1e-15);
  EXPECT_NEAR(d.grid.axis(1).spacing(), 16 * cal.metres_per_pixel, 1e-15);
  for (std::size_t k = 0; k < d.values.size(); ++k)
    EXPECT_NEAR(d.values[k], before.values[k] * cal.metres_per_pixel / cal.seconds_per_frame, 1e-15) << k;
}

TEST(TimeScale, EveryUnitOfTheTableInSeconds) {
  EXPECT_DOUBLE_EQ(time_scale("s"), 1.0);
  EXPECT_DOUBLE_EQ(time_scale("ms"), 1e-3);
  EXPECT_DOUBLE_EQ(time_scale("us"), 1e-6);
  EXPECT_DOUBLE_EQ(time_scale("\xc2\xb5s"), 1e-6);  // micro sign
  EXPECT_DOUBLE_EQ(time_scale("\xce\xbcs"), 1e-6);  // Greek mu
  EXPECT_DOUBLE_EQ(time_scale("ns"), 1e-9);
  EXPECT_DOUBLE_EQ(time_scale("min"), 60.0);
  EXPECT_DOUBLE_EQ(time_scale("h"), 3600.0);
  EXPECT_DOUBLE_EQ(time_scale("day"), 86400.0);
  EXPECT_DOUBLE_EQ(time_scale(" Seconds "), 1.0);
  EXPECT_DOUBLE_EQ(time_scale("milliseconds"), 1e-3);
  EXPECT_DOUBLE_EQ(time_scale("microsecond"), 1e-6);
  EXPECT_DOUBLE_EQ(time_scale("nanoseconds"), 1e-9);
  EXPECT_DOUBLE_EQ(time_scale("minutes"), 60.0);
  EXPECT_DOUBLE_EQ(time_scale("hours"), 3600.0);
  // Each spelling once, and every one its entry's length; velocities divide by the same table.
  std::set<std::string_view> names;
  for (const auto& u : time_units()) {
    SCOPED_TRACE(std::string(u.name));
    EXPECT_TRUE(names.insert(u.name).second) << "spelled twice";
    ASSERT_TRUE(find_time_unit(std::string(u.name)));
    EXPECT_EQ(find_time_unit(std::string(u.name))->seconds, u.seconds);
    if (u.frame) {
      EXPECT_THROW(time_scale(std::string(u.name)), ConfigError);
      EXPECT_DOUBLE_EQ(time_scale(std::string(u.name), PixelCalibration{0, 2e-3}), 2e-3);
      EXPECT_DOUBLE_EQ(velocity_scale("m/" + std::string(u.name), PixelCalibration{0, 2e-3}), 1 / 2e-3);
    } else {
      EXPECT_DOUBLE_EQ(time_scale(std::string(u.name)), u.seconds);
      EXPECT_DOUBLE_EQ(velocity_scale("m/" + std::string(u.name)), 1 / u.seconds);
      EXPECT_DOUBLE_EQ(velocity_scale("mm " + std::string(u.name) + "-1"), 1e-3 / u.seconds);
    }
  }
}

TEST(TimeScale, CfTimesSinceAnEpoch) {
  EXPECT_DOUBLE_EQ(time_scale("seconds since 2000-01-01 00:00:00"), 1.0);
  EXPECT_DOUBLE_EQ(time_scale("hours since 2000-01-01"), 3600.0);
  EXPECT_DOUBLE_EQ(time_scale("days since 1970-01-01T00:00:00Z"), 86400.0);
  const auto u = parse_time_unit("  Minutes   SINCE 2024-03-01 12:00:00Z ");
  EXPECT_DOUBLE_EQ(u.seconds, 60.0);
  EXPECT_EQ(u.epoch, "2024-03-01 12:00:00Z");  // as written
  EXPECT_EQ(parse_time_unit("ms").epoch, "");
  EXPECT_THAT([] { time_scale("seconds since"); }, ThrowsMessage<ConfigError>(HasSubstr("names no epoch")));
  EXPECT_THAT([] { time_scale("fortnights since 2000-01-01"); },
              ThrowsMessage<ConfigError>(HasSubstr("unknown time unit 'fortnights since 2000-01-01'")));
  // Not a plain unit: a case file's time_unit takes none with an epoch.
  EXPECT_FALSE(find_time_unit("seconds since 2000-01-01"));
}

TEST(TimeScale, UnknownUnitListsTheKnownOnes) {
  EXPECT_THAT([] { time_scale("fortnight"); },
              ThrowsMessage<ConfigError>(AllOf(StartsWith("time_scale: unknown time unit 'fortnight'"),
                                               HasSubstr("s (sec, second), ms"), HasSubstr("ns (nanosecond)"),
                                               HasSubstr("since EPOCH"))));
  EXPECT_THAT([] { time_scale(""); }, ThrowsMessage<ConfigError>(HasSubstr("no time unit")));
  EXPECT_THAT([] { time_scale("m/s"); }, ThrowsMessage<ConfigError>(HasSubstr("unknown time unit")));
  EXPECT_THAT([] { time_scale("frame"); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr("'frame' is in frames"), HasSubstr("field.frame_interval"))));
  EXPECT_THAT(time_units_text(false), AllOf(HasSubstr("ns"), ::testing::Not(HasSubstr("frame"))));
}

TEST(TimeScale, WhatACaseAcceptsIsWhatTimeScaleAccepts) {
  // The case file's [case] time_unit takes a spelling of time_units() that is not a frame
  // (find_time_unit); time_scale takes exactly those without a calibration, and no other
  // plain unit.
  for (const auto& u : time_units()) {
    const std::string name(u.name);
    const bool case_accepts = find_time_unit(name) && !find_time_unit(name)->frame;
    bool scale_accepts = true;
    try {
      (void)time_scale(name);
    } catch (const ConfigError&) {
      scale_accepts = false;
    }
    EXPECT_EQ(case_accepts, scale_accepts) << name;
  }
  for (const char* other : {"fortnight", "year", "Ms s", "sec/s", "px", "m"}) {
    EXPECT_FALSE(find_time_unit(other)) << other;
    EXPECT_THROW(time_scale(other), ConfigError) << other;
  }
  // Those the run's old table of seconds_per lacked, and the old case check took.
  for (const char* unit : {"ns", "\xc2\xb5s", "\xce\xbcs", "us", "ms", "s", "min", "h"}) {
    EXPECT_TRUE(find_time_unit(unit)) << unit;
    EXPECT_GT(time_scale(unit), 0) << unit;
  }
}
