#include <gtest/gtest.h>
#include "partrans/core/analytic_flows.hpp"
#include "partrans/core/grid_field.hpp"
#include "partrans/core/transport.hpp"
#include "partrans/core/profiles.hpp"
using namespace partrans;
TEST(Smoke, Compiles) {
  Swirl f(1.5);
  ParticleStore<2> ps;
  Profile<2> prof{ProfileShape::cosine_bell, {0.5, 0.75}, 0.15, 1};
  seed_lattice<2>(ps, f.domain(), 0.02, prof);
  Transport<2> tr(f, ps, {});
  for (int i = 0; i < 10; ++i) tr.step(i * 0.01, 0.01);
  EXPECT_NEAR(tr.ledger().residual(), 0, 1e-12);
  Grid<2> g = Grid<2>::uniform(f.domain(), {33, 33});
  GridVelocityField<2> gf(g, sample_on_grid<2>(f, g, {0.0}), Interpolation::cubic);
  Transport<2> tr2(gf, ps, {});
  tr2.step(0, 0.01);
  ReconstructionOptions ro; ro.epsilon = 0.03; ro.method = Method::rsf;
  auto r = reconstruct<2>(tr.particles(), GridTargets<2>{g}, ro);
  EXPECT_EQ(r.concentration.size(), g.node_count());
}
