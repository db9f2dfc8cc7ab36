// Case-file reading: the valid keys, and one clear message for each kind of mistake.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "case_text.hpp"
#include "partrans/app/case_config.hpp"
#include "partrans/core/error.hpp"
#include "partrans/io/units.hpp"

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
  EXPECT_THAT(msg, HasSubstr("reconstruction.method: 'magic' is not one of: plain, rsf, mls1, mls2, relax, rsf+relax, mls1+relax, mls2+relax"));
}

TEST(CaseFile, MlsRefusesKernelsWithNegativeValuesAndBadConditioning) {
  auto msg = error_of(replace(small_swirl_case(), "method = \"rsf\"", "method = \"mls2\"\nkernel = \"m4prime\""));
  EXPECT_THAT(msg, HasSubstr("reconstruction.kernel: 'm4prime' takes negative values"));
  msg = error_of(replace(small_swirl_case(), "method = \"rsf\"", "method = \"mls1\"\nmls_conditioning = 2"));
  EXPECT_THAT(msg, HasSubstr("reconstruction.mls_conditioning: expected a number in (0, 1]"));
  TempDir dir;
  const auto c =
      read_case_file(dir.file("case.toml", replace(small_swirl_case(), "method = \"rsf\"", "method = \"mls2+relax\"")));
  EXPECT_EQ(c.reconstruction.method, Method::mls2_relax);
  EXPECT_DOUBLE_EQ(c.reconstruction.mls_conditioning, 1e-3);
}

