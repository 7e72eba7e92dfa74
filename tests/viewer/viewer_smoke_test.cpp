// The viewer under a virtual display (Xvfb + Mesa's software OpenGL): it starts, is driven
// (scripted input; and real X input through xdotool), restarts accumulation on an orbit and on
// a technique switch, saves a snapshot with the right metadata, and keeps screenshots in
// <build>/tests/viewer-out/smoke for people to look at. Skipped only when Xvfb is missing
// (scripts/install-deps.sh installs it, so CI runs it).
#include <gtest/gtest.h>
#include <stb_image.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "io/exr.h"
#include "xvfb_run.h"

namespace paprsek {
namespace {

using test::onPath;
using test::Png;
using test::readPng;
using test::readText;
using test::underXvfb;
using test::ViewerRun;
namespace fs = std::filesystem;

fs::path freshDir(const char* name) { return test::freshDir(PAPRSEK_TEST_OUTPUT, name); }

std::string viewerCommand(const fs::path& dir, const std::string& script) {
  return std::string(PAPRSEK_EXE) +
         " view --width 96 --height 96 --spp 0 --window 900x560 --snapshots " +
         (dir / "snapshots").string() + " --script \"" + script + "\"";
}

size_t distinctColours(const Png& p, int x0, int y0, int x1, int y1) {
  std::set<uint32_t> seen;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const unsigned char* c = &p.rgb[(size_t(y) * p.w + x) * 3];
      seen.insert(uint32_t(c[0]) << 16 | uint32_t(c[1]) << 8 | c[2]);
    }
  return seen.size();
}

// scripts/install-deps.sh installs Xvfb and xdotool, so in CI (CI=true) a missing one is a
// failure of the set-up, not a reason to skip: the test must not pass there without running.
#define REQUIRE_TOOL(present, why)                                                           \
  if (!(present)) {                                                                          \
    if (test::inCi()) FAIL() << why << " (CI=true: scripts/install-deps.sh installs it)";    \
    GTEST_SKIP() << why;                                                                     \
  }
#define REQUIRE_XVFB()                                                                     \
  REQUIRE_TOOL(onPath("xvfb-run") && onPath("Xvfb"),                                       \
               "Xvfb is not installed (apt-get install xvfb xauth libgl1-mesa-dri, or "    \
               "scripts/install-deps.sh): the viewer test needs a virtual display")

TEST(ViewerSmoke, ScriptedOrbitTechniqueSwitchAndSnapshot) {
  REQUIRE_XVFB();
  const fs::path dir = freshDir("smoke");
  const std::string script =
      "timeout 60; wait-spp 4; screenshot " + (dir / "start.png").string() +
      "; orbit 60 -20; wait-preview; wait-spp 2; view direct-light; wait-frames 2; view colour; "
      "key 2; wait-spp 4; snapshot; wait-snapshots; "
      "key H; wait-frames 2; screenshot " +
      (dir / "help.png").string() + "; key H; view rel-std-error; wait-spp 8; screenshot " +
      (dir / "viewer.png").string() + "; view albedo; wait-frames 2; snapshot; wait-snapshots; quit";
  const ViewerRun run = underXvfb(dir, viewerCommand(dir, script));
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;

  // Accumulation restarted on the orbit and on the technique switch, in that order.
  const std::regex camera(R"(restart epoch=2 cause=camera )");
  const std::regex settings(R"(restart epoch=3 cause=settings .*direct=bsdf)");
  std::smatch m1, m2;
  ASSERT_TRUE(std::regex_search(run.log, m1, camera)) << run.log;
  ASSERT_TRUE(std::regex_search(run.log, m2, settings)) << run.log;
  EXPECT_LT(m1.position(), m2.position());
  EXPECT_NE(run.log.find("first-image epoch=2"), std::string::npos) << run.log;
  EXPECT_NE(run.log.find("first-film epoch=3"), std::string::npos) << run.log;

  // The snapshot: EXR with the settings of epoch 3 and the layers asked for (the parts, which
  // the direct-light view enabled before epoch 3 began), PNG as displayed.
  std::smatch snap;
  ASSERT_TRUE(std::regex_search(run.log, snap, std::regex(R"(snapshot exr=(\S+) png=(\S+))")))
      << run.log;
  const std::string exrPath = snap[1], pngPath = snap[2];
  const std::string afterFirst = snap.suffix();
  EXPECT_NE(exrPath.find("_bsdf-"), std::string::npos) << "the name carries the settings";
  const ExrImage exr = readExr(exrPath);
  EXPECT_EQ(exr.width, 96);
  EXPECT_EQ(exr.height, 96);
  for (const char* layer : {"", "variance", "spp", "emitted", "direct_light", "direct_bsdf",
                            "indirect"})
    EXPECT_NE(exr.layer(layer), nullptr) << "layer '" << layer << "'";
  for (const char* layer : {"albedo", "normal"})
    EXPECT_EQ(exr.layer(layer), nullptr) << "layer '" << layer << "' was never asked for";
  EXPECT_EQ(exr.attribute("paprsek.partial_layers"), nullptr);
  ASSERT_NE(exr.attribute("paprsek.setting.direct"), nullptr);
  EXPECT_EQ(*exr.attribute("paprsek.setting.direct"), "bsdf");
  ASSERT_NE(exr.attribute("paprsek.spp"), nullptr);
  EXPECT_GE(std::stoi(*exr.attribute("paprsek.spp")), 4);
  ASSERT_NE(exr.attribute("paprsek.camera.eye"), nullptr);
  EXPECT_EQ(exr.attribute("paprsek.camera.eye")->find("278 273 -800"), std::string::npos)
      << "the orbit moved the camera: " << *exr.attribute("paprsek.camera.eye");
  ASSERT_NE(exr.attribute("paprsek.viewer.view"), nullptr);
  EXPECT_EQ(*exr.attribute("paprsek.viewer.view"), "colour");
  const ExrLayer* spp = exr.layer("spp");
  ASSERT_NE(spp, nullptr);
  for (float n : spp->data) ASSERT_GE(n, 4.f);
  const Png png = readPng(pngPath);
  EXPECT_EQ(png.w, 96);
  EXPECT_EQ(png.h, 96);
  EXPECT_GT(distinctColours(png, 0, 0, png.w, png.h), 50u);

  // Opening the albedo view part-way added the AOV layers without losing the image: no
  // restart, the second snapshot holds more samples than the first, and says its AOVs hold
  // fewer samples than its image.
  EXPECT_EQ(run.log.find("restart epoch=4"), std::string::npos) << run.log;
  ASSERT_TRUE(std::regex_search(afterFirst, snap, std::regex(R"(snapshot exr=(\S+) png=(\S+))")))
      << run.log;
  const ExrImage later = readExr(snap[1].str());
  ASSERT_NE(later.attribute("paprsek.spp"), nullptr);
  EXPECT_GE(std::stoi(*later.attribute("paprsek.spp")), 8);
  EXPECT_NE(later.layer("albedo"), nullptr);
  EXPECT_NE(later.layer("emitted"), nullptr);
  ASSERT_NE(later.attribute("paprsek.partial_layers"), nullptr);
  EXPECT_EQ(*later.attribute("paprsek.partial_layers"), "albedo normal");

  // Screenshots of the whole window: image and panel are drawn.
  for (const char* name : {"start.png", "help.png", "viewer.png"}) {
    const Png shot = readPng(dir / name);
    ASSERT_EQ(shot.w, 900) << name;
    ASSERT_EQ(shot.h, 560) << name;
    EXPECT_GT(distinctColours(shot, 0, 0, 500, 560), 100u) << name << ": the image area";
    EXPECT_GT(distinctColours(shot, 560, 0, 900, 560), 4u) << name << ": the panel";
  }
}

// A reference (rendered headlessly first): live metrics, the comparison views; then a second
// scene opened from the script (the path a dropped .json takes).
TEST(ViewerSmoke, ReferenceMetricsAndOpeningAScene) {
  REQUIRE_XVFB();
  const fs::path dir = freshDir("smoke-reference");
  const std::string ref = (dir / "ref.exr").string();
  ASSERT_EQ(std::system((std::string(PAPRSEK_EXE) +
                         " render --width 96 --height 96 --spp 32 --seed 7 --quiet -o " + ref)
                            .c_str()),
            0);
  const std::string script =
      "timeout 60; wait-spp 4; view difference; wait-spp 8; screenshot " +
      (dir / "difference.png").string() + "; view rel-squared-error; wait-frames 3; screenshot " +
      (dir / "rel-squared-error.png").string() + "; open " + PAPRSEK_SOURCE_DIR +
      "/assets/scenes/veach-mis.json; wait-spp 2; screenshot " + (dir / "veach.png").string() +
      "; quit";
  const ViewerRun run = underXvfb(dir, viewerCommand(dir, script) + " --ref " + ref);
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
  EXPECT_NE(run.log.find("reference path=" + ref), std::string::npos) << run.log;
  EXPECT_NE(run.log.find("scene name=veach-mis"), std::string::npos) << run.log;
  for (const char* name : {"difference.png", "rel-squared-error.png", "veach.png"})
    EXPECT_GT(distinctColours(readPng(dir / name), 0, 0, 500, 560), 20u) << name;
}

// glTF files in the viewer: a Khronos model without light (Debian's assimp-testmodels, which
// scripts/install-deps.sh installs) opens under the default studio environment, the panel says
// so, and opening the interior glTF (what a dropped file does) replaces it.
TEST(ViewerSmoke, OpensGltfFilesAndSaysHowAModelWithoutLightIsLit) {
  REQUIRE_XVFB();
  const std::string box =
      "/usr/share/assimp/models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb";
  ASSERT_TRUE(fs::exists(box)) << box << " missing: scripts/install-deps.sh installs assimp-testmodels";
  const fs::path dir = freshDir("smoke-gltf");
  const std::string script = "timeout 90; wait-spp 4; screenshot " + (dir / "box.png").string() +
                             "; open " + PAPRSEK_SOURCE_DIR +
                             "/assets/scenes/interior.glb; wait-spp 2; screenshot " +
                             (dir / "interior.png").string() + "; quit";
  std::string cmd = viewerCommand(dir, script);
  cmd.replace(cmd.find(" view "), 6, " view " + box + " ");
  const ViewerRun run = underXvfb(dir, cmd);
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
  EXPECT_NE(run.log.find("scene name=BoxTextured"), std::string::npos) << run.log;
  EXPECT_NE(run.log.find("scene name=interior"), std::string::npos) << run.log;
  EXPECT_NE(run.errors.find("has no light: lit by the default studio environment"),
            std::string::npos)
      << run.errors;
  for (const char* name : {"box.png", "interior.png"})
    EXPECT_GT(distinctColours(readPng(dir / name), 0, 0, 500, 560), 20u) << name;
}

// Metrics against a reference run only while the render shows the reference's view: an orbit
// pauses them (the log and the panel say why), R brings them back. A reference with paprsek
// metadata shows the camera of its header; one without shows the view it was loaded in.
TEST(ViewerSmoke, MetricsPauseWhileTheCameraDiffersFromTheReference) {
  REQUIRE_XVFB();
  const fs::path dir = freshDir("smoke-comparable");
  const std::string ref = (dir / "ref.exr").string();
  ASSERT_EQ(std::system((std::string(PAPRSEK_EXE) +
                         " render --width 96 --height 96 --spp 64 --seed 7 --quiet -o " + ref)
                            .c_str()),
            0);
  const auto relMseAt = [](const std::string& log, const std::string& line) {
    std::smatch m;
    if (!std::regex_search(log, m, std::regex(line + R"( .*relmse=(\S+))"))) return -1.0;
    return std::stod(m[1]);
  };
  {
    const std::string script =
        "timeout 60; wait-spp 4; orbit 60 -20; wait-spp 4; screenshot " +
        (dir / "paused.png").string() + "; key r; wait-spp 4; quit";
    const ViewerRun run = underXvfb(dir, viewerCommand(dir, script) + " --ref " + ref);
    ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
    EXPECT_NE(run.log.find("reference path=" + ref + " view=header"), std::string::npos) << run.log;
    const size_t live = run.log.find("metrics epoch=1 ");
    const size_t paused =
        run.log.find("metrics-paused epoch=2 why=\"the render has a different camera.eye (");
    const size_t resumed = run.log.find("metrics-resumed epoch=3");
    const size_t liveAgain = run.log.find("metrics epoch=3 ");
    ASSERT_NE(live, std::string::npos) << run.log;
    ASSERT_NE(paused, std::string::npos) << run.log;
    ASSERT_NE(resumed, std::string::npos) << run.log;
    ASSERT_NE(liveAgain, std::string::npos) << run.log;
    EXPECT_LT(live, paused);
    EXPECT_LT(paused, resumed);
    EXPECT_LT(resumed, liveAgain);
    EXPECT_EQ(run.log.find("metrics epoch=2 "), std::string::npos) << "metrics of the orbited view";
    // After R the metrics are of the reference's view again: the final relMSE (at 4 spp or
    // more, against 64 spp; 0.01-0.2 measured) is far below that of two different pictures
    // (about 10: the orbited view against the reference, measured below).
    const double first = relMseAt(run.log, "metrics epoch=1"), last = relMseAt(run.log, "stats");
    EXPECT_GT(first, 0.0) << run.log;
    EXPECT_GT(last, 0.0) << run.log;
    EXPECT_LT(last, 1.0) << run.log;
  }
  {
    // The same pixels without paprsek metadata: loaded after the orbit, the reference counts
    // as showing the orbited view, so there the metrics run, and R pauses them.
    ExrImage bare = readExr(ref);
    bare.attributes.clear();
    const std::string bareRef = (dir / "bare.exr").string();
    writeExr(bareRef, bare);
    const std::string script = "timeout 60; orbit 60 -20; wait-spp 2; ref " + bareRef +
                               "; wait-frames 2; key r; wait-spp 2; quit";
    const ViewerRun run = underXvfb(dir, viewerCommand(dir, script));
    ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
    EXPECT_NE(run.log.find("view=camera-at-loading"), std::string::npos) << run.log;
    // What the metrics say of a reference that does not show the view: nonsense (the bug of
    // issue 13), which is why a reference with metadata is checked against its header.
    EXPECT_GT(relMseAt(run.log, "metrics epoch=2"), 1.0) << run.log;
    EXPECT_NE(run.log.find("metrics-paused epoch=3 why=\"the render has a different camera.eye"),
              std::string::npos)
        << run.log;
  }
}

// --target-relmse in the viewer: the epoch pauses once the film's estimated relMSE reaches the
// target, the relMSE against a reference is then below the bound of cli_test's CliTarget, and
// no samples are added after the pause. The viewer checks the films it fetches (up to 10 a
// second), so on an image this small it pauses well past the target (54-166 spp, relMSE
// 0.0028-0.0073 for 0.02 measured): no lower bound here; the command line's is exact.
TEST(ViewerSmoke, TargetRelMsePausesTheRender) {
  REQUIRE_XVFB();
  const fs::path dir = freshDir("smoke-target");
  const std::string ref = (dir / "ref.exr").string();
  ASSERT_EQ(std::system((std::string(PAPRSEK_EXE) +
                         " reference --width 48 --height 48 --spp 2048 --seed 9 --sampler "
                         "independent --quiet -o " + ref)
                            .c_str()),
            0);
  const std::string cmd = std::string(PAPRSEK_EXE) +
                          " view --width 48 --height 48 --window 600x400 --spp 0 --sampler "
                          "independent --target-relmse 0.02 --ref " + ref +
                          " --script \"timeout 90; wait-paused; wait-frames 2; screenshot " +
                          (dir / "target.png").string() + "; quit\"";
  const ViewerRun run = underXvfb(dir, cmd);
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      run.log, m, std::regex(R"(target-reached epoch=1 spp=(\d+) \S+ estimated_relmse=(\S+))")))
      << run.log;
  EXPECT_GE(std::stoi(m[1]), 16);
  EXPECT_LE(std::stod(m[2]), 0.02);
  std::smatch s;
  ASSERT_TRUE(std::regex_search(run.log, s, std::regex(R"(stats .*relmse=(\S+))"))) << run.log;
  const double measured = std::stod(s[1]);
  EXPECT_LT(measured, 1.5 * 0.02 + 0.002) << run.log;  // + the 2048 spp reference's noise
  std::smatch spp;
  ASSERT_TRUE(std::regex_search(run.log, spp, std::regex(R"(stats epoch=1 spp=(\d+))")));
  EXPECT_LE(std::stoi(spp[1]), std::stoi(m[1]) + 4) << "rendering went on after the pause";
  // A new view renders towards the target again (the pause was the target's, not the user's).
  const ViewerRun again = underXvfb(
      dir, std::string(PAPRSEK_EXE) +
               " view --width 48 --height 48 --window 600x400 --spp 0 --target-relmse 0.02 "
               "--script \"timeout 90; wait-paused; orbit 20 0; wait-epoch 2; wait-paused; quit\"");
  ASSERT_EQ(again.exitCode, 0) << again.log << again.errors;
  EXPECT_NE(again.log.find("target-reached epoch=2 "), std::string::npos) << again.log;
}

