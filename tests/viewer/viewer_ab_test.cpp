// The A/B split at equal time under a virtual display (Xvfb + Mesa), scripted with fixed seeds:
// it turns on and off, B renders its own settings, a camera orbit restarts both sides, the two
// sides get equal rendering time, and a snapshot writes an EXR of each side and the split PNG,
// whose halves are those two films. Skipped only when Xvfb is missing (CI installs it).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>

#include "io/exr.h"
#include "viewer/ui/colormap.h"
#include "xvfb_run.h"

namespace paprsek {
namespace {

using test::fs::path;

path freshDir(const char* name) { return test::freshDir(path(PAPRSEK_TEST_OUTPUT), name); }

std::string viewer(const path& dir, const std::string& options, const std::string& script) {
  return std::string(PAPRSEK_EXE) + " view --seed 3 --spp 0 --window 900x560 --snapshots " +
         (dir / "snapshots").string() + " " + options + " --script \"" + script + "\"";
}

// A field of the log's stats line (NaN when missing).
double statsField(const std::string& log, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(log, m, std::regex(" stats .* " + key + "=([-0-9.e+]+)"))) return NAN;
  return std::stod(m[1]);
}

TEST(ViewerAb, TurnsOnAndOffRendersBsSettingsAndRestartsBothOnAnOrbit) {
  PAPRSEK_REQUIRE_XVFB();
  const path dir = freshDir("ab-on-off");
  const std::string script =
      "timeout 90; wait-spp 2; ab-set direct light; ab on; wait-ab-setting direct light; "
      "wait-ab-spp 4; screenshot " + (dir / "ab.png").string() +
      "; orbit 60 -20; wait-ab-spp 2; ab off; wait-spp 2; quit";
  const test::ViewerRun run = test::underXvfb(dir, viewer(dir, "--width 96 --height 96", script));
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
  const std::string& log = run.log;
  // On: B's session starts (its epoch 1) as A restarts; B renders light sampling, A still MIS.
  const size_t on = log.find("ab on epoch=1 ");
  std::smatch start, orbit;
  ASSERT_NE(on, std::string::npos) << log;
  ASSERT_TRUE(std::regex_search(
      log, start, std::regex(R"(restart epoch=2 cause=ab-on \S+ direct=mis b_epoch=1 b_direct=light)")))
      << log;
  EXPECT_GT(size_t(start.position()), on);
  // The orbit restarts both.
  ASSERT_TRUE(std::regex_search(
      log, orbit, std::regex(R"(restart epoch=3 cause=camera \S+ direct=mis b_epoch=2 b_direct=light)")))
      << log;
  // Off: a summary of the split, then A alone (no restart), and no A/B in the final statistics.
  const size_t off = log.find("ab off ab=1 ");
  ASSERT_NE(off, std::string::npos) << log;
  EXPECT_GT(off, size_t(orbit.position()));
  EXPECT_EQ(log.find("restart epoch=4"), std::string::npos) << log;
  EXPECT_TRUE(std::isnan(statsField(log, "ab_a_seconds"))) << log;
  EXPECT_GE(statsField(log, "spp"), 2) << log;
  // The screenshot shows two halves and the panel.
  const test::Png shot = test::readPng(dir / "ab.png");
  EXPECT_EQ(shot.w, 900);
  EXPECT_EQ(shot.h, 560);
}

// Equal time, not equal spp: BSDF sampling (A) costs less per sample than light sampling with
// its shadow rays (B), so A gets more spp in the same time. The time each side rendered (CPU
// time per thread) must agree within 10 %. The script waits for spp rather than seconds, so
// each side renders over a second of CPU time however busy the machine is (B's 256 spp of
// 128 x 128 pixels at about 3 Msamples per second), and the scheduler's bound (a 40 ms slice
// and the UI's latency) stays a few per cent of it. The wait may take 300 s: under ASan beside
// another test of the stage, B once got a third of a core and 218 of its 256 spp in 120 s
// (2026-12-22).
TEST(ViewerAb, AAndBGetEqualRenderingTime) {
  PAPRSEK_REQUIRE_XVFB();
  const path dir = freshDir("ab-time");
  const std::string script =
      "timeout 300; set direct bsdf; ab-set direct light; ab on; wait-ab-spp 256; quit";
  const test::ViewerRun run =
      test::underXvfb(dir, viewer(dir, "--width 128 --height 128 --threads 2", script));
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
  const double a = statsField(run.log, "ab_a_seconds"), b = statsField(run.log, "ab_b_seconds");
  ASSERT_GT(a, 0.3) << run.log;
  ASSERT_GT(b, 0.3) << run.log;
  EXPECT_NEAR(a / b, 1.0, 0.10) << run.log;
  EXPECT_GE(statsField(run.log, "ab_switches"), 4) << run.log;
  EXPECT_GT(statsField(run.log, "ab_a_spp"), statsField(run.log, "ab_b_spp"))
      << "BSDF sampling is the cheaper per sample: " << run.log;
  // Wall clock: one side runs at any moment, so their running intervals fill the time from
  // the restart that began A/B to the end.
  std::smatch restart, quit;
  ASSERT_TRUE(std::regex_search(run.log, restart, std::regex(R"(t=(\S+) restart epoch=2 )")));
  ASSERT_TRUE(std::regex_search(run.log, quit, std::regex(R"(t=(\S+) stats )")));
  const double elapsed = std::stod(quit[1]) - std::stod(restart[1]);
  EXPECT_GT(statsField(run.log, "ab_a_wall_seconds") + statsField(run.log, "ab_b_wall_seconds"),
            0.9 * elapsed)
      << run.log;
}

// With an spp target, the first side to reach it sets the time both get: A (BSDF sampling, the
// cheaper) stops at its 256 spp, B (light sampling) at A's time, short of its own 256. The same
// 300 s bound on the wait as above.
TEST(ViewerAb, AnSppTargetKeepsTheTimesEqual) {
  PAPRSEK_REQUIRE_XVFB();
  const path dir = freshDir("ab-target");
  const std::string script =
      "timeout 300; set direct bsdf; ab-set direct light; ab on; wait-ab-spp 256; wait-frames 2; "
      "quit";
  const std::string cmd = std::string(PAPRSEK_EXE) +
                          " view --seed 3 --spp 256 --width 128 --height 128 --threads 2 "
                          "--window 900x560 --script \"" + script + "\"";
  const test::ViewerRun run = test::underXvfb(dir, cmd);
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
  EXPECT_EQ(statsField(run.log, "ab_a_spp"), 256) << run.log;
  EXPECT_LT(statsField(run.log, "ab_b_spp"), 256) << run.log;
  EXPECT_GT(statsField(run.log, "ab_b_spp"), 64) << run.log;
  const double a = statsField(run.log, "ab_a_seconds"), b = statsField(run.log, "ab_b_seconds");
  ASSERT_GT(a, 0.2) << run.log;
  EXPECT_NEAR(b / a, 1.0, 0.10) << run.log;
}

// sRGB 8-bit of a linear value, as shaders/display.frag shows it at exposure 0.
int srgb8(float v) {
  v = std::clamp(v, 0.f, 1.f);
  const float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
  return int(std::lround(s * 255.f));
}

// Pixels of columns [x0, x1) of the PNG within 2 levels of the EXR's display colour.
double matching(const test::Png& png, const ExrImage& exr, int x0, int x1) {
  const ExrLayer* rgb = exr.layer("");
  if (!rgb || png.w != exr.width || png.h != exr.height) return 0;
  size_t good = 0, all = 0;
  for (int y = 0; y < png.h; ++y)
    for (int x = x0; x < x1; ++x, ++all) {
      bool ok = true;
      for (int c = 0; c < 3; ++c) {
        const float v = rgb->data[(size_t(y) * png.w + x) * 3 + c];
        ok = ok && std::abs(int(png.rgb[(size_t(y) * png.w + x) * 3 + c]) - srgb8(v)) <= 2;
      }
      good += ok;
    }
  return all ? double(good) / double(all) : 0;
}

TEST(ViewerAb, SnapshotWritesBothSidesAndTheSplitAsDisplayed) {
  PAPRSEK_REQUIRE_XVFB();
  const path dir = freshDir("ab-snapshot");
  const std::string script =
      "timeout 90; set direct bsdf; ab-set direct light; ab on; ab-split 0.25; wait-ab-spp 8; "
      "snapshot; wait-snapshots; quit";
  const test::ViewerRun run = test::underXvfb(dir, viewer(dir, "--width 96 --height 96", script));
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(run.log, m, std::regex(R"(snapshot exr=(\S+) png=(\S+) exr_b=(\S+))")))
      << run.log;
  const std::string exrA = m[1], pngPath = m[2], exrB = m[3];
  EXPECT_NE(exrA.find("_A_bsdf-"), std::string::npos) << exrA;
  EXPECT_NE(exrB.find("_B_light-"), std::string::npos) << exrB;
  EXPECT_NE(pngPath.find("_AB_bsdf-"), std::string::npos) << pngPath;
  EXPECT_NE(pngPath.find("_vs_light-"), std::string::npos) << pngPath;
  // Exactly two EXRs and one PNG.
  int exrs = 0, pngs = 0;
  for (const auto& f : test::fs::directory_iterator(dir / "snapshots")) {
    exrs += f.path().extension() == ".exr";
    pngs += f.path().extension() == ".png";
  }
  EXPECT_EQ(exrs, 2);
  EXPECT_EQ(pngs, 1);
  const ExrImage a = readExr(exrA), b = readExr(exrB);
  for (const ExrImage* e : {&a, &b}) {
    ASSERT_NE(e->attribute("paprsek.ab.side"), nullptr);
    ASSERT_NE(e->attribute("paprsek.setting.direct"), nullptr);
    ASSERT_NE(e->attribute("paprsek.spp"), nullptr);
    EXPECT_GE(std::stoi(*e->attribute("paprsek.spp")), 8);
  }
  EXPECT_EQ(*a.attribute("paprsek.ab.side"), "A");
  EXPECT_EQ(*b.attribute("paprsek.ab.side"), "B");
  EXPECT_EQ(*a.attribute("paprsek.setting.direct"), "bsdf");
  EXPECT_EQ(*b.attribute("paprsek.setting.direct"), "light");
  ASSERT_NE(a.attribute("paprsek.ab.other"), nullptr);
  EXPECT_EQ(*a.attribute("paprsek.ab.other"), exrB);

