// Emitters: emissive triangle meshes (sampled by area), exact spheres (sampled by the solid
// angle of their visible cap; by area from inside), point lights (delta) and the environment
// (sampled by its map, see environment.h). Every pdf returned
// here is per solid angle at the reference point and excludes the light-pick probability,
// which the LightSampler supplies.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "sampling/distribution1d.h"

namespace paprsek {

class Scene;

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
  std::vector<vec3> normals;  ///< mesh: unit normal of each triangle (as Scene::intersect's)
  float power = 0.f;         ///< emitted flux (luminance), for power-proportional selection
  bool isDelta() const { return type == LightType::Point; }
  bool isInfinite() const { return type == LightType::Environment; }
};

struct LightSample {
  vec3 wi{0.f};     ///< unit direction from the reference point to the light
  vec3 point{0.f};  ///< the sampled point, already offset off the light's surface
  vec3 Li{0.f};     ///< radiance arriving along wi (for a point light: I / d^2)
  float pdf = 0.f;  ///< solid angle density (1 for a delta light)
  bool delta = false;
};

/// Samples a point on `light` as seen from `ref`. pdf == 0 means no sample.
LightSample sampleLight(const Scene& scene, const Light& light, const vec3& ref, vec2 u);

/// Solid-angle density with which sampleLight would produce the direction `wi` from `ref`,
/// given that the ray (ref, wi) first hits the light at `hitPoint` with geometric normal `hitNg`.
float lightPdf(const Scene& scene, const Light& light, const vec3& ref, const vec3& wi,
               const vec3& hitPoint, const vec3& hitNg);

/// Radiance the light emits at a surface point with geometric normal `ng` towards direction
/// `w` (pointing away from the light).
vec3 emittedRadiance(const Light& light, const vec3& ng, const vec3& w);

}  // namespace paprsek
