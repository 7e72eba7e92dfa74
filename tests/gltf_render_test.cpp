// glTF scenes rendered: the Cornell box as glTF (assets/scenes/cornell-box.glb, made by
// scripts/make_cornell_gltf.py) renders the image of cornell-box.json; a mesh placed by
// instances renders as the same mesh copied into place; cut-outs (alphaMode MASK) let rays
// through where the alpha is under the cut-off, and BLEND with the probability 1 - alpha; the
// direct-lighting techniques and light selections agree on a textured metallic-roughness scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/gltf_loader.h"
#include "scene/scene_error.h"
#include "scene/scene_fingerprint.h"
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
  // 16.7 M samples each: the means' standard errors are 0.1 % (independent samples, whose
  // film variance is the true one), so 0.5 % is over 3.5 combined standard errors. Under the
  // sanitizers (10x slower) a sixteenth of that checks the same code for memory errors, the
  // means within 5 standard errors; the release stage makes the 0.5 % claim.
#ifdef PAPRSEK_SANITIZED
  const int w = 32, h = 32, spp = 1024;
  constexpr bool kDecisive = false;
#else
  const int w = 64, h = 64, spp = 4096;
  constexpr bool kDecisive = true;
#endif
  const FilmSnapshot a = test::render(json, settings(w, h, spp, 1), json->camera());
  const FilmSnapshot b = test::render(gltf, settings(w, h, spp, 2), json->camera());
  std::string report;
  EXPECT_LT(test::maxRegionZ(a, b, 4, 4, &report), kMaxZ) << report;
  double sa, sb;
  const double ma = wholeMean(a, &sa), mb = wholeMean(b, &sb);
  EXPECT_NEAR(mb, ma, 5 * std::hypot(sa, sb)) << ma << " vs " << mb;
  if (kDecisive) {
    EXPECT_NEAR(mb / ma, 1.0, 0.005) << ma << " vs " << mb;
    EXPECT_LT(std::hypot(sa, sb), 0.0014 * ma) << "not decisive at 0.5 %";
  }
  RecordProperty("mean_ratio", std::to_string(mb / ma));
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

