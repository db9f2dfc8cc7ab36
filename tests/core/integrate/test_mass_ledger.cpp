// The mass ledger (mass_ledger.hpp): compensated sums that keep what a naive sum loses, and a
// residual that is zero for consistent books and shows an unbooked change.
#include <gtest/gtest.h>

#include <random>

#include "partrans/core/integrate/mass_ledger.hpp"

using namespace partrans;

TEST(CompensatedSum, KeepsWhatANaiveSumLoses) {
  CompensatedSum s;
  double naive = 0;
  for (double x : {1e16, 1.0, -1e16, 1.0, 1e100, 1.0, -1e100}) {
    s.add(x);
    naive += x;
  }
  EXPECT_EQ(s.value(), 3.0);
  EXPECT_NE(naive, 3.0);
}

TEST(CompensatedSum, ManyTermsToRoundOff) {
  // 10^6 terms of 0.1 (not representable): the error stays at one rounding of the total.
  std::vector<double> v(1000000, 0.1);
  EXPECT_NEAR(compensated_total(v), 100000.0, 1e-10);
  double naive = 0;
  for (double x : v) naive += x;
  EXPECT_GT(std::abs(naive - 100000.0), 1e-7);  // the naive sum drifts
  // Order does not matter beyond round-off.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> w(10000);
  for (double& x : w) x = u(rng) * std::pow(10.0, 8 * u(rng));
  auto r = w;
  std::reverse(r.begin(), r.end());
  EXPECT_NEAR(compensated_total(w), compensated_total(r), 1e-16 * 1e8);
}

TEST(MassLedger, ResidualClosesForConsistentBooks) {
  MassLedger l;
  l.initial = 2.0;
  l.injected.add(0.3);
  l.injected.add(0.4);
  l.outflow.add(0.5);
  l.relax.add(-0.05);
  l.remesh.add(0.01);
  l.in_domain = 2.0 + 0.7 - 0.5 - 0.05 + 0.01;
  EXPECT_NEAR(l.residual(), 0.0, 1e-15);
  EXPECT_EQ(l.scale(), l.in_domain);
  // An unbooked change shows in the residual with its sign.
  l.in_domain -= 0.001;
  EXPECT_NEAR(l.residual(), 0.001, 1e-15);
  MassLedger out;
  out.outflow.add(-7);  // scale takes magnitudes
  EXPECT_EQ(out.scale(), 7.0);
}
