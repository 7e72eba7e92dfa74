// The immutable, render-ready scene: Embree BVH over triangle meshes (placed directly or as
// instances of one shared mesh) and exact spheres, materials and their textures, lights and
// the light-selection distributions. Built once from a SceneDesc; thread-safe to query from
// any number of workers afterwards.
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
#include "materials/bsdf.h"
#include "sampling/distribution1d.h"
#include "scene/camera.h"
#include "scene/scene_desc.h"

namespace paprsek {

struct TriangleMesh {
  std::string name;
  uint32_t material = 0;
  int32_t light = -1;  ///< index into Scene::lights() if emissive
  /// Local coordinates (see origin()); for a mesh placed by instances (`instanced`), its own.
  std::vector<vec3> positions;
  std::vector<vec3> normals;  ///< empty: flat shading
  std::vector<vec2> uv0, uv1;             ///< empty, or one per position
  std::vector<glm::vec4> tangents;        ///< empty, or one per position (w: bitangent sign)
  std::vector<glm::vec4> colors;          ///< empty, or one per position (linear RGBA)
  std::vector<glm::uvec3> triangles;
  bool instanced = false;  ///< placed only by instances (never emissive: those are copied)
  /// The texture coordinates of set `set` (0 or 1) at barycentrics (u, v) of triangle `t`;
  /// (0, 0) when the mesh has none.
  vec2 uv(uint32_t t, float u, float v, int set) const {
    const std::vector<vec2>& c = set == 0 ? uv0 : uv1;
    if (c.empty()) return vec2(0.f);
    const glm::uvec3 i = triangles[t];
    return (1.f - u - v) * c[i.x] + u * c[i.y] + v * c[i.z];
  }
};

/// One placement of an instanced mesh: the affine map from the mesh's coordinates to the
/// scene's local ones, and what shading needs of it.
struct MeshInstance {
  std::string name;
  uint32_t mesh = 0;
  glm::mat3 linear{1.f};   ///< the map's linear part
  vec3 translation{0.f};   ///< and its translation (local coordinates)
  glm::mat3 normalMatrix{1.f};  ///< inverse transpose of `linear`, for normals
  float errorScale = 1.f;  ///< max row sum of |linear|: how it scales an error bound
  vec3 apply(const vec3& p) const { return linear * p + translation; }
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
  vec3 ng;      ///< unit geometric normal: the front face's (triangle winding / sphere outward)
  vec3 ns;      ///< unit shading normal (interpolated), same hemisphere as ng
  float t;      ///< ray distance
  float error;  ///< absolute error bound of p (see core/ray_offset.h)
  uint32_t material;
  int32_t light;       ///< emitter index or -1
  uint32_t primitive;  ///< triangle index in its mesh (lightPdf needs it), or sphere index
  uint32_t mesh = kNoMesh;      ///< Scene::meshes() index; kNoMesh: a sphere
  uint32_t instance = kNoMesh;  ///< Scene::instances() index; kNoMesh: placed directly
  float u = 0.f, v = 0.f;       ///< barycentrics of the triangle's second and third vertex
  static constexpr uint32_t kNoMesh = ~0u;
};

/// What a shading point adds to its Hit once its material's textures are read: the BSDF's
/// parameters, the shading normal (normal-mapped) and the emission's texture factor.
struct SurfaceShading {
  BsdfParams bsdf;
  vec3 ns;  ///< unit shading normal (front side, as Hit::ns)
  vec3 emissionScale{1.f};  ///< multiplies the light's emission (its emissive texture)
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
  /// The same, releasing the description's meshes and images as they are built (peak memory:
  /// a large scene's geometry and texels are not held twice). `desc` is left partly empty.
  static std::shared_ptr<const Scene> build(SceneDesc&& desc);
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
  /// Whether material `m` needs shade(): it reads textures, or its BSDF depends on the side
  /// the ray arrives from (refraction); else materialBsdf(m) and Hit::ns are its shading.
  bool needsShading(uint32_t m) const { return needsShading_[m] != 0; }
  /// The BSDF parameters of material `m` without textures (the front side's).
  const BsdfParams& materialBsdf(uint32_t m) const { return materialBsdf_[m]; }
  /// The shading at `hit` seen from the side `front` (wo on the side Hit::ng points to):
  /// textures read at its texture coordinates, the normal map applied.
  SurfaceShading shade(const Hit& hit, bool front) const;
  /// The factor an emissive texture gives emission at (u, v) of triangle `t` of mesh `mesh`.
  vec3 emissionScale(uint32_t mesh, uint32_t t, float u, float v) const;
  const std::vector<Image>& images() const { return images_; }
  const std::vector<Texture>& textures() const { return textures_; }
  const std::vector<TriangleMesh>& meshes() const { return meshes_; }
  const std::vector<MeshInstance>& instances() const { return instances_; }
  const std::vector<Sphere>& spheres() const { return spheres_; }
  const std::vector<Light>& lights() const { return lights_; }
  /// Radiance arriving from infinity (constant background plus map), or null when black.
  const EnvironmentMap* environment() const { return env_.get(); }
  /// Index of the environment in lights(), or -1.
  int32_t environmentLight() const { return envLight_; }
  /// The entries of light selection: one per triangle of a mesh light, one per other light,
  /// in the order of lights(). The infinitely distant lights come last (the directional
  /// lights, then the environment), from firstInfiniteEmitter() on.
  const std::vector<Emitter>& emitters() const { return emitters_; }
  uint32_t firstInfiniteEmitter() const { return firstInfiniteEmitter_; }
  /// Emitted flux (luminance) of each emitter, as Light::power.
  const std::vector<float>& emitterPowers() const { return emitterPowers_; }
  /// The emitter of light `light` (Hit::light) at primitive `primitive` (Hit::primitive).
  uint32_t emitterIndex(uint32_t light, uint32_t primitive) const {
    return emitterBase_[light] + (lights_[light].type == LightType::Mesh ? primitive : 0u);
  }
  /// The light tree over every emitter at a finite distance (the ones before
  /// firstInfiniteEmitter()): its ids are emitter indices.
  const LightTree& lightTree() const { return lightTree_; }
  /// Seconds the light tree took to build.
  double lightTreeSeconds() const { return lightTreeSeconds_; }
  /// Radius of the sphere bounding the geometry (around the local origin).
  float boundingRadius() const { return 0.5f * glm::length(boundsMax_ - boundsMin_); }
  const std::vector<SettingField>& renderDefaults() const { return renderDefaults_; }
  const std::vector<std::string>& warnings() const { return warnings_; }

