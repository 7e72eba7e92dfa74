// RenderSession under concurrent control: start, stop, restart, pause, camera and setting
// changes hammered from other threads while workers render and readers take snapshots (run
// under ThreadSanitizer by scripts/test.sh), and progressive renders that are paused and
// resumed or restarted many times yet end with the right spp, an unbiased mean and the very
// image an uninterrupted render gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#ifdef __linux__
#include <sys/resource.h>
#endif

#include "core/rng.h"
#include "test_util.h"

namespace paprsek {
namespace {

using namespace std::chrono_literals;

// Camera inside a closed two-sided emitting sphere of albedo a: every pixel is Le / (1 - a).
constexpr float kAlbedo = 0.5f, kLe = 0.5f;
constexpr double kExpected = kLe / (1.0 - kAlbedo);

std::shared_ptr<const Scene> furnace() {
  SceneDesc d = test::emptyScene({0.1, -0.2, 0.05}, {1, 0.3, 0.2}, 12, 10, 60.f);
  d.materials.push_back(test::lambert(vec3(kAlbedo), vec3(kLe), /*twoSided=*/true));
  SphereDesc s;
  s.center = {0, 0, 0};
  s.radius = 1.0;
  d.spheres.push_back(s);
  return Scene::build(d);
}

RenderSettings baseSettings(int spp) {
  RenderSettings s;
  s.spp = spp;
  s.threads = 2;
  s.seed = 42;
  s.width = 40;  // two tiles across, partial ones on both axes
  s.height = 36;
  return s;
}

/// The reference: the same settings rendered without interruption.
FilmSnapshot uninterrupted(const std::shared_ptr<const Scene>& scene, RenderSettings s) {
  s.threads = 1;
  return test::render(scene, s);
}

void expectFinishedAndIdentical(const RenderSession& session, const FilmSnapshot& ref, int spp) {
  const SessionStats st = session.stats();
  EXPECT_TRUE(st.finished);
  EXPECT_EQ(st.spp, spp);
  const FilmSnapshot snap = session.snapshot();
  ASSERT_EQ(snap.mean.size(), ref.mean.size());
  EXPECT_EQ(st.samples, uint64_t(spp) * snap.mean.size());
  for (size_t i = 0; i < snap.mean.size(); ++i) {
    ASSERT_EQ(snap.spp[i], uint32_t(spp)) << "pixel " << i;
    ASSERT_EQ(snap.mean[i], ref.mean[i]) << "pixel " << i;
  }
  // And the estimate is unbiased: the furnace's analytic value within 5 standard errors.
  const auto r = test::regionMean(snap, 0, 0, snap.width, snap.height);
  EXPECT_NEAR(r.mean, kExpected, 5 * r.standardError);
}

/// Waits (bounded) until `pred` holds; returns whether it did.
template <typename Pred>
bool eventually(Pred pred, std::chrono::milliseconds limit = 60000ms) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

TEST(SessionLongRun, PausedAndResumedManyTimesEndsAsAnUninterruptedRender) {
  const auto scene = furnace();
  const RenderSettings s = baseSettings(48);
  const FilmSnapshot ref = uninterrupted(scene, s);

  RenderSession session(scene, s, scene->camera());
  session.start();
  int pauses = 0;
  for (; !session.stats().finished && pauses < 10000; ++pauses) {
    session.setPaused(true);
    const SessionStats paused = session.stats();
    std::this_thread::sleep_for(200us);
    // While paused no new pass completes beyond the ones in flight.
    EXPECT_LE(session.stats().spp, paused.spp + 2 * RenderSession::sppOfPass(100));
    session.setPaused(false);
    std::this_thread::sleep_for(300us);
  }
  session.wait();
  EXPECT_GT(pauses, 3);
  expectFinishedAndIdentical(session, ref, s.spp);
}

TEST(SessionLongRun, RestartedManyTimesEndsWithTheRightSppAndImage) {
  const auto scene = furnace();
  const RenderSettings s = baseSettings(24);
  const FilmSnapshot ref = uninterrupted(scene, s);

  RenderSession session(scene, s, scene->camera());
  session.start();
  Pcg32 rng(5, 1);
  for (int i = 0; i < 300; ++i) {
    RenderSettings other = s;
    other.seed = rng.nextUint();
    other.spp = 1 + int(rng.nextUint() % 40);
    other.threads = 1 + int(rng.nextUint() % 2);  // also respawns the workers
    CameraDesc cam = scene->camera();
    cam.eye.x += 0.01f * float(i % 7);
    session.restart(other, cam);
    std::this_thread::sleep_for(std::chrono::microseconds(rng.nextUint() % 500));
  }
  session.restart(s, scene->camera());
  session.wait();
  EXPECT_EQ(session.settings(), s);
  expectFinishedAndIdentical(session, ref, s.spp);
}

TEST(SessionLongRun, StoppedAndStartedAgainContinuesTheSameAccumulation) {
  const auto scene = furnace();
  const RenderSettings s = baseSettings(32);
  const FilmSnapshot ref = uninterrupted(scene, s);
  RenderSession session(scene, s, scene->camera());
  for (int i = 0; i < 50 && !session.stats().finished; ++i) {
    session.start();
    std::this_thread::sleep_for(std::chrono::microseconds(200 + 100 * i));
    session.stop();
  }
  session.start();
  session.wait();
  expectFinishedAndIdentical(session, ref, s.spp);
}

TEST(SessionStress, ControlsHammeredFromOtherThreadsWhileRendering) {
  const auto scene = furnace();
  RenderSettings s = baseSettings(0);  // unbounded until the end
  RenderSession session(scene, s, scene->camera());
  std::atomic<int> callbacks{0};
  session.setProgressCallback([&](const SessionStats& st) {
    // A callback may read the session (it runs on a worker, without the session's lock: a
    // deadlock here hangs the test). What it reads is never older than what it was given:
    // epochs only grow, and within one epoch the counts only grow.
    const SessionStats now = session.stats();
    EXPECT_GE(now.epoch, st.epoch);
    if (now.epoch == st.epoch) {
      EXPECT_GE(now.spp, st.spp);
      EXPECT_GE(now.samples, st.samples);
    }
    callbacks.fetch_add(1);
  });
  session.start();

  std::atomic<bool> done{false};
  std::atomic<uint64_t> snapshots{0};
  // Readers: snapshots, statistics, settings and camera, continuously.
  std::thread reader([&] {
    while (!done.load()) {
      const FilmSnapshot snap = session.snapshot(snapshots % 2 ? kLayerAll : 0u);
      const SessionStats st = session.stats();
      EXPECT_EQ(snap.mean.size(), size_t(snap.width) * snap.height);
      for (size_t i = 0; i < snap.mean.size(); ++i)
        if (!isFinite(snap.mean[i])) ADD_FAILURE() << "non-finite pixel in a snapshot";
      EXPECT_EQ(st.invalidSamples, 0u);
      (void)session.settings();
      (void)session.camera();
      (void)session.threadCount();
      snapshots.fetch_add(1);
    }
  });
  // Controllers: settings and camera changes, pauses, stops and starts from two threads.
  const auto control = [&](uint64_t seed) {
    Pcg32 rng(seed, 3);
    for (int i = 0; i < 150; ++i) {
      const uint32_t op = rng.nextUint() % 6;
      RenderSettings other = s;
      other.seed = rng.nextUint() % 4;
      other.maxDepth = 1 + int(rng.nextUint() % 16);
      other.threads = 1 + int(rng.nextUint() % 3);
      other.width = 8 + int(rng.nextUint() % 40);
      other.height = 8 + int(rng.nextUint() % 40);
      CameraDesc cam = scene->camera();
      cam.eye.y += 0.02f * float(rng.nextUint() % 5);
      switch (op) {
        case 0:
          session.restart(other, session.camera());
          break;
        case 1:
          session.restart(session.settings(), cam);
          break;
        case 2:
          session.setPaused(rng.nextUint() % 2 == 0);
          break;
        case 3:
          session.stop();
          break;
        case 4:
          session.start();
          break;
        default:
          (void)session.snapshot();
          break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(rng.nextUint() % 2000));
    }
  };
  std::thread controllerA(control, 1), controllerB(control, 2);
  controllerA.join();
  controllerB.join();

  // Settle on a bounded render and check that it finishes correctly after all that.
  s.spp = 16;
  const FilmSnapshot ref = uninterrupted(scene, s);
  session.setPaused(false);
  session.restart(s, scene->camera());
  session.start();
  session.wait();
  done.store(true);
  reader.join();
  EXPECT_GT(snapshots.load(), 0u);
  EXPECT_GT(callbacks.load(), 0);
  expectFinishedAndIdentical(session, ref, s.spp);
}

#ifdef __linux__
// The nice values of this process's threads (/proc/self/task/*/stat, field 19).
std::vector<int> threadNiceValues() {
  std::vector<int> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream f(e.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    // After the ") " that closes the command name: state is field 3, nice field 19.
    std::istringstream rest(stat.substr(stat.rfind(')') + 2));
    std::string field;
    for (int k = 3; k <= 19 && rest >> field; ++k)
      if (k == 19) out.push_back(std::stoi(field));
  }
  return out;
}

// setWorkerNice lowers the workers it starts by its steps below the starting thread (capped
// at 19), and nothing else.
TEST(SessionPriority, WorkersRunBelowTheThreadThatStartsThem) {
  const int own = getpriority(PRIO_PROCESS, 0);  // this thread's (ctest may run under nice)
  const int target = std::min(own + 3, 19);
  if (target == own) GTEST_SKIP() << "this thread already runs at nice 19";
  const auto niceCount = [](int v) {
    const std::vector<int> n = threadNiceValues();
    return int(std::count(n.begin(), n.end(), v));
  };
  const int before = niceCount(target);
  RenderSession session(furnace(), baseSettings(0), furnace()->camera());
  session.setWorkerNice(3);
  session.start();
  bool seen = false;
  for (int i = 0; i < 200 && !seen; ++i) {  // the workers lower themselves as they start
    seen = niceCount(target) == before + 2;
    if (!seen) std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(seen) << "threads at nice " << target << ": " << niceCount(target) - before
                    << " of 2 workers";
  EXPECT_EQ(getpriority(PRIO_PROCESS, 0), own) << "the calling thread keeps its priority";
  session.stop();
}
#endif

TEST(SessionStress, DestroyedWhileRendering) {
  // The destructor stops and joins the workers, whatever state they are in. There is nothing
  // to compare: the test fails by a crash, a hang (CTest's timeout) or, under the sanitizers,
  // a report of a worker touching the destroyed session.
  const auto scene = furnace();
  for (int i = 0; i < 20; ++i) {
    RenderSession session(scene, baseSettings(0), scene->camera());
    session.start();
    if (i % 2) session.setPaused(true);
    if (i % 3 == 0) session.restart(baseSettings(5), scene->camera());
    std::this_thread::sleep_for(std::chrono::microseconds(100 * i));
  }
}

TEST(SessionStress, WaitReturnsWhenAnotherThreadStops) {
  const auto scene = furnace();
  RenderSession session(scene, baseSettings(0), scene->camera());
  session.start();
  std::thread stopper([&] {
    std::this_thread::sleep_for(20ms);
    session.stop();
  });
  session.wait();  // unbounded render: only stop() ends it
  stopper.join();
  EXPECT_FALSE(session.stats().finished);
  EXPECT_EQ(session.threadCount(), 0);
}

}  // namespace
}  // namespace paprsek
