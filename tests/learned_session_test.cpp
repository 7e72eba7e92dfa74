// Learned roulette and splitting in the session (learning/rrs_cache.h, session/
// render_session.h): the iterations' barrier and ordered reduction keep a render the same bits
// whatever the thread count, restarts and stops in the middle of an iteration leave nothing
// behind, and what the viewer reads of the cache. Run under ThreadSanitizer too.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "learning/rrs_cache.h"
#include "test_util.h"

namespace paprsek {
namespace {

// The cache is reduced in tile order: the film is the same bits with 1 thread and with 3.
TEST(LearnedSurvival, BitIdenticalWhateverTheThreadCount) {
  const auto scene = test::loadAsset("assets/scenes/cornell-box.json");
  for (const Survival sv : {Survival::Ears, Survival::Adrrs, Survival::RrAlbedo}) {
    RenderSettings s = test::learnedSettings(sv, 40, 40, 32, 5);
    // rr-albedo: with the path guide (which learns in the same iterations); the others with
    // and without it.
    s.guiding = sv == Survival::Adrrs ? Guiding::Off : Guiding::SdTree;
    s.threads = 1;
    const FilmSnapshot one = test::render(scene, s);
    s.threads = 3;
    const FilmSnapshot three = test::render(scene, s);
    ASSERT_EQ(one.mean.size(), three.mean.size());
    EXPECT_EQ(std::memcmp(one.mean.data(), three.mean.data(), one.mean.size() * sizeof(vec3)), 0)
        << name(sv);
  }
}

// Restarts (a new camera, new settings) and a stop and start while the workers are inside an
// iteration, or waiting at its barrier: the render still completes, every pixel with its spp.
TEST(LearnedSession, RestartsAndStopsInTheMiddleOfAnIteration) {
  const auto scene = test::loadAsset("assets/scenes/cornell-box.json");
  RenderSettings s = test::learnedSettings(Survival::Ears, 32, 32, 64, 4);
  s.threads = 3;
  CameraDesc cam = scene->camera();
  RenderSession session(scene, s, cam);
  session.start();
  for (int i = 0; i < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(15));
    cam.eye.x += 0.01;
    s.seed += 1;
    s.survival = i == 1 ? Survival::Adrrs : Survival::Ears;
    s.guiding = i == 2 ? Guiding::SdTree : Guiding::Off;
    session.restart(s, cam);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  session.stop();
  session.start();
  session.wait();
  const SessionStats st = session.stats();
  EXPECT_TRUE(st.finished);
  EXPECT_EQ(st.spp, 64);
  EXPECT_EQ(st.learnedIterations, 6);  // 1 + 2 + ... + 32 = 63 of the 64
  const FilmSnapshot f = session.snapshot();
  for (const uint32_t n : f.spp) ASSERT_EQ(n, 64u);
  EXPECT_EQ(f.invalidSamples, 0u);
  session.stop();
}

// What the viewer shows: the first-hit factor image (asked for) and the decisions along one
// path of a pixel; neither exists under a survival that does not learn.
TEST(LearnedSurvival, FactorImageAndPathDecisionsForTheViewer) {
  const auto scene = test::loadAsset("assets/scenes/cornell-box.json");
  RenderSettings s = test::learnedSettings(Survival::Ears, 24, 24, 16, 3);
  RenderSession session(scene, s, scene->camera());
  session.setLearnedFactorImage(true);
  session.start();
  session.wait();
  const auto state = session.learnedState();
  ASSERT_TRUE(state);
  EXPECT_EQ(session.stats().learnedIterations, 4);  // 1 + 2 + 4 + 8 = 15 of 16 spp
  ASSERT_EQ(state->firstHitFactor.size(), size_t(24 * 24));
  int decided = 0;
  for (const float f : state->firstHitFactor)
    if (!std::isnan(f)) {
      ++decided;
      EXPECT_GE(f, learning::kMinFactor);
      EXPECT_LE(f, learning::kMaxFactor);
    }
  EXPECT_GT(decided, 24 * 24 / 2);  // the walls; not the light
  const auto decisions = session.learnedDecisions(12, 12);
  ASSERT_FALSE(decisions.empty());
  EXPECT_EQ(decisions.front().depth, 1);
  for (size_t i = 0; i < decisions.size(); ++i) {
    EXPECT_EQ(decisions[i].depth, int(i) + 1);
    EXPECT_GE(decisions[i].factor, learning::kMinFactor);
    EXPECT_LE(decisions[i].continuations, int(std::ceil(decisions[i].factor)));
  }
  EXPECT_TRUE(session.learnedDecisions(-1, 3).empty());
  session.stop();

  s.survival = Survival::RrAlbedo;
  RenderSession plain(scene, s, scene->camera());
  plain.start();
  plain.wait();
  EXPECT_FALSE(plain.learnedState());
  EXPECT_TRUE(plain.learnedDecisions(12, 12).empty());
  plain.stop();
}

}  // namespace
}  // namespace paprsek