// A reference of the same scene: the stats line carries its metrics, and a render at more spp
// has a smaller relMSE than one at fewer (the error falls as the render converges).
TEST(ViewerSmoke, MetricsFallAsTheRenderConverges) {
  REQUIRE_XVFB();
  const fs::path dir = freshDir("smoke-metrics");
  const std::string ref = (dir / "ref.exr").string();
  ASSERT_EQ(std::system((std::string(PAPRSEK_EXE) +
                         " render --width 48 --height 48 --spp 256 --seed 9 --quiet -o " + ref)
                            .c_str()),
            0);
  auto relMse = [&](int spp) {
    const std::string cmd = std::string(PAPRSEK_EXE) +
                            " view --width 48 --height 48 --window 600x400 --spp " +
                            std::to_string(spp) + " --ref " + ref +
                            " --script \"timeout 60; wait-spp " + std::to_string(spp) + "; quit\"";
    const ViewerRun run = underXvfb(dir, cmd);
    std::smatch m;
    EXPECT_TRUE(std::regex_search(run.log, m, std::regex(R"(stats .*relmse=(\S+))"))) << run.log;
    return m.size() > 1 ? std::stod(m[1]) : -1.0;
  };
  const double coarse = relMse(2), fine = relMse(32);
  EXPECT_GT(coarse, 0.0);
  EXPECT_GT(fine, 0.0);
  EXPECT_LT(fine, coarse);
}

