#include "partrans/io/piv_reader.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "partrans/core/error.hpp"
#include "temp_folder.hpp"

using namespace partrans;
using partrans::io::detect_piv_format;
using partrans::io::PivReadOptions;
using partrans::io::read_piv;
using partrans::io::VectorFieldData;
using partrans::io::testing::TempFolder;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

namespace {

const std::string piv_dir = PARTRANS_SOURCE_DIR "/tests/data/piv/";
const std::string tsi_file = piv_dir + "insight_soapfilm.vec";
const std::string davis_file = piv_dir + "davis_B00001.txt";
const std::string openpiv_file = piv_dir + "openpiv_exp1_001_b.txt";

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string write(const TempFolder& folder, const std::string& name, const std::string& text) {
  const std::string path = folder.file(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

/// One row of a file as the test reads it itself (strtod on fields split by `separators`).
struct RawRow {
  std::vector<double> fields;
  std::size_t line;
};

std::vector<RawRow> raw_rows(const std::string& path, std::size_t first_line, const std::string& separators,
                             bool decimal_comma) {
  std::vector<RawRow> rows;
  const auto lines = lines_of(path);
  for (std::size_t n = first_line; n <= lines.size(); ++n) {
    std::string text = lines[n - 1];
    if (decimal_comma) std::replace(text.begin(), text.end(), ',', '.');
    for (char& c : text)
      if (separators.find(c) != std::string::npos) c = ' ';
    std::istringstream in(text);
    RawRow row{{}, n};
    for (std::string field; in >> field;) row.fields.push_back(std::strtod(field.c_str(), nullptr));
    if (!row.fields.empty()) rows.push_back(row);
  }
  return rows;
}

/// The node of `d` nearest (x, y), which must be within a thousandth of the spacing.
std::size_t node_at(const VectorFieldData<2>& d, double x, double y) {
  std::array<std::size_t, 2> ij{};
  const std::array<double, 2> p{x, y};
  for (int a = 0; a < 2; ++a) {
    const Axis& axis = d.grid.axis(a);
    std::size_t best = 0;
    for (std::size_t i = 1; i < axis.size(); ++i)
      if (std::abs(axis.node(i) - p[a]) < std::abs(axis.node(best) - p[a])) best = i;
    EXPECT_NEAR(axis.node(best), p[a], 1e-3 * axis.spacing()) << "axis " << a;
    ij[a] = best;
  }
  return d.grid.linear_index(ij);
}

void expect_vector(const VectorFieldData<2>& d, double x, double y, double u, double v) {
  const std::size_t node = node_at(d, x, y);
  EXPECT_EQ(d.valid[node], 1) << "(" << x << ", " << y << ")";
  EXPECT_DOUBLE_EQ(d.values[2 * node], u) << "(" << x << ", " << y << ")";
  EXPECT_DOUBLE_EQ(d.values[2 * node + 1], v) << "(" << x << ", " << y << ")";
}

void expect_invalid(const VectorFieldData<2>& d, double x, double y) {
  const std::size_t node = node_at(d, x, y);
  EXPECT_EQ(d.valid[node], 0) << "(" << x << ", " << y << ")";
  EXPECT_TRUE(std::isnan(d.values[2 * node])) << "(" << x << ", " << y << ")";
  EXPECT_TRUE(std::isnan(d.values[2 * node + 1])) << "(" << x << ", " << y << ")";
}

std::size_t count_valid(const VectorFieldData<2>& d) {
  return static_cast<std::size_t>(std::count(d.valid.begin(), d.valid.end(), 1));
}

/// Every node valid or NaN, as the contract says.
void expect_consistent(const VectorFieldData<2>& d) {
  ASSERT_EQ(d.values.size(), 2 * d.grid.node_count());
  ASSERT_EQ(d.valid.size(), d.grid.node_count());
  for (std::size_t n = 0; n < d.valid.size(); ++n) {
    if (d.valid[n]) {
      EXPECT_TRUE(std::isfinite(d.values[2 * n]) && std::isfinite(d.values[2 * n + 1])) << n;
    } else {
      EXPECT_TRUE(std::isnan(d.values[2 * n]) && std::isnan(d.values[2 * n + 1])) << n;
    }
  }
  EXPECT_EQ(count_valid(d) + d.invalid.total(), d.grid.node_count());
}

/// u = 1 + x + 10 y, v = x * y - 2 at a point: a field whose values say where they belong.
double u_at(double x, double y) { return 1 + x + 10 * y; }
double v_at(double x, double y) { return x * y - 2; }

/// CSV rows of a 4x3 grid (x = 0, 0.5, 1, 1.5; y = 2, 3, 4) in the given order of (i, j).
std::string grid_csv(const std::vector<std::pair<int, int>>& order) {
  std::string text = "x,y,u,v\n";
  for (const auto& [i, j] : order) {
    const double x = 0.5 * i;
    const double y = 2.0 + j;
    text += std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(u_at(x, y)) + "," +
            std::to_string(v_at(x, y)) + "\n";
  }
  return text;
}

void expect_grid_field(const VectorFieldData<2>& d) {
  ASSERT_EQ(d.grid.shape(0), 4u);
  ASSERT_EQ(d.grid.shape(1), 3u);
  EXPECT_TRUE(d.grid.is_uniform());
  EXPECT_DOUBLE_EQ(d.grid.axis(0).first(), 0.0);
  EXPECT_DOUBLE_EQ(d.grid.axis(0).last(), 1.5);
  EXPECT_DOUBLE_EQ(d.grid.axis(1).first(), 2.0);
  EXPECT_DOUBLE_EQ(d.grid.axis(1).last(), 4.0);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) {
      const double x = 0.5 * i;
      const double y = 2.0 + j;
      const std::size_t node = d.grid.linear_index({std::size_t(i), std::size_t(j)});
      EXPECT_NEAR(d.values[2 * node], u_at(x, y), 1e-6) << i << "," << j;
      EXPECT_NEAR(d.values[2 * node + 1], v_at(x, y), 1e-6) << i << "," << j;
    }
  EXPECT_EQ(count_valid(d), 12u);
}

}  // namespace

// ---------------------------------------------------------------- the real files

TEST(PivRealFiles, DetectsTheirFormats) {
  EXPECT_EQ(detect_piv_format(tsi_file), "tsi");
  EXPECT_EQ(detect_piv_format(davis_file), "davis");
  EXPECT_EQ(detect_piv_format(openpiv_file), "openpiv");
}

TEST(PivRealFiles, TsiInsightVec) {
  const auto d = read_piv(tsi_file);
  expect_consistent(d);
  EXPECT_EQ(d.format, "TSI Insight .vec");
  EXPECT_EQ(d.source, tsi_file);
  EXPECT_EQ(d.length_unit, "mm");
  EXPECT_EQ(d.velocity_unit, "m/s");
  ASSERT_EQ(d.grid.shape(0), 63u);
  ASSERT_EQ(d.grid.shape(1), 63u);
  EXPECT_TRUE(d.grid.is_uniform());
  EXPECT_NEAR(d.grid.axis(0).first(), 0.312480, 1e-9);
  EXPECT_NEAR(d.grid.axis(0).last(), 19.686239, 1e-9);
  EXPECT_NEAR(d.grid.axis(1).first(), -19.686239, 1e-9);  // the file writes y decreasing
  EXPECT_NEAR(d.grid.axis(1).last(), -0.312480, 1e-9);
  EXPECT_NEAR(d.grid.axis(0).spacing(), 0.31248, 1e-6);
  EXPECT_NEAR(d.grid.axis(1).spacing(), 0.31248, 1e-6);

  // First and last rows: zero vectors with CHC -1 and -3, invalid.
  expect_invalid(d, 0.312480, -0.312480);
  expect_invalid(d, 19.686239, -19.686239);
  // Line 14: a nonzero vector with CHC -1 is invalid too.
  expect_invalid(d, 4.062240, -0.312480);
  // Valid ones (CHC 1), as the text has them.
  expect_vector(d, 4.374720, -0.312480, 0.009765, -0.000033);
  expect_vector(d, 14.374080, -9.999360, 0.048841, -0.001463);  // line 2000

  // The status of every row, counted here from the text: CHC <= 0 is invalid.
  const auto rows = raw_rows(tsi_file, 2, ",", false);
  ASSERT_EQ(rows.size(), 63u * 63u);
  std::size_t invalid = 0;
  for (const auto& r : rows) {
    ASSERT_EQ(r.fields.size(), 5u) << "line " << r.line;
    const std::size_t node = node_at(d, r.fields[0], r.fields[1]);
    if (r.fields[4] <= 0) {
      ++invalid;
      EXPECT_EQ(d.valid[node], 0) << "line " << r.line;
    } else {
      EXPECT_EQ(d.values[2 * node], r.fields[2]) << "line " << r.line;
      EXPECT_EQ(d.values[2 * node + 1], r.fields[3]) << "line " << r.line;
    }
  }
  EXPECT_EQ(invalid, 353u);  // 276 rows with CHC -1, 77 with -3
  EXPECT_EQ(d.invalid.flagged, invalid);
  EXPECT_EQ(d.invalid.non_finite, 0u);
  EXPECT_EQ(count_valid(d), rows.size() - invalid);
}

TEST(PivRealFiles, DavisDecimalCommas) {
  const auto d = read_piv(davis_file);
  expect_consistent(d);
  EXPECT_EQ(d.format, "LaVision DaVis text export");
  EXPECT_EQ(d.length_unit, "mm");
  EXPECT_EQ(d.velocity_unit, "m/s");
  ASSERT_EQ(d.grid.shape(0), 64u);
  ASSERT_EQ(d.grid.shape(1), 64u);
  EXPECT_TRUE(d.grid.is_uniform());
  EXPECT_NEAR(d.grid.axis(0).first(), -14.9635, 1e-9);
  EXPECT_NEAR(d.grid.axis(0).last(), 24.1629, 1e-9);
  EXPECT_NEAR(d.grid.axis(1).first(), -6.71505, 1e-9);
  EXPECT_NEAR(d.grid.axis(1).last(), 32.4113, 1e-9);
  EXPECT_NEAR(d.grid.axis(0).spacing(), (24.1629 + 14.9635) / 63, 1e-12);
  EXPECT_NEAR(d.grid.axis(0).spacing(), 0.621, 1e-3);

  // "9,25759	29,9271	-0,00993483	3,17294e-005" (line 297), "8,01548	16,885	-2,14176	-0,394294" (1639)
  expect_vector(d, 9.25759, 29.9271, -0.00993483, 3.17294e-5);
  expect_vector(d, 8.01548, 16.885, -2.14176, -0.394294);
  // First and last rows are DaVis's masked zero vectors.
  expect_invalid(d, -14.9635, 32.4113);
  expect_invalid(d, 24.1629, -6.71505);

  const auto rows = raw_rows(davis_file, 2, "\t", true);
  ASSERT_EQ(rows.size(), 64u * 64u);
  std::size_t zeros = 0;
  for (const auto& r : rows) {
    const std::size_t node = node_at(d, r.fields[0], r.fields[1]);
    if (r.fields[2] == 0 && r.fields[3] == 0) {
      ++zeros;
      EXPECT_EQ(d.valid[node], 0) << "line " << r.line;
    } else {
      EXPECT_EQ(d.values[2 * node], r.fields[2]) << "line " << r.line;
      EXPECT_EQ(d.values[2 * node + 1], r.fields[3]) << "line " << r.line;
    }
  }
  EXPECT_EQ(zeros, 2530u);
  EXPECT_EQ(d.invalid.flagged, zeros);
  EXPECT_EQ(count_valid(d), rows.size() - zeros);
}

TEST(PivRealFiles, DavisZeroVectorsKeptOnRequest) {
  PivReadOptions options;
  options.davis_zero_is_invalid = false;
  const auto d = read_piv(davis_file, options);
  expect_consistent(d);
  EXPECT_EQ(d.invalid.total(), 0u);
  EXPECT_EQ(count_valid(d), 64u * 64u);
  expect_vector(d, -14.9635, 32.4113, 0.0, 0.0);
}

TEST(PivRealFiles, OpenPivPixels) {
  const auto d = read_piv(openpiv_file);
  expect_consistent(d);
  EXPECT_EQ(d.format, "OpenPIV text");
  EXPECT_EQ(d.length_unit, "px");
  EXPECT_EQ(d.velocity_unit, "px/frame");
  ASSERT_EQ(d.grid.shape(0), 30u);
  ASSERT_EQ(d.grid.shape(1), 22u);
  EXPECT_TRUE(d.grid.is_uniform());
  EXPECT_DOUBLE_EQ(d.grid.axis(0).first(), 16.0);
  EXPECT_DOUBLE_EQ(d.grid.axis(0).last(), 480.0);
  EXPECT_DOUBLE_EQ(d.grid.axis(1).first(), 16.0);
  EXPECT_DOUBLE_EQ(d.grid.axis(1).last(), 352.0);
  EXPECT_DOUBLE_EQ(d.grid.axis(0).spacing(), 16.0);
  EXPECT_DOUBLE_EQ(d.grid.axis(1).spacing(), 16.0);
  // First, a middle and the last row; the fifth column (signal-to-noise) does not invalidate.
  expect_vector(d, 16, 16, -0.2660, 0.0000);
  expect_vector(d, 480, 176, 0.0420, 4.8546);
  expect_vector(d, 480, 352, 0.1291, 0.0000);
  EXPECT_EQ(d.invalid.total(), 0u);
  const auto rows = raw_rows(openpiv_file, 1, "", false);
  ASSERT_EQ(rows.size(), 660u);
  for (const auto& r : rows) {
    const std::size_t node = node_at(d, r.fields[0], r.fields[1]);
    EXPECT_EQ(d.values[2 * node], r.fields[2]) << "line " << r.line;
    EXPECT_EQ(d.values[2 * node + 1], r.fields[3]) << "line " << r.line;
  }
}

TEST(PivRealFiles, ExplicitFormatAgreesWithDetection) {
  const auto a = read_piv(tsi_file, "tsi");
  const auto b = read_piv(tsi_file, "AUTO");
  EXPECT_EQ(a.valid, b.valid);
  EXPECT_EQ(a.invalid.flagged, b.invalid.flagged);
  // The DaVis file is not a TSI file.
  EXPECT_THAT([] { read_piv(davis_file, "tsi"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(davis_file + ":1: "), HasSubstr("no VARIABLES="))));
}

// ---------------------------------------------------------------- formats written here

TEST(PivFormats, PivlabExportWithInfoLinesYFastestAndNaN) {
  TempFolder folder;
  // As PIVlab writes it: MATLAB's column-major order (y fastest), NaN where there is no vector,
  // Vector type 0 where masked.
  std::string text =
      "PIVlab, ASCII chart output - 13-Dec-2024\r\n"
      "FRAME: 1, filenames: a.jpg & b.jpg, conversion factor xy (px -> m): 0.0001, conversion factor uv "
      "(px/frame -> m/s): 0.01\r\n"
      "x [m],y [m],u [m/s],v [m/s],Vector type [-],vorticity [1/s],magnitude [m/s]\r\n";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) {
      const double x = 0.001 * (i + 1);
      const double y = 0.002 * (j + 1);
      std::string u = std::to_string(u_at(x, y));
      std::string v = std::to_string(v_at(x, y));
      int type = 1;
      if (i == 1 && j == 0) u = v = "NaN";  // rejected, not interpolated
      if (i == 2 && j == 1) type = 0, u = v = "NaN";
      if (i == 0 && j == 1) type = 2;  // interpolated: kept
      text += std::to_string(x) + "," + std::to_string(y) + "," + u + "," + v + "," + std::to_string(type) +
              ",0.5,NaN\r\n";
    }
  const auto path = write(folder, "pivlab.txt", text);
  EXPECT_EQ(detect_piv_format(path), "pivlab");
  const auto d = read_piv(path);
  expect_consistent(d);
  EXPECT_EQ(d.format, "PIVlab text export");
  EXPECT_EQ(d.length_unit, "m");
  EXPECT_EQ(d.velocity_unit, "m/s");
  ASSERT_EQ(d.grid.shape(0), 3u);
  ASSERT_EQ(d.grid.shape(1), 2u);
  EXPECT_EQ(d.invalid.non_finite, 1u);
  EXPECT_EQ(d.invalid.flagged, 1u);
  expect_invalid(d, 0.002, 0.002);
  expect_invalid(d, 0.003, 0.004);
  expect_vector(d, 0.001, 0.004, std::stod(std::to_string(u_at(0.001, 0.004))),
                std::stod(std::to_string(v_at(0.001, 0.004))));
}

