// Random numbers, warps and the discrete distribution: chi-square tests of every sampler
// against its density, and the densities' integrals.
#include <gtest/gtest.h>

#include "core/rng.h"
#include "core/trig.h"
#include "sampling/distribution1d.h"
#include "sampling/warp.h"
#include "stats.h"

namespace paprsek {
namespace {

using test::chiSquareTest;
constexpr double kAlpha = 1e-3;  // family-wise significance of each test case

TEST(Pcg32, UniformInUnitInterval) {
  Pcg32 rng(42, 7);
  constexpr int kBins = 100, kN = 1000000;
  std::vector<double> obs(kBins, 0.0), exp(kBins, double(kN) / kBins);
  for (int i = 0; i < kN; ++i) {
    const float u = rng.next1D();
    ASSERT_GE(u, 0.f);
    ASSERT_LT(u, 1.f);
    obs[std::min(kBins - 1, int(u * kBins))] += 1;
  }
  const auto r = chiSquareTest(obs, exp);
  EXPECT_GT(r.pValue, kAlpha) << r.report;
}

// Neighbouring pixels and consecutive sample indices must draw independent sequences (the
// lecture insists): the correlation of their first numbers is zero within 5 standard errors.
TEST(Pcg32, SampleGeneratorsAreIndependent) {
  constexpr int kN = 200000;
  double sxy = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
  for (int i = 0; i < kN; ++i) {
    const uint32_t pixel = uint32_t(i % 512) + 512u * uint32_t(i / 512);
    Pcg32 a = makeSampleRng(pixel, 0, 1), b = makeSampleRng(pixel + 1, 0, 1);
    Pcg32 c = makeSampleRng(pixel, 1, 1);
    const double x = a.next1D(), y = (i % 2 ? b : c).next1D();
    sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
  }
  const double cov = sxy / kN - (sx / kN) * (sy / kN);
  const double corr =
      cov / std::sqrt((sxx / kN - sx * sx / kN / kN) * (syy / kN - sy * sy / kN / kN));
  EXPECT_LT(std::abs(corr), 5.0 / std::sqrt(double(kN)));
  // Different seeds give different images.
  EXPECT_NE(makeSampleRng(3, 4, 0).nextUint(), makeSampleRng(3, 4, 1).nextUint());
}

// Short lists (<= 8: a linear count) and long ones (binary search) take different paths.
void checkDistribution(const std::vector<double>& w) {
  SCOPED_TRACE(::testing::Message() << w.size() << " weights");
  const Distribution1D d(w);
  const size_t big = size_t(std::max_element(w.begin(), w.end()) - w.begin());
  double total = 0;
  for (double x : w) total += x;
  for (size_t i = 0; i < w.size(); ++i) EXPECT_NEAR(d.pmf(uint32_t(i)), w[i] / total, 1e-7);
  Pcg32 rng(1, 2);
  constexpr int kN = 500000;
  std::vector<double> obs(w.size(), 0.0), exp(w.size());
  std::vector<double> remapObs(10, 0.0);
  for (size_t i = 0; i < w.size(); ++i) exp[i] = kN * w[i] / total;
  for (int i = 0; i < kN; ++i) {
    float rem;
    const uint32_t k = d.sample(rng.next1D(), &rem);
    ASSERT_GT(w[k], 0.0) << "sampled a zero-weight bin";
    obs[k] += 1;
    if (k == big) remapObs[std::min(9, int(rem * 10))] += 1;
  }
  auto r = chiSquareTest(obs, exp);
  EXPECT_GT(r.pValue, kAlpha) << r.report;
  // The remapped random number is uniform inside the chosen bin.
  std::vector<double> remapExp(10, obs[big] / 10);
  r = chiSquareTest(remapObs, remapExp);
  EXPECT_GT(r.pValue, kAlpha) << r.report;
  EXPECT_LT(d.sample(0x1.fffffep-1f), w.size());
  EXPECT_GT(w[d.sample(0x1.fffffep-1f)], 0.0);
  EXPECT_GT(w[d.sample(0.f)], 0.0);
}

TEST(Distribution1D, PmfFollowsWeightsAndSamplingMatches) {
  checkDistribution({0.0, 1.0, 3.0, 0.0, 0.5, 10.0, 1e-3, 0.0});
  std::vector<double> longList;
  for (int i = 0; i < 29; ++i) longList.push_back(i % 4 == 0 ? 0.0 : (i == 5 ? 10.0 : 0.1 * i));
  checkDistribution(longList);
  checkDistribution({0.0, 2.0});
  checkDistribution({3.0});
}

TEST(Distribution1D, AllZeroWeightsAreUniform) {
  const Distribution1D d(std::vector<double>{0, 0, 0, 0});
  for (uint32_t i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(d.pmf(i), 0.25f);
}

// Bins over (z, phi) of the sphere; expected counts from numerical integration of `pdf`.
template <typename Sample, typename Pdf>
test::ChiSquareResult sphereChiSquare(Sample&& sample, Pdf&& pdf, int n, int zBins, int phiBins) {
  std::vector<double> obs(size_t(zBins) * phiBins, 0.0), exp(obs.size(), 0.0);
  Pcg32 rng(123, 456);
  for (int i = 0; i < n; ++i) {
    const vec3 w = sample(rng.next2D());
    const double z = std::clamp(double(w.z), -1.0, 1.0);
    double phi = std::atan2(double(w.y), double(w.x));
    if (phi < 0) phi += 2 * M_PI;
    const int zi = std::min(zBins - 1, int((z + 1) * 0.5 * zBins));
    const int pi = std::min(phiBins - 1, int(phi / (2 * M_PI) * phiBins));
    obs[size_t(zi) * phiBins + pi] += 1;
  }
  constexpr int kSub = 8;
  for (int zi = 0; zi < zBins; ++zi)
    for (int pi = 0; pi < phiBins; ++pi) {
      double sum = 0;
      for (int a = 0; a < kSub; ++a)
        for (int b = 0; b < kSub; ++b) {
          const double z = -1 + 2.0 * (zi + (a + 0.5) / kSub) / zBins;
          const double phi = 2 * M_PI * (pi + (b + 0.5) / kSub) / phiBins;
          const double r = std::sqrt(std::max(0.0, 1 - z * z));
          sum += pdf(vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)));
        }
      // d(omega) = dz dphi
      exp[size_t(zi) * phiBins + pi] =
          n * sum / (kSub * kSub) * (2.0 / zBins) * (2 * M_PI / phiBins);
    }
  return chiSquareTest(obs, exp);
}

// The warps' sine and cosine against libm in double: within 3 ulp of 1 absolute everywhere
// (the warps multiply them by radii <= 1), and within 4 ulp relative away from the zeros.
TEST(Trig, SinCosMatchLibmToAFewUlp) {
  double worstAbs = 0, worstRel = 0;
  const auto check = [&](float got, double want) {
    worstAbs = std::max(worstAbs, std::abs(got - want));
    if (std::abs(want) > 1e-3) worstRel = std::max(worstRel, std::abs(got - want) / std::abs(want));
  };
  constexpr int kN = 1 << 20;
  for (int i = 0; i <= kN; ++i) {
    const float u = float(i) / kN;  // exact
    const SinCos t = sinCosTurns(u);
    check(t.s, std::sin(2 * M_PI * double(u)));
    check(t.c, std::cos(2 * M_PI * double(u)));
    const SinCos n = sinCosTurns(-u);  // negative turns (the environment's phi)
    check(n.s, std::sin(-2 * M_PI * double(u)));
    check(n.c, std::cos(-2 * M_PI * double(u)));
    const float x = (kPi / 4.f) * (2.f * u - 1.f);
    const SinCos q = sinCosQuarter(x);
    check(q.s, std::sin(double(x)));
    check(q.c, std::cos(double(x)));
    ASSERT_LE(std::abs(t.s), 1.f);
    ASSERT_LE(std::abs(t.c), 1.f);
  }
  EXPECT_LE(worstAbs, 3 * 0x1p-24) << worstAbs;
  EXPECT_LE(worstRel, 4 * 0x1p-24) << worstRel;
  // Exact at the quarter turns.
  EXPECT_EQ(sinCosTurns(0.f).c, 1.f);
  EXPECT_EQ(sinCosTurns(0.25f).s, 1.f);
  EXPECT_EQ(sinCosTurns(0.5f).c, -1.f);
  EXPECT_EQ(sinCosTurns(0.75f).s, -1.f);
}

TEST(Warp, CosineHemisphereMatchesItsPdf) {
  const auto r = sphereChiSquare([](vec2 u) { return squareToCosineHemisphere(u); },
                                 [](vec3 w) { return cosineHemispherePdf(w); }, 1000000, 20, 40);
  EXPECT_GT(r.pValue, test::sidak(kAlpha, 1)) << r.report;
}

TEST(Warp, UniformSphereMatchesItsPdf) {
  const auto r = sphereChiSquare([](vec2 u) { return squareToUniformSphere(u); },
                                 [](vec3) { return kInv4Pi; }, 500000, 20, 40);
  EXPECT_GT(r.pValue, kAlpha) << r.report;
}

TEST(Warp, DensitiesIntegrateToOne) {
  // Midpoint rule over (z, phi).
  constexpr int kN = 400;
  double cosine = 0, cone = 0;
  const float oneMinusCosMax = 0.3f;
  for (int i = 0; i < kN; ++i) {
    const float z = -1.f + 2.f * (i + 0.5f) / kN;
    const float dOmega = (2.f / kN) * 2.f * kPi;  // integrated over phi (pdfs are symmetric)
    cosine += cosineHemispherePdf(vec3(std::sqrt(1 - z * z), 0, z)) * dOmega;
    if (1.f - z <= oneMinusCosMax) cone += uniformConePdf(oneMinusCosMax) * dOmega;
  }
  EXPECT_NEAR(cosine, 1.0, 1e-4);
  EXPECT_NEAR(cone, 1.0, 2e-2);  // bin edges do not align with the cone's rim
}

// The cone in its own coordinates (1 - cos theta) / (1 - cos theta_max) and phi, which stays
// meaningful for cones far smaller than any fixed binning of the sphere.
TEST(Warp, UniformConeIsUniformForWideAndTinyCones) {
  for (const double omcMax : {1.0, 0.3, 1e-3, 1e-7}) {
    constexpr int kA = 10, kP = 20, kN = 200000;
    std::vector<double> obs(kA * kP, 0.0), exp(obs.size(), double(kN) / obs.size());
    Pcg32 rng(5, uint64_t(omcMax * 1e9));
    for (int i = 0; i < kN; ++i) {
      const vec3 w = squareToUniformCone(rng.next2D(), float(omcMax));
      ASSERT_NEAR(glm::length(w), 1.f, 1e-5f);
      const double s2 = double(w.x) * w.x + double(w.y) * w.y;
      const double omc = s2 / (1.0 + w.z);  // 1 - cos, without cancellation
      ASSERT_LE(omc, omcMax * (1 + 1e-4));
      double phi = std::atan2(double(w.y), double(w.x));
      if (phi < 0) phi += 2 * M_PI;
      const int a = std::min(kA - 1, int(omc / omcMax * kA));
      const int p = std::min(kP - 1, int(phi / (2 * M_PI) * kP));
      obs[size_t(a) * kP + p] += 1;
    }
    const auto r = chiSquareTest(obs, exp);
    EXPECT_GT(r.pValue, test::sidak(kAlpha, 4)) << "1 - cos max = " << omcMax << "\n" << r.report;
  }
}

TEST(Warp, UniformTriangleIsUniform) {
  // Bins over the unit square's lower-left triangle in (b1, b2): 10 x 10 cells, of which the
  // ones on the diagonal are half inside.
  constexpr int kB = 10, kN = 400000;
  std::vector<double> obs(kB * kB, 0.0), exp(kB * kB, 0.0);
  Pcg32 rng(9, 9);
  for (int i = 0; i < kN; ++i) {
    const vec2 b = squareToUniformTriangle(rng.next2D());
    ASSERT_GE(b.x, 0.f);
    ASSERT_GE(b.y, 0.f);
    ASSERT_LE(b.x + b.y, 1.f + 1e-6f);
    obs[size_t(std::min(kB - 1, int(b.x * kB))) * kB + std::min(kB - 1, int(b.y * kB))] += 1;
  }
  for (int i = 0; i < kB; ++i)
    for (int j = 0; j < kB; ++j)
      exp[size_t(i) * kB + j] = i + j < kB - 1    ? 2.0 * kN / (kB * kB)
                                : i + j == kB - 1 ? 1.0 * kN / (kB * kB)
                                                  : 0.0;
  const auto r = chiSquareTest(obs, exp);
  EXPECT_GT(r.pValue, kAlpha) << r.report;
}

}  // namespace
}  // namespace paprsek