// Real X events (xdotool): a left drag over the image orbits, the key 3 switches to light
// sampling, through GLFW's callbacks rather than the script's shortcuts.
TEST(ViewerSmoke, RealMouseAndKeyboardInput) {
  REQUIRE_XVFB();
  REQUIRE_TOOL(onPath("xdotool"), "xdotool is not installed (scripts/install-deps.sh)");
  const fs::path dir = freshDir("smoke-xdotool");
  const std::string viewer = viewerCommand(
      dir, "timeout 60; wait-spp 2; wait-setting direct light; wait-spp 2; screenshot " +
               (dir / "after-input.png").string() + "; quit");
  const std::string input =
      "xdotool search --sync --name paprsek > /dev/null; sleep 2; "
      "xdotool mousemove 250 280 mousedown 1 sleep 0.3 mousemove 300 290 sleep 0.3 "
      "mousemove 330 300 sleep 0.3 mouseup 1; sleep 1; xdotool key 3";
  const ViewerRun run = underXvfb(dir, viewer + " & pid=$!; " + input + "; wait $pid");
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
  EXPECT_TRUE(std::regex_search(run.log, std::regex(R"(restart epoch=2 cause=camera )")))
      << run.log;
  EXPECT_TRUE(std::regex_search(run.log, std::regex(R"(cause=settings .*direct=light)")))
      << run.log;
}

}  // namespace
}  // namespace paprsek
