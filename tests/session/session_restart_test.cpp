// Restarts reuse the film (cleared lazily by generation): after any sequence of restarts, some
// while tiles are in flight, the film must be bit-identical to a fresh render of the last
// settings and camera. Nothing of an earlier epoch may survive.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "test_util.h"

namespace paprsek {
namespace {

std::shared_ptr<const Scene> cornellBox() {
  return Scene::build(parseScene(embeddedDefaultScene(), kEmbeddedSceneName, ""));
}

TEST(SessionRestart, TheFilmAfterRestartsEqualsAFreshRender) {
  const auto scene = cornellBox();
  RenderSettings a;
  a.width = 96;
  a.height = 64;
  a.spp = 0;  // unbounded: restarts hit a busy session
  a.threads = 2;
  RenderSettings b = a;
  b.spp = 8;
  b.direct = DirectTechnique::Light;
  CameraDesc camB = scene->camera();
  camB.eye += vec3(20.f, -10.f, 0.f);

  for (int preview : {0, 4}) {
    RenderSession session(scene, a, scene->camera());
    session.setPreview(preview);
    session.start();
    CameraDesc cam = scene->camera();
    for (int i = 0; i < 6; ++i) {  // restarts at different moments of a pass
      std::this_thread::sleep_for(std::chrono::milliseconds(3 * i));
      cam.eye.x += 1.f;
      session.restart(a, cam);
    }
    session.restart(b, camB);
    session.wait();
    const FilmSnapshot got = session.snapshot();
    session.stop();
    EXPECT_EQ(session.stats().epoch, 8u);

    const FilmSnapshot want = test::render(scene, b, camB);
    ASSERT_EQ(got.mean.size(), want.mean.size());
    EXPECT_TRUE(got.spp == want.spp) << "preview " << preview;
    EXPECT_TRUE(got.mean == want.mean) << "preview " << preview;
    EXPECT_TRUE(got.variance == want.variance) << "preview " << preview;
    EXPECT_EQ(got.totalSamples, want.totalSamples);
  }
}

TEST(SessionRestart, AResolutionChangeGetsAFilmOfTheNewSize) {
  const auto scene = cornellBox();
  RenderSettings s;
  s.width = 40;
  s.height = 30;
  s.spp = 2;
  RenderSession session(scene, s, scene->camera());
  session.setPreview(4);
  session.start();
  session.wait();
  s.width = 24;
  s.height = 50;
  session.restart(s, scene->camera());
  session.wait();
  const SessionCapture film = session.capture(CaptureSource::Film);
  const SessionCapture preview = session.capture(CaptureSource::Preview);
  session.stop();
  EXPECT_EQ(film.image.width, 24);
  EXPECT_EQ(film.image.height, 50);
  for (uint32_t n : film.image.spp) ASSERT_EQ(n, 2u);
  EXPECT_EQ(preview.image.width, 6);
  EXPECT_EQ(preview.image.height, 13);
}

}  // namespace
}  // namespace paprsek
