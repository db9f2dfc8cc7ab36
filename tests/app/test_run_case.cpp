// Whole cases through run_case: outputs, the mass ledger, and bad input caught before any
// output is created.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "case_text.hpp"
#include "partrans/app/case_config.hpp"
#include "partrans/app/run_case.hpp"
#include "partrans/core/error.hpp"
#include "partrans/io/vtk_reader.hpp"
#include "partrans/io/vtk_writer.hpp"

namespace fs = std::filesystem;
using namespace partrans;
using partrans::app::read_case_file;
using partrans::app::run_case;
using partrans::testing::replace;
using partrans::testing::small_swirl_case;
using partrans::testing::TempDir;
using ::testing::HasSubstr;

namespace {

app::RunSummary run_text(const TempDir& dir, const std::string& text, const std::string& out = "out") {
  const auto config = read_case_file(dir.file("case.toml", text));
  return run_case(config, {(dir.path() / out).string(), 0, true});
}

/// Runs `text` expecting an error of type E; returns its message and checks no output exists.
template <class E>
std::string failure_of(const TempDir& dir, const std::string& text) {
  try {
    run_text(dir, text);
  } catch (const E& e) {
    EXPECT_FALSE(fs::exists(dir.path() / "out")) << "output created despite the error";
    return e.what();
  }
  ADD_FAILURE() << "expected an error";
  return "";
}

/// A uniform flow through [0,2]x[0,1] fed by a jet patch and an ambient fill on xmin.
std::string channel_case(int dimension) {
  const bool three = dimension == 3;
  return fmt::format(R"([case]
dimension = {0}
[field]
flow = "uniform"
lower = [0, 0{1}]
upper = [2, 1{2}]
velocity = [1.0, 0{1}]
[[inflow]]
face = "xmin"
shape = "disc"
center = [0, 0.5{3}]
radius = 0.2
concentration = 1.0
spacing = 0.05
[ambient]
faces = ["xmin"]
spacing = 0.05
[time]
dt = 0.02
end = 3.0
[reconstruction]
method = "rsf"
shape = [21, 11{4}]
[output]
particles = false
)",
                     dimension, three ? ", 0" : "", three ? ", 1" : "", three ? ", 0.5" : "", three ? ", 11" : "");
}

}  // namespace

TEST(RunCase, WritesTheOutputsAndClosesTheLedger) {
  TempDir dir;
  const auto s = run_text(dir, small_swirl_case());
  EXPECT_EQ(s.steps, 10u);
  EXPECT_DOUBLE_EQ(s.dt, 0.01);
  for (const char* f : {"particles_000000.vtp", "particles_000005.vtp", "particles_000010.vtp", "field_000010.vti",
                        "field.pvd", "particles.pvd", "ledger.csv"})
    EXPECT_TRUE(fs::exists(dir.path() / "out" / f)) << f;
  // No temporary file is left behind.
  for (const auto& entry : fs::directory_iterator(dir.path() / "out"))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  EXPECT_LE(std::abs(s.residual), 1e-13 * s.initial);
  EXPECT_NEAR(s.in_domain, s.initial, 1e-12 * s.initial);  // plain weights, nothing leaves
}

TEST(RunCase, InflowAndOutflowLedgerClosesIn2DAnd3D) {
  for (int d : {2, 3}) {
    TempDir dir;
    const auto s = run_text(dir, channel_case(d));
    EXPECT_GT(s.outflow, 0) << d;
    EXPECT_GT(s.injected, 0) << d;
    EXPECT_LE(std::abs(s.residual), 1e-12 * s.injected) << d;
    // Jet of concentration 1, speed 1, exact area (2 r in 2D, pi r^2 in 3D) for 3 time units;
    // the emitted mass lags the flux by less than one particle per emission point.
    const double area = d == 2 ? 0.4 : M_PI * 0.04;
    const double exact = area * 3.0;
    EXPECT_NEAR(s.injected, exact, 0.02 * exact) << d;
  }
}