TEST(PivFormats, PivlabSpaceDelimitedPixels) {
  TempFolder folder;
  const auto path = write(folder, "pivlab_space.txt",
                          "x [px] y [px] u [px/frame] v [px/frame] Vector type [-]\n"
                          "8 8 1.5 -0.5 1\n"
                          "8 24 1.25 -0.25 1\n"
                          "24 8 NaN NaN 0\n"
                          "24 24 1 0 1\n");
  EXPECT_EQ(detect_piv_format(path), "pivlab");
  const auto d = read_piv(path);
  expect_consistent(d);
  EXPECT_EQ(d.length_unit, "px");
  EXPECT_EQ(d.velocity_unit, "px/frame");
  EXPECT_EQ(d.invalid.flagged, 1u);
  expect_vector(d, 8, 24, 1.25, -0.25);
}

TEST(PivFormats, OpenPivWithHeaderFlagsAndMask) {
  TempFolder folder;
  // As openpiv.tools.save writes it (numpy.savetxt, tab delimited, "%.4e").
  const auto path = write(folder, "openpiv.txt",
                          "# x\ty\tu\tv\tflags\tmask\n"
                          "1.6000e+01\t1.6000e+01\t1.0000e+00\t2.0000e+00\t0.0000e+00\t0.0000e+00\n"
                          "3.2000e+01\t1.6000e+01\t1.5000e+00\t2.5000e+00\t1.0000e+00\t0.0000e+00\n"
                          "1.6000e+01\t3.2000e+01\t3.0000e+00\t4.0000e+00\t0.0000e+00\t1.0000e+00\n"
                          "3.2000e+01\t3.2000e+01\t3.5000e+00\t4.5000e+00\t0.0000e+00\t0.0000e+00\n");
  EXPECT_EQ(detect_piv_format(path), "openpiv");
  const auto d = read_piv(path);
  expect_consistent(d);
  EXPECT_EQ(d.length_unit, "px");
  EXPECT_EQ(d.velocity_unit, "px/frame");
  EXPECT_EQ(d.invalid.flagged, 2u);
  expect_vector(d, 16, 16, 1.0, 2.0);
  expect_invalid(d, 32, 16);
  expect_invalid(d, 16, 32);
  expect_vector(d, 32, 32, 3.5, 4.5);
}

