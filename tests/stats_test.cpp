// The test statistics themselves (tests/stats.h): the chi-square p-value against tabulated
// quantiles, and Pearson's test with pooled small cells, which must fail a pool it cannot test
// on its own rather than drop it.
#include "stats.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>

namespace paprsek {
namespace {

TEST(ChiSquare, PValueMatchesTabulatedQuantiles) {
  // Upper 5 % and 0.1 % points of chi-square (Abramowitz & Stegun, table 26.8).
  EXPECT_NEAR(test::chiSquarePValue(3.841459, 1), 0.05, 1e-6);
  EXPECT_NEAR(test::chiSquarePValue(18.307038, 10), 0.05, 1e-6);
  EXPECT_NEAR(test::chiSquarePValue(29.588298, 10), 0.001, 1e-7);
  EXPECT_NEAR(test::chiSquarePValue(124.342113, 100), 0.05, 1e-6);
  EXPECT_NEAR(test::sidak(0.01, 1), 0.01, 1e-15);
  EXPECT_NEAR(1 - std::pow(1 - test::sidak(0.01, 7), 7), 0.01, 1e-12);
}

// Samples piling up in cells of tiny expectation: the pool of those cells expects 1 and holds
// 25. Too small to test alone, it is merged with the smallest tested cell (and the earlier
// helper, which dropped a small pool holding up to 25 observations, passed this).
TEST(ChiSquare, FailsSamplesPiledIntoASmallPool) {
  std::vector<double> expected = {10, 10, 10, 10, 10, 0.25, 0.25, 0.25, 0.25};
  std::vector<double> observed = {5, 5, 5, 5, 6, 7, 6, 6, 6};
  const test::ChiSquareResult r = test::chiSquareTest(observed, expected);
  EXPECT_LT(r.pValue, 1e-6) << r.report;
  EXPECT_EQ(r.dof, 4) << r.report;  // four big cells and the pool merged with the fifth
}

TEST(ChiSquare, FailsSamplesWhereThePdfIsZero) {
  const test::ChiSquareResult r = test::chiSquareTest({10, 9, 1}, {10, 10, 0});
  EXPECT_EQ(r.pValue, 0.0) << r.report;
}

// Multinomial samples of the very distribution tested, with many small cells: the test passes
// (fixed seed; a false alarm at this threshold has probability 1e-3). The ten small cells
// expect 3.7 together, so the pool is merged with a large cell.
TEST(ChiSquare, PassesSamplesOfTheExpectedDistribution) {
  std::vector<double> pmf;
  for (int i = 0; i < 40; ++i) pmf.push_back(i < 30 ? 1.0 : 1e-4 * (i - 29));
  double total = 0;
  for (double p : pmf) total += p;
  const int n = 20000;
  std::mt19937_64 gen(12345);
  std::vector<double> observed(pmf.size(), 0.0), expected(pmf.size());
  for (int s = 0; s < n; ++s) {
    double u = double(gen() >> 11) * 0x1p-53 * total;
    size_t k = 0;
    while (k + 1 < pmf.size() && u >= pmf[k]) u -= pmf[k++];
    observed[k] += 1;
  }
  for (size_t i = 0; i < pmf.size(); ++i) expected[i] = n * pmf[i] / total;
  const test::ChiSquareResult r = test::chiSquareTest(observed, expected);
  EXPECT_GT(r.pValue, 1e-3) << r.report;
  EXPECT_GE(r.dof, 28) << r.report;
}

}  // namespace
}  // namespace paprsek
