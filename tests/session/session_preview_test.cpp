// The session's low-resolution preview: it must not change the full-resolution film by a single
// bit, it must cover the image block by block, and capture() must describe one epoch.
#include <gtest/gtest.h>

#include "test_util.h"

namespace paprsek {
namespace {

FilmSnapshot renderWith(std::shared_ptr<const Scene> scene, const RenderSettings& s,
                        int previewBlock, SessionStats* stats = nullptr,
                        FilmSnapshot* preview = nullptr) {
  RenderSession session(scene, s, scene->camera());
  session.enableLayers(kOptionalLayers);
  session.setPreview(previewBlock);
  session.start();
  session.wait();
  session.stop();
  if (stats) *stats = session.stats();
  if (preview) *preview = session.capture(CaptureSource::Preview).image;
  return session.snapshot();
}

std::shared_ptr<const Scene> cornellBox() {
  return Scene::build(parseScene(embeddedDefaultScene(), kEmbeddedSceneName, ""));
}

RenderSettings smallSettings(int threads) {
  RenderSettings s;
  s.width = 50;  // not a multiple of the block: ragged preview edges
  s.height = 38;
  s.spp = 6;
  s.threads = threads;
  return s;
}

TEST(SessionPreview, FullResolutionFilmIsBitIdentical) {
  const auto scene = cornellBox();
  for (int threads : {1, 2}) {
    const FilmSnapshot plain = renderWith(scene, smallSettings(threads), 0);
    const FilmSnapshot withPreview = renderWith(scene, smallSettings(threads), 4);
    ASSERT_EQ(plain.mean.size(), withPreview.mean.size());
    EXPECT_TRUE(plain.mean == withPreview.mean) << "threads " << threads;
    EXPECT_TRUE(plain.variance == withPreview.variance) << "threads " << threads;
    EXPECT_TRUE(plain.spp == withPreview.spp) << "threads " << threads;
    for (int p = 0; p < kPartCount; ++p) {
      ASSERT_EQ(plain.parts[p].size(), plain.mean.size()) << kPartNames[p];
      EXPECT_TRUE(plain.parts[p] == withPreview.parts[p]) << kPartNames[p];
    }
  }
}

TEST(SessionPreview, CoversTheImageWithOneSamplePerBlock) {
  SessionStats st;
  FilmSnapshot preview;
  renderWith(cornellBox(), smallSettings(2), 4, &st, &preview);
  EXPECT_TRUE(st.previewReady);
  EXPECT_EQ(st.previewBlock, 4);
  EXPECT_EQ(st.samples, uint64_t(50 * 38 * 6)) << "preview samples must not count as film samples";
  ASSERT_EQ(preview.width, 13);
  ASSERT_EQ(preview.height, 10);
  for (uint32_t n : preview.spp) ASSERT_EQ(n, 1u);
}

TEST(SessionPreview, OffByDefault) {
  SessionStats st;
  FilmSnapshot preview;
  renderWith(cornellBox(), smallSettings(2), 0, &st, &preview);
  EXPECT_FALSE(st.previewReady);
  EXPECT_EQ(st.previewBlock, 0);
  EXPECT_TRUE(preview.empty());
}

// A two-sided emitter covers the left of the view over a black background. Wherever every
// full-resolution sample of a block hit the emitter (or missed it), the block's preview pixel,
// traced through the block centre, must agree: a flipped or shifted mapping fails this.
TEST(SessionPreview, PreviewPixelsMapToTheirBlocks) {
  SceneDesc d = test::emptyScene(dvec3(0, 0, 0), dvec3(0, 0, -1), 64, 48);
  const vec3 emission(1.f, 2.f, 3.f);
  MeshDesc quad;
  quad.name = "emitter";
  quad.material = test::addMaterial(d, test::lambert(vec3(0.f), emission, true));
  quad.positions = {{-10, -10, -1}, {0.13, -10, -1}, {0.13, 0.05, -1}, {-10, 0.05, -1}};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  d.meshes.push_back(quad);
  const auto scene = Scene::build(d);
  RenderSettings s;
  s.spp = 16;
  s.threads = 2;
  FilmSnapshot preview;
  const FilmSnapshot film = renderWith(scene, s, 8, nullptr, &preview);
  ASSERT_EQ(preview.width, 8);
  ASSERT_EQ(preview.height, 6);
  int lit = 0, dark = 0;
  for (int py = 0; py < preview.height; ++py)
    for (int px = 0; px < preview.width; ++px) {
      bool allLit = true, allDark = true;
      for (int y = py * 8; y < py * 8 + 8; ++y)
        for (int x = px * 8; x < px * 8 + 8; ++x) {
          const vec3 m = film.mean[size_t(y) * film.width + x];
          allLit = allLit && m == emission;
          allDark = allDark && m == vec3(0.f);
        }
      const vec3 p = preview.mean[size_t(py) * preview.width + px];
      if (allLit) {
        EXPECT_EQ(p, emission) << "block " << px << "," << py;
        ++lit;
      }
      if (allDark) {
        EXPECT_EQ(p, vec3(0.f)) << "block " << px << "," << py;
        ++dark;
      }
    }
  EXPECT_GE(lit, 10);
  EXPECT_GE(dark, 10);
}

TEST(SessionPreview, CaptureDescribesTheCurrentEpoch) {
  const auto scene = cornellBox();
  RenderSettings s = smallSettings(2);
  RenderSession session(scene, s, scene->camera());
  session.setPreview(4);
  session.start();
  RenderSettings s2 = s;
  s2.direct = DirectTechnique::Bsdf;
  s2.width = 40;
  s2.height = 20;
  CameraDesc cam = scene->camera();
  cam.eye += vec3(10.f, 0.f, 0.f);
  session.restart(s2, cam);
  session.wait();
  const SessionCapture film = session.capture(CaptureSource::Film);
  const SessionCapture preview = session.capture(CaptureSource::Preview, kLayerVariance);
  session.stop();
  EXPECT_EQ(film.stats.epoch, 2u);
  EXPECT_EQ(film.settings.direct, DirectTechnique::Bsdf);
  EXPECT_EQ(film.camera.eye, cam.eye);
  EXPECT_EQ(film.camera.width, 40);
  EXPECT_EQ(film.image.width, 40);
  EXPECT_EQ(film.image.height, 20);
  EXPECT_EQ(film.stats.spp, 6);
  for (uint32_t n : film.image.spp) EXPECT_EQ(n, 6u);
  EXPECT_EQ(preview.image.width, 10);
  EXPECT_EQ(preview.image.height, 5);
}

}  // namespace
}  // namespace paprsek
