// Long-run accuracy of the film: ten million samples of known mean go into one pixel through
// the same tile-buffer merges the workers use, and the mean and variance show no drift. The
// double sums are exact for these samples where a float sum would have stalled long before.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"
#include "film/film.h"

namespace paprsek {
namespace {

constexpr uint64_t kSamples = 10'000'000;
constexpr uint64_t kPerMerge = 1000;  // samples per tile-buffer merge, as a worker's pass would

TEST(Accumulation, TenMillionSamplesShowNoDrift) {
  // Channels: R = u (multiples of 2^-24, so its sums are exact in double and checkable with
  // integers), G = the constant 0.1f, B = 100 + u (a bright pixel with little noise: the
  // variance from sum and sum of squares suffers cancellation if anything does).
  Film film(1, 1);
  TileBuffer buf;
  Pcg32 rng(2024, 7);
  uint64_t sumK = 0;  // R's exact sum in units of 2^-24
  unsigned __int128 sumK2 = 0;
  double meanB = 0, m2B = 0;                       // B's reference moments, by Welford's algorithm
  const double trueMeanR = 0.5 * (1.0 - 0x1p-24);  // mean of k 2^-24, k uniform in [0, 2^24)

  for (uint64_t done = 0; done < kSamples; done += kPerMerge) {
    buf.reset({0, 0, 1, 1});
    for (uint64_t i = 0; i < kPerMerge; ++i) {
      const uint32_t k = rng.nextUint() >> 8;
      const float u = float(k) * 0x1p-24f;
      PathSample s;
      s.L = vec3(u, 0.1f, 100.f + u);
      buf.at(0, 0).add(s);
      sumK += k;
      sumK2 += (unsigned __int128)k * k;
      const double b = double(s.L.z), n = double(done + i + 1);
      const double d = b - meanB;
      meanB += d / n;
      m2B += d * (b - meanB);
    }
    film.merge(0, buf, [] { return true; });

    // At 1e5, 1e6 and 1e7 samples: the running mean stays within 5 standard errors.
    const uint64_t n = done + kPerMerge;
    if (n == 100'000 || n == 1'000'000 || n == kSamples) {
      const FilmSnapshot snap = film.snapshot();
      const double se = std::sqrt(1.0 / 12.0 / double(n));
      EXPECT_NEAR(snap.mean[0].x, trueMeanR, 5 * se) << "after " << n << " samples";
    }
  }

  const FilmSnapshot snap = film.snapshot();
  ASSERT_EQ(snap.spp[0], kSamples);
  const double n = double(kSamples);

  // R: the film's double sum is exact, so its mean is the exact sample mean (rounded to float).
  const double exactMeanR = double(sumK) * 0x1p-24 / n;
  EXPECT_EQ(snap.mean[0].x, float(exactMeanR));
  const double exactVarR =
      (double(sumK2) * 0x1p-48 - double(sumK) * 0x1p-24 * exactMeanR) / (n - 1.0);
  EXPECT_NEAR(snap.variance[0].x, exactVarR, 1e-7 * exactVarR);
  EXPECT_NEAR(snap.variance[0].x, 1.0 / 12.0, 1e-3);  // and close to the uniform's 1/12

  // G: ten million copies of 0.1f average to 0.1f exactly; the variance is zero.
  EXPECT_EQ(snap.mean[0].y, 0.1f);
  EXPECT_EQ(snap.variance[0].y, 0.f);
  // (A float sum of them stalls once its spacing passes 0.2, near 2^21: it would end far more
  // than 1 % off. That is IEEE arithmetic, not the film, so it is not asserted here.)

  // B: mean and variance agree with Welford's algorithm despite a mean 350x the deviation.
  const double welfordVar = m2B / (n - 1.0);
  EXPECT_NEAR(snap.mean[0].z, meanB, 1e-5);
  EXPECT_NEAR(snap.variance[0].z, welfordVar, 1e-3 * welfordVar);
}

TEST(Accumulation, ManySmallMergesEqualOneBigAccumulation) {
  // The order of tile merges does not change the double sums of exactly representable values.
  Film merged(2, 1);
  PixelAccum direct;
  TileBuffer buf;
  Pcg32 rng(3, 3);
  for (int m = 0; m < 20000; ++m) {
    buf.reset({0, 0, 2, 1});
    for (int i = 0; i < 50; ++i) {
      PathSample s;
      s.L = vec3(float(rng.nextUint() >> 8) * 0x1p-24f);
      buf.at(0, 0).add(s);
      direct.add(s);
    }
    merged.merge(0, buf, [] { return true; });
  }
  const FilmPixel& p = merged.pixel(0, 0);
  EXPECT_EQ(p.count, direct.count);
  EXPECT_EQ(p.sum, direct.sum);
  EXPECT_EQ(merged.pixel(1, 0).count, 0u);
}

}  // namespace
}  // namespace paprsek