// A textured metallic-roughness scene: a floor with base-colour, metallic-roughness and normal
// textures (checkers and bumps, 4 x 4 texels, bilinear), a rough metal box, a rough glass panel
// standing in the light (seen from both sides: light sampling reaches through it), and a quad
// light whose emission a texture scales. `punctual`: a spot and a directional light too.
SceneDesc texturedScene(bool punctual) {
  SceneDesc d = test::emptyScene({0.3, 2.2, 3.2}, {0, 0.3, 0}, 24, 16, 50.f);
  const auto image = [&](int channels, std::vector<uint8_t> data) {
    Image im;
    im.width = im.height = 4;
    im.channels = channels;
    im.data = std::move(data);
    d.images.push_back(std::move(im));
    TextureDesc t;
    t.image = uint32_t(d.images.size() - 1);
    d.textures.push_back(t);
    return int32_t(d.textures.size() - 1);
  };
  std::vector<uint8_t> checker, mr, normal, glow;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      const bool on = (x + y) % 2 == 0;
      for (const uint8_t c : on ? std::vector<uint8_t>{230, 200, 120} : std::vector<uint8_t>{40, 90, 160})
        checker.push_back(c);
      for (const uint8_t c : {uint8_t(0), uint8_t(on ? 60 : 255), uint8_t(on ? 255 : 0)}) mr.push_back(c);
      // A tilted normal per texel (unit length, encoded as glTF's n * 0.5 + 0.5).
      const vec3 n = glm::normalize(vec3(0.4f * (x - 1.5f) / 1.5f, 0.3f * (y - 1.5f) / 1.5f, 1.f));
      for (int k = 0; k < 3; ++k) normal.push_back(uint8_t(std::lround((n[k] * 0.5f + 0.5f) * 255.f)));
      for (const uint8_t c : {uint8_t(on ? 255 : 90), uint8_t(on ? 255 : 90), uint8_t(200)}) glow.push_back(c);
    }
  MaterialDesc floor;
  floor.type = MaterialType::MetallicRoughness;
  floor.baseColorTexture.texture = image(3, checker);
  floor.metallicRoughnessTexture.texture = image(3, mr);
  floor.normalTexture.texture = image(3, normal);
  floor.normalTexture.scale = vec2(1.f);
  floor.baseColorTexture.scale = vec2(2.f);  // KHR_texture_transform: the checker twice
  const uint32_t mFloor = test::addMaterial(d, floor);
  MaterialDesc metal;
  metal.type = MaterialType::MetallicRoughness;
  metal.baseColor = vec3(0.9f, 0.6f, 0.3f);
  metal.metallic = 1.f;
  metal.roughness = 0.4f;
  const uint32_t mMetal = test::addMaterial(d, metal);
  MaterialDesc glass;
  glass.type = MaterialType::MetallicRoughness;
  glass.baseColor = vec3(0.9f, 1.f, 0.95f);
  glass.metallic = 0.f;
  glass.roughness = 0.35f;
  glass.transmission = 1.f;
  glass.ior = 1.5f;
  const uint32_t mGlass = test::addMaterial(d, glass);
  MaterialDesc light;
  light.type = MaterialType::MetallicRoughness;
  light.baseColor = vec3(0.f);
  light.metallic = 0.f;
  light.specularFactor = 0.f;
  light.emission = vec3(5.f);
  light.emissiveTexture.texture = image(3, glow);
  const uint32_t mLight = test::addMaterial(d, light);
  const auto quad = [&](uint32_t mat, std::vector<dvec3> p) {
    MeshDesc m;
    m.material = mat;
    m.positions = std::move(p);
    m.normals.assign(4, glm::normalize(glm::cross(vec3(m.positions[1] - m.positions[0]),
                                                  vec3(m.positions[2] - m.positions[0]))));
    m.uv0 = {{0.f, 0.f}, {1.f, 0.f}, {1.f, 1.f}, {0.f, 1.f}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    d.meshes.push_back(std::move(m));
  };
  quad(mFloor, {{-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}});
  quad(mGlass, {{0.2, 0, -0.6}, {0.9, 0, 0.1}, {0.9, 1.1, 0.1}, {0.2, 1.1, -0.6}});
  quad(mLight, {{-1.2, 2.2, -1.0}, {0.8, 2.2, -1.0}, {0.8, 2.2, 0.4}, {-1.2, 2.2, 0.4}});
  // (The light's winding faces down: its front emits towards the floor.)
  MeshDesc box;
  box.material = mMetal;
  for (int i = 0; i < 8; ++i)
    box.positions.push_back({i & 1 ? -0.3 : -0.9, i & 2 ? 0.6 : 0.0, i & 4 ? 0.5 : -0.1});
  box.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                   {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  d.meshes.push_back(box);
  if (punctual) {
    PointLightDesc spot;
    spot.position = {1.5, 2.0, 1.2};
    spot.intensity = vec3(6.f);
    spot.spot = true;
    spot.direction = glm::normalize(vec3(-1.5f, -2.f, -1.2f));
    spot.innerConeAngle = 0.2f;
    spot.outerConeAngle = 0.5f;
    d.pointLights.push_back(spot);
    DirectionalLightDesc sun;
    sun.direction = glm::normalize(vec3(0.3f, -1.f, -0.4f));
    sun.irradiance = vec3(0.8f, 0.7f, 0.6f);
    d.directionalLights.push_back(sun);
  }
  return d;
}

RenderSettings direct(DirectTechnique t, int spp, uint64_t seed,
                      LightSelection ls = LightSelection::Power, int maxDepth = 1) {
  RenderSettings s = settings(24, 16, spp, seed);
  s.direct = t;
  s.lights = ls;
  s.maxDepth = maxDepth;
  return s;
}

// Direct light (one bounce) by BSDF sampling, light sampling and MIS: the same image, through
// the textures, the normal map, the metal and both sides of the glass.
TEST(GltfTechniques, DirectTechniquesAgreeOnATexturedScene) {
  const auto scene = Scene::build(texturedScene(false));
  const FilmSnapshot mis = test::render(scene, direct(DirectTechnique::Mis, 4096, 11));
  const FilmSnapshot bsdf = test::render(scene, direct(DirectTechnique::Bsdf, 16384, 12));
  const FilmSnapshot light = test::render(scene, direct(DirectTechnique::Light, 8192, 13));
  std::string r1, r2;
  EXPECT_LT(test::maxRegionZ(mis, bsdf, 4, 2, &r1), kMaxZ) << r1;
  EXPECT_LT(test::maxRegionZ(mis, light, 4, 2, &r2), kMaxZ) << r2;
  EXPECT_EQ(mis.invalidSamples + bsdf.invalidSamples + light.invalidSamples, 0u);
  double se;
  EXPECT_GT(wholeMean(mis, &se), 20 * se) << "a lit image";
}

// Full path tracing with the punctual lights too: light selection by power, the light tree
// (with its lobe bound at the metal) and a ray to every light estimate the same image.
TEST(GltfTechniques, LightSelectionsAgreeWithSpotAndDirectionalLights) {
  const auto scene = Scene::build(texturedScene(true));
  const FilmSnapshot power =
      test::render(scene, direct(DirectTechnique::Mis, 4096, 21, LightSelection::Power, 6));
  const FilmSnapshot tree =
      test::render(scene, direct(DirectTechnique::Mis, 4096, 22, LightSelection::Tree, 6));
  const FilmSnapshot all =
      test::render(scene, direct(DirectTechnique::Mis, 2048, 23, LightSelection::All, 6));
  std::string r1, r2;
  EXPECT_LT(test::maxRegionZ(power, tree, 4, 2, &r1), kMaxZ) << r1;
  EXPECT_LT(test::maxRegionZ(power, all, 4, 2, &r2), kMaxZ) << r2;
  EXPECT_EQ(power.invalidSamples + tree.invalidSamples + all.invalidSamples, 0u);
  double se;
  EXPECT_GT(wholeMean(power, &se), 20 * se) << "a lit image";
}

// Every Khronos model of Debian's assimp-testmodels that loads also builds and renders (8 x 8,
// 4 spp, under the studio map as the command line lights it when it has no light of its own)
// without a NaN or infinite sample: textures, tangents, alpha modes, instances and extensions
// of files no one here wrote, under the sanitizers in the asan stage.
TEST(GltfModels, EveryLoadableAssimpModelRenders) {
  const std::string root = "/usr/share/assimp/models/glTF2";
  ASSERT_TRUE(std::filesystem::is_directory(root))
      << root << " is missing: scripts/install-deps.sh installs assimp-testmodels";
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file() && isGltfPath(e.path().string())) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  const SceneDesc studio = parseScene(
      R"({"camera": {"eye": [0, 0, 1], "look_at": [0, 0, 0], "vfov": 40, "width": 8, "height": 8}, "environment": {"file": "studio.exr"},
          "shapes": [], "materials": []})",
      "studio", std::string(PAPRSEK_SOURCE_DIR) + "/assets/envmaps");
  int rendered = 0;
  for (const std::string& f : files) {
    SceneDesc d;
    try {
      d = loadGltfFile(f);
    } catch (const SceneError&) {
      continue;  // refused: gltf_test's sweep checks that this is all that happens
    }
    if (d.meshes.empty()) continue;
    d.environment = studio.environment;
    d.camera.width = d.camera.height = 8;
    const auto scene = Scene::build(d);
    const FilmSnapshot film = test::render(scene, settings(8, 8, 4, 1));
    EXPECT_EQ(film.invalidSamples, 0u) << f;
    double sum = 0;
    for (const vec3& v : film.mean) sum += v.x + v.y + v.z;
    EXPECT_TRUE(std::isfinite(sum)) << f;
    ++rendered;
  }
  // 27 of the 46 files in Debian 12's package (8 are refused, 11 hold points, lines or nothing).
  EXPECT_GE(rendered, 25) << "of " << files.size() << " files";
  RecordProperty("rendered", rendered);
}

