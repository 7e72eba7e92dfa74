#include "bench_scenes.h"

#include <map>
#include <mutex>

#include "scene/scene_loader.h"

namespace paprsek::bench {
namespace {

bool gSmoke = false;

/// An icosphere subdivided `levels` times (20 * 4^levels triangles), its radius displaced by
/// a few sines so the surface is bumpy and every triangle has its own orientation.
MeshDesc bumpySphere(dvec3 centre, double radius, int levels, uint32_t material) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<dvec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                          {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                          {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<glm::uvec3> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                               {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                               {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                               {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (dvec3& p : v) p = glm::normalize(p);
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    const auto middle = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(glm::normalize(v[a] + v[b]));
      return mid[key] = uint32_t(v.size() - 1);
    };
    std::vector<glm::uvec3> next;
    next.reserve(f.size() * 4);
    for (const glm::uvec3& tri : f) {
      const uint32_t a = middle(tri.x, tri.y), b = middle(tri.y, tri.z), c = middle(tri.z, tri.x);
      next.insert(next.end(), {{tri.x, a, c}, {tri.y, b, a}, {tri.z, c, b}, {a, b, c}});
    }
    f = std::move(next);
  }
  MeshDesc m;
  m.name = "bumpy-sphere";
  m.material = material;
  m.triangles = std::move(f);
  m.positions.reserve(v.size());
  for (const dvec3& p : v) {
    const double bump = 1.0 + 0.06 * std::sin(23 * p.x) * std::sin(19 * p.y) * std::sin(17 * p.z);
    m.positions.push_back(centre + radius * bump * p);
  }
  return m;
}

BenchScene build(const std::string& name) {
  BenchScene b;
  b.name = name;
  SceneDesc d;
  if (name == "heavy") {
    d = parseScene(embeddedDefaultScene(), "<heavy>", "");
    d.meshes.push_back(bumpySphere({278, 200, 280}, 150, gSmoke ? 3 : 7, 0));
  } else if (name == "cornell-box" || name == "veach-mis") {
    d = loadSceneFile(std::string(PAPRSEK_SOURCE_DIR) + "/assets/scenes/" + name + ".json");
  } else {
    throw std::runtime_error("unknown benchmark scene '" + name + "'");
  }
  b.scene = Scene::build(d);
  for (const SettingField& f : b.scene->renderDefaults()) setField(b.settings, f.key, f.value);
  if (gSmoke) {
    b.settings.width = 32;
    b.settings.height = 24;
  }
  return b;
}

}  // namespace

const BenchScene& benchScene(const std::string& name) {
  static std::mutex m;
  static std::map<std::string, std::unique_ptr<BenchScene>> cache;
  std::lock_guard lock(m);
  auto& slot = cache[name];
  if (!slot) slot = std::make_unique<BenchScene>(build(name));
  return *slot;
}

const std::vector<std::string>& benchSceneNames() {
  static const std::vector<std::string> names = {"cornell-box", "veach-mis", "heavy"};
  return names;
}

bool smokeMode() { return gSmoke; }
void setSmokeMode(bool on) { gSmoke = on; }

}  // namespace paprsek::bench