TEST(RunCase, SourcesReleaseTheirScheduleAndTheLedgerCloses) {
  // In the channel (ambient fill from xmin at speed 1, outflow at xmax), a point source on a
  // schedule and a box at a constant rate, both from t = 1, when the fill has reached them:
  // the injected mass is the jet's plus exactly their integrals, and the ledger closes.
  TempDir dir;
  const std::string sources =
      "[[source]]\nshape = \"point\"\ncenter = [0.5, 0.3]\ntimes = [1.0, 1.5, 2.0]\nrates = [2.0, 0.0, 1.0]\n"
      "[[source]]\nshape = \"box\"\ncenter = [0.8, 0.7]\nsize = [0.2, 0.2]\nrate = 0.5\nstart = 1.0\n[time]";
  const auto base = run_text(dir, channel_case(2), "base");
  const auto s = run_text(dir, replace(channel_case(2), "[time]", sources), "sources");
  EXPECT_NEAR(s.released, 2.0 * 0.5 + 1.0 * 1.0 + 0.5 * 2.0, 1e-12);
  EXPECT_NEAR(s.injected - base.injected, s.released, 1e-12 * s.injected);
  EXPECT_EQ(s.unreleased, 0.0);
  EXPECT_LE(std::abs(s.residual), 1e-12 * s.injected);
  // From t = 0 the fill reaches the point (x = 0.5, within 2 widths) only after about 0.4:
  // what finds no particle is reported, not released, and the rest is.
  const auto early = run_text(dir, replace(channel_case(2), "[time]",
                                           "[[source]]\ncenter = [0.5, 0.3]\nrate = 2.0\n[time]"),
                              "early");
  EXPECT_GT(early.unreleased, 0.6);
  EXPECT_LT(early.unreleased, 1.0);
  EXPECT_NEAR(early.released + early.unreleased, 2.0 * 3.0, 1e-12);
}

TEST(RunCase, SourcesOutsideTheFieldOrWithBadRatesAreRefused) {
  TempDir dir;
  auto with = [&](const std::string& source) { return replace(channel_case(2), "[time]", source + "\n[time]"); };
  EXPECT_THAT(failure_of<ConfigError>(dir, with("[[source]]\ncenter = [2.5, 0.3]\nrate = 1.0")),
              HasSubstr("source[0].center: (2.5, 0.3) is outside the field's domain"));
  EXPECT_THAT(failure_of<ConfigError>(dir, with("[[source]]\ncenter = [0.5, 0.3]\nrate = -1.0")),
              HasSubstr("source[0].rate: expected a finite number >= 0, got -1"));
  EXPECT_THAT(failure_of<ConfigError>(dir, with("[[source]]\ncenter = [0.5, 0.3]\nrate = nan")),
              HasSubstr("source[0].rate: expected a finite number"));
  EXPECT_THAT(failure_of<ConfigError>(dir, with("[[source]]\ncenter = [0.5, 0.3]\ntimes = [0, 1]\nrates = [1]")),
              HasSubstr("source[0].rates: expected as many rates as times (2), got 1"));
  EXPECT_THAT(failure_of<ConfigError>(dir, with("[[source]]\ncenter = [0.5, 0.3]")),
              HasSubstr("source[0].rate: give exactly one of 'rate'"));
  EXPECT_THAT(failure_of<ConfigError>(dir, with("[[source]]\nshape = \"sphere\"\ncenter = [0.5, 0.3]\nrate = 1")),
              HasSubstr("missing key 'radius' in [source[0]]"));
  EXPECT_FALSE(fs::exists(dir.path() / "out"));
}

TEST(RunCase, SeedOutsideTheFieldIsAnInputError) {
  TempDir dir;
  const auto msg = failure_of<InputError>(dir, replace(small_swirl_case(), "spacing = 0.025",
                                                       "spacing = 0.025\nlower = [0.5, 0.5]\nupper = [1.5, 1.0]"));
  EXPECT_THAT(msg, HasSubstr("case.toml: [seed] region"));
  EXPECT_THAT(msg, HasSubstr("extends outside the field's domain [0, 1] x [0, 1] along x"));
}

TEST(RunCase, MissingVelocityFileIsAnIoError) {
  TempDir dir;
  const auto msg = failure_of<IoError>(
      dir, replace(small_swirl_case(), "type = \"analytic\"\nflow = \"swirl\"\nperiod = 1.5", "type = \"vtk\"\nfile = \"nothere.vti\""));
  EXPECT_THAT(msg, HasSubstr("nothere.vti"));
}

