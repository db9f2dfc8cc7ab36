// partrans inspect: the figures on a field whose divergence and vorticity are known, the
// JSON keys, the divergence file, and the real PIV exports.
#include <cmath>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "case_text.hpp"
#include "partrans/app/inspect.hpp"
#include "partrans/core/error.hpp"
#include "partrans/io/vtk_reader.hpp"
#include "partrans/io/vtk_writer.hpp"

namespace fs = std::filesystem;
using namespace partrans;
using partrans::testing::TempDir;
using ::testing::HasSubstr;

namespace {

/// u = (1 + a x - w y, w x + b y) on [0, 2] x [0, 1], with a NaN at one node.
std::string linear_field(const TempDir& dir, double a, double b, double w) {
  const Grid<2> grid = Grid<2>::uniform({{0, 0}, {2, 1}}, {21, 11});
  std::vector<double> u(grid.node_count() * 2);
  for (std::size_t k = 0; k < grid.node_count(); ++k) {
    const auto x = grid.node(k);
    u[2 * k] = 1 + a * x[0] - w * x[1];
    u[2 * k + 1] = w * x[0] + b * x[1];
  }
  u[2 * grid.linear_index({10, 5})] = NAN;
  const auto path = (dir.path() / "linear.vti").string();
  io::write_grid<2>(path, grid, {{"U", &u, 2}});
  return path;
}

nlohmann::json inspect_json(const app::InspectOptions& options) {
  app::InspectOptions o = options;
  o.json = true;
  ::testing::internal::CaptureStdout();
  const std::string text = app::run_inspect(o);
  ::testing::internal::GetCapturedStdout();
  return nlohmann::json::parse(text);
}

}  // namespace

TEST(Inspect, FiguresOfAFieldWithKnownDivergenceAndVorticity) {
  TempDir dir;
  const double a = 0.3, b = -0.1, w = 0.7;
  app::InspectOptions o;
  o.files = {linear_field(dir, a, b, w)};
  o.write_divergence = (dir.path() / "div.vti").string();
  const auto j = inspect_json(o).at(0);
  EXPECT_EQ(j["format"], "VTK ImageData");
  EXPECT_EQ(j["dimension"], 2);
  EXPECT_EQ(j["grid"]["shape"], nlohmann::json::array({21, 11}));
  EXPECT_EQ(j["grid"]["uniform"], true);
  EXPECT_NEAR(j["grid"]["spacing_max"][0].get<double>(), 0.1, 1e-15);
  EXPECT_EQ(j["snapshots"]["count"], 1);
  EXPECT_EQ(j["invalid"]["count"], 1);
  EXPECT_EQ(j["invalid"]["non_finite"], 1);
  EXPECT_NEAR(j["invalid"]["share"].get<double>(), 1.0 / 231, 1e-15);
  EXPECT_NEAR(j["values"]["u"]["min"].get<double>(), 1 - w, 1e-12);  // at (0, 1)
  EXPECT_NEAR(j["values"]["v"]["max"].get<double>(), 2 * w, 1e-12);  // at (2, 0)
  const auto& d = j["divergence"];
  EXPECT_EQ(d["cells"], 200);
  EXPECT_EQ(d["valid_cells"], 196);
  EXPECT_NEAR(d["rms_divergence"].get<double>(), a + b, 1e-12);
  EXPECT_NEAR(d["max_divergence"].get<double>(), a + b, 1e-12);
  EXPECT_NEAR(d["rms_vorticity"].get<double>(), 2 * w, 1e-12);
  EXPECT_NEAR(d["vorticity_rms_ratio"].get<double>(), (a + b) / (2 * w), 1e-12);
  EXPECT_NEAR(d["relative_rms"].get<double>(), 0.1 * (a + b) / d["rms_speed"].get<double>(), 1e-12);
  // The divergence file: cell centres, the divergence a + b where valid.
  const auto div = io::read_vtk_grid<2>(o.write_divergence, "divergence", 1);
  EXPECT_EQ(div.grid.shape(0), 20u);
  EXPECT_NEAR(div.values[0], a + b, 1e-12);
}

