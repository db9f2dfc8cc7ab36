// The command line as a user runs it: exit statuses, messages, and no output on bad input.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "case_text.hpp"

namespace fs = std::filesystem;
using partrans::testing::replace;
using partrans::testing::small_swirl_case;
using partrans::testing::TempDir;
using ::testing::HasSubstr;

namespace {

struct Result {
  int status;
  std::string output;  // stdout and stderr together
};

Result partrans_cli(const std::string& args) {
  const std::string cmd = std::string(PARTRANS_BINARY_DIR) + "/bin/partrans " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int raw = pclose(pipe);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, out};
}

}  // namespace

TEST(Cli, HelpAndVersion) {
  auto r = partrans_cli("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("run"));
  r = partrans_cli("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("partrans 0."));
  r = partrans_cli("run --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("--threads"));
}

TEST(Cli, UsageErrorsExitWith2) {
  EXPECT_EQ(partrans_cli("").status, 2);
  EXPECT_EQ(partrans_cli("frobnicate").status, 2);
  EXPECT_EQ(partrans_cli("run").status, 2);
  EXPECT_EQ(partrans_cli("run case.toml --threads 0").status, 2);
  for (const char* threads : {"0", "-1", "abc", "100000"}) {
    const auto r = partrans_cli(std::string("run case.toml --threads ") + threads);
    EXPECT_EQ(r.status, 2) << threads;
    EXPECT_THAT(r.output, HasSubstr(std::string("--threads: expected a thread count from 1 to 1024, got ") + threads));
  }
}

TEST(Cli, RunWritesOutputsAndTheLedger) {
  TempDir dir;
  const auto file = dir.file("case.toml", small_swirl_case());
  const auto r = partrans_cli("run " + file + " --output " + (dir.path() / "out").string() + " --threads 2");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("mass ledger"));
  EXPECT_THAT(r.output, HasSubstr("residual"));
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "field_000010.vti"));
}