  // The PNG: A's film left of column 24 (0.25 of 96), the divider white, B's film right of it;
  // and the two films differ (BSDF-only direct light is far noisier), so each half matches
  // only its own side.
  const test::Png png = test::readPng(pngPath);
  ASSERT_EQ(png.w, 96);
  ASSERT_EQ(png.h, 96);
  for (int y = 0; y < png.h; ++y)
    for (int c = 0; c < 3; ++c) ASSERT_EQ(png.rgb[(size_t(y) * 96 + 24) * 3 + c], 255) << y;
  EXPECT_GT(matching(png, a, 0, 24), 0.99);
  EXPECT_GT(matching(png, b, 25, 96), 0.99);
  EXPECT_LT(matching(png, b, 0, 24), 0.8) << "the left part is not B's";
  EXPECT_LT(matching(png, a, 25, 96), 0.8) << "the right part is not A's";
}

// Pixels of columns [x0, x1) of the PNG: grey (no data: shaders/display.frag's 0.35) and false
// colour (within 2 levels of the colour map somewhere along it).
struct FractionPixels {
  int grey = 0, falseColour = 0, other = 0;
};
FractionPixels fractionPixels(const test::Png& png, int x0, int x1) {
  std::vector<glm::ivec3> map;
  for (int i = 0; i <= 1024; ++i) {
    const vec3 c = viewer::falseColour(float(i) / 1024.f);
    map.push_back(glm::ivec3(glm::round(c * 255.f)));
  }
  FractionPixels out;
  for (int y = 0; y < png.h; ++y)
    for (int x = x0; x < x1; ++x) {
      const unsigned char* p = &png.rgb[(size_t(y) * png.w + x) * 3];
      const glm::ivec3 c(p[0], p[1], p[2]);
      const auto near = [&](glm::ivec3 m) {
        return std::abs(c.x - m.x) <= 2 && std::abs(c.y - m.y) <= 2 && std::abs(c.z - m.z) <= 2;
      };
      if (near(glm::ivec3(89))) ++out.grey;
      else if (std::any_of(map.begin(), map.end(), near)) ++out.falseColour;
      else ++out.other;
    }
  return out;
}