TEST(PivFormats, OpenPivHeaderlessSixColumns) {
  TempFolder folder;
  const auto path = write(folder, "openpiv6.txt",
                          "16 16 1 2 0 0\n32 16 1 2 0 0\n16 32 1 2 1 0\n32 32 nan nan 0 0\n");
  const auto d = read_piv(path);
  EXPECT_EQ(d.invalid.flagged, 1u);
  EXPECT_EQ(d.invalid.non_finite, 1u);
  const auto bad = write(folder, "openpiv3.txt", "16 16 1\n");
  EXPECT_THAT([&] { read_piv(bad, "openpiv"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(bad + ":1: "), HasSubstr("expected 4 columns"),
                                           HasSubstr("found 3"))));
}

TEST(PivFormats, CsvWithUnitsAndMask) {
  TempFolder folder;
  const auto path = write(folder, "field.csv",
                          "x [mm],y [mm],z [mm],u (m/s),v (m/s),w (m/s),mask\n"
                          "0,0,5,1.0,2.0,9,0\n"
                          "1,0,5,1.5,2.5,9,1\n"
                          "0,1,5,3.0,4.0,9,0\n"
                          "1,1,5,,4.5,9,0\n");
  EXPECT_EQ(detect_piv_format(path), "csv");
  const auto d = read_piv(path);
  expect_consistent(d);
  EXPECT_EQ(d.format, "CSV");
  EXPECT_EQ(d.length_unit, "mm");
  EXPECT_EQ(d.velocity_unit, "m/s");
  EXPECT_EQ(d.invalid.flagged, 1u);     // mask 1
  EXPECT_EQ(d.invalid.non_finite, 1u);  // empty u
  expect_vector(d, 0, 0, 1.0, 2.0);
  expect_invalid(d, 1, 0);
  expect_vector(d, 0, 1, 3.0, 4.0);
  expect_invalid(d, 1, 1);
}