TEST(CaseFile, ReconstructionDefaultsFollowTheMethod) {
  // No method: mls2 with the Gaussian (docs/accuracy.md); rsf without a kernel: M4.
  TempDir dir;
  const auto mls = read_case_file(dir.file("mls.toml", replace(small_swirl_case(), "method = \"rsf\"", "")));
  EXPECT_EQ(mls.reconstruction.method, Method::mls2);
  EXPECT_EQ(mls.reconstruction.kernel, KernelType::gaussian);
  EXPECT_DOUBLE_EQ(mls.reconstruction.epsilon, 1.5);
  const auto rsf = read_case_file(dir.file("rsf.toml", small_swirl_case()));
  EXPECT_EQ(rsf.reconstruction.kernel, KernelType::m4);
  const auto chosen = read_case_file(dir.file("chosen.toml", small_swirl_case()), {"reconstruction.method=mls1",
                                                                                 "reconstruction.kernel=wendland_c4"});
  EXPECT_EQ(chosen.reconstruction.kernel, KernelType::wendland_c4);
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

TEST(CaseFile, SyntheticPivKeysTheirDefaultsAndChecks) {
  TempDir dir;
  const auto plain = read_case_file(dir.file("plain.toml", small_swirl_case()));
  EXPECT_EQ(plain.field.window, 1u);
  EXPECT_EQ(plain.field.stride, 1u);
  EXPECT_EQ(plain.field.missing, 0.0);
  EXPECT_EQ(plain.field.invalid, partrans::app::InvalidNodes::error);
  const std::string sampled = replace(small_swirl_case(), "period = 1.5", "period = 1.5\nsample_shape = [33, 33]");
  const auto with_keys = [&](const std::string& keys) {
    return replace(sampled, "sample_shape = [33, 33]", "sample_shape = [33, 33]\n" + keys);
  };
  const auto c = read_case_file(dir.file(
      "piv.toml", with_keys("window = 4\nstride = 2\nmissing = 0.03\ninvalid = \"fill\"\nnoise_seed = 5")));
  EXPECT_EQ(c.field.window, 4u);
  EXPECT_EQ(c.field.stride, 2u);
  EXPECT_DOUBLE_EQ(c.field.missing, 0.03);
  EXPECT_EQ(c.field.invalid, partrans::app::InvalidNodes::fill);
  EXPECT_EQ(c.field.noise_seed, 5u);  // seeds the missing vectors without noise
  const auto with = [&](const std::string& keys) { return error_of(with_keys(keys)); };
  EXPECT_THAT(with("window = 0"), HasSubstr("field.window: expected a width of at least 1 grid spacing"));
  EXPECT_THAT(with("window = 1.5"), HasSubstr("field.window: expected a non-negative integer"));
  EXPECT_THAT(with("stride = 0"), HasSubstr("field.stride: expected an integer of at least 1"));
  EXPECT_THAT(with("missing = 0.6\ninvalid = \"fill\""),
              HasSubstr("field.missing: expected a fraction of the vectors in [0, 0.5], got 0.6"));
  EXPECT_THAT(with("missing = -0.1"), HasSubstr("field.missing: expected a fraction of the vectors in [0, 0.5]"));
  // Lost vectors are holes: field.invalid says what becomes of them, "error" refuses them.
  const std::string holes = "set field.invalid = \"fill\" (filled from their neighbours) or \"remove\"";
  EXPECT_THAT(with("missing = 0.02"), HasSubstr("field.missing: the lost vectors are nodes without data: " + holes));
  EXPECT_THAT(with("missing = 0.02\ninvalid = \"error\""), HasSubstr("field.missing: the lost vectors"));
  EXPECT_THAT(with("missing = 0.02\ninvalid = \"remove\"\nproject = true"),
              HasSubstr("field.project: not with missing and invalid = \"remove\""));
  EXPECT_EQ(with("missing = 0.02\ninvalid = \"remove\"\nnoise = 0.01"), "");  // the noise comes before the holes
  EXPECT_THAT(with("invalid = \"fill\""), HasSubstr("field.invalid: only for field.type = \"file\", or with missing"));
  EXPECT_THAT(with("noise_seed = 3"), HasSubstr("field.noise_seed: only with noise or missing"));
  // Only for gridded fields.
  for (const char* key : {"window = 2", "stride = 2", "missing = 0.01"})
    EXPECT_THAT(error_of(replace(small_swirl_case(), "period = 1.5", std::string("period = 1.5\n") + key)),
                HasSubstr(fmt::format("field.{}: a synthetic PIV measurement degrades a gridded field: give "
                                      "sample_shape",
                                      std::string(key).substr(0, std::string(key).find(' ')))));
  // A file's holes kept with "remove" have no velocity to average; lost vectors need invalid.
  const std::string from_file = replace(small_swirl_case(), "type = \"analytic\"\nflow = \"swirl\"\nperiod = 1.5",
                                        "type = \"file\"\nfile = \"u.vti\"");
  EXPECT_THAT(error_of(replace(from_file, "file = \"u.vti\"", "file = \"u.vti\"\ninvalid = \"remove\"\nwindow = 3")),
              HasSubstr("field.window: not with invalid = \"remove\": the field's holes have no velocity to average"));
  EXPECT_THAT(error_of(replace(from_file, "file = \"u.vti\"", "file = \"u.vti\"\nmissing = 0.01")),
              HasSubstr("field.missing: the lost vectors are nodes without data"));
  EXPECT_EQ(error_of(replace(from_file, "file = \"u.vti\"",
                             "file = \"u.vti\"\ninvalid = \"remove\"\nstride = 2\nmissing = 0.01")),
            "");
}

// diffusion.width: "uniform" by default, "volume" with epsilon as the ratio to V_p^(1/D);
// only with method = "pse", like epsilon.
TEST(CaseFile, PseWidthReadsWithPseOnly) {
  const std::string swirl = small_swirl_case();
  const std::string pse = swirl + "\n[diffusion]\nmethod = \"pse\"\ndiffusivity = 1e-4\n";
  TempDir dir;
  const auto c = read_case_file(dir.file("pse.toml", pse));
  EXPECT_EQ(c.diffusion.width, partrans::PseWidth::uniform);
  EXPECT_DOUBLE_EQ(c.diffusion.epsilon, 1.5);
  const auto v = read_case_file(dir.file("volume.toml", pse + "width = \"volume\"\nepsilon = 2\n"));
  EXPECT_EQ(v.diffusion.width, partrans::PseWidth::volume);
  EXPECT_DOUBLE_EQ(v.diffusion.epsilon, 2.0);
  EXPECT_THAT(error_of(pse + "width = \"variable\"\n"),
              HasSubstr("diffusion.width: 'variable' is not one of: uniform, volume"));
  EXPECT_THAT(error_of(swirl + "\n[diffusion]\nmethod = \"random_walk\"\ndiffusivity = 1e-4\nwidth = \"volume\"\n"),
              HasSubstr("diffusion.width: only with method = \"pse\""));
  // Kept but unused with method = "none", as the other keys.
  EXPECT_NO_THROW(
      read_case_file(dir.file("none.toml", swirl + "\n[diffusion]\nmethod = \"none\"\nwidth = \"volume\"\n")));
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

namespace {

/// The ConfigError of reading `path` with the one --set `setting` (empty when it reads).
std::string override_error(const std::string& path, const std::string& setting) {
  try {
    read_case_file(path, {setting});
  } catch (const ConfigError& e) {
    return e.what();
  }
  return {};
}

}  // namespace

TEST(CaseFile, CommandLineSettingsAreCheckedLikeTheFile) {
  TempDir dir;
  const auto path = dir.file("case.toml", small_swirl_case());
  auto message = [&](const std::string& setting) { return override_error(path, setting); };
  EXPECT_THAT(message("reconstruction.methd=rsf"), HasSubstr("unknown key 'methd' in [reconstruction]"));
  EXPECT_THAT(message("reconstruction.method=best"), HasSubstr("reconstruction.method"));
  EXPECT_THAT(message("reconstruction"), HasSubstr("--set reconstruction: expected KEY=VALUE"));
  EXPECT_THAT(message("time.dt.x=1"), HasSubstr("'dt' is not a table"));
  EXPECT_THAT(message("time..dt=1"), HasSubstr("empty part"));
}

TEST(CaseFile, CommandLineSettingsReachArraysOfTables) {
  TempDir dir;
  const auto patch = [](const char* face, const char* center, const char* size, int c) {
    return fmt::format("\n[[inflow]]\nface = \"{}\"\ncenter = {}\nsize = {}\nspacing = 0.05\nconcentration = {}\n", face,
                       center, size, c);
  };
  const std::string two_patches =
      small_swirl_case() + patch("xmin", "[0, 0.5]", "[0, 0.5]", 1) + patch("ymin", "[0.5, 0]", "[0.5, 0]", 0);
  const auto path = dir.file("case.toml", two_patches);
  const auto c = read_case_file(path, {"inflow[1].spacing=0.02", "inflow[0].concentration=0.5"});
  ASSERT_EQ(c.inflow.size(), 2u);
  EXPECT_DOUBLE_EQ(c.inflow[0].spacing, 0.05);
  EXPECT_DOUBLE_EQ(c.inflow[1].spacing, 0.02);
  EXPECT_DOUBLE_EQ(c.inflow[0].concentration, 0.5);
  auto message = [&](const std::string& setting) { return override_error(path, setting); };
  // Each message names the --set item, not the case file, since the key came from the command line.
  EXPECT_THAT(message("inflow.spacing=0.1"),
              HasSubstr("--set inflow.spacing=0.1: 'inflow' is an array of tables ([[inflow]]); address one of "
                        "them as inflow[0].spacing"));
  EXPECT_THAT(message("inflow[2].spacing=0.1"), HasSubstr("has 2 [[inflow]] table(s), so the index is 0 to 1; got 2"));
  EXPECT_THAT(message("time[0].dt=0.1"), HasSubstr("'time' is not an array of tables"));
  EXPECT_THAT(message("inflow[0]=1"), HasSubstr("'inflow[0]' is a whole table"));
  EXPECT_THAT(message("inflow[0].spacng=0.1"), HasSubstr("unknown key 'spacng'"));
}

namespace {

/// Every name of `table` set through `--set key=name` on the small swirl case reads as its
/// value (`member` picks it from the CaseConfig), and a name outside the table is refused
/// with the key and exactly the table's names.
template <class T, std::size_t N, class Member>
void expect_every_choice_reads(const std::array<partrans::Choice<T>, N>& table, const std::string& key,
                               Member member, const std::vector<std::string>& extra = {}) {
  TempDir dir;
  const auto path = dir.file("case.toml", small_swirl_case());
  for (const auto& choice : table) {
    SCOPED_TRACE(key + "=" + std::string(choice.name));
    std::vector<std::string> settings = extra;
    settings.push_back(key + "=\"" + std::string(choice.name) + "\"");
    const auto c = read_case_file(path, settings);
    EXPECT_TRUE(member(c) == choice.value);
  }
  std::vector<std::string> settings = extra;
  settings.push_back(key + "=\"not-a-choice\"");
  try {
    read_case_file(path, settings);
    ADD_FAILURE() << key << ": a name outside the table was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(key + ": 'not-a-choice' is not one of: " + partrans::choice_names(table)));
  }
}

}  // namespace

TEST(CaseFile, EveryNameOfEveryChoiceTableReadsAsItsValue) {
  using partrans::app::CaseConfig;
  using namespace partrans::app;
  expect_every_choice_reads(partrans::kernel_choices, "reconstruction.kernel",
                            [](const CaseConfig& c) { return c.reconstruction.kernel; });
  expect_every_choice_reads(partrans::method_choices, "reconstruction.method",
                            [](const CaseConfig& c) { return c.reconstruction.method; });
  expect_every_choice_reads(partrans::time_scheme_choices, "time.scheme", [](const CaseConfig& c) { return c.time.scheme; });
  expect_every_choice_reads(partrans::interpolation_choices, "field.interpolation",
                            [](const CaseConfig& c) { return c.field.interpolation; });
  expect_every_choice_reads(precision_choices, "field.precision", [](const CaseConfig& c) { return c.field.precision; });
  expect_every_choice_reads(partrans::diffusion_choices, "diffusion.method",
                            [](const CaseConfig& c) { return c.diffusion.method; }, {"diffusion.diffusivity=1e-4"});
  expect_every_choice_reads(partrans::pse_width_choices, "diffusion.width",
                            [](const CaseConfig& c) { return c.diffusion.width; },
                            {"diffusion.method=\"pse\"", "diffusion.diffusivity=1e-4"});
  {  // the gaussian takes sigma, the others the case's radius
    TempDir dir;
    const auto path = dir.file("case.toml", replace(small_swirl_case(), "radius = 0.15", "sigma = 0.15"));
    EXPECT_EQ(read_case_file(path, {"seed.concentration.profile=gaussian"}).seed.concentration.profile,
              partrans::ProfileShape::gaussian);
    const auto others = dir.file("others.toml", small_swirl_case());
    for (const auto& choice : partrans::profile_choices) {
      if (choice.value == partrans::ProfileShape::gaussian) continue;
      const auto c = read_case_file(others, {"seed.concentration.profile=" + std::string(choice.name)});
      EXPECT_EQ(c.seed.concentration.profile, choice.value);
    }
    EXPECT_THAT(error_of(replace(small_swirl_case(), "\"cosine_bell\"", "\"bump\"")),
                HasSubstr("seed.concentration.profile: 'bump' is not one of: " + partrans::choice_names(partrans::profile_choices)));
  }
  // The rsf volumes only with an rsf method (the case's is rsf).
  expect_every_choice_reads(partrans::volume_source_choices, "reconstruction.volumes",
                            [](const CaseConfig& c) { return c.reconstruction.volumes; });
}

TEST(CaseFile, EveryFlowAndFieldSourceNameReads) {
  using namespace partrans::app;
  TempDir dir;
  // Each flow with the parameters it needs, in its dimension.
  const std::map<AnalyticFlow, std::string> fields = {
      {AnalyticFlow::rotation, "flow = \"rotation\"\nomega = 1\nlower = [0, 0]\nupper = [1, 1]"},
      {AnalyticFlow::uniform, "flow = \"uniform\"\nvelocity = [1, 0]\nlower = [0, 0]\nupper = [1, 1]"},
      {AnalyticFlow::expansion, "flow = \"expansion\"\nalpha = 0.1\nlower = [0, 0]\nupper = [1, 1]"},
      {AnalyticFlow::swirl, "flow = \"swirl\"\nperiod = 1.5"},
      {AnalyticFlow::deformation, "flow = \"deformation\"\nperiod = 3"},
      {AnalyticFlow::abc, "flow = \"abc\""}};
  ASSERT_EQ(fields.size(), flow_choices.size());
  for (const auto& choice : flow_choices) {
    SCOPED_TRACE(std::string(choice.name));
    const int d = flow_dimension(choice.value) ? flow_dimension(choice.value) : 2;
    std::string text = "[case]\ndimension = " + std::to_string(d) + "\n[field]\ntype = \"analytic\"\n" +
                       fields.at(choice.value) +
                       "\n[seed]\nspacing = 0.5\n[seed.concentration]\nvalue = 1\n[time]\ndt = 0.1\nend = 1\n";
    const auto c = read_case_file(dir.file("flow.toml", text));
    EXPECT_EQ(c.field.flow, choice.value);
    EXPECT_EQ(c.field.type, FieldSource::analytic);
  }
  EXPECT_THAT(error_of(replace(small_swirl_case(), "flow = \"swirl\"", "flow = \"vortex\"")),
              HasSubstr("field.flow: 'vortex' is not one of: " + partrans::choice_names(flow_choices)));
}

TEST(CaseFile, EveryFaceAndPatchShapeNameReads) {
  using namespace partrans::app;
  TempDir dir;
  for (std::size_t k = 0; k < face_choices.size(); ++k) {
    const auto& face = face_choices[k];
    SCOPED_TRACE(std::string(face.name));
    const bool in_2d = face.value.axis < 2;
    const std::string dims = in_2d ? "2" : "3";
    const std::string box = in_2d ? "lower = [0, 0]\nupper = [1, 1]\nvelocity = [1, 1]"
                                  : "lower = [0, 0, 0]\nupper = [1, 1, 1]\nvelocity = [1, 1, 1]";
    for (const auto& shape : partrans::patch_shape_choices) {
      const std::string point = in_2d ? "[0.5, 0.5]" : "[0.5, 0.5, 0.5]";
      const std::string extra = shape.value == partrans::PatchShape::rectangle ? "center = " + point + "\nsize = " + point
                                : shape.value == partrans::PatchShape::disc     ? "center = " + point + "\nradius = 0.2"
                                                                                : "";
      const std::string text = "[case]\ndimension = " + dims + "\n[field]\ntype = \"analytic\"\nflow = \"uniform\"\n" + box +
                               "\n[[inflow]]\nface = \"" + std::string(face.name) + "\"\nshape = \"" +
                               std::string(shape.name) + "\"\n" + extra +
                               "\nconcentration = 1\nspacing = 0.1\n[ambient]\nfaces = [\"" + std::string(face.name) +
                               "\"]\nspacing = 0.1\n[time]\ndt = 0.1\nend = 1\n[reconstruction]\nshape = " +
                               (in_2d ? "[5, 5]" : "[5, 5, 5]") + "\n";
      const auto c = read_case_file(dir.file("faces.toml", text));
      ASSERT_EQ(c.inflow.size(), 1u);
      EXPECT_EQ(c.inflow[0].face, face.value);
      EXPECT_EQ(c.inflow[0].shape, shape.value);
      ASSERT_EQ(c.ambient_faces.size(), 1u);
      EXPECT_EQ(c.ambient_faces[0], face.value);
    }
  }
}

TEST(CaseFile, EveryChoiceNameIsDocumented) {
  // docs/case-file.md is the user's reference: each name a table accepts appears in it.
  std::ifstream in(std::string(PARTRANS_SOURCE_DIR) + "/docs/case-file.md");
  ASSERT_TRUE(in) << "docs/case-file.md not found";
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto expect_documented = [&](const auto& table) {
    for (const auto& c : table) EXPECT_NE(doc.find(std::string(c.name)), std::string::npos) << c.name;
  };
  using namespace partrans::app;
  expect_documented(partrans::kernel_choices);
  expect_documented(partrans::method_choices);
  expect_documented(partrans::time_scheme_choices);
  expect_documented(partrans::interpolation_choices);
  expect_documented(partrans::diffusion_choices);
  expect_documented(partrans::pse_width_choices);
  expect_documented(partrans::volume_source_choices);
  expect_documented(partrans::profile_choices);
  expect_documented(partrans::patch_shape_choices);
  expect_documented(field_source_choices);
  expect_documented(flow_choices);
  expect_documented(precision_choices);
  expect_documented(invalid_choices);
  expect_documented(face_choices);
}

TEST(CaseFile, EveryTimeUnitOfTheUnitTableIsACaseTimeUnit) {
  // The case file and the readers take their time units from one table (units.hpp): each of
  // its units other than PIV frames is a valid case.time_unit.
  TempDir dir;
  const auto path = dir.file("case.toml", replace(small_swirl_case(), "dimension = 2", "dimension = 2\nlength_unit = \"m\"\ntime_unit = \"s\""));
  std::size_t tried = 0;
  for (const auto& unit : partrans::io::time_units()) {
    if (unit.frame) continue;
    SCOPED_TRACE(std::string(unit.name));
    EXPECT_EQ(read_case_file(path, {"case.time_unit=\"" + std::string(unit.name) + "\""}).time_unit, unit.name);
    ++tried;
  }
  EXPECT_GE(tried, 10u);  // s, ms, us, µs, ns, min, h and their long names at least
  EXPECT_THAT(error_of(replace(small_swirl_case(), "dimension = 2", "dimension = 2\nlength_unit = \"m\"\ntime_unit = \"fortnight\"")),
              HasSubstr("case.time_unit: 'fortnight' is not a time unit"));
}
