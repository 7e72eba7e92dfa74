// Views, colour maps and the pixel inspector: each view shows the layer it names, comparison
// views need a reference, the relative standard error follows its formula, the preview expands
// block by block, and screen positions map to the right pixels.
#include <gtest/gtest.h>

#include <cmath>

#include "viewer/ui/colormap.h"
#include "viewer/ui/pixel_inspector.h"
#include "viewer/ui/views.h"

namespace paprsek::viewer {
namespace {

FilmSnapshot makeSnapshot(int w, int h) {
  FilmSnapshot s;
  s.width = w;
  s.height = h;
  const size_t n = size_t(w) * h;
  s.mean.resize(n);
  s.variance.resize(n);
  s.spp.assign(n, 16);
  for (auto& p : s.parts) p.resize(n);
  s.albedo.resize(n);
  s.normal.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const float f = float(i);
    s.mean[i] = vec3(f, 2.f * f, 3.f * f);
    s.variance[i] = vec3(0.5f * f);
    for (int p = 0; p < kPartCount; ++p) s.parts[p][i] = vec3(float(p) + 10.f * f);
    s.albedo[i] = vec3(0.25f);
    s.normal[i] = vec3(0.f, 0.f, -1.f);
  }
  return s;
}

TEST(Views, NamesAndLabelsCoverEveryView) {
  EXPECT_EQ(kViewNames.size(), size_t(kViewCount));
  EXPECT_EQ(kViewLabels.size(), size_t(kViewCount));
  for (int i = 0; i < kViewCount; ++i) EXPECT_EQ(parseView(kViewNames[i]), View(i));
  EXPECT_FALSE(parseView("sepia"));
}

TEST(Views, EachViewShowsItsLayer) {
  const FilmSnapshot s = makeSnapshot(4, 3);
  EXPECT_EQ(makeViewImage(View::Colour, s, nullptr).pixels, s.mean);
  EXPECT_EQ(makeViewImage(View::Emitted, s, nullptr).pixels, s.parts[0]);
  EXPECT_EQ(makeViewImage(View::DirectLight, s, nullptr).pixels, s.parts[1]);
  EXPECT_EQ(makeViewImage(View::DirectBsdf, s, nullptr).pixels, s.parts[2]);
  EXPECT_EQ(makeViewImage(View::Indirect, s, nullptr).pixels, s.parts[3]);
  const ViewImage normal = makeViewImage(View::Normal, s, nullptr);
  EXPECT_EQ(normal.encoding, Encoding::Direct);
  EXPECT_EQ(normal.pixels[5], vec3(0.5f, 0.5f, 0.f));
  const ViewImage rse = makeViewImage(View::RelStdError, s, nullptr);
  EXPECT_EQ(rse.encoding, Encoding::LogScalar);
  EXPECT_FLOAT_EQ(rse.pixels[7].x, relativeStandardError(s.mean[7], s.variance[7], 16));
}

TEST(Views, ComparisonViewsNeedAMatchingReference) {
  const FilmSnapshot s = makeSnapshot(4, 3);
  EXPECT_TRUE(makeViewImage(View::Difference, s, nullptr).pixels.empty());
  const std::vector<vec3> wrongSize(5, vec3(1.f));
  EXPECT_TRUE(makeViewImage(View::Difference, s, &wrongSize).pixels.empty());
  const std::vector<vec3> ref(12, vec3(1.f));
  const ViewImage d = makeViewImage(View::Difference, s, &ref);
  EXPECT_EQ(d.encoding, Encoding::Signed);
  EXPECT_EQ(d.pixels[2], s.mean[2] - vec3(1.f));
  EXPECT_EQ(makeViewImage(View::Reference, s, &ref).pixels, ref);
  const ViewImage e = makeViewImage(View::RelSquaredError, s, &ref);
  EXPECT_NEAR(e.pixels[1].x, ((0.f) + 1.f + 4.f) / (1.01f * 3.f), 1e-5f);  // d = 0, 1, 2
}

TEST(Views, CyclingSkipsComparisonViewsWithoutAReference) {
  View v = View::Normal;
  v = cycleView(v, 1, false);
  EXPECT_EQ(v, View::Colour);
  EXPECT_EQ(cycleView(View::Colour, -1, false), View::Normal);
  EXPECT_EQ(cycleView(View::Normal, 1, true), View::Reference);
  EXPECT_EQ(cycleView(View::Colour, -1, true), View::RelSquaredError);
}

// The learning's views show the session's images, one value per pixel, only at the film's
// size; the guide-share view is listed only while a side guides, and V skips both.
TEST(Views, LearningViewsShowTheirImages) {
  const FilmSnapshot s = makeSnapshot(4, 3);
  std::vector<float> share(12, 0.25f), factor(12, 2.f);
  share[5] = NAN;
  LearnedImages learned;
  EXPECT_TRUE(makeViewImage(View::GuideShare, s, nullptr, learned).pixels.empty());
  learned.factor = &factor;
  EXPECT_TRUE(makeViewImage(View::GuideShare, s, nullptr, learned).pixels.empty())
      << "the factor is not the share";
  learned.guideShare = &share;
  const ViewImage g = makeViewImage(View::GuideShare, s, nullptr, learned);
  EXPECT_EQ(g.encoding, Encoding::Fraction);
  ASSERT_EQ(g.pixels.size(), 12u);
  EXPECT_EQ(g.pixels[0], vec3(0.25f));
  EXPECT_TRUE(std::isnan(g.pixels[5].x)) << "no data stays NaN (grey)";
  const ViewImage f = makeViewImage(View::LearnedFactor, s, nullptr, learned);
  EXPECT_EQ(f.encoding, Encoding::LogScalar);
  EXPECT_EQ(f.pixels[5], vec3(2.f));
  const std::vector<float> wrongSize(11, 0.5f);
  learned.guideShare = &wrongSize;
  EXPECT_TRUE(makeViewImage(View::GuideShare, s, nullptr, learned).pixels.empty());
  // A side without the data shows none (grey) in the view's own encoding, which the A/B split
  // can compose with the other side's image; the other views have no such image.
  for (const View lv : {View::GuideShare, View::LearnedFactor}) {
    ViewImage none;
    ASSERT_TRUE(makeNoDataImage(lv, s, none));
    EXPECT_EQ(none.encoding, makeViewImage(lv, s, nullptr, LearnedImages{&factor, &share}).encoding);
    ASSERT_EQ(none.pixels.size(), 12u);
    for (const vec3& p : none.pixels) EXPECT_TRUE(std::isnan(p.x));
  }
  ViewImage colour;
  EXPECT_FALSE(makeNoDataImage(View::Colour, s, colour));
  EXPECT_TRUE(colour.pixels.empty());
  EXPECT_FALSE(makeNoDataImage(View::GuideShare, FilmSnapshot{}, colour));

  EXPECT_FALSE(listedView(View::GuideShare, false));
  EXPECT_TRUE(listedView(View::GuideShare, true));
  for (int i = 0; i < kViewCount; ++i)
    EXPECT_EQ(listedView(View(i), false), View(i) != View::GuideShare) << kViewNames[i];
  EXPECT_EQ(cycleView(View::RelSquaredError, 1, true), View::Colour);
  EXPECT_EQ(cycleView(View::Colour, -1, true), View::RelSquaredError);
}

TEST(Views, RelativeStandardErrorFormula) {
  const vec3 m(1.f, 0.f, 2.f), var(4.f, 0.01f, 1.f);
  const double expected = std::sqrt((4.0 / 8 / 1.01 + 0.01 / 8 / 0.01 + 1.0 / 8 / 4.01) / 3.0);
  EXPECT_NEAR(relativeStandardError(m, var, 8), expected, 1e-6);
  EXPECT_TRUE(std::isnan(relativeStandardError(m, var, 1)));
  EXPECT_EQ(relativeStandardError(m, vec3(0.f), 8), 0.f);
}

TEST(Views, PreviewExpandsBlockByBlock) {
  FilmSnapshot p;
  p.width = 3;  // 10 x 5 at block 4: 3 x 2 preview pixels, ragged edges
  p.height = 2;
  for (int i = 0; i < 6; ++i) p.mean.push_back(vec3(float(i)));
  p.spp.assign(6, 1);
  const FilmSnapshot s = expandPreview(p, 4, 10, 5);
  ASSERT_EQ(s.mean.size(), 50u);
  EXPECT_EQ(s.mean[0], vec3(0.f));
  EXPECT_EQ(s.mean[3], vec3(0.f));
  EXPECT_EQ(s.mean[4], vec3(1.f));
  EXPECT_EQ(s.mean[9], vec3(2.f));
  EXPECT_EQ(s.mean[4 * 10 + 9], vec3(5.f));
  EXPECT_EQ(s.spp[0], 0u) << "no film samples behind a preview pixel";
}

TEST(Colormap, EndpointsAndMonotoneLightness) {
  const auto t = falseColourTable();
  EXPECT_EQ(falseColour(0.f), t.front());
  EXPECT_EQ(falseColour(1.f), t.back());
  EXPECT_EQ(falseColour(-3.f), t.front());
  EXPECT_EQ(falseColour(NAN), t.front());
  float last = -1.f;
  for (int i = 0; i <= 64; ++i) {
    const float l = luminance(falseColour(float(i) / 64.f));
    EXPECT_GT(l, last) << "viridis brightens monotonically";
    last = l;
  }
}

TEST(Colormap, LogScaleAndTicks) {
  EXPECT_FLOAT_EQ(logScalePosition(1e-3f, 1e-3f, 1.f), 0.f);
  EXPECT_FLOAT_EQ(logScalePosition(1.f, 1e-3f, 1.f), 1.f);
  EXPECT_NEAR(logScalePosition(std::sqrt(1e-3f), 1e-3f, 1.f), 0.5f, 1e-5f);
  EXPECT_EQ(logScalePosition(0.f, 1e-3f, 1.f), 0.f);
  const auto ticks = decadeTicks(1e-3f, 1.f);
  ASSERT_EQ(ticks.size(), 4u);
  EXPECT_NEAR(ticks[0], 1e-3f, 1e-9f);
  EXPECT_NEAR(ticks[3], 1.f, 1e-6f);
  EXPECT_EQ(decadeTicks(2e-3f, 5e-3f).size(), 0u);
}

TEST(PixelInspector, MapsScreenPositionsToPixels) {
  // A 100 x 50 image drawn at (20, 10), 200 x 100 on screen: 2 screen pixels per image pixel.
  EXPECT_EQ(pixelAt(20.f, 10.f, 20.f, 10.f, 200.f, 100.f, 100, 50), glm::ivec2(0, 0));
  EXPECT_EQ(pixelAt(219.9f, 109.9f, 20.f, 10.f, 200.f, 100.f, 100, 50), glm::ivec2(99, 49));
  EXPECT_EQ(pixelAt(25.f, 14.f, 20.f, 10.f, 200.f, 100.f, 100, 50), glm::ivec2(2, 2));
  EXPECT_FALSE(pixelAt(19.f, 50.f, 20.f, 10.f, 200.f, 100.f, 100, 50));
  EXPECT_FALSE(pixelAt(220.f, 50.f, 20.f, 10.f, 200.f, 100.f, 100, 50));
}

TEST(PixelInspector, ReportsValueErrorAndSpp) {
  const FilmSnapshot s = makeSnapshot(4, 3);
  const std::vector<vec3> ref(12, vec3(7.f));
  const auto p = inspectPixel(s, &ref, 1, 2);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->mean, s.mean[9]);
  EXPECT_EQ(p->spp, 16u);
  EXPECT_FLOAT_EQ(p->standardError.x, std::sqrt(4.5f / 16.f));
  ASSERT_TRUE(p->reference);
  EXPECT_EQ(*p->reference, vec3(7.f));
  EXPECT_FALSE(inspectPixel(s, nullptr, 4, 0));
  EXPECT_FALSE(inspectPixel(s, nullptr, 0, -1));
}

}  // namespace
}  // namespace paprsek::viewer