TEST(PivFormats, CsvValidAndFlagColumns) {
  TempFolder folder;
  const auto path = write(folder, "valid.csv",
                          "X,Y,U,V,valid,flag\n"
                          "0,0,1,2,1,0\n"
                          "1,0,1,2,0,0\n"
                          "0,1,1,2,1,1\n"
                          "1,1,inf,2,1,0\n");
  const auto d = read_piv(path);
  expect_consistent(d);
  EXPECT_EQ(d.length_unit, "");
  EXPECT_EQ(d.velocity_unit, "");
  EXPECT_EQ(d.invalid.flagged, 2u);
  EXPECT_EQ(d.invalid.non_finite, 1u);
  EXPECT_EQ(count_valid(d), 1u);
}

TEST(PivFormats, CsvHeaderAfterComments) {
  TempFolder folder;
  const auto path = write(folder, "commented.csv",
                          "# exported by a script\n# frame 1\n"
                          "# x [cm],y [cm],u [cm/s],v [cm/s]\n0,0,1,2\n1,0,1,2\n0,1,1,2\n1,1,1,2\n");
  EXPECT_EQ(detect_piv_format(path), "csv");
  const auto d = read_piv(path);
  EXPECT_EQ(d.length_unit, "cm");
  EXPECT_EQ(d.velocity_unit, "cm/s");
  EXPECT_EQ(count_valid(d), 4u);
}

