// The lecture presets' table (viewer/presets.h) without a display: every preset names a scene
// that exists, a view, settings the `set` command accepts for A and B (which differ), a claim
// and a measured figure from a document that exists; scenes are found in an installed copy's
// share/paprsek and in a source tree above the build; a bad field is named; and the script's
// `preset` command checks its name.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "temp_dir.h"
#include "viewer/ab/ab_split.h"
#include "viewer/presets/presets.h"
#include "viewer/script.h"
#include "viewer/ui/views.h"

namespace paprsek::viewer {
namespace {

namespace fs = std::filesystem;

std::string valueOf(const RenderSettings& s, const std::string& key) {
  for (const SettingField& f : describe(s))
    if (f.key == key) return f.value;
  return "";
}

TEST(Presets, EveryPresetIsComplete) {
  ASSERT_GE(presets().size(), 10u);
  std::set<std::string> names;
  for (const Preset& p : presets()) {
    SCOPED_TRACE(p.name);
    EXPECT_TRUE(names.insert(p.name).second) << "duplicate name";
    EXPECT_EQ(findPreset(p.name), &p);
    EXPECT_NE(std::string(p.title), "");
    EXPECT_GT(std::string(p.claim).size(), 40u);
    EXPECT_NE(std::string(p.measured).find_first_of("0123456789"), std::string::npos)
        << "no measured number";
    EXPECT_TRUE(fs::is_regular_file(fs::path(PAPRSEK_SOURCE_DIR) / p.source)) << p.source;
    EXPECT_TRUE(fs::is_regular_file(fs::path(PAPRSEK_SOURCE_DIR) / "assets/scenes" / p.scene))
        << p.scene;
    EXPECT_TRUE(parseView(p.view).has_value()) << p.view;
    EXPECT_NE(presetNames().find(p.name), std::string::npos);
  }
  EXPECT_EQ(findPreset("no-such-preset"), nullptr);
}

TEST(Presets, SettingsParseAndAAndBDiffer) {
  for (const Preset& p : presets()) {
    SCOPED_TRACE(p.name);
    RenderSettings base, a, b;
    base.width = 32;  // the command line's flags stay where a preset does not set them
    ASSERT_EQ(presetSettings(p, base, a, b), "");
    EXPECT_FALSE(a.sameEstimator(b)) << "A and B render the same estimator";
    EXPECT_EQ(a.width, 32);
    EXPECT_EQ(b.width, 32);
    for (const SettingField& f : p.both) {
      EXPECT_EQ(valueOf(a, f.key), f.value) << f.key;
      EXPECT_EQ(valueOf(b, f.key), f.value) << f.key;
    }
    for (const SettingField& f : p.a) EXPECT_EQ(valueOf(a, f.key), f.value) << f.key;
    for (const SettingField& f : p.b) {
      EXPECT_EQ(valueOf(b, f.key), f.value) << f.key;
      EXPECT_EQ(abSettableProblem(f.key), "") << f.key;
    }
  }
}

TEST(Presets, ABadFieldIsNamed) {
  const Preset bad{"bad", "t", "cornell-box.json", {}, {}, {{"direct", "sideways"}}, "colour",
                   "c", "m", "s"};
  RenderSettings a, b;
  const std::string err = presetSettings(bad, RenderSettings{}, a, b);
  EXPECT_NE(err.find("preset bad: B: direct: 'sideways'"), std::string::npos) << err;
}

TEST(Presets, ScenesAreFoundInstalledOrInTheSourceTree) {
  const test::TempDir dir;
  // An installed copy: PREFIX/bin/paprsek, PREFIX/share/paprsek/scenes.
  dir.write("prefix/bin/paprsek", "");
  const std::string installed = dir.write("prefix/share/paprsek/scenes/veach-mis.json", "{}");
  EXPECT_EQ(findScene("veach-mis.json", dir.file("prefix/bin")), installed);
  EXPECT_EQ(findScene("cornell-box.json", dir.file("prefix/bin")).find(dir.path().string()),
            std::string::npos)
      << "found a file that is not there";
  // A build inside the source tree: SRC/build/app/paprsek, SRC/assets/scenes.
  const std::string source = dir.write("src/assets/scenes/env-courtyard.json", "{}");
  dir.write("src/build/app/paprsek", "");
  EXPECT_EQ(findScene("env-courtyard.json", dir.file("src/build/app")), source);
  // The running test binary is in this repository's build tree.
  EXPECT_FALSE(executableDir().empty());
}

TEST(Presets, TheScriptCommandChecksTheName) {
  EXPECT_EQ(parseScript("preset fig4-layers").at(0).args.at(0), "fig4-layers");
  try {
    parseScript("wait-spp 1; preset fig99");
    FAIL() << "an unknown preset parsed";
  } catch (const ScriptError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("unknown preset 'fig99'"), std::string::npos) << what;
    EXPECT_NE(what.find("fig2-bsdf-light"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace paprsek::viewer