TEST(Cli, BadInputGivesOneMessageStatus2AndNoOutput) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {replace(small_swirl_case(), "dt = 0.01", "dt = \"x\""), "time.dt: expected a number"},
      {replace(small_swirl_case(), "kernel", "kernel") + "\n[output2]\n", "unknown key 'output2'"},
      {replace(small_swirl_case(), "spacing = 0.025", "spacing = 0.025\nlower = [-1, 0]\nupper = [1, 1]"),
       "extends outside the field's domain"},
      {replace(small_swirl_case(), "type = \"analytic\"\nflow = \"swirl\"\nperiod = 1.5", "type = \"vtk\"\nfile = \"missing.vti\""),
       "missing.vti"},
      {replace(small_swirl_case(), "spacing = 0.025", "spacing = 1e-7"), "seed.spacing: 1e-07 gives about 1e+14 particles over the region"},
      {replace(small_swirl_case(), "end = 0.1", "end = nan"), "time.end: expected a finite number"},
  };
  for (const auto& [text, expected] : cases) {
    TempDir dir;
    const auto file = dir.file("case.toml", text);
    const auto out = dir.path() / "out";
    const auto r = partrans_cli("run " + file + " --output " + out.string());
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("partrans: error: "));
    EXPECT_THAT(r.output, HasSubstr(expected));
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(Cli, VerifyQuickWritesTheTableAndShowsTheOrdering) {
  TempDir dir;
  const auto out = dir.path() / "verify";
  const auto r = partrans_cli("verify --quick --no-plots --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream csv(out / "accuracy.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "case,perturbation,amplitude,div_rel_rms,method,kernel,eps_over_h,resolution,time,l1,l2,linf,mass_error,"
            "peak_ratio,seconds");
  // Relative L2 at T/2 on the swirl with the gradient error, finest quick resolution.
  std::map<std::string, double> l2;
  std::map<std::string, std::map<std::size_t, double>> exact_field;  // "case method" -> resolution -> L2
  std::map<std::string, double> swirl_half;  // no error, T/2, finest quick resolution
  std::map<std::string, std::map<std::size_t, double>> smooth_half;  // swirl_smooth at T/2: method -> n -> L2
  std::map<std::string, std::map<std::size_t, double>> point_source;  // method -> resolution -> L2
  std::string line;
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    ASSERT_EQ(f.size(), 15u) << line;
    if (f[0] == "swirl" && f[1] == "gradient" && f[7] == "128" && f[8] == "0.75") l2[f[4]] = std::stod(f[10]);
    if (f[0] == "swirl" && f[1] == "none" && f[7] == "128" && f[8] == "0.75") swirl_half[f[4]] = std::stod(f[10]);
    if (f[0] == "point_source" && f[1] == "none") point_source[f[4]][std::stoul(f[7])] = std::stod(f[10]);
    if (f[0] == "swirl_smooth" && f[8] == "0.75") smooth_half[f[4]][std::stoul(f[7])] = std::stod(f[10]);
    if (f[1] == "none" && ((f[0] == "rotation" && f[8] == "1") || (f[0] == "swirl" && f[8] == "1.5")))
      exact_field[f[0] + " " + f[4]][std::stoul(f[7])] = std::stod(f[10]);
  }
  // End to end (trajectories, weights and reconstruction together), without perturbation, the
  // L2 error at the end falls at second order between the two finest resolutions. Measured:
  // rotation (40, 80, 160 per axis) rsf 1.98, remesh 2.00, plain 1.91; swirl at T (32, 64,
  // 128) rsf 1.95, plain 1.92, remesh 2.07.
  for (const std::string run : {"rotation rsf", "rotation remesh", "rotation plain", "swirl rsf", "swirl plain",
                                "swirl remesh"}) {
    const auto& e = exact_field[run];
    ASSERT_EQ(e.size(), 3u) << run;
    const double order = std::log2(std::next(e.begin())->second / e.rbegin()->second);
    EXPECT_GT(order, 1.8) << run;
    EXPECT_LT(order, 2.3) << run;
  }
  // The order-2 consistent reconstruction on the smooth rotation (Gaussian hill): third order
  // between the two finest resolutions (measured 3.9 for both kernels).
  for (const std::string run : {"rotation mls2:m4:2.25", "rotation mls2:gaussian:1.5"}) {
    const auto& e = exact_field[run];
    ASSERT_EQ(e.size(), 3u) << run;
    EXPECT_GT(std::log2(std::next(e.begin())->second / e.rbegin()->second), 2.8) << run;
  }
  // And on the swirl at T/2, where the particles are stretched, with the smooth Gaussian blob
  // (the cosine bell's rim limits every method to about 2): third order from 64 to 128 per axis
  // (measured 3.19 with the Gaussian kernel, 3.25 with M4), while rsf stays near 2 (1.72).
  for (const std::string m : {"mls2:gaussian:1.5", "mls2:m4:2.25"}) {
    const auto& e = smooth_half[m];
    ASSERT_EQ(e.size(), 3u) << m;
    EXPECT_GT(std::log2(e.at(64) / e.at(128)), 2.8) << m;
  }
  EXPECT_LT(std::log2(smooth_half["rsf"].at(64) / smooth_half["rsf"].at(128)), 2.3);
  // The continuous point source against its exact steady solution: second order from 25 to 50
  // particles per unit length (measured 1.9 for rsf, 2.0 for mls2), mls2 within 1 % at 50
  // (measured 0.0056).
  for (const std::string m : {"rsf", "mls2:gaussian:1.5", "mls2:m4:2.25"}) {
    const auto& e = point_source[m];
    ASSERT_EQ(e.size(), 2u) << m;
    EXPECT_GT(std::log2(e.at(25) / e.at(50)), 1.7) << m;
  }
  EXPECT_LT(point_source["mls2:gaussian:1.5"].at(50), 0.01);
  EXPECT_GT(rows, 100u);
  // plain, rsf, relax, rsf+relax, remesh, remesh+relax, and the kernels and orders of
  // recipes(quick): rsf with m4prime, mls2 with m4 and with the Gaussian
  ASSERT_EQ(l2.size(), 9u);
  // Measured: plain 0.214, relax 0.142, rsf 0.137, remesh 0.211, remesh+relax 0.140.
  EXPECT_LT(l2["relax"], 0.75 * l2["plain"]);
  EXPECT_LT(l2["rsf"], 0.75 * l2["plain"]);
  EXPECT_LT(l2["remesh+relax"], 0.75 * l2["remesh"]);
  // On the stretched swirl without error, at T/2: mls2 well below rsf (measured 0.0107-0.0118
  // against 0.0407 at 128 per axis).
  EXPECT_LT(swirl_half["mls2:gaussian:1.5"], 0.5 * swirl_half["rsf"]);
  EXPECT_LT(swirl_half["mls2:m4:2.25"], 0.5 * swirl_half["rsf"]);
  EXPECT_TRUE(fs::exists(out / "summary.md"));
  EXPECT_TRUE(fs::exists(out / "map_swirl_relax.vti"));
}