// The normal map's frame follows glTF: tangent along +u, bitangent = w cross(n, t) pointing up
// the image (-v). A texel tilting the normal by (+0.5, +0.5) in that frame gives the same
// shading normal from vertex tangents as from the per-triangle fallback (dp/du, -dp/dv).
TEST(GltfNormalMaps, VertexTangentsAndTheFallbackFrameAgreeWithGltfsHandedness) {
  for (const bool withTangents : {true, false}) {
    SceneDesc d = test::emptyScene({0.5, 3, 1.5}, {0.5, 0, 0.5}, 4, 4);
    Image im;
    im.width = im.height = 1;
    im.channels = 3;
    const vec3 c = glm::normalize(vec3(0.5f, 0.5f, 0.7f));
    for (int k = 0; k < 3; ++k) im.data.push_back(uint8_t(std::lround((c[k] * 0.5f + 0.5f) * 255.f)));
    d.images.push_back(im);
    d.textures.push_back(TextureDesc{});
    MaterialDesc m;
    m.type = MaterialType::MetallicRoughness;
    m.normalTexture.texture = 0;
    d.materials.push_back(m);
    MeshDesc q;
    q.material = 0;
    q.positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}};
    q.uv0 = {{0.f, 0.f}, {1.f, 0.f}, {1.f, 1.f}, {0.f, 1.f}};
    q.normals.assign(4, vec3(0, 1, 0));
    q.triangles = {{0, 2, 1}, {0, 3, 2}};  // facing +y
    // dp/du = +x, dp/dv = +z: the bitangent is -z = cross(+y, +x), so w = +1.
    if (withTangents) q.tangents.assign(4, glm::vec4(1, 0, 0, 1));
    d.meshes.push_back(q);
    const auto scene = Scene::build(d);
    Hit hit;
    const vec3 o = vec3(dvec3(0.3, 2, 0.6) - scene->origin());
    ASSERT_TRUE(scene->intersect(Ray{o, vec3(0, -1, 0)}, hit));
    const vec3 ns = scene->shade(hit, true).ns;
    const vec3 decoded = vec3(2.f * im.data[0] / 255.f - 1.f, 2.f * im.data[1] / 255.f - 1.f,
                              2.f * im.data[2] / 255.f - 1.f);
    const vec3 expected = glm::normalize(decoded.x * vec3(1, 0, 0) + decoded.y * vec3(0, 0, -1) +
                                         decoded.z * vec3(0, 1, 0));
    EXPECT_NEAR(glm::dot(ns, expected), 1.f, 1e-4f)
        << (withTangents ? "vertex tangents" : "fallback") << ": " << ns.x << " " << ns.y << " "
        << ns.z;
  }
}

