#include "cli/args.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "scene/scene_loader.h"

namespace paprsek::cli {

Args::Args(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) args_.emplace_back(argv[i]);
  used_.assign(args_.size(), false);
}

std::optional<std::string> Args::take(const std::string& name, const std::string& alias) {
  for (size_t i = 0; i < args_.size(); ++i) {
    if (used_[i]) continue;
    const std::string& a = args_[i];
    const std::string eq = name + "=";
    if (a.rfind(eq, 0) == 0) {
      used_[i] = true;
      return a.substr(eq.size());
    }
    if (a == name || (!alias.empty() && a == alias)) {
      if (i + 1 >= args_.size()) throw UsageError(a + " needs a value");
      used_[i] = used_[i + 1] = true;
      return args_[i + 1];
    }
  }
  return std::nullopt;
}

bool Args::takeFlag(const std::string& name) {
  for (size_t i = 0; i < args_.size(); ++i)
    if (!used_[i] && args_[i] == name) return used_[i] = true;
  return false;
}

std::vector<SettingField> Args::takeSettingFlags() {
  std::vector<SettingField> out;
  RenderSettings probe;
  for (const SettingField& f : describe(probe)) {
    while (auto v = take("--" + f.key)) {
      const std::string err = setField(probe, f.key, *v);
      if (!err.empty()) throw UsageError("--" + f.key + ": " + err);
      out.push_back({f.key, *v});
    }
  }
  return out;
}

std::vector<std::string> Args::positionals() {
  std::vector<std::string> out;
  for (size_t i = 0; i < args_.size(); ++i) {
    if (used_[i]) continue;
    const std::string& a = args_[i];
    if (a.size() > 1 && a[0] == '-')
      throw UsageError("unknown option '" + a + "' (see paprsek --help)");
    out.push_back(a);
  }
  return out;
}

LoadedScene loadScene(const std::string& path) {
  SceneDesc desc = path.empty() ? parseScene(embeddedDefaultScene(), kEmbeddedSceneName, "")
                                : loadSceneFile(path);
  LoadedScene out;
  out.scene = Scene::build(desc);
  out.name = path.empty() ? "cornell-box" : std::filesystem::path(path).stem().string();
  for (const std::string& w : out.scene->warnings())
    std::fprintf(stderr, "warning: %s\n", w.c_str());
  return out;
}

RenderSettings settingsFor(const Scene& scene, const std::vector<SettingField>& flags) {
  RenderSettings s;
  s.sampler = kDefaultSampler;
  s.rrStartDepth = kDefaultRrStart;
  s.treeImportance = kDefaultTreeImportance;
  for (const SettingField& f : scene.renderDefaults()) setField(s, f.key, f.value);
  // --time without --spp means "for this long", not "for this long or the scene's spp".
  bool sppGiven = false, timeGiven = false;
  for (const SettingField& f : flags) {
    setField(s, f.key, f.value);
    sppGiven = sppGiven || f.key == "spp";
    timeGiven = timeGiven || f.key == "time";
  }
  if (timeGiven && !sppGiven) s.spp = 0;
  return s;
}

float parseFloat(const std::string& text, const std::string& flag) {
  char* end = nullptr;
  const float v = std::strtof(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    throw UsageError(flag + ": '" + text + "' is not a number");
  return v;
}

double parseTargetRelMse(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v) || !(v > 0))
    throw UsageError("--target-relmse: '" + text + "' is not a positive number");
  return v;
}

std::string formatSeconds(double s) {
  char buf[64];
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%dm %02ds", int(s) / 60, int(s) % 60);
  else
    std::snprintf(buf, sizeof buf, "%dh %02dm", int(s) / 3600, (int(s) / 60) % 60);
  return buf;
}

}  // namespace paprsek::cli
