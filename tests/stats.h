// Statistics for the tests: Welford running moments, the chi-square survival function, and a
// Pearson chi-square goodness-of-fit test that pools small expected cells (as Mitsuba's and
// Nori's harnesses do) and reports its table when it fails.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace paprsek::test {

struct RunningStats {
  double n = 0, mean = 0, m2 = 0;
  void add(double x) {
    n += 1;
    const double d = x - mean;
    mean += d / n;
    m2 += d * (x - mean);
  }
  double variance() const { return n > 1 ? m2 / (n - 1) : 0.0; }
  double standardError() const { return n > 0 ? std::sqrt(variance() / n) : 0.0; }
};

/// Regularised lower incomplete gamma P(a, x) by its series / continued fraction (the standard
/// expansions, e.g. Abramowitz & Stegun 6.5.29 and 6.5.31).
inline double gammaP(double a, double x) {
  if (x <= 0) return 0.0;
  const double lg = std::lgamma(a);
  if (x < a + 1) {
    double sum = 1.0 / a, term = sum;
    for (int n = 1; n < 10000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-15) break;
    }
    return sum * std::exp(-x + a * std::log(x) - lg);
  }
  // Lentz's continued fraction for Q(a, x).
  double b = x + 1 - a, c = 1e300, d = 1 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < 1e-300) d = 1e-300;
    c = b + an / c;
    if (std::abs(c) < 1e-300) c = 1e-300;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < 1e-15) break;
  }
  return 1.0 - std::exp(-x + a * std::log(x) - lg) * h;
}

/// P(X >= stat) for X ~ chi-square with `dof` degrees of freedom.
inline double chiSquarePValue(double stat, double dof) {
  return 1.0 - gammaP(0.5 * dof, 0.5 * stat);
}

/// Sidak-corrected per-test significance for `tests` independent tests at family level alpha.
inline double sidak(double alpha, int tests) { return 1.0 - std::pow(1.0 - alpha, 1.0 / tests); }

struct ChiSquareResult {
  double statistic = 0, pValue = 1;
  int dof = 0;
  std::string report;
};

/// Pearson's test of observed counts against expected counts (same total). Cells whose
/// expectation is below `minExpected` are pooled into one cell; if that pool's expectation is
/// still below `minExpected`, the tested cells of smallest expectation are merged into it until
/// it is not (or none are left), and the merged cell is tested like any other: a pool is never
/// dropped, so samples piling up where the pdf is small always count. Observations in a cell of
/// zero expectation fail outright.
inline ChiSquareResult chiSquareTest(const std::vector<double>& observed,
                                     const std::vector<double>& expected,
                                     double minExpected = 5.0) {
  ChiSquareResult r;
  char buf[256];
  struct Cell {
    double obs, exp;
    size_t index;
  };
  std::vector<Cell> tested;
  Cell pool{0, 0, size_t(-1)};
  for (size_t i = 0; i < observed.size(); ++i) {
    if (expected[i] <= 0 && observed[i] > 0) {
      std::snprintf(buf, sizeof buf, "cell %zu: %g samples where the pdf integrates to 0\n", i,
                    observed[i]);
      r.report += buf;
      r.statistic = INFINITY;
      r.pValue = 0;
      return r;
    }
    if (expected[i] < minExpected) {
      pool.obs += observed[i];
      pool.exp += expected[i];
    } else {
      tested.push_back({observed[i], expected[i], i});
    }
  }
  if (pool.exp > 0) {
    // Merge the smallest tested cells into a pool that is itself too small to test.
    std::sort(tested.begin(), tested.end(),
              [](const Cell& a, const Cell& b) { return a.exp > b.exp; });
    while (pool.exp < minExpected && !tested.empty()) {
      pool.obs += tested.back().obs;
      pool.exp += tested.back().exp;
      tested.pop_back();
    }
    tested.push_back(pool);
  }
  for (const Cell& c : tested) {
    const double d = c.obs - c.exp;
    r.statistic += d * d / c.exp;
    if (d * d / c.exp > 25.0) {
      if (c.index == size_t(-1))
        std::snprintf(buf, sizeof buf, "pooled small cells: observed %g expected %.2f\n", c.obs,
                      c.exp);
      else
        std::snprintf(buf, sizeof buf, "cell %zu: observed %g expected %.2f\n", c.index, c.obs,
                      c.exp);
      r.report += buf;
    }
  }
  const int cells = int(tested.size());
  r.dof = std::max(1, cells - 1);
  r.pValue = chiSquarePValue(r.statistic, r.dof);
  std::snprintf(buf, sizeof buf, "chi2 = %.2f, dof = %d, p = %.3g\n", r.statistic, r.dof, r.pValue);
  r.report += buf;
  return r;
}

}  // namespace paprsek::test