TEST(RunCase, VelocityFileChecks) {
  TempDir dir;
  const Grid<2> grid = Grid<2>::uniform({{0, 0}, {1, 1}}, {11, 11});
  std::vector<double> u(grid.node_count() * 2, 0.0);
  for (std::size_t k = 0; k < grid.node_count(); ++k) u[2 * k] = 5.0;  // u = (5, 0)
  io::write_grid<2>((dir.path() / "u.vti").string(), grid, {{"U", &u, 2}});
  const std::string vtk_case =
      replace(small_swirl_case(), "type = \"analytic\"\nflow = \"swirl\"\nperiod = 1.5", "type = \"vtk\"\nfile = \"u.vti\"");
  // A good file runs.
  const auto s = run_text(dir, vtk_case, "good");
  // In 0.1 time units the flow carries the bell's centre to x = 1: about half leaves.
  EXPECT_NEAR(s.outflow, 0.5 * s.initial, 0.05 * s.initial);
  EXPECT_LE(std::abs(s.residual), 1e-12 * s.initial);
  // Without the named array.
  EXPECT_THAT(failure_of<IoError>(dir, replace(vtk_case, "file = \"u.vti\"", "file = \"u.vti\"\narray = \"velocity\"")),
              HasSubstr("no point array 'velocity'"));
  // Without field.array: the file's only vector array, whatever its name, the same answer.
  std::vector<double> p(grid.node_count(), 1.0);
  io::write_grid<2>((dir.path() / "v.vti").string(), grid, {{"p", &p, 1}, {"velocity", &u, 2}});
  const auto chosen = run_text(dir, replace(vtk_case, "file = \"u.vti\"", "file = \"v.vti\""), "chosen");
  EXPECT_EQ(chosen.outflow, s.outflow);
  // With a NaN.
  u[2 * 17 + 1] = std::numeric_limits<double>::quiet_NaN();
  io::write_grid<2>((dir.path() / "u.vti").string(), grid, {{"U", &u, 2}});
  const auto msg = failure_of<InputError>(dir, vtk_case);
  EXPECT_THAT(msg, HasSubstr("u.vti"));
  EXPECT_THAT(msg, HasSubstr("non-finite velocity"));
  EXPECT_THAT(msg, HasSubstr("node 17"));
}

TEST(RunCase, ExpressionConcentration) {
  TempDir dir;
  const auto s = run_text(dir, replace(replace(replace(small_swirl_case(), "profile = \"cosine_bell\"", "expression = \"x < 0.5 ? 2 : 0\""),
                                               "center = [0.5, 0.75]\n", ""),
                                       "radius = 0.15\n", ""));
  EXPECT_NEAR(s.initial, 1.0, 1e-12);  // 2 on half of the unit square
  TempDir bad;
  const auto msg = failure_of<ConfigError>(
      bad, replace(replace(replace(small_swirl_case(), "profile = \"cosine_bell\"", "expression = \"sin(q)\""),
                           "center = [0.5, 0.75]\n", ""),
                   "radius = 0.15\n", ""));
  EXPECT_THAT(msg, HasSubstr("seed.concentration.expression: 'sin(q)' is not a valid expression"));
  // An assignment and a list, which muparser would evaluate, are refused; comparisons are not.
  const auto with = [&](const std::string& expression) {
    return replace(replace(replace(small_swirl_case(), "profile = \"cosine_bell\"", "expression = \"" + expression + "\""),
                           "center = [0.5, 0.75]\n", ""),
                   "radius = 0.15\n", "");
  };
  TempDir bad2, bad3, good;
  EXPECT_THAT(failure_of<ConfigError>(bad2, with("x = 1")), HasSubstr("it assigns (write == to compare)"));
  EXPECT_THAT(failure_of<ConfigError>(bad3, with("x, y")), HasSubstr("expected one value, got 2"));
  EXPECT_NEAR(run_text(good, with("x <= 0.5 && y >= 0 && x != 2 ? 2 : 0")).initial, 1.0, 1e-12);
}