TEST(PivFormats, CsvSemicolonsWithDecimalCommas) {
  TempFolder folder;
  const auto path = write(folder, "excel.csv",
                          "\xEF\xBB\xBFx [m];y [m];u [m/s];v [m/s]\r\n"
                          "0,5;0;1,25;-2,5\r\n"
                          "1,5;0;1;2\r\n"
                          "0,5;1;1;2\r\n"
                          "1,5;1;1;2\r\n");
  const auto d = read_piv(path);
  EXPECT_EQ(d.length_unit, "m");
  EXPECT_DOUBLE_EQ(d.grid.axis(0).first(), 0.5);
  EXPECT_DOUBLE_EQ(d.grid.axis(0).last(), 1.5);
  expect_vector(d, 0.5, 0, 1.25, -2.5);
}

// ---------------------------------------------------------------- grid building

TEST(PivGrid, RowOrderDoesNotMatter) {
  TempFolder folder;
  std::vector<std::pair<int, int>> x_fastest, y_fastest, y_decreasing, shuffled;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) x_fastest.emplace_back(i, j);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) y_fastest.emplace_back(i, j);
  for (int j = 2; j >= 0; --j)
    for (int i = 0; i < 4; ++i) y_decreasing.emplace_back(i, j);  // as DaVis and TSI write
  shuffled = x_fastest;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(7));
  for (const auto* order : {&x_fastest, &y_fastest, &y_decreasing, &shuffled}) {
    const auto d = read_piv(write(folder, "order.csv", grid_csv(*order)));
    SCOPED_TRACE(grid_csv(*order));
    expect_grid_field(d);
  }
}

