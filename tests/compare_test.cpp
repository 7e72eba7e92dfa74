// The numbers `paprsek compare` prints, on synthetic images with known answers: tev's metrics,
// NaN counting, the reference-noise floor, the false-colour ramp, and whether an image and a
// reference show the same view (scene and camera) at all.
#include <gtest/gtest.h>

#include "metrics/error_metrics.h"
#include "metrics/estimated_error.h"
#include "metrics/false_colour.h"
#include "metrics/reference_noise.h"
#include "snapshot/render_view.h"
#include "snapshot/snapshot.h"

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

// The metadata renderMetadata writes reads back as the view it describes.
Metadata cameraMetadata() {
  return {{"paprsek.camera.eye", "278 273 -800"},   {"paprsek.camera.look_at", "278 273 0"},
          {"paprsek.camera.up", "0 1 0"},           {"paprsek.camera.vfov", "39.3"},
          {"paprsek.camera.resolution", "512 384"}, {"paprsek.scene_fingerprint", "00ab"}};
}

TEST(RenderView, ReadsTheCameraFromMetadata) {
  std::string problem = "stale";
  const auto v = renderViewFromMetadata(cameraMetadata(), &problem);
  ASSERT_TRUE(v) << problem;
  EXPECT_EQ(problem, "");
  EXPECT_EQ(v->eye, dvec3(278, 273, -800));
  EXPECT_EQ(v->lookAt, dvec3(278, 273, 0));
  EXPECT_DOUBLE_EQ(v->vfovDeg, 39.3);
  EXPECT_EQ(v->width, 512);
  EXPECT_EQ(v->height, 384);
  EXPECT_EQ(v->sceneFingerprint, "00ab");
  // Not a paprsek render: no view, and no problem either.
  EXPECT_FALSE(renderViewFromMetadata({{"owner", "someone"}}, &problem));
  EXPECT_EQ(problem, "");
}

TEST(RenderView, BadCameraMetadataNamesTheAttribute) {
  const auto problemWith = [](const std::string& key, const std::string* value) {
    Metadata m;
    for (auto kv : cameraMetadata()) {
      if (kv.first == key && !value) continue;
      if (kv.first == key) kv.second = *value;
      m.push_back(kv);
    }
    std::string problem;
    EXPECT_FALSE(renderViewFromMetadata(m, &problem)) << key;
    return problem;
  };
  const std::string two = "1 2", word = "abc", flat = "0 0 1";
  EXPECT_EQ(problemWith("paprsek.camera.eye", &two),
            "paprsek.camera.eye = '1 2' is not three numbers");
  EXPECT_EQ(problemWith("paprsek.camera.vfov", &word),
            "paprsek.camera.vfov = 'abc' is not a field of view in (0, 180) degrees");
  EXPECT_EQ(problemWith("paprsek.camera.resolution", nullptr),
            "paprsek.camera.resolution is missing");
  EXPECT_EQ(problemWith("paprsek.camera.up", &flat),
            "paprsek.camera.up = '0 0 1' is not a direction across the view");
}

