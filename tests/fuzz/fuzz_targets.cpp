#include "fuzz_targets.h"

#include <stb_image_write.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/rng.h"
#include "integrator/path_tracer.h"
#include "io/exr.h"
#include "io/io_error.h"
#include "io/rgb_image.h"
#include "scene/gltf_loader.h"
#include "scene/scene.h"
#include "scene/scene_error.h"
#include "scene/scene_loader.h"
#include "snapshot/snapshot.h"

namespace paprsek::fuzz {
namespace {

namespace fs = std::filesystem;

/// A private folder for the files the targets write, removed at exit. It holds `m.obj`,
/// `env.hdr` and `env.exr` so that fuzzed scenes can reference a valid OBJ and environment
/// maps by those names.
const std::string& workDir() {
  // Never destroyed: the exit handler below still needs it.
  static const std::string* const dir = [] {
    std::string tmpl = (fs::temp_directory_path() / "paprsek-fuzz-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) std::abort();
    std::ofstream(tmpl + "/m.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\n"
                                      "f 1//1 2//1 3//1\nf 2//1 4//1 3//1\n";
    std::vector<float> texels(8 * 4 * 3);
    for (size_t i = 0; i < texels.size(); ++i) texels[i] = float(i % 7) * 0.5f;
    stbi_write_hdr((tmpl + "/env.hdr").c_str(), 8, 4, 3, texels.data());
    ExrImage exr;
    exr.width = 8;
    exr.height = 4;
    exr.layers.push_back({"", 3, texels});
    writeExr(tmpl + "/env.exr", exr);
    return new std::string(tmpl);
  }();
  static const bool cleanup = [] {
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(*dir, ec);
    });
    return true;
  }();
  (void)cleanup;
  return *dir;
}

std::string writeInput(const char* name, const uint8_t* data, size_t size) {
  const std::string path = workDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

/// Whether a path's radiance may legitimately overflow a float in this scene: emission,
/// background or environment radiance above 1e6 (the loader accepts up to 1e30, and a product
/// of two such values is beyond float range), or a point light (I / d^2 grows without bound as
/// a surface approaches it). Elsewhere radiance is a product of bounded factors (albedos at
/// most 1, MIS and survival weights, area-light contributions that shrink with their pdf's
/// growth), so a non-finite sample is a bug.
bool mayOverflow(const SceneDesc& desc) {
  constexpr float kLimit = 1e6f;
  const auto big = [&](const vec3& c) { return !(std::max({c.x, c.y, c.z}) <= kLimit); };
  if (!desc.pointLights.empty() || big(desc.background)) return true;
  for (const MaterialDesc& m : desc.materials)
    if (big(m.emission)) return true;
  if (desc.environment)
    for (const vec3& t : desc.environment->texels)
      if (big(t)) return true;
  return false;
}

/// Builds the scene and traces a handful of camera paths (corners and centre of the image),
/// with the scene's own render defaults but a short depth cap so a closed white box cannot
/// turn one input into a hang. Aborts on a non-finite radiance unless `mayOverflow`.
void buildAndTrace(const SceneDesc& desc) {
  size_t triangles = 0;
  for (const MeshDesc& m : desc.meshes) triangles += m.triangles.size();
  if (triangles > 100000) return;  // valid but slow to build: not what we are looking for
  const auto scene = Scene::build(desc);
  RenderSettings settings;
  for (const SettingField& f : scene->renderDefaults()) setField(settings, f.key, f.value);
  settings.maxDepth = std::min(settings.maxDepth, 8);
  const PathTracer tracer(*scene, settings);
  const Camera camera(scene->camera());
  const float w = float(camera.width()), h = float(camera.height());
  const float xs[3] = {0.f, 0.5f * w, w - 0.5f}, ys[3] = {0.f, 0.5f * h, h - 0.5f};
  const bool mustBeFinite = !mayOverflow(desc);
  uint32_t index = 0;
  for (float y : ys)
    for (float x : xs) {
      Pcg32 rng = makeSampleRng(index++, 0, settings.seed);
      const PathSample sample = tracer.Li(camera.generateRay(x, y), rng);
      bool finite = isFinite(sample.L);
      for (const vec3& part : sample.parts) finite = finite && isFinite(part);
      if (mustBeFinite && !finite) {
        std::fprintf(stderr, "fuzz: non-finite radiance (%g %g %g) at pixel (%g, %g)\n",
                     double(sample.L.x), double(sample.L.y), double(sample.L.z), double(x),
                     double(y));
        std::abort();
      }
    }
}

}  // namespace

Outcome sceneJson(const uint8_t* data, size_t size) {
  try {
    const std::string text(reinterpret_cast<const char*>(data), size);
    buildAndTrace(parseScene(text, "fuzz.json", workDir()));
    return Outcome::Accepted;
  } catch (const SceneError&) {
  } catch (const IoError&) {
  }
  return Outcome::Rejected;
}

Outcome objFile(const uint8_t* data, size_t size) {
  static const char* const kScene = R"({
    "camera": {"eye": [0.5, 0.5, 3], "look_at": [0.5, 0.5, 0], "vfov": 60, "width": 8,
               "height": 8},
    "background": [1, 1, 1],
    "materials": [{"name": "m", "type": "lambert", "albedo": [0.5, 0.5, 0.5],
                   "emission": [1, 1, 1]}],
    "shapes": [{"type": "obj", "material": "m", "file": "fuzz.obj"}]
  })";
  writeInput("fuzz.obj", data, size);
  try {
    buildAndTrace(parseScene(kScene, "fuzz-obj.json", workDir()));
    return Outcome::Accepted;
  } catch (const SceneError&) {
  }
  return Outcome::Rejected;
}

Outcome exrFile(const uint8_t* data, size_t size) {
  const std::string path = writeInput("fuzz.exr", data, size);
  try {
    const ExrImage img = readExr(path);
    const FilmSnapshot snap = exrToSnapshot(img);
    std::string problem;
    (void)settingsFromMetadata(img.attributes, &problem);
    // Touch every pixel that was read.
    double sum = 0;
    for (const vec3& m : snap.mean) sum += double(m.x);
    for (const uint32_t n : snap.spp) sum += n;
    if (sum == -1.0) std::puts("");  // keep the loop
    return Outcome::Accepted;
  } catch (const IoError&) {
  }
  return Outcome::Rejected;
}

Outcome hdrFile(const uint8_t* data, size_t size) {
  const std::string path = writeInput("fuzz.hdr", data, size);
  try {
    const RgbImage img = loadRgbImage(path);
    double sum = 0;
    for (const vec3& p : img.pixels) sum += double(p.x + p.y + p.z);
    if (sum == -1.0) std::puts("");
    return Outcome::Accepted;
  } catch (const IoError&) {
  }
  return Outcome::Rejected;
}

Outcome gltfFile(const uint8_t* data, size_t size) {
  try {
    const SceneDesc desc =
        parseGltf(std::string(reinterpret_cast<const char*>(data), size), "fuzz.gltf", "");
    // Touch what was read, so that nothing of it is optimized away.
    double sum = 0;
    for (const MeshDesc& m : desc.meshes)
      for (const dvec3& p : m.positions) sum += p.x;
    for (const Image& i : desc.images) sum += i.data.empty() ? 0 : i.data[0];
    if (sum == -1.0) std::puts("");
    return Outcome::Accepted;
  } catch (const SceneError&) {
  }
  return Outcome::Rejected;
}

}  // namespace paprsek::fuzz
