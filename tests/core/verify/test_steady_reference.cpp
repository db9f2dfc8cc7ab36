// Backward characteristics (steady_reference.hpp): exact on a uniform flow.
#include <gtest/gtest.h>

#include "partrans/core/verify/analytic_flows.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/verify/steady_reference.hpp"

using namespace partrans;

TEST(BackwardCharacteristics, ExactOnAUniformFlow) {
  // Flow (1, 0.25) through [0,2] x [0,1]: a point (x, y) came in through x = 0 at
  // y0 = y - 0.25 x, or through y = 0 when that is negative.
  const Box<2> box{{0, 0}, {2, 1}};
  const UniformFlow<2> flow(box, {1.0, 0.25});
  InflowPatch<2> jet;
  jet.axis = 0;
  jet.shape = PatchShape::rectangle;
  jet.center = {0, 0.5};
  jet.size = {0, 0.2};
  jet.concentration = 1.0;
  InflowPatch<2> bottom;
  bottom.axis = 1;
  bottom.concentration = 0.5;
  const Grid<2> grid = Grid<2>::uniform(box, {41, 21});
  const auto c = backward_characteristics<2>(flow, {jet, bottom}, GridTargets<2>{grid}, 0.01, 10.0, -1.0);
  for (std::size_t k = 0; k < grid.node_count(); ++k) {
    const auto x = grid.node(k);
    const double y0 = x[1] - 0.25 * x[0];
    double expected = y0 < 0 ? 0.5 : (std::abs(y0 - 0.5) <= 0.1 ? 1.0 : -1.0);  // -1: the x = 0 face outside the jet
    if (std::abs(std::abs(y0 - 0.5) - 0.1) < 1e-9 || std::abs(y0) < 1e-9) continue;  // exactly on an edge
    EXPECT_EQ(c[k], expected) << x[0] << ", " << x[1];
  }
}