TEST(RunCase, SampledFieldFollowsTheAnalyticOne) {
  TempDir dir;
  const auto analytic = run_text(dir, replace(small_swirl_case(), "method = \"rsf\"", "method = \"relax\""), "a");
  const auto sampled = run_text(
      dir, replace(replace(small_swirl_case(), "method = \"rsf\"", "method = \"relax\""), "period = 1.5",
                   "period = 1.5\nsample_shape = [65, 65]\ninterpolation = \"cubic\""),
      "b");
  // Divergence-free analytic flow: relax changes nothing; the sampled one is slightly divergent.
  EXPECT_LE(std::abs(analytic.relax), 1e-9 * analytic.initial);
  EXPECT_GT(std::abs(sampled.relax), std::abs(analytic.relax));
  EXPECT_LE(std::abs(sampled.relax), 1e-3 * sampled.initial);
  // And the tracer follows: the final fields agree to the interpolation's error.
  const auto field = [&](const char* out) {
    return io::read_vtk_grid<2>((dir.path() / out / fmt::format("field_{:06d}.vti", analytic.steps)).string(),
                                "concentration", 1)
        .values;
  };
  const auto ca = field("a"), cb = field("b");
  ASSERT_EQ(ca.size(), cb.size());
  double diff = 0, peak = 0;
  for (std::size_t i = 0; i < ca.size(); ++i) diff = std::max(diff, std::abs(ca[i] - cb[i])), peak = std::max(peak, ca[i]);
  std::printf("[   info   ] sampled against analytic: largest difference %.2e of the peak %.3f\n", diff, peak);
  EXPECT_GT(peak, 0.5);
  EXPECT_LT(diff, 1e-4 * peak);
}

TEST(RunCase, RemeshingKeepsTheLedgerClosed) {
  TempDir dir;
  const auto s = run_text(dir, replace(small_swirl_case(), "period = 1.5", "period = 1.5\ngradient_amplitude = 0.1\ngradient_mode = 2") +
                                   "\n[remesh]\nevery = 3\n");
  EXPECT_NE(s.remesh, 0.0);  // M4' spreads onto nodes beyond the walls, booked here
  EXPECT_LE(std::abs(s.residual), 1e-12 * s.initial);
}

TEST(RunCase, ProjectionRemovesTheGradientErrorOfASampledField) {
  TempDir dir;
  const std::string sampled = replace(small_swirl_case(), "period = 1.5", "period = 1.5\nsample_shape = [41, 41]");
  const std::string perturbed = replace(sampled, "period = 1.5", "period = 1.5\ngradient_amplitude = 0.1");
  const auto floor = run_text(dir, sampled, "floor");
  const auto before = run_text(dir, perturbed, "a");
  const auto after = run_text(dir, replace(perturbed, "sample_shape = [41, 41]", "sample_shape = [41, 41]\nproject = true"), "b");
  // Measured: sampled 0.008252, sampled + gradient 0.02681, projected 0.008252.
  EXPECT_GT(before.div_rel_rms, 2 * floor.div_rel_rms);
  // What is left is the divergence of the bilinear interpolant between the grid's nodes,
  // which no grid projection removes: that of the unperturbed sampled field.
  EXPECT_LT(after.div_rel_rms, 1.05 * floor.div_rel_rms);
}

TEST(RunCase, ProjectionOfARectilinearFieldSaysWhy) {
  TempDir dir;
  std::array<Axis, 2> axes = {Axis::from_nodes({0, 0.1, 0.3, 0.6, 1.0}), Axis::uniform(0, 1, 5)};
  const Grid<2> grid(axes);
  std::vector<double> u(grid.node_count() * 2, 0.0);
  io::write_grid<2>((dir.path() / "u.vtr").string(), grid, {{"U", &u, 2}});
  const auto msg = failure_of<ConfigError>(
      dir, replace(small_swirl_case(), "type = \"analytic\"\nflow = \"swirl\"\nperiod = 1.5",
                   "type = \"vtk\"\nfile = \"u.vtr\"\nproject = true"));
  EXPECT_THAT(msg, HasSubstr("field.project: projection: the grid is rectilinear"));
}

