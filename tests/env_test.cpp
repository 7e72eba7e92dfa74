// Environment-map lighting: the map's direction convention, the importance sampler (chi-square
// on the city map and on a synthetic map whose only bright texel touches a pole), pdf
// consistency, the white furnace in every environment-sampling mode, agreement of the modes on
// a convex object, and no NaN/Inf under the city sun.
#include <gtest/gtest.h>
#include <stb_image_write.h>

#include <filesystem>

#include "core/rng.h"
#include "lights/environment.h"
#include "sampling/warp.h"
#include "stats.h"
#include "test_util.h"

namespace paprsek {
namespace {

constexpr double kAlpha = 1e-3;

std::string envmap(const char* name) {
  return std::string(PAPRSEK_SOURCE_DIR) + "/assets/envmaps/" + name + ".exr";
}

SceneDesc envScene(const std::string& file, float rotation = 0.f) {
  SceneDesc d = parseScene(R"({
    "camera": {"eye": [0, 0, 4], "look_at": [0, 0, 0], "vfov": 30, "width": 8, "height": 8},
    "environment": {"file": ")" +
                               file + R"(", "rotation": )" + std::to_string(rotation) + R"(},
    "materials": [{"name": "m", "type": "lambert", "albedo": [0.5, 0.5, 0.5]}],
    "shapes": []})",
                           "<env test>", "");
  return d;
}

TEST(EnvironmentMap, DirectionConvention) {
  // A 4 x 2 map with distinct texels: centre column looks along +X, u = 0.75 along +Z, top
  // row is +Y.
  std::vector<vec3> t(8);
  for (int i = 0; i < 8; ++i) t[i] = vec3(float(i + 1));
  const EnvironmentMap m(4, 2, t, 0.f);
  int c, r;
  m.texelOf(glm::normalize(vec3(1, 0.1f, 0.01f)), c, r);  // +X, slightly up
  EXPECT_EQ(c, 2);
  EXPECT_EQ(r, 0);
  m.texelOf(glm::normalize(vec3(-0.01f, -0.1f, 1)), c, r);  // just past +Z (u = 0.75), down
  EXPECT_EQ(c, 3);
  EXPECT_EQ(r, 1);
  m.texelOf(glm::normalize(vec3(-1, 0.1f, -0.01f)), c, r);  // -X: u = 0 (wraps)
  EXPECT_TRUE(c == 0 || c == 3);
  EXPECT_EQ(m.eval(vec3(0, 1, 0)).x, m.eval(glm::normalize(vec3(0.3f, 1, 0))).x);  // top row
  // Rotation by +90 degrees about +Y turns the +X column to +Z.
  const EnvironmentMap rot(4, 2, t, 90.f);
  EXPECT_EQ(rot.eval(glm::normalize(vec3(0.01f, 0.1f, 1))),
            m.eval(glm::normalize(vec3(1, 0.1f, -0.01f))));
}

// Bins of 16 x 16 texels; the expected count of a bin is the sum of its texels' pmfs.
void chiSquareOfMap(const EnvironmentMap& m, int samples, const char* what) {
  const int bw = std::max(1, m.width() / 64), bh = std::max(1, m.height() / 32);
  const int nx = m.width() / bw, ny = m.height() / bh;
  std::vector<double> obs(size_t(nx) * ny, 0.0), exp(obs.size(), 0.0);
  double total = 0;
  for (int row = 0; row < m.height(); ++row)
    for (int col = 0; col < m.width(); ++col) {
      exp[size_t(row / bh) * nx + col / bw] += samples * double(m.texelPmf(col, row));
      total += m.texelPmf(col, row);
    }
  EXPECT_NEAR(total, 1.0, 1e-4) << what;
  Pcg32 rng(17, 71);
  int mismatches = 0, nonFinite = 0;
  for (int i = 0; i < samples; ++i) {
    const EnvironmentSample s = m.sample(rng.next2D());
    if (!(s.pdf > 0.f) || !std::isfinite(s.pdf) || !isFinite(s.direction)) {
      ++nonFinite;
      continue;
    }
    int c, r;
    m.texelOf(s.direction, c, r);
    obs[size_t(r / bh) * nx + c / bw] += 1;
    if (std::abs(m.pdf(s.direction) - s.pdf) > 1e-4f * s.pdf) ++mismatches;
  }
  EXPECT_EQ(nonFinite, 0) << what;
  // A direction drawn at a texel's very edge may round into its neighbour: allow 1e-4.
  EXPECT_LE(mismatches, samples / 10000) << what << ": sampled pdf differs from pdf()";
  const auto r = test::chiSquareTest(obs, exp);
  EXPECT_GT(r.pValue, kAlpha) << what << "\n" << r.report;
}

