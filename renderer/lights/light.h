// Emitters as data: emissive triangle meshes (their emission possibly textured), exact
// spheres, point and spot lights (delta positions), directional lights (delta directions) and
// the environment (its map: environment.h), and the entries of light selection (Emitter).
// Sampling a point on one of them and the density of that sample are in
// integrator/light_sampling.h, which reads their shapes from the Scene.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"
#include "sampling/distribution1d.h"
#include "textures/texture.h"

namespace paprsek {

enum class LightType : uint8_t { Mesh, Sphere, Point, Environment, Directional };

struct Light {
  LightType type = LightType::Mesh;
  uint32_t shape = 0;        ///< mesh or sphere index in the Scene
  vec3 emission{0.f};        ///< radiance (mesh, sphere)
  bool twoSided = false;     ///< mesh/sphere emit from both faces
  vec3 position{0.f};        ///< point light
  vec3 intensity{0.f};       ///< point light: W/sr (a spot's on its axis); directional: W/m^2
  /// A spot (a point light with a cone): its unit axis; directional: the unit direction the
  /// light travels. A point light's is zero.
  vec3 direction{0.f};
  /// A spot's falloff, glTF KHR_lights_punctual's: saturate(cos * spotScale + spotOffset)^2
  /// with cos the cosine between the axis and the direction of emission, spotScale =
  /// 1 / max(0.001, cos inner - cos outer), spotOffset = -cos outer * spotScale. A point
  /// light's (0, 1) is 1 in every direction.
  float spotScale = 0.f, spotOffset = 1.f;
  /// A mesh light whose emission an emissive texture scales: its texture and how the
  /// material reads it (emission = `emission` x the texture's sRGB-decoded rgb).
  bool textured = false;
  Texture emissionTexture;
  TextureRef emissionRef;
  float area = 0.f;          ///< total emitting area (mesh, sphere)
  Distribution1D triangles;  ///< mesh: triangle by area
  std::vector<float> triangleAreas;  ///< mesh: area of each triangle
  std::vector<float> triangleLuminance;  ///< textured mesh: each triangle's mean emitted luminance
  std::vector<vec3> normals;  ///< mesh: unit normal of each triangle (as Scene::intersect's)
  vec3 boundCenter{0.f};     ///< mesh: a sphere around every vertex, for `auto`
  float boundRadius = 0.f;
  float power = 0.f;         ///< emitted flux (luminance), for power-proportional selection
  bool isDelta() const { return type == LightType::Point || type == LightType::Directional; }
  bool isInfinite() const {
    return type == LightType::Environment || type == LightType::Directional;
  }
};

/// The spot falloff of a point light towards unit direction `w` (away from the light).
inline float spotFalloff(const Light& light, const vec3& w) {
  const float t = std::clamp(glm::dot(light.direction, w) * light.spotScale + light.spotOffset,
                             0.f, 1.f);
  return t * t;
}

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