TEST(RunCase, InvalidVectorsRemovedOrFilledAsTheCaseSays) {
  TempDir dir;
  const Grid<2> grid = Grid<2>::uniform({{0, 0}, {1, 1}}, {11, 11});
  std::vector<double> u(grid.node_count() * 2, 0.0);
  for (std::size_t k = 0; k < grid.node_count(); ++k) {
    u[2 * k] = 5.0;
    if (grid.multi_index(k)[0] == 7) u[2 * k] = std::numeric_limits<double>::quiet_NaN();  // no data at x = 0.7
  }
  io::write_grid<2>((dir.path() / "u.vti").string(), grid, {{"U", &u, 2}});
  const std::string base =
      replace(small_swirl_case(), "type = \"analytic\"\nflow = \"swirl\"\nperiod = 1.5", "type = \"vtk\"\nfile = \"u.vti\"");
  // remove: the bell (centre x = 0.5) runs into the column without data at x = 0.7.
  const auto removed = run_text(dir, replace(base, "file = \"u.vti\"", "file = \"u.vti\"\ninvalid = \"remove\""), "r");
  EXPECT_GT(removed.invalid, 0.3 * removed.initial);
  EXPECT_EQ(removed.outflow, 0.0);
  EXPECT_LE(std::abs(removed.residual), 1e-12 * removed.initial);
  // fill: the column gets its neighbours' 5.0 and the bell moves on as in a uniform flow.
  const auto filled = run_text(dir, replace(base, "file = \"u.vti\"", "file = \"u.vti\"\ninvalid = \"fill\""), "f");
  EXPECT_EQ(filled.invalid, 0.0);
  EXPECT_NEAR(filled.outflow, 0.5 * filled.initial, 0.05 * filled.initial);
  // error (the default) names the file and the node.
  EXPECT_THAT(failure_of<InputError>(dir, base), HasSubstr("non-finite velocity (component x) in snapshot 0 at node 7"));
}

TEST(RunCase, PivFieldInCaseUnitsWithItsRejectedVectors) {
  TempDir dir;
  const std::string data = std::string(PARTRANS_SOURCE_DIR) + "/tests/data/piv/insight_soapfilm.vec";
  const std::string piv_case = fmt::format(R"([case]
dimension = 2
length_unit = "mm"
time_unit = "s"
[field]
type = "file"
file = "{}"
invalid = "fill"
[seed]
spacing = 0.5
[seed.concentration]
profile = "gaussian"
center = [10.0, -10.0]
sigma = 1.5
[time]
dt = 0.002
end = 0.02
[reconstruction]
method = "rsf+relax"
)",
                                           data);
  const auto s = run_text(dir, piv_case, "ok");
  EXPECT_LE(std::abs(s.residual), 1e-12 * s.initial);
  // The field is divergent: relax changes the mass, by a few percent over 0.02 s.
  EXPECT_GT(std::abs(s.relax), 1e-4 * s.initial);
  EXPECT_LT(std::abs(s.relax), 0.1 * s.initial);
  // The rejected vectors stop the run unless the case says what to do with them.
  EXPECT_THAT(failure_of<InputError>(dir, replace(piv_case, "invalid = \"fill\"\n", "")),
              HasSubstr("353 of 3969 vectors hold no data (non-finite 0, fill value 0, flagged by the file 353"));
  // A series whose grids differ.
  EXPECT_THAT(failure_of<InputError>(dir, replace(piv_case, fmt::format("file = \"{}\"", data),
                                                  fmt::format("files = [\"{}\", \"{}\"]\ntimes = [0, 1]", data,
                                                              std::string(PARTRANS_SOURCE_DIR) + "/tests/data/piv/davis_B00001.txt"))),
              HasSubstr("its grid differs from that of"));
  // Pixels without a calibration cannot become mm.
  EXPECT_THAT(failure_of<ConfigError>(dir, replace(piv_case, "insight_soapfilm.vec", "openpiv_exp1_001_b.txt")),
              HasSubstr("is in pixels; give field.pixel_size and field.frame_interval"));
}