TEST(Inspect, RealPivExportsAndTheirInvalidVectors) {
  app::InspectOptions o;
  const std::string data = std::string(PARTRANS_SOURCE_DIR) + "/tests/data/piv/";
  o.files = {data + "insight_soapfilm.vec", data + "davis_B00001.txt", data + "openpiv_exp1_001_b.txt"};
  const auto j = inspect_json(o);
  ASSERT_EQ(j.size(), 3u);
  EXPECT_EQ(j[0]["invalid"]["flagged"], 353);  // CHC <= 0
  EXPECT_EQ(j[0]["units"]["length"], "mm");
  EXPECT_EQ(j[2]["units"]["velocity"], "px/frame");
  for (const auto& f : j) {
    // Raw PIV: divergence comparable to the vorticity (measured 0.24, 0.50, 0.89).
    EXPECT_GT(f["divergence"]["vorticity_rms_ratio"].get<double>(), 0.1) << f["file"];
    EXPECT_LT(f["divergence"]["vorticity_rms_ratio"].get<double>(), 2.0) << f["file"];
  }
}

TEST(Inspect, UnknownFormatNamesTheFileAndTheKnownFormats) {
  TempDir dir;
  const auto path = dir.file("field.xyz", "hello\n");
  app::InspectOptions o;
  o.files = {path};
  try {
    app::run_inspect(o);
    FAIL() << "expected an error";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("field.xyz"));
  }
  o.read.format = "fortran";
  try {
    app::run_inspect(o);
    FAIL() << "expected an error";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown format 'fortran'; known formats: vti, vtr, vts, vtk, vtu, openfoam, netcdf, tsi"));
  }
}

TEST(Inspect, SaysWhichArrayItReadAndChoosesTheOnlyVectorArray) {
  TempDir dir;
  const Grid<2> grid = Grid<2>::uniform({{0, 0}, {1, 1}}, {5, 5});
  std::vector<double> u(grid.node_count() * 2, 1.0), w(grid.node_count() * 2, 2.0), p(grid.node_count(), 3.0);
  const auto one = (dir.path() / "one.vti").string(), two = (dir.path() / "two.vti").string(),
             with_u = (dir.path() / "with_u.vti").string(), none = (dir.path() / "none.vti").string();
  io::write_grid<2>(one, grid, {{"p", &p, 1}, {"velocity", &u, 2}});
  io::write_grid<2>(two, grid, {{"velocity", &u, 2}, {"wind", &w, 2}});
  io::write_grid<2>(with_u, grid, {{"wind", &w, 2}, {"U", &u, 2}});
  io::write_grid<2>(none, grid, {{"p", &p, 1}});
  auto run = [](const std::string& file, const std::string& array = "") {
    app::InspectOptions o;
    o.files = {file};
    o.read.array = array;
    return o;
  };
  // The only vector array, said so in the JSON and the text, with the arrays present.
  const auto j = inspect_json(run(one)).at(0);
  EXPECT_EQ(j["array"], "velocity");
  EXPECT_EQ(j["array_reason"], "the file's only vector point array");
  EXPECT_EQ(j["point_arrays"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["values"]["u"]["max"].get<double>(), 1.0);
  ::testing::internal::CaptureStdout();
  app::run_inspect(run(one));
  const std::string text = ::testing::internal::GetCapturedStdout();
  EXPECT_THAT(text, HasSubstr("array       velocity (the file's only vector point array; point arrays: p (1), "
                              "velocity (3))"));
  // U wins where it is present (OpenFOAM's name, the former default); an array asked for is read.
  EXPECT_EQ(inspect_json(run(with_u)).at(0)["array"], "U");
  const auto asked = inspect_json(run(two, "wind")).at(0);
  EXPECT_EQ(asked["array"], "wind");
  EXPECT_EQ(asked["array_reason"], "as asked");
  EXPECT_DOUBLE_EQ(asked["values"]["u"]["max"].get<double>(), 2.0);
  // Several vector arrays and no U, or none: the file and the candidates, and what to do.
  auto error = [&](const std::string& file) {
    std::string message;
    ::testing::internal::CaptureStdout();
    try {
      app::run_inspect(run(file));
    } catch (const IoError& e) {
      message = e.what();
    }
    ::testing::internal::GetCapturedStdout();
    return message;
  };
  EXPECT_THAT(error(two), HasSubstr(two + ": which point array is the velocity? vector arrays present: 'velocity', "
                                          "'wind'; name one (the case's field.array, inspect's --array)"));
  EXPECT_THAT(error(none), HasSubstr(none + ": no vector point array (2 or 3 components) to read as the velocity; "
                                            "arrays present: p (1 component)"));
}