TEST(PivGrid, IrregularSpacingGivesARectilinearAxis) {
  TempFolder folder;
  std::string text = "x,y,u,v\n";
  const std::vector<double> xs{0, 1, 3, 7};
  for (double y : {5.0, 4.0})
    for (double x : xs) text += fmt::format("{},{},{},{}\n", x, y, u_at(x, y), v_at(x, y));
  const auto d = read_piv(write(folder, "stretched.csv", text));
  ASSERT_EQ(d.grid.shape(0), 4u);
  EXPECT_FALSE(d.grid.axis(0).is_uniform());
  EXPECT_THAT(d.grid.axis(0).nodes(), ElementsAre(0, 1, 3, 7));
  EXPECT_TRUE(d.grid.axis(1).is_uniform());
  for (double x : xs) expect_vector(d, x, 4.0, u_at(x, 4.0), v_at(x, 4.0));
}

TEST(PivGrid, RoundingNoiseInCoordinatesIsOneGridLine) {
  TempFolder folder;
  // The same x printed with a difference in the 9th digit is the same grid line.
  const auto d = read_piv(write(folder, "noise.csv",
                                "x,y,u,v\n0.1000000001,0,1,1\n0.2,0,2,2\n0.1,1,3,3\n0.2000000002,1,4,4\n"));
  ASSERT_EQ(d.grid.shape(0), 2u);
  ASSERT_EQ(d.grid.shape(1), 2u);
  expect_vector(d, 0.1, 1, 3, 3);
}

TEST(PivGrid, ScatteredPointsNameTheFirstOffendingRow) {
  TempFolder folder;
  // A 3x3 grid and one point between its nodes (line 6).
  const auto path = write(folder, "scattered.csv",
                          "x,y,u,v\n0,0,1,1\n1,0,1,1\n2,0,1,1\n0,1,1,1\n0.5,0.5,1,1\n1,1,1,1\n2,1,1,1\n"
                          "0,2,1,1\n1,2,1,1\n2,2,1,1\n");
  EXPECT_THAT([&] { read_piv(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ":6: "),
                                           HasSubstr("scattered points: not a structured grid"),
                                           HasSubstr("(0.5, 0.5)"))));
}

TEST(PivGrid, MissingPointIsScattered) {
  TempFolder folder;
  // 3x3 without (1, 1): the first row on the short lines is (1, 0), line 3.
  const auto path = write(folder, "hole.csv",
                          "x,y,u,v\n0,0,1,1\n1,0,1,1\n2,0,1,1\n0,1,1,1\n2,1,1,1\n0,2,1,1\n1,2,1,1\n2,2,1,1\n");
  EXPECT_THAT([&] { read_piv(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ":3: "),
                                           HasSubstr("scattered points: not a structured grid"),
                                           HasSubstr("its line x = 1 has 2 points, most have 3"))));
}

TEST(PivGrid, RandomPointsAreScattered) {
  TempFolder folder;
  const auto path = write(folder, "random.csv", "x,y,u,v\n0,0,1,1\n1,1,1,1\n");
  EXPECT_THAT([&] { read_piv(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ":2: "),
                                           HasSubstr("scattered points: not a structured grid"))));
}

TEST(PivGrid, DuplicatePointNamesBothLines) {
  TempFolder folder;
  const auto path = write(folder, "twice.csv", "x,y,u,v\n0,0,1,1\n1,0,1,1\n0,1,1,1\n1,1,1,1\n1,0,2,2\n");
  EXPECT_THAT([&] { read_piv(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ":6: "), HasSubstr("duplicate point (1, 0)"),
                                           HasSubstr("also on line 3"))));
}

TEST(PivGrid, OneLineIsNotAPlane) {
  TempFolder folder;
  const auto path = write(folder, "line.csv", "x,y,u,v\n0,0,1,1\n1,0,1,1\n2,0,1,1\n");
  EXPECT_THAT([&] { read_piv(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ":2: "), HasSubstr("all 3 points have the same y"))));
}

// ---------------------------------------------------------------- bad input

namespace {

/// The real TSI file's header and its first `rows` data rows, with `edit` applied to each line.
std::string tsi_text(std::size_t rows, const std::function<void(std::size_t, std::string&)>& edit = {}) {
  const auto lines = lines_of(tsi_file);
  std::string text;
  for (std::size_t n = 1; n <= std::min(lines.size(), rows + 1); ++n) {
    std::string line = lines[n - 1];
    if (edit) edit(n, line);
    text += line + "\n";
  }
  return text;
}

}  // namespace

TEST(PivErrors, EmptyFile) {
  TempFolder folder;
  for (const std::string text : {"", "  \n\n\t\n"}) {
    const auto path = write(folder, "empty.vec", text);
    EXPECT_THAT([&] { read_piv(path); },
                ThrowsMessage<IoError>(AllOf(StartsWith(path + ":1: "), HasSubstr("empty file"),
                                             HasSubstr("expected a PIV export"))));
    EXPECT_THAT([&] { detect_piv_format(path); }, ThrowsMessage<IoError>(HasSubstr("empty file")));
  }
}