TEST(RunCase, DiffusionFromTheCaseFileKeepsTheLedgerClosed) {
  TempDir dir;
  const std::string still = replace(small_swirl_case(), "period = 1.5", "period = 1.5\ngradient_amplitude = 0.05");
  for (const char* method : {"random_walk", "pse"}) {
    const auto s = run_text(dir, still + fmt::format("\n[diffusion]\nmethod = \"{}\"\ndiffusivity = 0.001\n", method), method);
    EXPECT_LE(std::abs(s.residual), 1e-12 * s.initial) << method;
    EXPECT_NEAR(s.in_domain, s.initial, 1e-12 * s.initial) << method;  // walls reflect, PSE conserves
  }
  // An unstable PSE step is refused before anything is written.
  EXPECT_THAT(failure_of<ConfigError>(dir, still + "\n[diffusion]\nmethod = \"pse\"\ndiffusivity = 1.0\n"),
              HasSubstr("diffusion: D dt / eps^2 = 7.11 is above 1/4"));
  // Widths from the volumes: the ledger closes, and the check is made on the narrowest kernel,
  // epsilon times the smallest spacing the case creates particles at.
  const std::string volume = "\n[diffusion]\nmethod = \"pse\"\nwidth = \"volume\"\ndiffusivity = ";
  const auto v = run_text(dir, still + volume + "0.001\n", "volume");
  EXPECT_LE(std::abs(v.residual), 1e-12 * v.initial);
  EXPECT_NEAR(v.in_domain, v.initial, 1e-12 * v.initial);
  EXPECT_THAT(failure_of<ConfigError>(dir, still + volume + "1.0\n"),
              HasSubstr("diffusion: D dt / eps^2 = 7.11 is above 1/4 for the narrowest kernel, eps = diffusion.epsilon "
                        "x 0.025 (seed.spacing, the smallest particle spacing of the case)"));
}

TEST(RunCase, SteadyReleaseEndsWhenTheAveragedFieldSettles) {
  // A continuous jet (c = 1) and ambient fill (c = 0) into a uniform channel flow: after the
  // domain has been swept once (2 time units) the field is steady.
  TempDir dir;
  const std::string text = replace(replace(channel_case(2), "end = 3.0", "end = 20.0"), "[output]",
                                   "[average]\nstart = 2.5\nwindow = 10\nsteady_tolerance = 0.01\n[output]");
  const auto s = run_text(dir, text);
  EXPECT_TRUE(s.steady);
  EXPECT_LT(s.steady_time, 10.0);
  EXPECT_GT(s.steady_time, 2.5);
  EXPECT_GE(s.average_samples, 20u);
  EXPECT_LE(std::abs(s.residual), 1e-12 * s.injected);
  // The averaged field is in the last output, and is about 1 inside the jet.
  const auto last = dir.path() / "out" / fmt::format("field_{:06d}.vti", s.steps);
  const auto mean = io::read_vtk_grid<2>(last.string(), "mean_concentration", 1);
  EXPECT_NEAR(mean.values[mean.grid.linear_index({10, 5})], 1.0, 0.05);  // (1.0, 0.5): on the jet axis
  EXPECT_NEAR(mean.values[mean.grid.linear_index({10, 1})], 0.0, 0.05);  // (1.0, 0.1): ambient
}

TEST(RunCase, SteadyReferenceTracesEachNodeBackToItsPatch) {
  // In the uniform channel, the backward characteristic of a node is the horizontal line
  // through it: c = 1 where it meets the jet disc (|y - 0.5| < 0.2), 0 elsewhere. Nodes on
  // the disc's edge (y = 0.3, 0.7) may go either way by round-off and are not checked.
  TempDir dir;
  const std::string text = replace(replace(channel_case(2), "end = 3.0", "end = 0.1"), "particles = false",
                                   "particles = false\nsteady_reference = true");
  const auto s = run_text(dir, text);
  EXPECT_THAT(s.files, ::testing::Contains("reference.vti"));
  const auto ref = io::read_vtk_grid<2>((dir.path() / "out" / "reference.vti").string(), "reference_concentration", 1);
  for (std::size_t j = 0; j < 11; ++j)
    for (std::size_t i = 0; i < 21; ++i) {
      if (j == 3 || j == 7) continue;
      const double expected = j > 3 && j < 7 ? 1.0 : 0.0;
      EXPECT_EQ(ref.values[ref.grid.linear_index({i, j})], expected) << "node (" << i << ", " << j << ")";
    }
}

TEST(RunCase, SteadyReferenceNeedsAPatch) {
  TempDir dir;
  EXPECT_THAT(failure_of<ConfigError>(dir, "[case]\ndimension = 2\n[field]\nflow = \"uniform\"\nlower = [0, 0]\n"
                                           "upper = [1, 1]\nvelocity = [1, 0]\n[seed]\nspacing = 0.1\n"
                                           "[seed.concentration]\nvalue = 1\n[time]\ndt = 0.1\nend = 1\n"
                                           "[output]\nsteady_reference = true\n"),
              HasSubstr("output.steady_reference"));
}

