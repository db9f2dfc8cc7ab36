// The jet-in-crossflow example (examples/04_jet_in_crossflow) on its shipped OpenFOAM field:
// the tracer injected through the exit is the jet's flux, and the case reads as documented.
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "partrans/app/case_config.hpp"
#include "partrans/app/run_case.hpp"
#include "case_text.hpp"

using namespace partrans::app;
using partrans::testing::TempDir;

namespace {
const std::string kCase = std::string(PARTRANS_SOURCE_DIR) + "/examples/04_jet_in_crossflow/jet.toml";
}

TEST(JetExample, InjectsTheJetFluxThroughTheExit) {
  // OpenFOAM's exit: side D = 1, bulk velocity 4, c = 1, so 4 units of tracer per unit time.
  // The sampled exit velocity is bilinear between the nodes; the patch covers all of it, so
  // its flux is 4 (the trapezoidal rule on the nodes). A particle leaves an emission point
  // when half of it has entered, so the injected account is 4 t within half a particle per
  // point (16 x 16 points of (1/12)^3): 1.2 % at t = 1.6. (That the flux is followed within
  // 0.1 % over long runs is tested in tests/core/test_inflow.cpp.)
  TempDir dir;
  const CaseConfig c = read_case_file(kCase, {"time.end=1.6", "average.start=0.8", "output.fields=false",
                                              "diffusion.method=none"});
  const RunSummary s = run_case(c, {(dir.path() / "out").string(), 0, true, nullptr});
  const double half_particle_per_point = 0.5 * 256 * std::pow(1.0 / 12, 3);
  EXPECT_NEAR(s.injected, 4.0 * 1.6, half_particle_per_point);
  EXPECT_LE(std::abs(s.residual), 1e-12 * s.injected);
  EXPECT_EQ(s.outflow, 0.0);  // nothing reaches a face in 1.6 time units but through the exit
}