TEST(PivErrors, MissingFile) {
  EXPECT_THAT([] { read_piv("/nonexistent/field.vec"); },
              ThrowsMessage<IoError>(StartsWith("/nonexistent/field.vec: cannot open file")));
}

TEST(PivErrors, UnknownFormatNameListsTheKnownOnes) {
  EXPECT_THAT([] { read_piv(tsi_file, "insight"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(tsi_file + ": unknown PIV format 'insight'"),
                                           HasSubstr("tsi (TSI Insight .vec)"), HasSubstr("davis"),
                                           HasSubstr("openpiv"), HasSubstr("pivlab"), HasSubstr("csv"))));
  EXPECT_THAT(io::piv_formats(), ElementsAre("tsi", "davis", "openpiv", "pivlab", "csv"));
}

TEST(PivErrors, UndetectableContent) {
  TempFolder folder;
  const auto path = write(folder, "notes.txt", "time,pressure\n1,2\n");
  EXPECT_THAT([&] { detect_piv_format(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ":1: "), HasSubstr("cannot tell the PIV format"),
                                           HasSubstr("known formats: tsi"), HasSubstr("csv"))));
  EXPECT_THAT([&] { read_piv(path); }, ThrowsMessage<IoError>(HasSubstr("cannot tell the PIV format")));
  // A .vec extension without a header reads as TSI, which then says what is missing.
  const auto vec = write(folder, "odd.vec", "hello\n");
  EXPECT_EQ(detect_piv_format(vec), "tsi");
}

TEST(PivErrors, TsiTruncated) {
  TempFolder folder;
  const auto path = write(folder, "cut.vec", tsi_text(100));
  EXPECT_THAT([&] { read_piv(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ":102: "),
                                           HasSubstr("expected 3969 data rows (ZONE I=63, J=63)"),
                                           HasSubstr("the file ends after 100; truncated?"))));
}

TEST(PivErrors, TsiTruncatedMidRow) {
  TempFolder folder;
  std::string text = tsi_text(50);
  text.resize(text.size() - 12);  // the last row loses its last fields and newline
  const auto path = write(folder, "cut.vec", text);
  EXPECT_THAT([&] { read_piv(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ":51: "), HasSubstr("expected 5 columns"))));
}

TEST(PivErrors, TsiMoreRowsThanTheZone) {
  TempFolder folder;
  const auto path = write(folder, "long.vec", tsi_text(63 * 63) + "0.1, 0.1, 0, 0, 1\n");
  EXPECT_THAT([&] { read_piv(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ":3971: "),
                                           HasSubstr("more data rows than the 3969 that ZONE I=63, J=63 announces"))));
}

TEST(PivErrors, TsiWrongColumnCount) {
  TempFolder folder;
  const auto path = write(folder, "cols.vec", tsi_text(63 * 63, [](std::size_t n, std::string& line) {
                            if (n == 5) line = "1.249920, -0.312480, 0.000000, -0.000000";
                          }));
  EXPECT_THAT([&] { read_piv(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ":5: "),
                                           HasSubstr("expected 5 columns (X mm, Y mm, U m/s, V m/s, CHC), found 4"))));
}

TEST(PivErrors, TsiNotANumber) {
  TempFolder folder;
  const auto path = write(folder, "nan.vec", tsi_text(63 * 63, [](std::size_t n, std::string& line) {
                            if (n == 7) line = "1.874880, -0.312480, abc, -0.000000, -1";
                          }));
  EXPECT_THAT([&] { read_piv(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ":7: "),
                                           HasSubstr("column 3 (U m/s): expected a number, found 'abc'"))));
}

TEST(PivErrors, TsiZoneDoesNotMatchTheGrid) {
  TempFolder folder;
  const auto path = write(folder, "zone.vec",
                          "VARIABLES=\"X mm\", \"Y mm\", \"U m/s\", \"V m/s\", \"CHC\"\nZONE I=6, J=1, F=POINT\n"
                          "0, 0, 1, 1, 1\n1, 0, 1, 1, 1\n2, 0, 1, 1, 1\n0, 1, 1, 1, 1\n1, 1, 1, 1, 1\n2, 1, 1, 1, 1\n");
  EXPECT_THAT([&] { read_piv(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ":2: "),
                                           HasSubstr("the points form a 3x2 grid but ZONE I=6, J=1 announces 6x1"))));
  const auto block = write(folder, "block.vec",
                           "VARIABLES=\"X mm\", \"Y mm\", \"U m/s\", \"V m/s\"\nZONE I=2, J=2, F=BLOCK\n0, 1\n");
  EXPECT_THAT([&] { read_piv(block); },
              ThrowsMessage<IoError>(AllOf(StartsWith(block + ":2: "), HasSubstr("expected F=POINT"))));
}