// An unstructured mesh is resampled onto the shape given as NX,NY,NZ (as docs/inspect.md
// writes it) or as separate values.
TEST(Cli, InspectTakesTheResampleShapeInEitherForm) {
  TempDir dir;
  // One hexahedron over the unit cube, u = (x, y, -2 z) at its corners.
  std::string mesh = "# vtk DataFile Version 3.0\nhex\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n";
  const int corners[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (const auto& c : corners) mesh += std::to_string(c[0]) + " " + std::to_string(c[1]) + " " + std::to_string(c[2]) + "\n";
  mesh += "CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\nPOINT_DATA 8\nVECTORS U double\n";
  for (const auto& c : corners)
    mesh += std::to_string(c[0]) + " " + std::to_string(c[1]) + " " + std::to_string(-2 * c[2]) + "\n";
  const auto path = dir.file("hex.vtk", mesh);
  // A curvilinear structured grid (x sheared by 0.25 y), resampled the same way.
  std::string sheared = "<?xml version=\"1.0\"?>\n<VTKFile type=\"StructuredGrid\" version=\"0.1\">\n"
                        "<StructuredGrid WholeExtent=\"0 2 0 2 0 1\"><Piece Extent=\"0 2 0 2 0 1\">\n"
                        "<PointData><DataArray type=\"Float64\" Name=\"U\" NumberOfComponents=\"3\" format=\"ascii\">";
  std::ostringstream points;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        sheared += " 1 0 0";
        points << " " << 0.5 * i + 0.125 * j << " " << 0.5 * j << " " << k;
      }
  sheared += "</DataArray></PointData>\n<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">" +
             points.str() + "</DataArray></Points>\n</Piece></StructuredGrid></VTKFile>\n";
  const auto curvilinear = dir.file("sheared.vts", sheared);
  const auto c = partrans_cli("inspect --json --resample-shape 4,3,5 " + curvilinear);
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_THAT(c.output, HasSubstr("StructuredGrid resampled"));
  EXPECT_THAT(c.output, HasSubstr("\"nodes\": 60,"));
  for (const std::string shape : {"4,3,5", "4 3 5"}) {
    const auto r = partrans_cli("inspect --json --resample-shape " + shape + " " + path);
    ASSERT_EQ(r.status, 0) << shape << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("UNSTRUCTURED_GRID resampled")) << shape;
    EXPECT_THAT(r.output, HasSubstr("\"nodes\": 60,")) << shape << ": " << r.output;  // 4 x 3 x 5
  }
}

TEST(Cli, InspectPrintsTheReportAndFailsCleanlyOnBadFiles) {
  const std::string data = std::string(PARTRANS_SOURCE_DIR) + "/tests/data/piv/";
  auto r = partrans_cli("inspect " + data + "insight_soapfilm.vec");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("TSI Insight .vec"));
  EXPECT_THAT(r.output, HasSubstr("invalid     353"));
  r = partrans_cli("inspect --json " + data + "openpiv_exp1_001_b.txt");
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("\"vorticity_rms_ratio\""));
  TempDir dir;
  const auto bad = dir.file("broken.vec", "TITLE=\"x\" VARIABLES=\"X mm\", \"Y mm\", \"U m/s\", \"V m/s\" ZONE I=3, J=3, F=POINT\n1, 2, 3, 4\n");
  const auto out = dir.path() / "div.vti";
  r = partrans_cli("inspect " + bad + " --write-divergence " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("broken.vec"));
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// The figures of `partrans verify` are drawn into any output folder, one whose name holds a
// single quote and a space included: the plotting script runs without a shell between.
TEST(Cli, VerifyDrawsTheFiguresIntoAFolderNamedWithAQuoteAndASpace) {
  TempDir dir;
  const auto out = dir.path() / "it's verify";
  std::string quoted = "'";  // for the shell that partrans_cli runs the command line with
  for (const char c : out.string()) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  quoted += "'";
  const auto r = partrans_cli("verify --quick --threads 2 --out " + quoted);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("partrans verify:"))) << r.output;
  EXPECT_TRUE(fs::exists(out / "accuracy.csv"));
  for (const char* png : {"convergence_rotation.png", "convergence_swirl.png", "maps_rotation.png", "maps_swirl.png"})
    EXPECT_TRUE(fs::is_regular_file(out / png)) << png << "\n" << r.output;
}
