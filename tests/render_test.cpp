// End-to-end renders with known answers: the closed furnace, a convex object under a uniform
// background, determinism across thread counts, NaN/Inf handling in the film, and a Cornell box
// smoke test. Bounds come from the renders' own per-pixel variances.
#include <gtest/gtest.h>

#include "film/film.h"
#include "integrator/path_tracer.h"
#include "stats.h"
#include "test_util.h"

namespace paprsek {
namespace {

// Camera inside a closed sphere of albedo a that emits Le everywhere: L = Le / (1 - a).
std::shared_ptr<const Scene> furnace(float albedo, float le) {
  SceneDesc d = test::emptyScene({0.1, -0.2, 0.05}, {1, 0.3, 0.2}, 8, 8, 60.f);
  d.materials.push_back(test::lambert(vec3(albedo), vec3(le), /*twoSided=*/true));
  SphereDesc s;
  s.material = 0;
  s.center = {0, 0, 0};
  s.radius = 1.0;
  d.spheres.push_back(s);
  return Scene::build(d);
}

struct FurnaceCase {
  DirectTechnique direct;
  Survival survival;
};

class Furnace : public ::testing::TestWithParam<FurnaceCase> {};

TEST_P(Furnace, RadianceIsEmissionOverOneMinusAlbedo) {
  const FurnaceCase c = GetParam();
  const float a = 0.6f, le = 0.8f;
  RenderSettings s;
  s.direct = c.direct;
  s.survival = c.survival;
  s.maxDepth = 1000;  // the cap must not matter: 0.6^1000
  s.spp = 512;
  s.threads = 2;
  const FilmSnapshot f = test::render(furnace(a, le), s);
  const auto r = test::regionMean(f, 0, 0, f.width, f.height, 0);
  const double expected = le / (1 - a);
  EXPECT_NEAR(r.mean, expected, 5 * r.standardError)
      << name(c.direct) << " " << name(c.survival) << " se " << r.standardError;
  EXPECT_LT(r.standardError, 0.01 * expected);  // decisive: a 5% error would show
  EXPECT_EQ(f.invalidSamples, 0u);
}

// Every direct technique x every unbiased survival strategy (the biased ones lose energy by
// design: technique_test measures that).
INSTANTIATE_TEST_SUITE_P(
    Matrix, Furnace,
    ::testing::Values(FurnaceCase{DirectTechnique::Bsdf, Survival::RrAlbedo},
                      FurnaceCase{DirectTechnique::Mis, Survival::RrAlbedo},
                      FurnaceCase{DirectTechnique::Light, Survival::RrAlbedo},
                      FurnaceCase{DirectTechnique::Mis, Survival::RrRatio},
                      FurnaceCase{DirectTechnique::Mis, Survival::RrThroughput},
                      FurnaceCase{DirectTechnique::Bsdf, Survival::RrThroughput},
                      FurnaceCase{DirectTechnique::Light, Survival::RrRatio},
                      FurnaceCase{DirectTechnique::Bsdf, Survival::RrRatio},
                      FurnaceCase{DirectTechnique::Light, Survival::RrThroughput},
                      FurnaceCase{DirectTechnique::Mis, Survival::Ears},
                      FurnaceCase{DirectTechnique::Bsdf, Survival::Ears},
                      FurnaceCase{DirectTechnique::Light, Survival::Ears},
                      FurnaceCase{DirectTechnique::Mis, Survival::Adrrs},
                      FurnaceCase{DirectTechnique::Light, Survival::Adrrs}),
    [](const auto& info) {
      std::string n = std::string(name(info.param.direct)) + "_" + name(info.param.survival);
      for (char& ch : n)
        if (ch == '-') ch = '_';
      return n;
    });

// A convex Lambertian object of albedo rho under a uniform background Lb shows rho * Lb: every
// reflected ray escapes.
TEST(Background, ConvexObjectShowsAlbedoTimesBackground) {
  SceneDesc d = test::emptyScene({0, 0, 5}, {0, 0, 0}, 16, 16, 8.f);
  d.background = vec3(0.5f, 1.f, 2.f);
  d.materials.push_back(test::lambert(vec3(0.3f, 0.6f, 0.9f)));
  SphereDesc s;
  s.center = {0, 0, 0};
  s.radius = 1.0;
  d.spheres.push_back(s);
  const auto scene = Scene::build(d);
  for (const DirectTechnique t : {DirectTechnique::Bsdf, DirectTechnique::Mis}) {
    RenderSettings rs;
    rs.direct = t;
    rs.spp = 64;
    const FilmSnapshot f = test::render(scene, rs);
    // The sphere fills the 8-degree view: every pixel sees it.
    for (int c = 0; c < 3; ++c) {
      const auto r = test::regionMean(f, 0, 0, 16, 16, c);
      const double expected = d.materials[0].albedo[c] * d.background[c];
      EXPECT_NEAR(r.mean, expected, 5 * r.standardError + 1e-6) << "channel " << c;
    }
  }
}

TEST(Determinism, OneAndTwoThreadsGiveBitIdenticalImages) {
  const auto scene = Scene::build(parseScene(embeddedDefaultScene(), "cornell", ""));
  RenderSettings s;
  s.width = 40;
  s.height = 24;  // tiles of 32: partial tiles on both axes
  s.spp = 9;      // passes 1 + 1 + 2 + 2 + 3
  s.threads = 1;
  const FilmSnapshot a = test::render(scene, s);
  s.threads = 2;
  const FilmSnapshot b = test::render(scene, s);
  s.threads = 3;
  const FilmSnapshot c = test::render(scene, s);
  ASSERT_EQ(a.mean.size(), b.mean.size());
  for (size_t i = 0; i < a.mean.size(); ++i) {
    ASSERT_EQ(a.spp[i], 9u);
    ASSERT_EQ(a.mean[i], b.mean[i]) << "pixel " << i;
    ASSERT_EQ(a.variance[i], b.variance[i]) << "pixel " << i;
    ASSERT_EQ(a.mean[i], c.mean[i]) << "pixel " << i;
  }
  // A different seed gives a different image.
  s.seed = 1;
  const FilmSnapshot d = test::render(scene, s);
  size_t differ = 0;
  for (size_t i = 0; i < a.mean.size(); ++i) differ += a.mean[i] != d.mean[i];
  EXPECT_GT(differ, a.mean.size() / 2);
}

TEST(Film, NonFiniteSamplesAreCountedNotAveraged) {
  PixelAccum p;
  PathSample s;
  s.L = vec3(1.f, 2.f, 3.f);
  s.parts[0] = s.L;
  EXPECT_TRUE(p.add(s));
  PathSample bad = s;
  bad.L.y = NAN;
  EXPECT_FALSE(p.add(bad));
  bad = s;
  bad.L.x = INFINITY;
  EXPECT_FALSE(p.add(bad));
  bad = s;
  bad.parts[3].z = -INFINITY;  // a non-finite part poisons the sample too
  EXPECT_FALSE(p.add(bad));
  EXPECT_TRUE(p.add(s));
  EXPECT_EQ(p.count, 2u);
  EXPECT_EQ(p.invalid, 3u);
  EXPECT_EQ(p.sum, dvec3(2, 4, 6));
  FilmSnapshot snap;
  snap.mean.resize(1);
  snap.spp.resize(1);
  snap.variance.resize(1);
  resolvePixel(p, 0, kLayerVariance, snap);
  EXPECT_EQ(snap.mean[0], vec3(1, 2, 3));
  EXPECT_EQ(snap.variance[0], vec3(0.f));
  EXPECT_EQ(snap.invalidSamples, 3u);
}

TEST(CornellBox, SmokeRenderIsFiniteNonBlackAndRedLeftGreenRight) {
  const auto scene = Scene::build(parseScene(embeddedDefaultScene(), "cornell", ""));
  RenderSettings s;
  s.width = s.height = 48;
  s.spp = 16;
  const FilmSnapshot f = test::render(scene, s);
  EXPECT_EQ(f.invalidSamples, 0u);
  double total = 0;
  for (const vec3& v : f.mean) {
    ASSERT_TRUE(isFinite(v));
    total += luminance(v);
  }
  EXPECT_GT(total / f.mean.size(), 0.05);
  // +x is the image left: the red wall (x ~ 556) is on the left, the green (x = 0) on the right.
  const auto leftR = test::regionMean(f, 1, 16, 6, 32, 0),
             leftG = test::regionMean(f, 1, 16, 6, 32, 1);
  const auto rightR = test::regionMean(f, 42, 16, 47, 32, 0),
             rightG = test::regionMean(f, 42, 16, 47, 32, 1);
  EXPECT_GT(leftR.mean, 2 * leftG.mean);
  EXPECT_GT(rightG.mean, 2 * rightR.mean);
  // The light is seen directly at the top centre with its exact radiance (17, 12, 4).
  const size_t top = size_t(6) * 48 + 24;  // rows 5.95 to 7.63 show the light
  EXPECT_NEAR(f.mean[top].x, 17.f, 1e-3f);
  EXPECT_NEAR(f.parts[int(Part::Emitted)][top].y, 12.f, 1e-3f);
  // Parts sum to the total.
  for (size_t i = 0; i < f.mean.size(); i += 37) {
    vec3 sum(0.f);
    for (int p = 0; p < kPartCount; ++p) sum += f.parts[p][i];
    EXPECT_NEAR(sum.x, f.mean[i].x, 1e-4f * (1 + f.mean[i].x));
  }
}

}  // namespace
}  // namespace paprsek