TEST(RunCase, Float32StorageAndSortingKeepTheAnswer) {
  // The 3D channel on a sampled grid: float32 node values (rounded once) and particles sorted
  // by cell every 3 steps give the same tracer as the double, unsorted run, to round-off. The
  // speed, 0.9, is not a float32 value (0.9f is 2.4e-8 below it), so the float32 run does round.
  const std::string base = replace(replace(channel_case(3), "velocity = [1.0, 0, 0]",
                                           "velocity = [0.9, 0, 0]\nsample_shape = [21, 11, 11]"),
                                   "end = 3.0", "end = 1.0");
  auto field_of = [&](const std::string& text) {
    TempDir dir;
    const auto s = run_text(dir, text);
    const auto f = io::read_vtk_grid<3>((dir.path() / "out" / fmt::format("field_{:06d}.vti", s.steps)).string(),
                                        "concentration", 1);
    return std::make_pair(s, f.values);
  };
  const auto [s64, c64] = field_of(base);
  const auto [s32, c32] = field_of(replace(base, "sample_shape", "precision = \"float32\"\nsample_shape"));
  const auto [sorted, c_sorted] = field_of(replace(base, "end = 1.0", "end = 1.0\nsort_every = 3"));
  EXPECT_EQ(s32.particles, s64.particles);
  EXPECT_NEAR(s32.injected, s64.injected, 1e-6 * s64.injected);
  EXPECT_EQ(sorted.particles, s64.particles);
  EXPECT_NEAR(sorted.injected, s64.injected, 1e-12 * s64.injected);
  ASSERT_EQ(c32.size(), c64.size());
  double rounded = 0;
  for (std::size_t i = 0; i < c64.size(); ++i) {
    EXPECT_NEAR(c32[i], c64[i], 1e-5) << i;
    EXPECT_NEAR(c_sorted[i], c64[i], 1e-12) << i;
    rounded = std::max(rounded, std::abs(c32[i] - c64[i]));
  }
  EXPECT_GT(rounded, 0.0);  // the float32 values were used
}

// A shorter run into the folder of a longer one: the longer run's later snapshots, named as
// this run names its outputs, go (they would look like part of it); other files stay.
TEST(RunCase, RunIntoAnEarlierRunsFolderRemovesItsOtherOutputs) {
  TempDir dir;
  fs::create_directories(dir.path() / "out");
  dir.file("out/notes.txt", "mine");
  dir.file("out/field_000150.vti.bak", "mine too");
  const std::string every = replace(channel_case(2), "particles = false", "particles = false\nevery = 25");
  const auto longer = run_text(dir, every);
  EXPECT_TRUE(longer.removed.empty());
  ASSERT_TRUE(fs::exists(dir.path() / "out" / "field_000150.vti"));
  const auto shorter = run_text(dir, replace(every, "end = 3.0", "end = 1.0"));
  EXPECT_THAT(shorter.removed, ::testing::ElementsAre("field_000075.vti", "field_000100.vti", "field_000125.vti",
                                                      "field_000150.vti"));
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir.path() / "out")) left.push_back(e.path().filename().string());
  EXPECT_THAT(left, ::testing::UnorderedElementsAre("notes.txt", "field_000150.vti.bak", "field_000000.vti",
                                                    "field_000025.vti", "field_000050.vti", "field.pvd", "ledger.csv"));
}

// A run that fails after it has written outputs (here at its first step, after the step-0
// fields: an inflow velocity that would emit without end) takes them back.
TEST(RunCase, FailureMidRunLeavesNoOutput) {
  const std::string runaway = replace(replace(channel_case(2), "velocity = [1.0, 0]", "velocity = [1e300, 0]"),
                                      "particles = false", "every = 1");
  TempDir dir;
  const auto msg = failure_of<InputError>(dir, runaway);
  EXPECT_THAT(msg, HasSubstr("case.toml: step 1 (from t = 0): inflow[0]: the normal velocity at its point"));
  EXPECT_THAT(msg, HasSubstr("spacings of fluid into the domain in one step"));
  // Into a folder that exists: the files go, the folder and what was there before stay.
  TempDir kept;
  fs::create_directories(kept.path() / "out");
  kept.file("out/notes.txt", "mine");
  EXPECT_THROW(run_text(kept, runaway), InputError);
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(kept.path() / "out")) left.push_back(e.path().filename().string());
  EXPECT_THAT(left, ::testing::ElementsAre("notes.txt"));
}

