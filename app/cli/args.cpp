#include "cli/args.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "io/io_error.h"
#include "io/rgb_image.h"
#include "scene/gltf_loader.h"
#include "scene/scene_error.h"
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

SceneOptions takeSceneOptions(Args& args) {
  SceneOptions o;
  if (const auto v = args.take("--gltf-scene")) {
    char* end = nullptr;
    const long n = std::strtol(v->c_str(), &end, 10);
    if (v->empty() || *end != '\0' || n < 0 || n > 1000000)
      throw UsageError("--gltf-scene: '" + *v + "' is not a scene index (0, 1, ...)");
    o.gltfScene = int(n);
  }
  if (const auto v = args.take("--camera")) o.camera = *v;
  if (const auto v = args.take("--env")) o.env = *v;
  return o;
}

bool isScenePath(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".json" || isGltfPath(path);
}

namespace {

// Whether anything in the scene emits: an emissive material on a shape, a punctual light, an
// environment or a background.
bool hasLight(const SceneDesc& d) {
  if (!d.pointLights.empty() || !d.directionalLights.empty() || d.environment ||
      !isBlack(d.background))
    return true;
  for (const MeshDesc& m : d.meshes)
    if (m.material < d.materials.size() && d.materials[m.material].isEmissive()) return true;
  for (const SphereDesc& s : d.spheres)
    if (s.material < d.materials.size() && d.materials[s.material].isEmissive()) return true;
  return false;
}

}  // namespace

LoadedScene loadScene(const std::string& path, const SceneOptions& options) {
  const bool gltf = !path.empty() && isGltfPath(path);
  if (!gltf && (options.gltfScene >= 0 || !options.camera.empty()))
    throw UsageError(std::string(options.gltfScene >= 0 ? "--gltf-scene" : "--camera") +
                     " applies to a glTF file (.gltf, .glb) only");
  SceneDesc desc;
  if (path.empty()) {
    desc = parseScene(embeddedDefaultScene(), kEmbeddedSceneName, "");
  } else if (gltf) {
    GltfOptions g;
    g.scene = options.gltfScene;
    g.camera = options.camera;
    desc = loadGltfFile(path, g);
  } else {
    desc = loadSceneFile(path);
  }
  LoadedScene out;
  if (!options.env.empty()) {
    RgbImage img;
    try {
      img = loadRgbImage(options.env);
    } catch (const IoError& e) {
      throw SceneError(options.env, "--env", e.what());
    }
    desc.environment = environmentFromImage(std::move(img), options.env, 1.f, options.env,
                                            "--env", desc.warnings);
  } else if (gltf && !hasLight(desc)) {
    // Most sample models carry no light: they are shown under the studio map at once (its
    // few negative texels, clamped as any map's, are not the user's concern).
    std::vector<std::string> ignored;
    desc.environment = environmentFromImage(
        decodeRgbExr(embeddedStudioEnvironment(), kDefaultEnvironmentName), kDefaultEnvironmentName,
        1.f, kDefaultEnvironmentName, "environment", ignored);
    out.note = std::filesystem::path(path).filename().string() +
               " has no light: lit by the default studio environment "
               "(assets/envmaps/studio.exr; --env FILE.exr replaces it)";
  }
  if (gltf && desc.meshes.empty() && desc.spheres.empty()) {
    std::string why;
    for (const std::string& w : desc.warnings) why += (why.empty() ? " (" : "; ") + w;
    throw SceneError(path, "", "nothing to render: the scene has no triangles" +
                                   (why.empty() ? std::string() : why + ")"));
  }
  out.scene = Scene::build(std::move(desc));
  out.name = path.empty() ? "cornell-box" : std::filesystem::path(path).stem().string();
  for (const std::string& w : out.scene->warnings())
    std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (!out.note.empty()) std::fprintf(stderr, "paprsek: %s\n", out.note.c_str());
  return out;
}

RenderSettings settingsFor(const Scene& scene, const std::vector<SettingField>& flags) {
  RenderSettings s;
  applyEstimator(s, Estimator::Best);
  // An estimator named by the scene or the command line first: the other fields refine it,
  // wherever they stand.
  for (const auto* list : {&scene.renderDefaults(), &flags})
    for (const SettingField& f : *list)
      if (f.key == "estimator")
        if (const auto e = parseEnum<Estimator>(f.value, kEstimatorNames)) applyEstimator(s, *e);
  for (const SettingField& f : scene.renderDefaults())
    if (f.key != "estimator") setField(s, f.key, f.value);
  // --time without --spp means "for this long", not "for this long or the scene's spp".
  bool sppGiven = false, timeGiven = false;
  for (const SettingField& f : flags) {
    if (f.key == "estimator") continue;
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
