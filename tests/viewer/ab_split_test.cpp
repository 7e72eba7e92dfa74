// The A/B split's logic without a window: the equal-time scheduler (simulated sessions whose
// clocks advance only while unpaused, with tiles still finishing after a pause), the divider
// math and the composition of the two sides' images.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "test_util.h"
#include "viewer/ab/ab_split.h"

namespace paprsek::viewer {
namespace {

TEST(AbScheduler, StartsWithAAndSwitchesOnlyWhenASideLeadsByMoreThanASlice) {
  AbScheduler s(0.04, 0.01, 0.02);
  EXPECT_DOUBLE_EQ(s.slice(0.1, 0.2), 0.01) << "at least 10 ms";
  EXPECT_DOUBLE_EQ(s.slice(1.0, 1.5), 0.02) << "2 % of the time";
  EXPECT_DOUBLE_EQ(s.slice(9.0, 9.0), 0.04) << "at most 40 ms";
  EXPECT_EQ(s.decide(0, 0, true, true), AbSide::A);
  EXPECT_EQ(s.decide(0.009, 0, true, true), AbSide::A) << "within the slice: keeps running";
  EXPECT_EQ(s.decide(0.011, 0, true, true), AbSide::B);
  EXPECT_EQ(s.decide(2.0, 2.03, true, true), AbSide::B) << "B leads by 30 ms of a 40 ms slice";
  EXPECT_EQ(s.decide(2.0, 2.05, true, true), AbSide::A);
  EXPECT_EQ(s.switches(), 2u);
  s.reset();
  EXPECT_EQ(s.decide(1.0, 0.5, true, true), AbSide::B) << "after a reset: the one behind";
}

TEST(AbScheduler, ASideThatCannotRenderLeavesTheCoresToTheOther) {
  AbScheduler s;
  EXPECT_EQ(s.decide(0, 0, false, true), AbSide::B) << "A finished";
  EXPECT_EQ(s.decide(5, 0, true, false), AbSide::A) << "B finished, A far ahead";
  EXPECT_EQ(s.decide(0, 0, false, false), AbSide::None) << "paused";
  EXPECT_EQ(s.decide(0, 0, true, true), AbSide::A);
}

// Two simulated sessions polled every `poll` seconds (the viewer's loop), each side's samples
// costing a different time per tile: a paused side's tile in flight finishes (and is charged
// to it) while the other side starts. The totals stay within a slice and a tile of each other.
TEST(AbScheduler, KeepsTheTotalsEqualWhateverTheTileCosts) {
  for (double tileB : {0.002, 0.011, 0.03}) {
    AbScheduler s;
    const double tileA = 0.005, poll = 0.01, dt = 0.0005;
    double t[2] = {0, 0};
    double inTile[2] = {0, 0};  // time left of the tile in flight
    const double tile[2] = {tileA, tileB};
    AbSide running = AbSide::None;
    double nextPoll = 0;
    for (double now = 0; now < 3.0; now += dt) {
      if (now >= nextPoll) {
        running = s.decide(t[0], t[1], true, true);
        nextPoll += poll;
      }
      for (int i = 0; i < 2; ++i) {
        const bool active = int(running) == i;
        if (active && inTile[i] <= 0) inTile[i] = tile[i];  // a new tile is issued
        if (inTile[i] > 0) {  // rendering (a paused side only finishes its tile)
          t[i] += dt;
          inTile[i] -= dt;
        }
      }
    }
    EXPECT_NEAR(t[0], t[1], 0.04 + poll + std::max(tileA, tileB) + 1e-9) << "tile B " << tileB;
    EXPECT_GT(t[0] + t[1], 2.9) << "the cores never idle";
    EXPECT_GT(s.switches(), 20u);
  }
}

// Two real sessions (BSDF- against light-sampled direct light: different costs per sample)
// under the slicer: until each has rendered 0.6 s, however busy the machine, their times agree
// within 10 %; a pause stops both, and resuming renders again.
TEST(AbTimeSlicer, GivesTwoSessionsEqualRenderingTime) {
  const auto scene = Scene::build(parseScene(embeddedDefaultScene(), kEmbeddedSceneName, ""));
  RenderSettings sa;
  sa.width = 64;
  sa.height = 64;
  sa.spp = 0;
  sa.threads = 2;
  sa.direct = DirectTechnique::Bsdf;
  RenderSettings sb = sa;
  sb.direct = DirectTechnique::Light;
  RenderSession a(scene, sa, scene->camera()), b(scene, sb, scene->camera());
  a.setPaused(true);
  b.setPaused(true);
  a.start();
  b.start();
  uint64_t switches = 0;
  {
    AbTimeSlicer slicer(a, b);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::min(abSeconds(a.stats()), abSeconds(b.stats())) < 0.6 &&
           std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    slicer.setPaused(true);
    switches = slicer.switches();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // tiles in flight finish
    const SessionStats pa = a.stats(), pb = b.stats();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    EXPECT_EQ(a.stats().samples, pa.samples) << "paused";
    EXPECT_EQ(b.stats().samples, pb.samples) << "paused";
    const double ta = abSeconds(pa), tb = abSeconds(pb);
    EXPECT_GE(ta, 0.6);
    EXPECT_GE(tb, 0.6);
    EXPECT_NEAR(ta / tb, 1.0, 0.10) << ta << " s against " << tb << " s";
    EXPECT_GT(pa.spp, pb.spp) << "BSDF sampling is cheaper per sample";
    slicer.setPaused(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    EXPECT_GT(a.stats().samples + b.stats().samples, pa.samples + pb.samples) << "resumed";
  }
  EXPECT_GE(switches, 10u);
  EXPECT_TRUE(a.stats().paused && b.stats().paused) << "the slicer leaves both paused";
  a.stop();
  b.stop();
}

TEST(AbDone, TheFirstSideToFinishSetsTheTimeOfBoth) {
  SessionStats a, b;
  a.threads = b.threads = 1;
  a.cpuSeconds = 2.0;
  b.cpuSeconds = 1.5;
  EXPECT_FALSE(abDone(a, b));
  EXPECT_FALSE(abDone(b, a));
  a.finished = true;  // A reached its spp target at 2 s
  EXPECT_TRUE(abDone(a, b));
  EXPECT_FALSE(abDone(b, a)) << "B renders on to A's time";
  b.cpuSeconds = 2.0;
  EXPECT_TRUE(abDone(b, a)) << "and stops there, before its own target";
}

TEST(AbSeconds, IsCpuTimePerThread) {
  SessionStats st;
  st.cpuSeconds = 3.0;
  st.threads = 2;
  EXPECT_DOUBLE_EQ(abSeconds(st), 1.5);
  st.threads = 0;
  EXPECT_DOUBLE_EQ(abSeconds(st), 3.0);
}

TEST(Divider, ColumnsFractionsAndHitTesting) {
  EXPECT_EQ(dividerColumn(0.5, 96), 48);
  EXPECT_EQ(dividerColumn(0.0, 96), 0);
  EXPECT_EQ(dividerColumn(1.0, 96), 96);
  EXPECT_EQ(dividerColumn(-3, 96), 0);
  EXPECT_EQ(dividerColumn(7, 96), 96);
  EXPECT_EQ(dividerColumn(std::nan(""), 96), 48);
  EXPECT_EQ(dividerColumn(0.25, 0), 0);
  EXPECT_DOUBLE_EQ(dividerFraction(150, 100, 200), 0.25);
  EXPECT_DOUBLE_EQ(dividerFraction(50, 100, 200), 0.0);
  EXPECT_DOUBLE_EQ(dividerFraction(400, 100, 200), 1.0);
  EXPECT_TRUE(nearDivider(203, 100, 200, 0.5, 6));
  EXPECT_FALSE(nearDivider(210, 100, 200, 0.5, 6));
  EXPECT_FALSE(nearDivider(200, 100, 0, 0.5, 6));
}

ViewImage filled(int w, int h, float v, Encoding e = Encoding::Radiance) {
  ViewImage img;
  img.width = w;
  img.height = h;
  img.encoding = e;
  img.pixels.assign(size_t(w) * size_t(h), vec3(v));
  return img;
}

TEST(ComposeSplit, TakesColumnsLeftOfTheDividerFromAAndTheRestFromB) {
  const ViewImage a = filled(5, 3, 1.f), b = filled(5, 3, 2.f);
  ViewImage out;
  ASSERT_TRUE(composeSplit(a, b, 2, out));
  ASSERT_EQ(out.pixels.size(), 15u);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) EXPECT_EQ(out.pixels[size_t(y * 5 + x)].x, x < 2 ? 1.f : 2.f);
  ASSERT_TRUE(composeSplit(a, b, 0, out));
  EXPECT_EQ(out.pixels[0].x, 2.f);
  ASSERT_TRUE(composeSplit(a, b, 5, out));
  EXPECT_EQ(out.pixels[4].x, 1.f);
}

TEST(ComposeSplit, BWithoutAMatchingImageShowsBlack) {
  const ViewImage a = filled(4, 2, 1.f);
  ViewImage out;
  for (const ViewImage& b : {ViewImage{}, filled(3, 2, 2.f), filled(4, 2, 2.f, Encoding::LogScalar)}) {
    ASSERT_TRUE(composeSplit(a, b, 1, out));
    EXPECT_EQ(out.pixels[0].x, 1.f);
    EXPECT_EQ(out.pixels[3].x, 0.f);
  }
  EXPECT_FALSE(composeSplit(ViewImage{}, a, 1, out));
  EXPECT_TRUE(out.pixels.empty());
}

TEST(AbSettings, BRendersAtAsResolution) {
  RenderSettings a, b;
  a.width = 96;
  a.height = 64;
  b.width = 10;
  b.direct = DirectTechnique::Light;
  const RenderSettings s = abSettingsFor(b, a);
  EXPECT_EQ(s.width, 96);
  EXPECT_EQ(s.height, 64);
  EXPECT_EQ(s.direct, DirectTechnique::Light);
  EXPECT_NE(abSettableProblem("width").find("A's resolution"), std::string::npos);
  EXPECT_EQ(abSettableProblem("direct"), "");
}

}  // namespace
}  // namespace paprsek::viewer