// Combinations that cannot work, found before anything runs.
TEST(RunCase, ImpossibleSettingsAreRefusedBeforeTheRun) {
  TempDir a, b;
  EXPECT_THAT(failure_of<ConfigError>(a, small_swirl_case() + "\n[diffusion]\nmethod = \"random_walk\"\ndiffusivity = 1.7e308\n"),
              HasSubstr("diffusion.diffusivity: 1.7e+308 gives 2 D dt = inf"));
  EXPECT_THAT(failure_of<ConfigError>(b, small_swirl_case() + "\n[remesh]\nevery = 1\nspacing = 1e-6\n"),
              HasSubstr("remesh.spacing: 1e-06 gives about 1e+12 lattice nodes over the domain"));
  // An ambient face that the [[inflow]] patch fills entirely is named as the ambient face.
  TempDir d;
  EXPECT_THAT(failure_of<ConfigError>(d, replace(channel_case(2), "shape = \"disc\"", "shape = \"face\"")),
              HasSubstr("ambient.faces: xmin: the patch holds no emission point at spacing 0.05 (the patches "
                        "listed before it cover it)"));
}

TEST(RunCase, SyntheticPivDegradesASampledFlowAndSaysHow) {
  // The 2D channel sampled on 41 x 21 nodes, then measured: window, noise, every 2nd node,
  // 3% of the vectors lost. The run's log names each step; the holes filled move every
  // particle, those kept ("remove") take the particles that reach them into the ledger.
  const std::string base = replace(replace(channel_case(2), "velocity = [1.0, 0]",
                                           "velocity = [1.0, 0]\nsample_shape = [41, 21]\nwindow = 3\nnoise = 0.02\n"
                                           "stride = 2\nmissing = 0.03\ninvalid = \"fill\""),
                                   "end = 3.0", "end = 1.0");
  TempDir dir;
  const auto config = read_case_file(dir.file("case.toml", base));
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();  // the progress lines
  const auto filled = run_case(config, {(dir.path() / "f").string(), 0, false});
  (void)::testing::internal::GetCapturedStderr();
  const std::string log = ::testing::internal::GetCapturedStdout();
  EXPECT_THAT(log, HasSubstr("sampled uniform flow"));
  EXPECT_THAT(log, HasSubstr(" + window 3 + 0.02 noise at every 2nd node (the domain ends at the last kept node: "
                             "[0, 2] x [0, 1]) + 3% missing ("));
  EXPECT_THAT(log, HasSubstr("% drawn), filled: 21x11 uniform grid"));
  EXPECT_EQ(filled.invalid, 0.0);
  EXPECT_GT(filled.div_rel_rms, 1e-3);  // the exact flow has none
  EXPECT_LE(std::abs(filled.residual), 1e-12 * filled.injected);
  // 20% lost, so that the jet's strip (about 11 x 5 nodes by the end) holds some holes.
  const std::string remove = replace(base, "invalid = \"fill\"", "invalid = \"remove\"");
  const auto removed = run_text(dir, replace(remove, "missing = 0.03", "missing = 0.2"), "r");
  EXPECT_GT(removed.invalid, 0.0);
  EXPECT_LT(removed.particles, filled.particles);
  EXPECT_LE(std::abs(removed.residual), 1e-12 * removed.injected);
  EXPECT_THAT(failure_of<ConfigError>(dir, replace(base, "stride = 2", "stride = 30")),
              HasSubstr("field.stride: keep_every: a stride of 30 leaves 1 of the 21 nodes along y; expected at "
                        "least 2"));
}

TEST(RunCase, Float32NeedsAGriddedField) {
  TempDir dir;
  EXPECT_THAT(failure_of<ConfigError>(dir, replace(channel_case(2), "velocity = [1.0, 0]",
                                                   "velocity = [1.0, 0]\nprecision = \"float32\"")),
              HasSubstr("field.precision = \"float32\" is for gridded fields"));
}
