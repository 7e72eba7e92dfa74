// The immutable, render-ready scene: Embree BVH over triangle meshes and exact spheres,
// materials, lights and the light-selection distributions. Built once from a SceneDesc;
// thread-safe to query from any number of workers afterwards.
//
// Precision: positions are stored relative to `origin()` (the centre of the scene's bounds,
// computed in double), so a scene far from the world origin keeps full float precision.
// World coordinates = local + origin(). The camera is in local coordinates too.
#pragma once

#include <embree3/rtcore.h>

#include <memory>
#include <string>
#include <vector>

#include "lights/environment.h"
#include "lights/light.h"
#include "lights/light_tree.h"
#include "sampling/distribution1d.h"
#include "scene/camera.h"
#include "scene/scene_desc.h"

namespace paprsek {

struct TriangleMesh {
  std::string name;
  uint32_t material = 0;
  int32_t light = -1;  ///< index into Scene::lights() if emissive
  std::vector<vec3> positions;
  std::vector<vec3> normals;  ///< empty: flat shading
  std::vector<glm::uvec3> triangles;
};

struct Sphere {
  std::string name;
  uint32_t material = 0;
  int32_t light = -1;
  vec3 center{0.f};
  float radius = 1.f;
};

/// A ray-surface intersection, reconstructed from the surface for precision.
struct Hit {
  vec3 p;       ///< on the surface
  vec3 ng;      ///< unit geometric normal: triangle winding / sphere outward (not flipped)
  vec3 ns;      ///< unit shading normal, same hemisphere as ng
  float t;      ///< ray distance
  float error;  ///< absolute error bound of p (see core/ray_offset.h)
  uint32_t material;
  int32_t light;       ///< emitter index or -1
  uint32_t primitive;  ///< triangle index in its mesh (lightPdf needs it), or sphere index
};

/// A shadow-ray query as Embree traces it: origin, direction and the far end of the open
/// interval (0, tfar) along it.
struct ShadowRay {
  vec3 o, d;
  float tfar;
  /// The open segment from `from` to `to` (d = to - from, tfar just below 1).
  static ShadowRay segment(const vec3& from, const vec3& to) {
    return {from, to - from, 1.f - 1e-5f};
  }
  /// From `from` along `dir` to infinity.
  static ShadowRay toInfinity(const vec3& from, const vec3& dir) { return {from, dir, INFINITY}; }
};

class Scene {
 public:
  /// Throws SceneError (scene/scene_error.h) if the description cannot be built.
  static std::shared_ptr<const Scene> build(const SceneDesc& desc);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  /// Nearest hit along the ray within (0, tMax).
  bool intersect(const Ray& ray, Hit& hit, float tMax = INFINITY) const;
  /// True if anything blocks the open segment from `from` to `to`.
  bool occluded(const vec3& from, const vec3& to) const {
    return occluded(ShadowRay::segment(from, to));
  }
  /// True if anything blocks the ray from `from` along `dir` to infinity.
  bool occludedToInfinity(const vec3& from, const vec3& dir) const {
    return occluded(ShadowRay::toInfinity(from, dir));
  }
  bool occluded(const ShadowRay& ray) const;

  /// Packets for coherent rays (a pixel block's camera rays, their shadow rays): the first
  /// `n` <= 16 rays as one Embree 16-wide packet. Same results as the single-ray calls (up to
  /// the last bits of Embree's hit distance and barycentrics); `found[i]`: ray i hit, with
  /// `hits[i]` filled (tMax = infinity); `blocked[i]`: shadow ray i is blocked.
  /// Only when packets() is true.
  void intersect16(const Ray* rays, int n, Hit* hits, bool* found) const;
  void occluded16(const ShadowRay* rays, int n, bool* blocked) const;
  /// Whether this Embree build traces ray packets (it reports a native packet width; an
  /// Embree configured without EMBREE_RAY_PACKETS rejects rtcIntersect16).
  bool packets() const { return packets_; }

  const std::string& source() const { return source_; }
  const CameraDesc& camera() const { return camera_; }  ///< local coordinates
  dvec3 origin() const { return origin_; }
  vec3 boundsMin() const { return boundsMin_; }
  vec3 boundsMax() const { return boundsMax_; }

  const std::vector<MaterialDesc>& materials() const { return materials_; }
  const std::vector<TriangleMesh>& meshes() const { return meshes_; }
  const std::vector<Sphere>& spheres() const { return spheres_; }
  const std::vector<Light>& lights() const { return lights_; }
  /// Radiance arriving from infinity (constant background plus map), or null when black.
  const EnvironmentMap* environment() const { return env_.get(); }
  /// Index of the environment in lights(), or -1.
  int32_t environmentLight() const { return envLight_; }
  /// The entries of light selection: one per triangle of a mesh light, one per other light,
  /// in the order of lights(); the environment, if any, comes last.
  const std::vector<Emitter>& emitters() const { return emitters_; }
  /// Emitted flux (luminance) of each emitter, as Light::power.
  const std::vector<float>& emitterPowers() const { return emitterPowers_; }
  /// The emitter of light `light` (Hit::light) at primitive `primitive` (Hit::primitive).
  uint32_t emitterIndex(uint32_t light, uint32_t primitive) const {
    return emitterBase_[light] + (lights_[light].type == LightType::Mesh ? primitive : 0u);
  }
  /// The light tree over every emitter but the environment: its ids are emitter indices.
  const LightTree& lightTree() const { return lightTree_; }
  /// Seconds the light tree took to build.
  double lightTreeSeconds() const { return lightTreeSeconds_; }
  /// Radius of the sphere bounding the geometry (around the local origin).
  float boundingRadius() const { return 0.5f * glm::length(boundsMax_ - boundsMin_); }
  const std::vector<SettingField>& renderDefaults() const { return renderDefaults_; }
  const std::vector<std::string>& warnings() const { return warnings_; }

  size_t triangleCount() const;
  /// The Embree scene, for benchmarks that trace the same rays without the renderer around.
  RTCScene embreeScene() const { return rtc_; }

 private:
  Scene() = default;
  void buildEmbree();
  void buildLights();
  void buildEmitters();
  /// Fills `hit` from Embree's hit record (reconstructed on the surface, for precision).
  void reconstruct(unsigned geomID, unsigned primID, float u, float v, const vec3& embreeNg,
                   float t, Hit& hit) const;

  std::string source_;
  CameraDesc camera_;
  dvec3 origin_{0.0};
  vec3 boundsMin_{0.f}, boundsMax_{0.f};
  std::vector<MaterialDesc> materials_;
  std::vector<TriangleMesh> meshes_;
  std::vector<Sphere> spheres_;
  std::vector<Light> lights_;
  std::unique_ptr<EnvironmentMap> env_;
  int32_t envLight_ = -1;
  std::vector<Emitter> emitters_;
  std::vector<float> emitterPowers_;
  std::vector<uint32_t> emitterBase_;  ///< per light: its first emitter
  LightTree lightTree_;
  double lightTreeSeconds_ = 0.0;
  std::vector<SettingField> renderDefaults_;
  std::vector<std::string> warnings_;

  RTCDevice device_ = nullptr;
  RTCScene rtc_ = nullptr;
  unsigned sphereGeomId_ = RTC_INVALID_GEOMETRY_ID;
  bool packets_ = false;
  std::vector<uint32_t> meshOfGeom_;  ///< geomID -> mesh index
};

}  // namespace paprsek