TEST(EnvironmentMap, CitySamplingMatchesItsPdf) {
  const SceneDesc d = envScene(envmap("city"), 33.f);
  const auto scene = Scene::build(d);
  ASSERT_NE(scene->environment(), nullptr);
  chiSquareOfMap(*scene->environment(), 2000000, "city");
  // The sun (~34000 over a mean of ~1) takes most of the samples but not all: the pdf is
  // positive wherever the radiance is.
  EXPECT_GT(scene->environment()->pdf(vec3(0, -1, 0)), 0.f);
}

TEST(EnvironmentMap, HotTexelAtThePole) {
  const int w = 64, h = 32;
  std::vector<vec3> t(size_t(w) * h, vec3(0.01f));
  t[5] = vec3(1e5f);  // top row touches the +Y pole
  const EnvironmentMap m(w, h, t, 0.f);
  chiSquareOfMap(m, 1000000, "pole");
  Pcg32 rng(3, 3);
  int atPole = 0;
  for (int i = 0; i < 10000; ++i) {
    const EnvironmentSample s = m.sample(rng.next2D());
    ASSERT_TRUE(std::isfinite(s.pdf) && s.pdf > 0.f);
    ASSERT_NEAR(glm::length(s.direction), 1.f, 1e-5f);
    atPole += s.direction.y > std::cos(kPi / h);
  }
  EXPECT_GT(atPole, 9900);
  EXPECT_TRUE(std::isfinite(m.pdf(vec3(0, 1, 0))));
}

TEST(EnvironmentMap, PdfIntegratesToOne) {
  const auto scene = Scene::build(envScene(envmap("courtyard")));
  const EnvironmentMap& m = *scene->environment();
  test::RunningStats st;
  Pcg32 rng(8, 8);
  for (int i = 0; i < 1000000; ++i) st.add(4 * M_PI * m.pdf(squareToUniformSphere(rng.next2D())));
  EXPECT_NEAR(st.mean, 1.0, 5 * st.standardError());
}

// Importance sampling by intensity: the density is the luminance over its integral, so a texel
// twice as bright (per solid angle) is sampled twice as densely, at the poles as at the equator.
TEST(EnvironmentMap, DensityIsProportionalToLuminance) {
  const auto scene = Scene::build(envScene(envmap("studio"), 15.f));
  const EnvironmentMap& m = *scene->environment();
  Pcg32 rng(4, 4);
  int checked = 0;
  for (int i = 0; i < 100000; ++i) {
    const vec3 d = squareToUniformSphere(rng.next2D());
    const float lum = luminance(m.eval(d));
    if (lum <= 0.f) {
      EXPECT_EQ(m.pdf(d), 0.f);
      continue;
    }
    ++checked;
    ASSERT_NEAR(m.pdf(d) * m.integratedLuminance() / lum, 1.0, 1e-3);
  }
  EXPECT_GT(checked, 90000);
}

TEST(EnvironmentMap, LoaderClampsNegativeTexelsWithAWarningAndReadsHdr) {
  const SceneDesc d = envScene(envmap("city"));
  ASSERT_TRUE(d.environment);
  bool warned = false;
  for (const std::string& w : d.warnings)
    warned = warned || w.find("299 negative texel") != std::string::npos;
  EXPECT_TRUE(warned);
  for (const vec3& t : d.environment->texels) ASSERT_TRUE(t.x >= 0 && t.y >= 0 && t.z >= 0);
  // Radiance .hdr through stb_image.
  const std::string hdr =
      (std::filesystem::temp_directory_path() / "paprsek_env_test.hdr").string();
  std::vector<float> px(4 * 2 * 3, 0.25f);
  px[0] = 4.f;
  ASSERT_TRUE(stbi_write_hdr(hdr.c_str(), 4, 2, 3, px.data()));
  const SceneDesc h = envScene(hdr);
  ASSERT_TRUE(h.environment);
  EXPECT_EQ(h.environment->width, 4);
  EXPECT_NEAR(h.environment->texels[0].x, 4.f, 0.05f);
  EXPECT_NEAR(h.environment->texels[7].z, 0.25f, 0.01f);
  std::filesystem::remove(hdr);
}