  /// Triangles placed in the scene (an instanced mesh counts once per instance).
  size_t triangleCount() const;
  /// Bytes of the texels of every image.
  size_t textureBytes() const;
  /// The Embree scene, for benchmarks that trace the same rays without the renderer around.
  RTCScene embreeScene() const { return rtc_; }

  struct FilterData;  ///< what an alpha filter of a mesh reads (scene_embree.cpp's)

 private:
  Scene();  // defined where FilterData is complete
  static std::shared_ptr<const Scene> build(const SceneDesc& desc, SceneDesc* consumed);
  void buildMeshes(const SceneDesc& desc,
                   const std::vector<std::vector<const InstanceDesc*>>& placements,
                   SceneDesc* consumed);
  /// Adds `md` to meshes_, mapped by `in` (null: as given) into local coordinates, or in its
  /// own coordinates for instances (`asInstanced`). Returns its index (kNoMesh: nothing left).
  uint32_t placeMesh(const SceneDesc& desc, const MeshDesc& md, const InstanceDesc* in,
                     bool asInstanced = false);
  void buildMaterials();
  void buildEmbree();
  void buildLights(const SceneDesc& desc);
  void buildEmitters();
  /// Fills `hit` from Embree's hit record (reconstructed on the surface, for precision).
  void reconstruct(unsigned instID, unsigned geomID, unsigned primID, float u, float v,
                   const vec3& embreeNg, float t, Hit& hit) const;

  std::string source_;
  CameraDesc camera_;
  dvec3 origin_{0.0};
  vec3 boundsMin_{0.f}, boundsMax_{0.f};
  std::vector<MaterialDesc> materials_;
  std::vector<BsdfParams> materialBsdf_;
  std::vector<char> needsShading_;
  std::vector<Image> images_;
  std::vector<Texture> textures_;
  std::vector<TriangleMesh> meshes_;
  std::vector<MeshInstance> instances_;
  std::vector<Sphere> spheres_;
  std::vector<Light> lights_;
  std::unique_ptr<EnvironmentMap> env_;
  int32_t envLight_ = -1;
  std::vector<Emitter> emitters_;
  uint32_t firstInfiniteEmitter_ = 0;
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
  std::vector<uint32_t> meshOfGeom_;      ///< top-level geomID -> mesh index (or kNoMesh)
  std::vector<uint32_t> instanceOfGeom_;  ///< top-level geomID -> instance index (or kNoMesh)
  std::vector<RTCScene> meshScenes_;      ///< per instanced mesh: its own Embree scene
  std::vector<std::unique_ptr<FilterData>> filters_;
};

}  // namespace paprsek