TEST(RenderView, NamesTheFirstDifference) {
  const RenderView ref = *renderViewFromMetadata(cameraMetadata(), nullptr);
  EXPECT_EQ(renderViewDifference(ref, ref), "");
  RenderView v = ref;
  v.sceneFingerprint = "00cd";
  EXPECT_EQ(renderViewDifference(ref, v),
            "a different scene (fingerprint 00cd against the reference's 00ab)");
  v.sceneFingerprint = "";  // unknown: not compared
  EXPECT_EQ(renderViewDifference(ref, v), "");
  v = ref;
  v.width = 256;
  EXPECT_EQ(renderViewDifference(ref, v),
            "a different camera.resolution (256x384 against the reference's 512x384)");
  v = ref;
  v.eye.x += 1.0;  // 1 unit at a view distance of 800: 1.25e-3 of it
  v.lookAt.x += 1.0;
  EXPECT_EQ(renderViewDifference(ref, v),
            "a different camera.eye (279 273 -800 against the reference's 278 273 -800)");
  v = ref;
  v.eye.x += 1e-3;  // float rounding of a camera at this distance: inside the tolerance
  EXPECT_EQ(renderViewDifference(ref, v), "");
  v = ref;
  v.lookAt = ref.eye + 0.5 * (ref.lookAt - ref.eye);  // same direction, nearer point
  EXPECT_EQ(renderViewDifference(ref, v), "");
  v.lookAt.y += 1.0;
  EXPECT_NE(renderViewDifference(ref, v).find("a different camera.look_at"), std::string::npos);
  v = ref;
  v.up = dvec3(0, 2, -5);  // tilted towards the view: the same up axis
  EXPECT_EQ(renderViewDifference(ref, v), "");
  v.up = dvec3(0.01, 1, 0);
  EXPECT_NE(renderViewDifference(ref, v).find("a different camera.up"), std::string::npos);
  v = ref;
  v.vfovDeg = 40;
  EXPECT_EQ(renderViewDifference(ref, v),
            "a different camera.vfov (40 against the reference's 39.3)");
}

TEST(RenderView, OfACameraInLocalCoordinatesIsInWorldCoordinates) {
  CameraDesc c;
  c.eye = vec3(1, 2, 3);
  c.lookAt = vec3(1, 2, 0);
  c.width = 64;
  c.height = 32;
  const RenderView v = renderViewOf("ff", dvec3(100, 0, 0), c);
  EXPECT_EQ(v.eye, dvec3(101, 2, 3));
  EXPECT_EQ(v.lookAt, dvec3(101, 2, 0));
  EXPECT_EQ(v.width, 64);
  EXPECT_EQ(v.sceneFingerprint, "ff");
}

// The relMSE a film estimates of itself (what --target-relmse stops on), on known numbers.
TEST(EstimatedRelMse, KnownFilmAndItsGuards) {
  FilmSnapshot f;
  f.width = 2;
  f.height = 1;
  f.mean = {vec3(1.f), vec3(0.f)};
  f.variance = {vec3(2.f), vec3(0.5f)};
  f.spp = {4, 16};
  RelMseEstimate e = estimateRelMse(f);
  // Pixel 0: Var(m) = 2/4, r^2 estimated as 1 - 0.5; pixel 1: Var(m) = 0.5/16, r^2 as 0.
  const double p0 = 0.5 / (0.5 + 0.01), p1 = (0.5 / 16) / 0.01;
  EXPECT_NEAR(e.relMse(), (p0 + p1) / 2, 1e-9);
  EXPECT_EQ(e.minSpp(), 4u);
  EXPECT_FALSE(e.valid()) << "below kMinSpp samples";
  f.spp = {RelMseEstimate::kMinSpp, 64};
  EXPECT_TRUE(estimateRelMse(f).valid());
  // Bands add up to the whole film; non-finite pixels are skipped.
  FilmSnapshot a = f, b = f;
  a.mean.resize(1), a.variance.resize(1), a.spp.resize(1);
  b.mean.erase(b.mean.begin()), b.variance.erase(b.variance.begin()), b.spp.erase(b.spp.begin());
  RelMseEstimate sum;
  sum.add(a);
  sum.add(b);
  EXPECT_NEAR(sum.relMse(), estimateRelMse(f).relMse(), 1e-12);
  f.mean[1] = vec3(NAN);
  EXPECT_EQ(estimateRelMse(f).pixels(), 1u);
  f.variance.clear();
  EXPECT_THROW(estimateRelMse(f), std::invalid_argument);
  EXPECT_TRUE(relMseEstimateIsUnbiased(SamplerType::Independent));
  EXPECT_FALSE(relMseEstimateIsUnbiased(SamplerType::Sobol));
}

}  // namespace
}  // namespace paprsek
