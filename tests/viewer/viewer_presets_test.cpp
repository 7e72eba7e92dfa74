// The lecture presets in the viewer under a virtual display (Xvfb + Mesa), fixed seeds, tiny
// images: every preset opens with `view --preset NAME` and from the script's `preset` command
// (the Presets tab's code path), both A/B sides render samples, and A and B render the preset's
// settings (the script waits on the settings the sessions render with). Skipped only when Xvfb
// is missing (CI installs it).
#include <gtest/gtest.h>

#include "viewer/presets.h"
#include "xvfb_run.h"

namespace paprsek {
namespace {

using test::fs::path;
using viewer::Preset;

path freshDir(const std::string& name) {
  return test::freshDir(path(PAPRSEK_TEST_OUTPUT), name.c_str());
}

std::string viewer(const std::string& options, const std::string& script) {
  return std::string(PAPRSEK_EXE) + " view --seed 3 --spp 0 --width 32 --height 24 " +
         "--window 900x560 " + options + " --script \"" + script + "\"";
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

TEST(ViewerPresets, AnUnknownPresetInTheScriptIsRefusedBeforeTheWindowOpens) {
  const path dir = freshDir("preset-unknown");
  const int code = std::system((viewer("", "preset fig99; quit") + " > " +
                                (dir / "log.txt").string() + " 2> " +
                                (dir / "err.txt").string())
                                   .c_str());
  EXPECT_EQ(WEXITSTATUS(code), 2);
  const std::string err = test::readText(dir / "err.txt");
  EXPECT_NE(err.find("--script: script command 1 'preset fig99': unknown preset 'fig99'"),
            std::string::npos)
      << err;
}

}  // namespace
}  // namespace paprsek