// The guide-share view (`--guiding`): the Cornell box's light is grey (an emitter: no
// direction to draw), the rest false colour once the guide has learned. With A/B on, A
// unguided and B guided, the split shows A all grey (no data) beside B's false colour.
TEST(ViewerAb, GuideShareViewOnASingleRenderAndOnEachSide) {
  PAPRSEK_REQUIRE_XVFB();
  const path dir = freshDir("ab-guide-share");
  const std::string script =
      "timeout 120; set guiding sd-tree; view guide-share; wait-setting guiding sd-tree; "
      "wait-spp 16; wait-frames 2; snapshot; wait-snapshots; "
      "set guiding off; ab-set guiding sd-tree; ab on; ab-split 0.5; wait-setting guiding off; "
      "wait-ab-setting guiding sd-tree; wait-ab-spp 16; wait-frames 2; snapshot; wait-snapshots; "
      "quit";
  const test::ViewerRun run = test::underXvfb(dir, viewer(dir, "--width 64 --height 64", script));
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(run.log, m, std::regex(R"(snapshot exr=(\S+) png=(\S+))")))
      << run.log;
  const ExrImage single = readExr(m[1].str());
  ASSERT_NE(single.attribute("paprsek.viewer.view"), nullptr);
  EXPECT_EQ(*single.attribute("paprsek.viewer.view"), "guide-share");
  const test::Png one = test::readPng(m[2].str());
  ASSERT_EQ(one.w, 64);
  const FractionPixels p = fractionPixels(one, 0, 64);
  EXPECT_GT(p.grey, 20) << "the light";
  EXPECT_LT(p.grey, 64 * 64 / 4);
  EXPECT_EQ(p.other, 0) << "every pixel is grey or false colour";

  const std::string after = m.suffix();
  ASSERT_TRUE(std::regex_search(after, m, std::regex(R"(snapshot exr=(\S+) png=(\S+) exr_b=)")))
      << run.log;
  const test::Png split = test::readPng(m[2].str());
  ASSERT_EQ(split.w, 64);
  const FractionPixels a = fractionPixels(split, 0, 32), b = fractionPixels(split, 33, 64);
  EXPECT_EQ(a.grey, 32 * 64) << "A is not guided: no data";
  EXPECT_GT(b.falseColour, 31 * 64 / 2) << "B shows its guide";
  EXPECT_GT(b.grey, 0) << "B's half of the light";
  EXPECT_EQ(b.other, 0);
}

}  // namespace
}  // namespace paprsek