TEST(PivErrors, TsiHeaderOverSeveralLinesAndPixels) {
  TempFolder folder;
  // Tecplot allows the header records on lines of their own; "pixel" units.
  const auto path = write(folder, "multi.vec",
                          "TITLE=\"run\"\nVARIABLES=\"X pixel\", \"Y pixel\", \"U pixel\", \"V pixel\", \"CHC\"\n"
                          "ZONE I=2, J=2, F=POINT\n"
                          "8, 8, 1, 2, 1\n24, 8, 1, 2, 0\n8, 24, 1, 2, 5\n24, 24, 1, 2, 1\n");
  const auto d = read_piv(path);
  EXPECT_EQ(d.length_unit, "px");
  EXPECT_EQ(d.velocity_unit, "px/frame");
  EXPECT_EQ(d.invalid.flagged, 1u);  // CHC 0; CHC 5 is valid
  expect_vector(d, 8, 24, 1, 2);
}

TEST(PivErrors, DavisHeaderAndTruncation) {
  TempFolder folder;
  const auto lines = lines_of(davis_file);
  std::string text;
  for (std::size_t n = 1; n <= 11; ++n) text += lines[n - 1] + "\n";
  const auto cut = write(folder, "cut.txt", text);
  EXPECT_THAT([&] { read_piv(cut); },
              ThrowsMessage<IoError>(AllOf(StartsWith(cut + ":12: "),
                                           HasSubstr("expected 4096 data rows (the #DaVis header (64 64))"),
                                           HasSubstr("the file ends after 10; truncated?"))));
  const auto three = write(folder, "3c.txt", "#DaVis 8.1.6 3C-vector 32 2 2 \"position\" \"mm\"\n1\t2\t3\t4\n");
  EXPECT_THAT([&] { read_piv(three); },
              ThrowsMessage<IoError>(AllOf(StartsWith(three + ":1: "), HasSubstr("expected a 2D-vector export"))));
  const auto comma = write(folder, "bad.txt", lines[0] + "\n1,5\t2\tx\t4\n");
  EXPECT_THAT([&] { read_piv(comma); },
              ThrowsMessage<IoError>(AllOf(StartsWith(comma + ":2: "),
                                           HasSubstr("column 3 (u [m/s]): expected a number, found 'x'"))));
}

TEST(PivErrors, CsvWrongColumnCountAndNotANumber) {
  TempFolder folder;
  const auto cols = write(folder, "cols.csv", "x,y,u,v\n0,0,1,1\n1,0,1\n");
  EXPECT_THAT([&] { read_piv(cols); },
              ThrowsMessage<IoError>(AllOf(StartsWith(cols + ":3: "),
                                           HasSubstr("expected 4 columns (x, y, u, v), found 3"))));
  const auto word = write(folder, "word.csv", "x,y,u,v\n0,0,1,1\n1,zero,1,1\n");
  EXPECT_THAT([&] { read_piv(word); },
              ThrowsMessage<IoError>(AllOf(StartsWith(word + ":3: "),
                                           HasSubstr("column 2 (y): expected a number, found 'zero'"))));
  const auto nan_position = write(folder, "nanpos.csv", "x,y,u,v\nnan,0,1,1\n");
  EXPECT_THAT([&] { read_piv(nan_position); },
              ThrowsMessage<IoError>(AllOf(StartsWith(nan_position + ":2: "),
                                           HasSubstr("column 1 (x): expected a finite position"))));
}

TEST(PivErrors, CsvHeaderProblems) {
  TempFolder folder;
  const auto no_v = write(folder, "nov.csv", "x,y,u,vel\n0,0,1,1\n");
  EXPECT_THAT([&] { read_piv(no_v, "csv"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(no_v + ":1: "), HasSubstr("expected a header naming the "
                                                                                "columns x, y, u, v"))));
  const auto units = write(folder, "units.csv", "x [mm],y [m],u,v\n0,0,1,1\n");
  EXPECT_THAT([&] { read_piv(units); },
              ThrowsMessage<IoError>(AllOf(StartsWith(units + ":1: "),
                                           HasSubstr("x is in 'mm' but y in 'm'; expected one length unit"))));
  const auto twice = write(folder, "twice.csv", "x,y,u,v,u\n0,0,1,1,1\n");
  EXPECT_THAT([&] { read_piv(twice); },
              ThrowsMessage<IoError>(AllOf(StartsWith(twice + ":1: "),
                                           HasSubstr("names column 'u' twice (columns 3 and 5)"))));
  const auto header_only = write(folder, "header.csv", "x,y,u,v\n");
  EXPECT_THAT([&] { read_piv(header_only); },
              ThrowsMessage<IoError>(AllOf(StartsWith(header_only + ":1: "), HasSubstr("found none"))));
}
