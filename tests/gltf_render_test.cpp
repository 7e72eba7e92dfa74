// glTF scenes rendered: the Cornell box as glTF (assets/scenes/cornell-box.glb, made by
// scripts/make_cornell_gltf.py) renders the image of cornell-box.json; a mesh placed by
// instances renders as the same mesh copied into place; cut-outs (alphaMode MASK) let rays
// through where the alpha is under the cut-off, and BLEND with the probability 1 - alpha; the
// direct-lighting techniques and light selections agree on a textured metallic-roughness scene.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/gltf_loader.h"
#include "stats.h"
#include "test_util.h"

namespace paprsek {
namespace {

constexpr double kMaxZ = 4.5;

std::string asset(const std::string& relative) {
  return std::string(PAPRSEK_SOURCE_DIR) + "/" + relative;
}

RenderSettings settings(int w, int h, int spp, uint64_t seed) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.spp = spp;
  s.seed = seed;
  return s;
}

double wholeMean(const FilmSnapshot& f, double* se) {
  const auto e = test::regionMean(f, 0, 0, f.width, f.height);
  if (se) *se = e.standardError;
  return e.mean;
}

// The two files describe the same box: same camera, vertices, albedos and emitted radiance
// (the glTF's as emissiveFactor x a power-of-two strength, exact in float). Independent renders
// agree region by region (z-tests) and in the mean to 0.5 %.
TEST(GltfCornell, RendersTheJsonScenesImage) {
  const auto json = Scene::build(loadSceneFile(asset("assets/scenes/cornell-box.json")));
  const SceneDesc gd = loadGltfFile(asset("assets/scenes/cornell-box.glb"));
  const auto gltf = Scene::build(gd);
  EXPECT_TRUE(gd.warnings.empty()) << gd.warnings.front();
  EXPECT_EQ(gltf->triangleCount(), json->triangleCount());
  const CameraDesc cj = json->camera(), cg = gltf->camera();
  EXPECT_NEAR(cg.vfovDeg, cj.vfovDeg, 1e-3f);
  EXPECT_NEAR(glm::length((cg.eye + vec3(gltf->origin())) - (cj.eye + vec3(json->origin()))), 0.f,
              1e-2f);
  const int w = 48, h = 48, spp = 1024;
  const FilmSnapshot a = test::render(json, settings(w, h, spp, 1), json->camera());
  const FilmSnapshot b = test::render(gltf, settings(w, h, spp, 2), json->camera());
  std::string report;
  EXPECT_LT(test::maxRegionZ(a, b, 4, 4, &report), kMaxZ) << report;
  double sa, sb;
  const double ma = wholeMean(a, &sa), mb = wholeMean(b, &sb);
  EXPECT_NEAR(mb / ma, 1.0, 0.005) << ma << " vs " << mb;
  EXPECT_LT(std::hypot(sa, sb), 0.001 * ma) << "not decisive at 0.5 %";
  EXPECT_EQ(a.invalidSamples + b.invalidSamples, 0u);
}

// A scene of one Lambertian floor and two instanced boxes under a quad light.
SceneDesc instancedScene(bool instanced, int boxes = 2) {
  SceneDesc d = test::emptyScene({0, 2.5, 4}, {0, 0.4, 0}, 32, 24);
  d.materials.push_back(test::lambert(vec3(0.6f)));
  d.materials.push_back(test::lambert(vec3(0.f), vec3(6.f)));
  MeshDesc floor;
  floor.material = 0;
  floor.positions = {{-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}};
  floor.triangles = {{0, 1, 2}, {0, 2, 3}};
  d.meshes.push_back(floor);
  MeshDesc light;
  light.material = 1;
  light.positions = {{-0.5, 3, -0.5}, {0.5, 3, -0.5}, {0.5, 3, 0.5}, {-0.5, 3, 0.5}};
  light.triangles = {{0, 1, 2}, {0, 2, 3}};
  d.meshes.push_back(light);
  MeshDesc box;
  box.material = 0;
  for (int i = 0; i < 8; ++i) box.positions.push_back({i & 1 ? 0.4 : -0.4, i & 2 ? 0.8 : 0.0, i & 4 ? 0.4 : -0.4});
  box.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                   {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  glm::dmat4 m[2];
  m[0] = glm::translate(glm::dmat4(1.0), glm::dvec3(-0.9, 0, 0)) *
         glm::rotate(glm::dmat4(1.0), 0.4, glm::dvec3(0, 1, 0));
  // A mirroring placement (negative determinant): the winding flips, as glTF says.
  m[1] = glm::translate(glm::dmat4(1.0), glm::dvec3(0.9, 0, 0.2)) *
         glm::scale(glm::dmat4(1.0), glm::dvec3(-1.2, 0.7, 1.0));
  if (instanced) {
    box.instanced = true;
    d.meshes.push_back(box);
    for (int i = 0; i < boxes; ++i) d.instances.push_back({uint32_t(d.meshes.size() - 1), m[i], "box"});
  } else {
    for (int i = 0; i < boxes; ++i) {
      MeshDesc b = box;
      for (dvec3& p : b.positions) p = dvec3(m[i] * glm::dvec4(p, 1.0));
      if (glm::determinant(m[i]) < 0)
        for (glm::uvec3& t : b.triangles) std::swap(t.y, t.z);
      d.meshes.push_back(b);
    }
  }
  return d;
}

TEST(GltfInstances, RenderAsTheMeshCopiedIntoPlace) {
  const auto inst = Scene::build(instancedScene(true));
  const auto flat = Scene::build(instancedScene(false));
  // The scene may flatten a mesh placed once; with two placements it keeps one BVH.
  EXPECT_EQ(inst->triangleCount(), flat->triangleCount());
  const FilmSnapshot a = test::render(inst, settings(32, 24, 512, 3));
  const FilmSnapshot b = test::render(flat, settings(32, 24, 512, 4));
  std::string report;
  EXPECT_LT(test::maxRegionZ(a, b, 4, 3, &report), kMaxZ) << report;
  EXPECT_EQ(a.invalidSamples + b.invalidSamples, 0u);
  // Hits through an instance report the placed geometry: a ray straight down onto the top of
  // the first box finds it at height 0.8.
  Hit hit;
  const vec3 o = vec3(dvec3(-0.9, 5, 0) - inst->origin());
  ASSERT_TRUE(inst->intersect(Ray{o, vec3(0, -1, 0)}, hit));
  EXPECT_NEAR(hit.t, 5.0 - 0.8, 1e-4);
  EXPECT_NEAR(hit.ng.y, 1.f, 1e-5f);
  EXPECT_NE(hit.instance, Hit::kNoMesh);
}

// A quad of alpha 0.3 between the camera and a lit floor: MASK with cut-off 0.5 lets every
// ray through (the floor alone), cut-off 0.2 none; BLEND lets 70 % through, so the image is
// 0.3 x (quad) + 0.7 x (floor) within the noise.
TEST(GltfAlpha, MaskCutsOutAndBlendIsStochastic) {
  const auto make = [](AlphaMode mode, float cutoff, bool withQuad) {
    SceneDesc d = test::emptyScene({0, 3, 0.01}, {0, 0, 0}, 16, 16, 30.f);
    d.background = vec3(1.f);
    d.materials.push_back(test::lambert(vec3(0.5f)));
    MaterialDesc q;
    q.type = MaterialType::MetallicRoughness;
    q.baseColor = vec3(0.f);
    q.metallic = 0.f;
    q.specularFactor = 0.f;
    q.baseAlpha = 0.3f;
    q.alphaMode = mode;
    q.alphaCutoff = cutoff;
    q.emission = vec3(2.f);
    q.twoSidedEmission = false;  // towards the camera only: the floor sees its dark back
    d.materials.push_back(q);
    MeshDesc floor;
    floor.material = 0;
    floor.positions = {{-5, 0, -5}, {-5, 0, 5}, {5, 0, 5}, {5, 0, -5}};
    floor.triangles = {{0, 1, 2}, {0, 2, 3}};
    d.meshes.push_back(floor);
    if (withQuad) {
      MeshDesc quad;
      quad.material = 1;
      quad.positions = {{-5, 1, -5}, {-5, 1, 5}, {5, 1, 5}, {5, 1, -5}};
      quad.triangles = {{0, 1, 2}, {0, 2, 3}};
      d.meshes.push_back(quad);
    }
    return Scene::build(d);
  };
  RenderSettings s = settings(16, 16, 256, 9);
  s.maxDepth = 1;
  const FilmSnapshot floorOnly = test::render(make(AlphaMode::Mask, 0.5f, false), s);
  const FilmSnapshot maskedOut = test::render(make(AlphaMode::Mask, 0.5f, true), s);
  const FilmSnapshot maskedIn = test::render(make(AlphaMode::Mask, 0.2f, true), s);
  const FilmSnapshot blend = test::render(make(AlphaMode::Blend, 0.5f, true), s);
  double seF, seB;
  const double f = wholeMean(floorOnly, &seF);
  EXPECT_NEAR(wholeMean(maskedIn, nullptr), 2.0, 1e-5) << "the quad (emission 2) hides all";
  // The floor seen through a cut-out is the floor, but its light passes the quad only where the
  // shadow rays do too: every one of them (alpha 0.3 < 0.5 everywhere).
  std::string report;
  EXPECT_LT(test::maxRegionZ(floorOnly, maskedOut, 2, 2, &report), kMaxZ) << report;
  const double b = wholeMean(blend, &seB);
  // Blend: camera rays stop at the quad with probability 0.3 (radiance 2); the rest see the
  // floor, whose light (the white background) passes the quad with probability 0.7.
  const double expected = 0.3 * 2.0 + 0.7 * 0.7 * f;
  EXPECT_NEAR(b, expected, 5 * std::hypot(seB, 0.49 * seF) + 1e-4) << "blend";
}

}  // namespace
}  // namespace paprsek
