// Emitters as data: emissive triangle meshes, exact spheres, point lights (delta) and the
// environment (its map: environment.h), and the entries of light selection (Emitter).
// Sampling a point on one of them and the density of that sample are in
// integrator/light_sampling.h, which reads their shapes from the Scene.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "sampling/distribution1d.h"

namespace paprsek {

enum class LightType : uint8_t { Mesh, Sphere, Point, Environment };

struct Light {
  LightType type = LightType::Mesh;
  uint32_t shape = 0;        ///< mesh or sphere index in the Scene
  vec3 emission{0.f};        ///< radiance (mesh, sphere)
  bool twoSided = false;     ///< mesh/sphere emit from both faces
  vec3 position{0.f};        ///< point light
  vec3 intensity{0.f};       ///< point light, W/sr
  float area = 0.f;          ///< total emitting area (mesh, sphere)
  Distribution1D triangles;  ///< mesh: triangle by area
  std::vector<float> triangleAreas;  ///< mesh: area of each triangle
  std::vector<vec3> normals;  ///< mesh: unit normal of each triangle (as Scene::intersect's)
  vec3 boundCenter{0.f};     ///< mesh: a sphere around every vertex, for `auto`
  float boundRadius = 0.f;
  float power = 0.f;         ///< emitted flux (luminance), for power-proportional selection
  bool isDelta() const { return type == LightType::Point; }
  bool isInfinite() const { return type == LightType::Environment; }
};

/// One entry of light selection under `--lights uniform|power|tree` (Scene::emitters()): a
/// light, and for a mesh light one of its triangles, so that a mesh of many triangles is
/// selected triangle by triangle like as many lights.
inline constexpr uint32_t kWholeLight = ~0u;
struct Emitter {
  uint32_t light = 0;
  uint32_t triangle = kWholeLight;  ///< a mesh light's triangle; kWholeLight otherwise
};

/// Radiance the light emits at a surface point with geometric normal `ng` towards direction
/// `w` (pointing away from the light).
inline vec3 emittedRadiance(const Light& light, const vec3& ng, const vec3& w) {
  if (light.twoSided || glm::dot(ng, w) > 0.f) return light.emission;
  return vec3(0.f);
}

}  // namespace paprsek
