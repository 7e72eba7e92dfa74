// SessionStats::cpuSeconds, what the viewer's A/B split balances: the workers' CPU time on the
// epoch's tiles. It is at most threads x the epoch's wall-clock time, starts again at a restart,
// and counts the tiles still in flight when a pause stops the wall clock, but nothing after.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "test_util.h"

namespace paprsek {
namespace {

std::shared_ptr<const Scene> cornellBox() {
  return Scene::build(parseScene(embeddedDefaultScene(), kEmbeddedSceneName, ""));
}

TEST(SessionCpuTime, CountsTheWorkersTimeOfTheEpoch) {
  const auto scene = cornellBox();
  RenderSettings s;
  s.width = 96;
  s.height = 64;
  s.spp = 32;
  s.threads = 2;
  RenderSession session(scene, s, scene->camera());
  session.start();
  session.wait();
  const SessionStats done = session.stats();
  EXPECT_EQ(done.threads, 2);
  EXPECT_GT(done.cpuSeconds, 0.0);
  EXPECT_LE(done.cpuSeconds, 2.0 * done.seconds + 0.01);
  // A restart begins a new count: one sample per pixel costs far less than 32.
  s.spp = 1;
  session.restart(s, scene->camera());
  session.wait();
  const SessionStats again = session.stats();
  session.stop();
  EXPECT_GT(again.cpuSeconds, 0.0);
  EXPECT_LT(again.cpuSeconds, 0.5 * done.cpuSeconds);
}

TEST(SessionCpuTime, APauseStopsItOnceTheTilesInFlightAreDone) {
  const auto scene = cornellBox();
  RenderSettings s;
  s.width = 128;
  s.height = 128;
  s.spp = 0;
  s.threads = 2;
  RenderSession session(scene, s, scene->camera());
  session.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  session.setPaused(true);
  const SessionStats atPause = session.stats();
  // A 32 x 32 tile of at most 4 samples takes milliseconds: 300 ms is ample to finish it.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const SessionStats drained = session.stats();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const SessionStats later = session.stats();
  session.stop();
  EXPECT_GT(atPause.cpuSeconds, 0.0);
  EXPECT_EQ(drained.seconds, atPause.seconds) << "the wall clock stops at the pause";
  EXPECT_GE(drained.cpuSeconds, atPause.cpuSeconds);
  EXPECT_GE(drained.samples, atPause.samples);
  EXPECT_EQ(later.cpuSeconds, drained.cpuSeconds) << "nothing renders while paused";
  EXPECT_EQ(later.samples, drained.samples);
}

}  // namespace
}  // namespace paprsek
