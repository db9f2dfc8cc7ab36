// Case-file reading: the valid keys, and one clear message for each kind of mistake.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "case_text.hpp"
#include "partrans/app/case_config.hpp"
#include "partrans/core/error.hpp"

using partrans::ConfigError;
using partrans::DiffusionMethod;
using partrans::KernelType;
using partrans::Method;
using partrans::ProfileShape;
using partrans::TimeScheme;
using partrans::app::AnalyticFlow;
using partrans::app::read_case_file;
using partrans::testing::replace;
using partrans::testing::small_swirl_case;
using partrans::testing::TempDir;
using ::testing::HasSubstr;

namespace {

/// The message of the ConfigError that reading `text` raises ("" if none).
std::string error_of(const std::string& text) {
  TempDir dir;
  const auto path = dir.file("case.toml", text);
  try {
    read_case_file(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CaseFile, ReadsTheValidCase) {
  TempDir dir;
  const auto c = read_case_file(dir.file("case.toml", small_swirl_case()));
  EXPECT_EQ(c.dimension, 2);
  EXPECT_EQ(c.field.flow, AnalyticFlow::swirl);
  EXPECT_DOUBLE_EQ(c.field.period, 1.5);
  EXPECT_DOUBLE_EQ(c.seed.spacing, 0.025);
  EXPECT_EQ(c.seed.concentration.profile, ProfileShape::cosine_bell);
  EXPECT_EQ(c.reconstruction.method, Method::rsf);
  EXPECT_EQ(c.reconstruction.kernel, KernelType::m4);  // default
  EXPECT_DOUBLE_EQ(c.reconstruction.epsilon, 1.5);
  EXPECT_EQ(c.time.scheme, TimeScheme::rk4);
  EXPECT_EQ(c.output.every, 5u);
}

TEST(CaseFile, UnknownKeyListsTheValidOnesAndSuggests) {
  const auto msg = error_of(replace(small_swirl_case(), "method = \"rsf\"", "methd = \"rsf\""));
  EXPECT_THAT(msg, HasSubstr("case.toml:"));
  EXPECT_THAT(msg, HasSubstr("unknown key 'methd' in [reconstruction]"));
  EXPECT_THAT(msg, HasSubstr("did you mean 'method'?"));
  EXPECT_THAT(msg, HasSubstr("valid keys: method, relax_factor, kernel, epsilon"));
}

TEST(CaseFile, UnknownKeyNamesItsLine) {
  const auto msg = error_of(replace(small_swirl_case(), "dt = 0.01", "dt = 0.01\nstep = 3"));
  EXPECT_THAT(msg, HasSubstr("case.toml:20:"));
  EXPECT_THAT(msg, HasSubstr("unknown key 'step' in [time]"));
}

TEST(CaseFile, WrongTypeSaysWhatWasExpected) {
  const auto msg = error_of(replace(small_swirl_case(), "dt = 0.01", "dt = \"small\""));
  EXPECT_THAT(msg, HasSubstr("time.dt: expected a number, got the string \"small\""));
  EXPECT_THAT(msg, HasSubstr("case.toml:19:"));
}

// TOML's nan and inf are numbers to the parser but no key of a case takes them; nor does a run
// of more than 10^9 steps (whose step list would not fit in memory), in one or as a
// quotient.
TEST(CaseFile, NonFiniteNumbersAndEndlessRunsAreRefused) {
  EXPECT_THAT(error_of(replace(small_swirl_case(), "dt = 0.01", "dt = nan")),
              HasSubstr("time.dt: expected a finite number, got the number nan"));
  EXPECT_THAT(error_of(replace(small_swirl_case(), "end = 0.1", "end = inf")),
              HasSubstr("time.end: expected a finite number, got the number inf"));
  EXPECT_THAT(error_of(replace(small_swirl_case(), "center = [0.5, 0.75]", "center = [0.5, -inf]")),
              HasSubstr("seed.concentration.center: expected finite numbers, got -inf as element 2"));
  EXPECT_THAT(error_of(replace(small_swirl_case(), "end = 0.1", "end = 1e300")),
              HasSubstr("time.dt: the run from 0 to 1e+300 would take 1e+302 steps of 0.01; at most 1e9 are allowed"));
}

// Each of these names the key at fault (each was once accepted, or blamed on another key).
TEST(CaseFile, EachMistakeNamesItsKey) {
  const std::string swirl = small_swirl_case();
  EXPECT_THAT(error_of(replace(swirl, "spacing = 0.025", "spacing = 0.025\nlower = [0.5, 0.5]\nupper = [0.4, 0.9]")),
              HasSubstr("seed.upper: expected upper > lower on every axis"));
  EXPECT_THAT(error_of(swirl + "\n[reconstruction2]\n"), HasSubstr("unknown key 'reconstruction2'"));
  EXPECT_THAT(error_of(replace(swirl, "method = \"rsf\"", "method = \"rsf\"\nlower = [0.2, 0.2]\nupper = [0.2, 0.8]")),
              HasSubstr("reconstruction.upper: expected upper > lower on every axis"));
  EXPECT_THAT(error_of(replace(swirl, "dimension = 2", "dimension = 2\nlength_unit = \"m\"\ntime_unit = \"fortnight\"")),
              HasSubstr("case.time_unit: 'fortnight' is not a time unit"));
  EXPECT_THAT(error_of(replace(swirl, "period = 1.5", "period = 1.5\nsample_shape = [9, 9]\nsample_snapshots = 0")),
              HasSubstr("field.sample_snapshots: expected at least 1 snapshot"));
  EXPECT_THAT(error_of(replace(swirl, "period = 1.5", "period = 1.5\nsample_snapshots = 3")),
              HasSubstr("field.sample_snapshots: only with sample_shape"));
  const std::string from_file = replace(swirl, "type = \"analytic\"\nflow = \"swirl\"\nperiod = 1.5", "type = \"file\"\nfile = \"\"");
  EXPECT_THAT(error_of(from_file), HasSubstr("field.file: expected a file name, got an empty string"));
  EXPECT_THAT(error_of(replace(from_file, "file = \"\"", "file = \"u.vec\"\npixel_size = 0\nframe_interval = 1")),
              HasSubstr("field.pixel_size: expected a positive number, got 0"));
  EXPECT_THAT(error_of(replace(from_file, "file = \"\"", "file = \"u.vec\"\npixel_size = 0.1")),
              HasSubstr("field.frame_interval: give both pixel_size and frame_interval"));
}

TEST(CaseFile, WrongArrayLength) {
  const auto msg = error_of(replace(small_swirl_case(), "center = [0.5, 0.75]", "center = [0.5, 0.75, 0.1]"));
  EXPECT_THAT(msg, HasSubstr("seed.concentration.center: expected an array of 2 numbers"));
}

TEST(CaseFile, UnknownChoiceListsTheOptions) {
  const auto msg = error_of(replace(small_swirl_case(), "method = \"rsf\"", "method = \"magic\""));
  EXPECT_THAT(msg, HasSubstr("reconstruction.method: 'magic' is not one of: plain, rsf, relax, rsf+relax"));
}

TEST(CaseFile, MalformedTomlNamesTheLine) {
  const auto msg = error_of(replace(small_swirl_case(), "dt = 0.01", "dt = = 0.01"));
  EXPECT_THAT(msg, HasSubstr("case.toml:19:"));
  EXPECT_THAT(msg, HasSubstr("not valid TOML"));
}

TEST(CaseFile, MissingFileIsAnError) {
  try {
    read_case_file("/nonexistent/case.toml");
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/case.toml: cannot read the case file"));
  }
}

TEST(CaseFile, FlowOfTheWrongDimension) {
  const auto msg = error_of(replace(small_swirl_case(), "dimension = 2", "dimension = 3"));
  EXPECT_THAT(msg, HasSubstr("the swirl flow is 2D but case.dimension is 3"));
}

TEST(CaseFile, ParameterOfAnotherFlowIsRejected) {
  const auto msg = error_of(replace(small_swirl_case(), "period = 1.5", "period = 1.5\nomega = 2.0"));
  EXPECT_THAT(msg, HasSubstr("field.omega: not a parameter of the swirl flow"));
}

TEST(CaseFile, ConcentrationNeedsExactlyOneSource) {
  const auto msg = error_of(replace(small_swirl_case(), "profile = \"cosine_bell\"", "profile = \"cosine_bell\"\nvalue = 1.0"));
  EXPECT_THAT(msg, HasSubstr("expected exactly one of value, profile, expression, file"));
}

TEST(CaseFile, RelaxFactorRange) {
  const auto msg = error_of(replace(small_swirl_case(), "method = \"rsf\"", "method = \"relax\"\nrelax_factor = 1.5"));
  EXPECT_THAT(msg, HasSubstr("reconstruction.relax_factor: expected a number in [0, 1]"));
}

TEST(CaseFile, NegativeSpacing) {
  const auto msg = error_of(replace(small_swirl_case(), "spacing = 0.025", "spacing = -0.025"));
  EXPECT_THAT(msg, HasSubstr("seed.spacing: expected a positive number, got -0.025"));
}

TEST(CaseFile, OutputTimeOutsideTheRun) {
  const auto msg = error_of(replace(small_swirl_case(), "every = 5", "times = [0.5]"));
  EXPECT_THAT(msg, HasSubstr("output time 0.5 lies outside [start, end] = [0, 0.1]"));
}

TEST(CaseFile, VtkFieldNeedsAFile) {
  const auto msg = error_of(replace(small_swirl_case(), "type = \"analytic\"\nflow = \"swirl\"\nperiod = 1.5",
                                    "type = \"vtk\""));
  EXPECT_THAT(msg, HasSubstr("give either 'file' or 'files' (a series of snapshots)"));
}

TEST(CaseFile, NoiseAndProjectionNeedAGriddedField) {
  EXPECT_THAT(error_of(replace(small_swirl_case(), "period = 1.5", "period = 1.5\nnoise = 0.05")),
              HasSubstr("field.noise: noise is added to a gridded field: give sample_shape"));
  EXPECT_THAT(error_of(replace(small_swirl_case(), "period = 1.5", "period = 1.5\nproject = true")),
              HasSubstr("field.project: the projection works on a gridded field"));
  EXPECT_THAT(error_of(replace(small_swirl_case(), "period = 1.5", "period = 1.5\ngradient_mode = 3")),
              HasSubstr("field.gradient_mode: only with gradient_amplitude"));
}

TEST(CaseFile, RemeshNeedsAStepCount) {
  EXPECT_THAT(error_of(small_swirl_case() + "\n[remesh]\nevery = 0\n"),
              HasSubstr("remesh.every: expected a number of steps of at least 1"));
  TempDir dir;
  const auto c = read_case_file(dir.file("case.toml", small_swirl_case() + "\n[remesh]\nevery = 4\n"));
  EXPECT_EQ(c.remesh.every, 4u);
  EXPECT_DOUBLE_EQ(c.remesh.spacing, 0.025);  // the seed spacing
}

TEST(CaseFile, AmbientFillNeedsItsFaces) {
  EXPECT_THAT(error_of(small_swirl_case() + "\n[ambient]\nconcentration = 0.5\n"),
              HasSubstr("ambient.faces: missing: expected the faces to fill, some of: xmin, xmax, ymin, ymax"));
  EXPECT_THAT(error_of(small_swirl_case() + "\n[ambient]\nfaces = []\n"), HasSubstr("ambient.faces: expected at least one of"));
  EXPECT_THAT(error_of(small_swirl_case() + "\n[ambient]\nfaces = [\"zmin\"]\n"), HasSubstr("'zmin' is not a face"));
}

TEST(CaseFile, FilePatternsExpandToASortedSeries) {
  TempDir dir;
  for (const char* name : {"piv_0002.vec", "piv_0001.vec", "piv_0010.vec", "other.vec"}) dir.file(name, "x");
  const std::string base = replace(small_swirl_case(), "type = \"analytic\"\nflow = \"swirl\"\nperiod = 1.5",
                                   "type = \"file\"\nfiles = [\"piv_*.vec\"]\ntimes = [0, 1, 2]");
  const auto c = read_case_file(dir.file("case.toml", base));
  ASSERT_EQ(c.field.files.size(), 3u);
  EXPECT_THAT(c.field.files[0], ::testing::EndsWith("piv_0001.vec"));
  EXPECT_THAT(c.field.files[2], ::testing::EndsWith("piv_0010.vec"));
  EXPECT_THAT(error_of(replace(base, "piv_*.vec", "nothing_*.vec")), HasSubstr("no file matches the pattern 'nothing_*.vec'"));
  // The case file named without a folder, from the folder it is in.
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  const auto here = read_case_file("case.toml");
  std::filesystem::current_path(cwd);
  ASSERT_EQ(here.field.files.size(), 3u);
  EXPECT_EQ(here.field.files[0], "piv_0001.vec");
}

TEST(CaseFile, CommandLineSettingsReplaceAndAddKeys) {
  TempDir dir;
  const auto path = dir.file("case.toml", small_swirl_case());
  const auto c = read_case_file(path, {"reconstruction.method=rsf+relax", "reconstruction.epsilon=2",
                                       "diffusion.method=\"random_walk\"", "diffusion.diffusivity=1e-4",
                                       "output.particles=false"});
  EXPECT_EQ(c.reconstruction.method, Method::rsf_relax);  // a bare word is a string
  EXPECT_DOUBLE_EQ(c.reconstruction.epsilon, 2.0);
  EXPECT_EQ(c.diffusion.method, DiffusionMethod::random_walk);    // a table the file did not have
  EXPECT_DOUBLE_EQ(c.diffusion.diffusivity, 1e-4);
  EXPECT_FALSE(c.output.particles);
}

TEST(CaseFile, CommandLineSettingsAreCheckedLikeTheFile) {
  TempDir dir;
  const auto path = dir.file("case.toml", small_swirl_case());
  auto message = [&](const std::string& setting) {
    try {
      read_case_file(path, {setting});
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(message("reconstruction.methd=rsf"), HasSubstr("unknown key 'methd' in [reconstruction]"));
  EXPECT_THAT(message("reconstruction.method=best"), HasSubstr("reconstruction.method"));
  EXPECT_THAT(message("reconstruction"), HasSubstr("--set reconstruction: expected KEY=VALUE"));
  EXPECT_THAT(message("time.dt.x=1"), HasSubstr("'dt' is not a table"));
  EXPECT_THAT(message("time..dt=1"), HasSubstr("empty part"));
}
