// Restart and display logic: one restart per frame however many changes, none for a change
// back to what is rendered; the display never goes back to an older epoch or from the film to
// the preview, and it keeps the old image until the new epoch has one.
#include <gtest/gtest.h>

#include "viewer/display/display_policy.h"
#include "viewer/display/frame_pacer.h"
#include "viewer/restart_logic.h"

namespace paprsek::viewer {
namespace {

TEST(RestartLogic, CoalescesChangesIntoOneRestartPerFrame) {
  RenderSettings s;
  CameraDesc c;
  RestartLogic r(s, c);
  EXPECT_EQ(r.takeRestart(), "");
  for (int i = 1; i <= 5; ++i) {
    c.eye.x = float(i);
    r.setCamera(c);
  }
  EXPECT_EQ(r.takeRestart(), "camera");
  EXPECT_EQ(r.takeRestart(), "") << "the same state must not restart twice";
  s.direct = DirectTechnique::Bsdf;
  r.setSettings(s);
  EXPECT_EQ(r.takeRestart(), "settings");
  EXPECT_EQ(r.activeSettings().direct, DirectTechnique::Bsdf);
  s.maxDepth = 3;
  c.eye.y = 2.f;
  r.setSettings(s);
  r.setCamera(c);
  EXPECT_EQ(r.takeRestart(), "camera+settings");
}

TEST(RestartLogic, AChangeUndoneWithinAFrameRestartsNothing) {
  RenderSettings s;
  CameraDesc c;
  RestartLogic r(s, c);
  RenderSettings t = s;
  t.direct = DirectTechnique::Light;
  r.setSettings(t);
  r.setSettings(s);
  CameraDesc d = c;
  d.eye.z = 5.f;
  r.setCamera(d);
  r.setCamera(c);
  EXPECT_EQ(r.takeRestart(), "");
}

SessionStats stats(uint64_t epoch, int spp, uint64_t samples, bool preview, int block = 4) {
  SessionStats s;
  s.epoch = epoch;
  s.spp = spp;
  s.samples = samples;
  s.previewReady = preview;
  s.previewBlock = block;
  return s;
}

TEST(DisplayPolicy, PreviewFirstThenFilm) {
  DisplayPolicy p(0.1);
  EXPECT_EQ(p.decide(stats(1, 0, 0, false), 0.0), Fetch::None) << "nothing to show yet";
  EXPECT_EQ(p.decide(stats(1, 0, 100, false), 0.0), Fetch::None)
      << "a partial first pass waits for the preview";
  EXPECT_EQ(p.decide(stats(1, 0, 100, true), 0.0), Fetch::Preview);
  ASSERT_TRUE(p.accept(Fetch::Preview, stats(1, 0, 100, true), false, 0.0));
  EXPECT_EQ(p.decide(stats(1, 0, 500, true), 0.5), Fetch::None) << "until a full pass is done";
  EXPECT_EQ(p.decide(stats(1, 1, 1000, true), 0.5), Fetch::Film);
  ASSERT_TRUE(p.accept(Fetch::Film, stats(1, 1, 1000, true), false, 0.5));
  EXPECT_FALSE(p.accept(Fetch::Preview, stats(1, 1, 1000, true), false, 0.6))
      << "never back from the film to the preview";
  EXPECT_EQ(p.shownSource(), Fetch::Film);
}

TEST(DisplayPolicy, RefetchesNewSamplesAtMostEveryInterval) {
  DisplayPolicy p(0.1);
  ASSERT_TRUE(p.accept(Fetch::Film, stats(1, 1, 1000, true), false, 1.0));
  EXPECT_EQ(p.decide(stats(1, 1, 1000, true), 2.0), Fetch::None) << "no new samples";
  EXPECT_EQ(p.decide(stats(1, 1, 1500, true), 1.05), Fetch::None) << "too soon";
  EXPECT_EQ(p.decide(stats(1, 1, 1500, true), 1.1), Fetch::Film);
  p.invalidate();
  EXPECT_EQ(p.decide(stats(1, 1, 1000, true), 1.01), Fetch::Film) << "the view changed";
}

TEST(DisplayPolicy, RefreshesLessOftenAsTheRenderConverges) {
  DisplayPolicy p(0.1, 1.0);
  EXPECT_DOUBLE_EQ(p.refreshInterval(0.0), 0.1);
  EXPECT_DOUBLE_EQ(p.refreshInterval(10.0), 0.6);
  EXPECT_DOUBLE_EQ(p.refreshInterval(100.0), 1.0);
  SessionStats late = stats(1, 64, 64000, true);
  late.seconds = 30.0;
  ASSERT_TRUE(p.accept(Fetch::Film, late, false, 100.0));
  late.samples += 1000;
  EXPECT_EQ(p.decide(late, 100.5), Fetch::None);
  EXPECT_EQ(p.decide(late, 101.0), Fetch::Film);
}

// A/B: each side's policy is asked with both sides' time together, and a side with new
// samples comes along when the other refetches (one compose and upload for the pair).
TEST(DisplayPolicy, ASideRefetchesAtTheCadenceOfBothSidesTime) {
  DisplayPolicy p(0.1, 1.0);
  SessionStats side = stats(1, 8, 8000, true);
  side.seconds = 5.0;  // its own share; both sides together rendered 10 s
  ASSERT_TRUE(p.accept(Fetch::Film, side, false, 100.0));
  side.samples += 1000;
  EXPECT_EQ(p.decide(side, 100.4), Fetch::Film) << "its own 5 s: every 0.35 s";
  EXPECT_EQ(p.decide(side, 100.4, 10.0), Fetch::None) << "both sides' 10 s: every 0.6 s";
  EXPECT_EQ(p.decide(side, 100.65, 10.0), Fetch::Film);
  EXPECT_TRUE(p.hasNewSamples(side)) << "so it may come along with the other side's refetch";
  ASSERT_TRUE(p.accept(Fetch::Film, side, false, 100.45));
  EXPECT_FALSE(p.hasNewSamples(side));
  EXPECT_FALSE(p.hasNewSamples(stats(2, 0, 0, true))) << "another epoch: decide() handles it";
}

TEST(DisplayPolicy, TheFinalImageIsFetchedAtOnce) {
  DisplayPolicy p(0.1);
  ASSERT_TRUE(p.accept(Fetch::Film, stats(1, 60, 6000, true), false, 1.0));
  SessionStats done = stats(1, 64, 6400, true);
  done.finished = true;
  EXPECT_EQ(p.decide(done, 1.01), Fetch::Film) << "the viewer sleeps after the last pass";
  ASSERT_TRUE(p.accept(Fetch::Film, done, false, 1.01));
  EXPECT_EQ(p.decide(done, 5.0), Fetch::None);
}

TEST(DisplayPolicy, ANewEpochKeepsTheOldImageUntilItHasOne) {
  DisplayPolicy p(0.1);
  ASSERT_TRUE(p.accept(Fetch::Film, stats(1, 8, 8000, true), false, 1.0));
  EXPECT_EQ(p.decide(stats(2, 0, 0, false), 1.5), Fetch::None);
  EXPECT_EQ(p.shownEpoch(), 1u);
  EXPECT_EQ(p.decide(stats(2, 0, 0, true), 1.5), Fetch::Preview);
  EXPECT_FALSE(p.accept(Fetch::Preview, stats(2, 0, 0, true), true, 1.5)) << "empty image";
  ASSERT_TRUE(p.accept(Fetch::Preview, stats(2, 0, 0, true), false, 1.5));
  EXPECT_FALSE(p.accept(Fetch::Film, stats(1, 9, 9000, true), false, 1.6))
      << "an older epoch's image must never replace a newer one";
  EXPECT_EQ(p.shownEpoch(), 2u);
}

TEST(DisplayPolicy, WithoutPreviewTheFilmShowsAtOnce) {
  DisplayPolicy p(0.1);
  EXPECT_EQ(p.decide(stats(3, 0, 0, false, 0), 0.0), Fetch::None);
  EXPECT_EQ(p.decide(stats(3, 0, 10, false, 0), 0.0), Fetch::Film);
}

TEST(FramePacer, DrawsOnlyWhenAskedAndNoFasterThanTheCap) {
  FramePacer f(20.0);  // 50 ms
  EXPECT_TRUE(f.shouldDraw(0.0)) << "the first frame";
  f.drew(0.0);
  EXPECT_FALSE(f.wantsFrame());
  EXPECT_EQ(f.waitSeconds(0.0, 0.25), 0.25) << "idle: block until the next poll";
  f.request(3);
  EXPECT_FALSE(f.shouldDraw(0.02));
  EXPECT_NEAR(f.waitSeconds(0.02, 0.25), 0.03, 1e-12);
  EXPECT_TRUE(f.shouldDraw(0.05));
  f.drew(0.05);
  f.drew(0.10);
  f.drew(0.15);
  EXPECT_FALSE(f.wantsFrame());
}

}  // namespace
}  // namespace paprsek::viewer