// Building from a description given away (what the command line and the viewer do, so a large
// file's geometry and texels are not held twice) makes the same scene as from a copy.
TEST(GltfInstances, BuildingFromAGivenAwayDescriptionMakesTheSameScene) {
  SceneDesc d = texturedScene(true);
  const SceneDesc inst = instancedScene(true);
  for (const MeshDesc& m : inst.meshes) d.meshes.push_back(m);
  for (InstanceDesc in : inst.instances) {
    in.mesh += uint32_t(d.meshes.size() - inst.meshes.size());
    d.instances.push_back(in);
  }
  for (size_t i = d.meshes.size() - inst.meshes.size(); i < d.meshes.size(); ++i)
    d.meshes[i].material = 0;
  const auto copied = Scene::build(d);
  SceneDesc given = d;
  const auto moved = Scene::build(std::move(given));
  EXPECT_EQ(sceneFingerprint(*moved), sceneFingerprint(*copied));
  EXPECT_EQ(moved->triangleCount(), copied->triangleCount());
  EXPECT_EQ(moved->textureBytes(), copied->textureBytes());
  const FilmSnapshot a = test::render(copied, settings(24, 16, 8, 5));
  const FilmSnapshot b = test::render(moved, settings(24, 16, 8, 5));
  EXPECT_EQ(a.mean, b.mean) << "the same seed renders the same image";
}

}  // namespace
}  // namespace paprsek
