// The numbers `paprsek compare` prints, on synthetic images with known answers: tev's metrics,
// NaN counting, the reference-noise floor, and the false-colour ramp.
#include <gtest/gtest.h>

#include "metrics/error_metrics.h"
#include "metrics/false_colour.h"
#include "metrics/reference_noise.h"

namespace paprsek {
namespace {

TEST(Compare, MetricsOfAKnownDifference) {
  // ref = 1 everywhere; the image is 1.5 in half the pixels, 1 in the other half.
  const std::vector<vec3> ref(4, vec3(1.f));
  const std::vector<vec3> img = {vec3(1.5f), vec3(1.f), vec3(1.5f), vec3(1.f)};
  const ErrorMetrics m = computeErrorMetrics(img, ref);
  EXPECT_EQ(m.pixels, 4u);
  EXPECT_EQ(m.nonFinite, 0u);
  EXPECT_NEAR(m.mse, 0.5 * 0.25, 1e-12);
  EXPECT_NEAR(m.relMse, 0.5 * 0.25 / 1.01, 1e-12);
  EXPECT_NEAR(m.relAe, 0.5 * 0.5 / 1.01, 1e-12);
  EXPECT_NEAR(m.ae, 0.25, 1e-12);
}

TEST(Compare, PerChannelAndRelativeToDarkReference) {
  // One pixel, channels differ: d = (0.1, 0, -0.2) against ref (0, 0.5, 2).
  const std::vector<vec3> ref = {vec3(0.f, 0.5f, 2.f)};
  const std::vector<vec3> img = {vec3(0.1f, 0.5f, 1.8f)};
  const ErrorMetrics m = computeErrorMetrics(img, ref);
  const double d0 = 0.1, d2 = double(1.8f) - 2.0;
  EXPECT_NEAR(m.mse, (d0 * d0 + d2 * d2) / 3, 1e-8);
  EXPECT_NEAR(m.relMse, (d0 * d0 / 0.01 + d2 * d2 / 4.01) / 3, 1e-6);
  EXPECT_NEAR(m.relAe, (d0 / 0.01 + std::abs(d2) / 2.01) / 3, 1e-6);
}

TEST(Compare, CountsNonFinitePixelsAndSkipsThem) {
  const std::vector<vec3> ref(3, vec3(1.f));
  const std::vector<vec3> img = {vec3(NAN, 1.f, 1.f), vec3(1.f, INFINITY, 1.f), vec3(2.f)};
  const ErrorMetrics m = computeErrorMetrics(img, ref);
  EXPECT_EQ(m.nonFinite, 2u);
  EXPECT_EQ(m.pixels, 1u);
  EXPECT_NEAR(m.mse, 1.0, 1e-12);
  const std::vector<float> e = relativeSquaredErrorImage(img, ref);
  EXPECT_TRUE(std::isnan(e[0]));
  EXPECT_NEAR(e[2], 1.0 / 1.01, 1e-6);
}

TEST(Compare, ReferenceNoiseFloorIsVarianceOfTheMean) {
  FilmSnapshot ref;
  ref.width = 2;
  ref.height = 1;
  ref.mean = {vec3(1.f), vec3(0.f)};
  ref.variance = {vec3(4.f), vec3(1.f)};
  ref.spp = {100, 10};
  // Pixel 0: (4 / 100) / 1.01, pixel 1: (1 / 10) / 0.01; averaged over 2 pixels.
  EXPECT_NEAR(*referenceNoiseRelMse(ref), 0.5 * (0.04 / 1.01 + 10.0), 1e-5);
  EXPECT_NEAR(*referenceNoiseMse(ref), 0.5 * (0.04 + 0.1), 1e-7);
  ref.variance.clear();
  EXPECT_FALSE(referenceNoiseRelMse(ref));
}

TEST(Compare, FalseColourRampAndNaNs) {
  EXPECT_EQ(falseColour(0.f), vec3(0.f));
  EXPECT_EQ(falseColour(1.f), vec3(1.f));
  EXPECT_EQ(falseColour(-3.f), vec3(0.f));
  // Luminance rises along the ramp, so a darker pixel always means a smaller error.
  float last = -1.f;
  for (int i = 0; i <= 100; ++i) {
    const float l = luminance(falseColour(i / 100.f));
    EXPECT_GT(l, last) << i;
    last = l;
  }
  const auto px = falseColourLog10({0.f, 1e-6f, 1.f, NAN, 1e3f}, -6.f, 0.f);
  ASSERT_EQ(px.size(), 15u);
  EXPECT_EQ(px[0] + px[1] + px[2], 0);        // zero error: black
  EXPECT_EQ(px[3] + px[4] + px[5], 0);        // the bottom of the range
  EXPECT_EQ(px[6] + px[7] + px[8], 3 * 255);  // the top
  EXPECT_EQ(px[9], 0);                        // NaN: green
  EXPECT_EQ(px[10], 255);
  EXPECT_EQ(px[13], 255);  // above the range: clamped white
}

}  // namespace
}  // namespace paprsek
