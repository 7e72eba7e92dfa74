// The lecture presets in the viewer under a virtual display (Xvfb + Mesa), fixed seeds, tiny
// images: every preset opens with `view --preset NAME` and from the script's `preset` command
// (the Presets tab's code path), both A/B sides render samples, and A and B render the preset's
// settings (the script waits on the settings the sessions render with). Skipped only when Xvfb
// is missing (CI installs it).
#include <gtest/gtest.h>

#include <fstream>

#include "viewer/presets/presets.h"
#include "xvfb_run.h"

namespace paprsek {
namespace {

using test::fs::path;
using viewer::Preset;

path freshDir(const std::string& name) {
  return test::freshDir(path(PAPRSEK_TEST_OUTPUT), name.c_str());
}

// The presets render their references in the background (viewer/reference_cache.h): tiny
// ones here, into the run's own cache (xvfb_run.h).
std::string viewer(const std::string& options, const std::string& script) {
  return "PAPRSEK_PRESET_REF_SPP=${PAPRSEK_PRESET_REF_SPP:-8} " + std::string(PAPRSEK_EXE) +
         " view --seed 3 --spp 0 --width 32 --height 24 " + "--window 900x560 " + options +
         " --script \"" + script + "\"";
}

// Waits until A renders the preset's settings and B its own, then until both sides show
// `spp` samples per pixel.
std::string waitsFor(const Preset& p, int spp) {
  std::string s;
  for (const auto* fields : {&p.both, &p.a})
    for (const SettingField& f : *fields) s += "wait-setting " + f.key + " " + f.value + "; ";
  for (const auto* fields : {&p.both, &p.b})
    for (const SettingField& f : *fields) s += "wait-ab-setting " + f.key + " " + f.value + "; ";
  return s + "wait-ab-spp " + std::to_string(spp) + "; ";
}

std::string sceneName(const Preset& p) {
  const std::string file = p.scene;
  return file.substr(0, file.size() - 5);  // without ".json"
}

void expectApplied(const std::string& log, const Preset& p) {
  EXPECT_NE(log.find(std::string("preset name=") + p.name + " scene=" + sceneName(p) +
                     " view=" + p.view + " "),
            std::string::npos)
      << p.name << "\n"
      << log;
}

TEST(ViewerPresets, EveryPresetOpensFromTheCommandLineAndRendersBothSides) {
  PAPRSEK_REQUIRE_XVFB();
  for (const Preset& p : viewer::presets()) {
    SCOPED_TRACE(p.name);
    const path dir = freshDir(std::string("preset-") + p.name);
    const test::ViewerRun run = test::underXvfb(
        dir, viewer(std::string("--preset ") + p.name, "timeout 90; " + waitsFor(p, 2) + "quit"));
    ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
    EXPECT_NE(run.log.find("scene name=" + sceneName(p) + " "), std::string::npos) << run.log;
    expectApplied(run.log, p);
    EXPECT_NE(run.log.find(" ab=1 "), std::string::npos) << run.log;  // A/B on at the end
  }
}

TEST(ViewerPresets, ThePresetCommandLoadsEachPresetLive) {
  PAPRSEK_REQUIRE_XVFB();
  const path dir = freshDir("preset-live");
  std::string script = "timeout 120; wait-spp 1; ";
  for (const Preset& p : viewer::presets())
    script += std::string("preset ") + p.name + "; " + waitsFor(p, 2);
  const test::ViewerRun run = test::underXvfb(dir, viewer("", script + "quit"));
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
  for (const Preset& p : viewer::presets()) expectApplied(run.log, p);
}

std::vector<path> filesIn(const path& dir) {
  std::vector<path> out;
  std::error_code ec;
  for (const auto& e : test::fs::directory_iterator(dir, ec)) out.push_back(e.path());
  return out;
}

// First open: no reference, so the preset renders one (8 spp), writes it into the cache and
// loads it, and the metrics against it appear. Second open with the same cache: loaded from
// the cache, nothing rendered.
TEST(ViewerPresets, APresetRendersItsReferenceOnceThenLoadsItFromTheCache) {
  PAPRSEK_REQUIRE_XVFB();
  const path dir = freshDir("preset-cache"), again = freshDir("preset-cache-again");
  const path cache = dir / "cache";
  const std::string env = "PAPRSEK_CACHE=" + cache.string() + " PAPRSEK_PRESET_REF_SPP=8 ";
  const std::string script =
      "timeout 90; wait-reference; wait-ab-spp 8; sleep 0.3; wait-ab-spp 16; wait-frames 3; quit";
  const test::ViewerRun first =
      test::underXvfb(dir, env + viewer("--preset samplers-sobol", script));
  ASSERT_EQ(first.exitCode, 0) << first.log << first.errors;
  EXPECT_NE(first.log.find("reference-cache render path=" + cache.string() + "/cornell-box-32x24-"),
            std::string::npos)
      << first.log;
  EXPECT_NE(first.log.find("reference-cache rendered path="), std::string::npos) << first.log;
  EXPECT_NE(first.log.find("reference path=" + cache.string()), std::string::npos) << first.log;
  EXPECT_NE(first.log.find(" view=header"), std::string::npos) << first.log;
  EXPECT_NE(first.log.find("metrics epoch="), std::string::npos) << first.log;
  EXPECT_EQ(first.log.find("reference-cache hit"), std::string::npos) << first.log;
  const std::vector<path> files = filesIn(cache);
  ASSERT_EQ(files.size(), 1u) << "only the reference, no temporary file left";
  EXPECT_EQ(files[0].extension(), ".exr");

  const test::ViewerRun second = test::underXvfb(
      again, env + viewer("--preset samplers-sobol", "timeout 60; wait-reference; quit"));
  ASSERT_EQ(second.exitCode, 0) << second.log << second.errors;
  EXPECT_NE(second.log.find("reference-cache hit path=" + files[0].string()), std::string::npos)
      << second.log;
  EXPECT_EQ(second.log.find("reference-cache render "), std::string::npos) << second.log;
  // Read off the UI thread: the read starts before the preset's first image is drawn.
  const size_t read = second.log.find("reference-cache read path=" + files[0].string());
  ASSERT_NE(read, std::string::npos) << second.log;
  EXPECT_LT(read, second.log.find("first-image ")) << second.log;
  EXPECT_EQ(filesIn(cache).size(), 1u);

  // A cache file that cannot be read (truncated, another program's) is rendered again.
  { std::ofstream(files[0], std::ios::binary | std::ios::trunc) << "not an EXR"; }
  const path third = freshDir("preset-cache-unreadable");
  const test::ViewerRun bad = test::underXvfb(
      third, env + viewer("--preset samplers-sobol", "timeout 60; wait-reference; quit"));
  ASSERT_EQ(bad.exitCode, 0) << bad.log << bad.errors;
  EXPECT_NE(bad.log.find("reference-cache unreadable path=" + files[0].string()),
            std::string::npos)
      << bad.log;
  EXPECT_NE(bad.log.find("reference-cache rendered path=" + files[0].string()), std::string::npos)
      << bad.log;
  EXPECT_EQ(filesIn(cache).size(), 1u);
}

// Opening another scene cancels the render: the partial film never becomes the cached file.
TEST(ViewerPresets, AnotherSceneCancelsTheReferenceRender) {
  PAPRSEK_REQUIRE_XVFB();
  const path dir = freshDir("preset-cache-cancel");
  const std::string env = "PAPRSEK_PRESET_REF_SPP=1000000 ";
  const std::string scene = std::string(PAPRSEK_SOURCE_DIR) + "/assets/scenes/veach-mis.json";
  const test::ViewerRun run = test::underXvfb(
      dir, env + viewer("--preset samplers-sobol",
                        "timeout 60; wait-ab-spp 2; open " + scene + "; wait-spp 2; quit"));
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
  EXPECT_NE(run.log.find("reference-cache render "), std::string::npos) << run.log;
  EXPECT_NE(run.log.find("reference-cache cancelled "), std::string::npos) << run.log;
  EXPECT_NE(run.log.find("why=\"another scene\""), std::string::npos) << run.log;
  EXPECT_EQ(run.log.find("reference-cache rendered "), std::string::npos) << run.log;
  EXPECT_TRUE(filesIn(dir / "cache").empty());
}

// A cache folder that cannot be created is a message, not a crash; the preset still renders.
TEST(ViewerPresets, AnUnwritableCacheIsAMessage) {
  PAPRSEK_REQUIRE_XVFB();
  const path dir = freshDir("preset-cache-bad");
  { std::ofstream(dir / "file") << "not a folder"; }
  const std::string env = "PAPRSEK_CACHE=" + (dir / "file" / "cache").string() + " ";
  const test::ViewerRun run =
      test::underXvfb(dir, env + viewer("--preset fig4-layers", "timeout 60; wait-ab-spp 2; quit"));
  ASSERT_EQ(run.exitCode, 0) << run.log << run.errors;
  EXPECT_NE(run.log.find("reference-cache error what=\"reference cache " + (dir / "file").string()),
            std::string::npos)
      << run.log;
}

TEST(ViewerPresets, AnUnknownPresetInTheScriptIsRefusedBeforeTheWindowOpens) {
  const path dir = freshDir("preset-unknown");
  const int code = std::system((viewer("", "preset fig99; quit") + " > " +
                                (dir / "log.txt").string() + " 2> " + (dir / "err.txt").string())
                                   .c_str());
  EXPECT_EQ(WEXITSTATUS(code), 2);
  const std::string err = test::readText(dir / "err.txt");
  EXPECT_NE(err.find("--script: script command 1 'preset fig99': unknown preset 'fig99'"),
            std::string::npos)
      << err;
}

}  // namespace
}  // namespace paprsek
