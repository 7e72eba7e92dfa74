// `paprsek view [SCENE] [options]` and `paprsek` alone: the interactive viewer. Without a
// display it says so and points to `paprsek render`; `paprsek` alone then renders the default
// scene headlessly, so the README's first command does something useful anywhere.
#include <cstdio>
#include <filesystem>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/output.h"
#include "io/atomic_file.h"
#include "io/io_error.h"
#include "viewer/presets/presets.h"
#include "viewer/script.h"
#include "viewer/viewer_app.h"

namespace paprsek::cli {

int viewCommand(Args& args, bool renderWithoutDisplay) {
  viewer::ViewerOptions o;
  if (auto p = args.take("--preset")) {
    if (*p == "list") {
      for (const viewer::Preset& pr : viewer::presets())
        std::printf("%-22s %s\n", pr.name, pr.title);
      return 0;
    }
    if (!viewer::findPreset(*p))
      throw UsageError("--preset: unknown preset '" + *p + "' (valid: " + viewer::presetNames() +
                       "; --preset list describes them)");
    o.preset = *p;
  }
  o.referencePath = args.take("--ref").value_or("");
  if (auto s = args.take("--script")) {
    std::error_code ec;
    o.script = std::filesystem::is_regular_file(*s, ec) ? readFile(*s) : *s;
  }
  o.snapshotFolder = args.take("--snapshots").value_or("snapshots");
  o.exposure = parseFloat(args.take("--exposure").value_or("0"), "--exposure");
  if (auto w = args.take("--window")) {
    if (std::sscanf(w->c_str(), "%dx%d", &o.windowWidth, &o.windowHeight) != 2 ||
        o.windowWidth < 64 || o.windowHeight < 64 || o.windowWidth > 16384 ||
        o.windowHeight > 16384)
      throw UsageError("--window: '" + *w + "' is not WIDTHxHEIGHT (e.g. 1280x800)");
  }
  if (auto k = args.take("--preview-block")) {
    const float v = parseFloat(*k, "--preview-block");
    if (v < 0 || v > 64 || v != float(int(v)))
      throw UsageError("--preview-block: '" + *k + "' is not a whole number in [0, 64]");
    o.previewBlock = int(v);
  }
  if (auto f = args.take("--max-fps")) {
    o.maxFps = parseFloat(*f, "--max-fps");
    if (o.maxFps < 1 || o.maxFps > 1000) throw UsageError("--max-fps: must be in [1, 1000]");
  }
  if (auto n = args.take("--worker-nice")) {
    const float v = parseFloat(*n, "--worker-nice");
    if (v < 0 || v > 19 || v != float(int(v)))
      throw UsageError("--worker-nice: '" + *n + "' is not a whole number in [0, 19]");
    o.workerNice = int(v);
  }
  o.log = args.takeFlag("--log");
  if (auto t = args.take("--target-relmse")) o.targetRelMse = parseTargetRelMse(*t);
  if (auto l = args.take("--layers")) o.layers = cli::parseLayers(*l);
  const std::vector<SettingField> flags = args.takeSettingFlags();
  o.sceneOptions = cli::takeSceneOptions(args);
  const std::vector<std::string> pos = args.positionals();
  if (pos.size() > 1)
    throw UsageError("view takes one scene file, got " + std::to_string(pos.size()));
  o.scenePath = pos.empty() ? "" : pos[0];
  if (!o.preset.empty()) {
    if (!pos.empty())
      throw UsageError("--preset " + o.preset + " opens its own scene: drop '" + pos[0] + "'");
    const std::string file = viewer::findPreset(o.preset)->scene;
    const std::string exeDir = viewer::executableDir();
    o.scenePath = viewer::findScene(file, exeDir);
    if (o.scenePath.empty()) {
      std::string folders;
      for (const std::string& f : viewer::sceneFolders(exeDir))
        (folders += folders.empty() ? "" : ", ") += f;
      std::fprintf(stderr, "paprsek: --preset %s: its scene %s is in none of %s\n",
                   o.preset.c_str(), file.c_str(), folders.c_str());
      return 1;
    }
  }
  o.flags = flags;
  // Check the script before opening a window, so a typo fails fast and clearly.
  if (!o.script.empty()) try {
      viewer::parseScript(o.script);
    } catch (const viewer::ScriptError& e) {
      throw UsageError(std::string("--script: ") + e.what());
    }

  try {
    viewer::ViewerApp app(o);
    return app.run();
  } catch (const viewer::NoDisplayError& e) {
    std::fprintf(stderr,
                 "paprsek: cannot open the viewer: %s.\n"
                 "  For a headless render use: paprsek render [SCENE] --spp N -o out.exr\n",
                 e.what());
    if (!renderWithoutDisplay) return 1;
    std::fprintf(stderr, "  Rendering the default scene headlessly now.\n");
    std::vector<std::string> argv = {"paprsek", "render"};
    for (const SettingField& f : flags) argv.push_back("--" + f.key), argv.push_back(f.value);
    std::vector<char*> ptrs;
    for (std::string& a : argv) ptrs.push_back(a.data());
    Args renderArgs(int(ptrs.size()), ptrs.data(), 2);
    return renderCommand(renderArgs);
  }
}

}  // namespace paprsek::cli