std::shared_ptr<const Scene> sphereUnder(const SceneDesc& base, MaterialDesc mat) {
  SceneDesc d = base;
  d.materials = {mat};
  SphereDesc s;
  s.radius = 1;
  d.spheres = {s};
  d.camera.eye = {0, 0.5, 4};
  d.camera.lookAt = {0, 0, 0};
  d.camera.vfovDeg = 27;  // the sphere fills the view
  d.camera.width = d.camera.height = 16;
  return Scene::build(d);
}

TEST(EnvironmentLighting, WhiteFurnaceInEveryMode) {
  SceneDesc d = test::emptyScene({0, 0, 4}, {0, 0, 0}, 16, 16);
  d.background = vec3(0.7f, 1.f, 1.3f);
  const auto scene = sphereUnder(d, test::lambert(vec3(1.f)));
  for (const EnvSampling m : {EnvSampling::Bsdf, EnvSampling::Map, EnvSampling::Mis}) {
    RenderSettings s;
    s.envSampling = m;
    s.spp = 256;
    const FilmSnapshot f = test::render(scene, s);
    for (int c = 0; c < 3; ++c) {
      const auto e = test::regionMean(f, 4, 4, 12, 12, c);  // inside the silhouette
      EXPECT_NEAR(e.mean, d.background[c], 5 * e.standardError + 1e-6)
          << name(m) << " channel " << c;
    }
    EXPECT_EQ(f.invalidSamples, 0u);
  }
}

TEST(EnvironmentLighting, ModesAgreeOnAConvexObject) {
  const SceneDesc base = envScene(envmap("courtyard"), 40.f);
  for (const float alpha : {1.f, 0.05f}) {  // 1: a Lambertian stand-in is too easy; use both
    MaterialDesc m;
    if (alpha == 1.f) {
      m = test::lambert(vec3(0.8f));
    } else {
      m.type = MaterialType::Ggx;
      m.specular = vec3(0.8f);
      m.alpha = alpha;
    }
    const auto scene = sphereUnder(base, m);
    FilmSnapshot f[3];
    uint64_t seed = 1;
    for (const EnvSampling mode : {EnvSampling::Bsdf, EnvSampling::Map, EnvSampling::Mis}) {
      RenderSettings s;
      s.envSampling = mode;
      s.spp = 2048;
      s.seed = seed++;
      f[int(mode)] = test::render(scene, s);
      EXPECT_EQ(f[int(mode)].invalidSamples, 0u);
    }
    std::string r1, r2;
    EXPECT_LT(test::maxRegionZ(f[int(EnvSampling::Mis)], f[int(EnvSampling::Bsdf)], 4, 4, &r1), 4.5)
        << "alpha " << alpha << ": " << r1;
    EXPECT_LT(test::maxRegionZ(f[int(EnvSampling::Mis)], f[int(EnvSampling::Map)], 4, 4, &r2), 4.5)
        << "alpha " << alpha << ": " << r2;
  }
}

TEST(EnvironmentLighting, NoNaNOrInfUnderTheCitySun) {
  const auto scene = test::loadAsset("assets/scenes/env-city.json");
  for (const EnvSampling m : {EnvSampling::Bsdf, EnvSampling::Map, EnvSampling::Mis}) {
    RenderSettings s;
    s.envSampling = m;
    s.width = 64;
    s.height = 32;
    s.spp = 16;
    const FilmSnapshot f = test::render(scene, s);
    EXPECT_EQ(f.invalidSamples, 0u) << name(m);
    for (const vec3& v : f.mean) ASSERT_TRUE(isFinite(v));
  }
}

}  // namespace
}  // namespace paprsek
