// The Scene's Embree side: triangle meshes placed directly or through instances of one shared
// BVH, exact spheres as user geometry, alpha cut-outs as filter functions, and the hit
// reconstruction that turns Embree's record into a precise Hit.
#include <bit>
#include <cstdio>
#include <limits>

#include "core/ray_offset.h"
#include "core/rng.h"
#include "scene/ray_recorder.h"
#include "scene/scene.h"
#include "scene/scene_error.h"

namespace paprsek {

/// What the alpha filter of a cut-out mesh reads: the mesh, its material and base texture.
struct Scene::FilterData {
  const TriangleMesh* mesh;
  const MaterialDesc* material;
  const Texture* baseColor;  ///< null: no base colour texture
};

namespace {

void embreeError(void*, RTCError code, const char* str) {
  std::fprintf(stderr, "paprsek: embree error %d: %s\n", int(code), str ? str : "");
}

// ---- exact spheres as Embree user geometry ------------------------------------------------
// Ray-sphere intersection in the form of Haines et al., "Precision Improvements for Ray/Sphere
// Intersection", Ray Tracing Gems (2019), ch. 7: the discriminant is computed from the
// distance of the centre to the ray line, and the near root as c / q, so both tiny and distant
// spheres keep their precision.

bool sphereRoots(const Sphere& s, const vec3& o, const vec3& d, float& t0, float& t1) {
  const vec3 f = o - s.center;
  const float a = glm::dot(d, d);
  const float b = glm::dot(f, d);
  const vec3 l = f - (b / a) * d;
  const float r2 = s.radius * s.radius;
  const float disc = r2 - glm::dot(l, l);
  if (disc < 0.f) return false;
  const float c = glm::dot(f, f) - r2;
  const float q = -b - std::copysign(std::sqrt(a * disc), b);
  t0 = c / q;
  t1 = q / a;
  if (t0 > t1) std::swap(t0, t1);
  return true;
}

void sphereBounds(const RTCBoundsFunctionArguments* args) {
  const auto* spheres = static_cast<const Sphere*>(args->geometryUserPtr);
  const Sphere& s = spheres[args->primID];
  RTCBounds* b = args->bounds_o;
  // Pad by a few ulps: the bounds must contain every point the intersector can report.
  const float r = s.radius * (1.f + 1e-6f) + 1e-7f * std::max(1.f, glm::length(s.center));
  b->lower_x = s.center.x - r;
  b->lower_y = s.center.y - r;
  b->lower_z = s.center.z - r;
  b->upper_x = s.center.x + r;
  b->upper_y = s.center.y + r;
  b->upper_z = s.center.z + r;
}

// Embree calls these with N == 1 for rtcIntersect1 / rtcOccluded1 and with N up to 16 for
// packets (Scene::intersect16, occluded16); `valid` masks the active lanes.
void sphereIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto* spheres = static_cast<const Sphere*>(args->geometryUserPtr);
  const Sphere& s = spheres[args->primID];
  const unsigned N = args->N;
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, N);
  for (unsigned i = 0; i < N; ++i) {
    if (!args->valid[i]) continue;
    const vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
    const vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
    const float tnear = RTCRayN_tnear(ray, N, i);
    float& tfar = RTCRayN_tfar(ray, N, i);
    float t0, t1;
    if (!sphereRoots(s, o, d, t0, t1)) continue;
    float t = t0;
    if (!(t > tnear && t < tfar)) {
      t = t1;
      if (!(t > tnear && t < tfar)) continue;
    }
    const vec3 n = o + t * d - s.center;
    tfar = t;
    RTCHitN_Ng_x(hit, N, i) = n.x;
    RTCHitN_Ng_y(hit, N, i) = n.y;
    RTCHitN_Ng_z(hit, N, i) = n.z;
    RTCHitN_u(hit, N, i) = RTCHitN_v(hit, N, i) = 0.f;
    RTCHitN_primID(hit, N, i) = args->primID;
    RTCHitN_geomID(hit, N, i) = args->geomID;
    RTCHitN_instID(hit, N, i, 0) = args->context->instID[0];
  }
}

void sphereOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto* spheres = static_cast<const Sphere*>(args->geometryUserPtr);
  const Sphere& s = spheres[args->primID];
  const unsigned N = args->N;
  RTCRayN* ray = args->ray;
  for (unsigned i = 0; i < N; ++i) {
    if (!args->valid[i]) continue;
    const vec3 o(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
    const vec3 d(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
    const float tnear = RTCRayN_tnear(ray, N, i);
    float& tfar = RTCRayN_tfar(ray, N, i);
    float t0, t1;
    if (!sphereRoots(s, o, d, t0, t1)) continue;
    if ((t0 > tnear && t0 < tfar) || (t1 > tnear && t1 < tfar))
      tfar = -std::numeric_limits<float>::infinity();
  }
}

// The calling thread's ray recorder (benchmarks only); see ray_recorder.h. The append is out
// of line and cold so the tracing functions pay only the load and the branch.
thread_local RayRecorder* tRecorder = nullptr;

[[gnu::noinline, gnu::cold]] void recordRay(const vec3& org, const vec3& dir, float tfar,
                                            bool shadow) {
  tRecorder->rays.push_back({org, dir, tfar, shadow});
}

// ---- alpha cut-outs -----------------------------------------------------------------------
// glTF's alpha at a point of a cut-out mesh: the base colour factor's alpha times the base
// colour texture's and the vertex colour's. MASK keeps a hit where alpha >= the cut-off;
// BLEND keeps it with probability alpha, decided by a hash of the ray and the triangle (a pure
// function of the ray, so a render stays the same whatever the thread count).
float surfaceAlpha(const Scene::FilterData& f, unsigned prim, float u, float v) {
  const TriangleMesh& m = *f.mesh;
  const MaterialDesc& mat = *f.material;
  float a = mat.baseAlpha;
  const glm::uvec3 t = m.triangles[prim];
  const float w = 1.f - u - v;
  if (f.baseColor) {
    const vec2 uv = mat.baseColorTexture.transform(m.uv(prim, u, v, mat.baseColorTexture.texCoord));
    a *= f.baseColor->sample(uv, true).w;
  }
  if (!m.colors.empty()) a *= w * m.colors[t.x].w + u * m.colors[t.y].w + v * m.colors[t.z].w;
  return a;
}

float blendNumber(const vec3& o, const vec3& d, unsigned prim) {
  const auto b = [](float x) { return uint64_t(std::bit_cast<uint32_t>(x)); };
  uint64_t h = mix64(b(o.x) | (b(o.y) << 32));
  h = mix64(h ^ (b(o.z) | (b(d.x) << 32)));
  h = mix64(h ^ (b(d.y) | (b(d.z) << 32)));
  h = mix64(h ^ prim);
  return float(h >> 40) * 0x1p-24f;
}

void alphaFilter(const RTCFilterFunctionNArguments* args) {
  const auto& f = *static_cast<const Scene::FilterData*>(args->geometryUserPtr);
  const unsigned N = args->N;
  const bool blend = f.material->alphaMode == AlphaMode::Blend;
  for (unsigned i = 0; i < N; ++i) {
    if (args->valid[i] == 0) continue;
    const unsigned prim = RTCHitN_primID(args->hit, N, i);
    const float a = surfaceAlpha(f, prim, RTCHitN_u(args->hit, N, i), RTCHitN_v(args->hit, N, i));
    bool keep;
    if (blend) {
      RTCRayN* r = args->ray;
      const vec3 o(RTCRayN_org_x(r, N, i), RTCRayN_org_y(r, N, i), RTCRayN_org_z(r, N, i));
      const vec3 d(RTCRayN_dir_x(r, N, i), RTCRayN_dir_y(r, N, i), RTCRayN_dir_z(r, N, i));
      keep = blendNumber(o, d, prim) < a;
    } else {
      keep = a >= f.material->alphaCutoff;
    }
    if (!keep) args->valid[i] = 0;
  }
}

// The triangle geometry of mesh m, attached to `target`; with an alpha filter if it cuts out.
unsigned attachMesh(RTCDevice device, RTCScene target, const TriangleMesh& m,
                    const Scene::FilterData* filter, const std::string& source) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree reads the mesh's own arrays (no copy: a large scene's geometry is held once). They
  // never change after the build, and placeMesh leaves the slack Embree's 16-byte loads of the
  // last element need.
  static_assert(sizeof(vec3) == 3 * sizeof(float) && sizeof(glm::uvec3) == 3 * sizeof(unsigned));
  if (m.positions.capacity() < m.positions.size() + 1 ||
      m.triangles.capacity() < m.triangles.size() + 1)
    throw SceneError(source, m.name, "internal: a mesh without Embree's padding");
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, m.positions.data(),
                             0, sizeof(vec3), m.positions.size());
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, m.triangles.data(), 0,
                             sizeof(glm::uvec3), m.triangles.size());
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE) {
    rtcReleaseGeometry(g);
    throw SceneError(source, m.name, "Embree refused the mesh's buffers");
  }
  if (filter) {
    rtcSetGeometryUserData(g, const_cast<Scene::FilterData*>(filter));
    rtcSetGeometryIntersectFilterFunction(g, alphaFilter);
    rtcSetGeometryOccludedFilterFunction(g, alphaFilter);
  }
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(target, g);
  rtcReleaseGeometry(g);
  return id;
}

template <typename T>
void setAt(std::vector<T>& v, unsigned id, T value) {
  if (v.size() <= id) v.resize(id + 1, T(Hit::kNoMesh));
  v[id] = value;
}

}  // namespace

void Scene::buildEmbree() {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw SceneError(source_, "", "cannot create the Embree device");
  rtcSetDeviceErrorFunction(device_, embreeError, nullptr);
  // An Embree built without EMBREE_RAY_PACKETS reports no native packet width and rejects
  // rtcIntersect16; with packets, a width the CPU lacks is emulated (the sphere callbacks take
  // any N).
  packets_ = rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED) ||
             rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED) ||
             rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED);
  rtc_ = rtcNewScene(device_);
  rtcSetSceneFlags(rtc_, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(rtc_, RTC_BUILD_QUALITY_HIGH);

  // A mesh's filter data, if its material cuts out.
  const auto filterOf = [&](const TriangleMesh& m) -> const FilterData* {
    const MaterialDesc& mat = materials_[m.material];
    if (!mat.cutsOut()) return nullptr;
    const Texture* tex =
        mat.baseColorTexture.valid() ? &textures_[mat.baseColorTexture.texture] : nullptr;
    filters_.push_back(std::make_unique<FilterData>(FilterData{&m, &mat, tex}));
    return filters_.back().get();
  };

  meshScenes_.assign(meshes_.size(), nullptr);
  for (size_t mi = 0; mi < meshes_.size(); ++mi) {
    const TriangleMesh& m = meshes_[mi];
    if (m.instanced) {
      // One BVH of its own, shared by its instances.
      RTCScene child = rtcNewScene(device_);
      rtcSetSceneFlags(child, RTC_SCENE_FLAG_ROBUST);
      rtcSetSceneBuildQuality(child, RTC_BUILD_QUALITY_HIGH);
      attachMesh(device_, child, m, filterOf(m), source_);
      rtcCommitScene(child);
      meshScenes_[mi] = child;
      continue;
    }
    setAt(meshOfGeom_, attachMesh(device_, rtc_, m, filterOf(m), source_), uint32_t(mi));
  }
  for (size_t ii = 0; ii < instances_.size(); ++ii) {
    const MeshInstance& in = instances_[ii];
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, meshScenes_[in.mesh]);
    float xfm[12];  // 3 x 4, column major
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) xfm[3 * c + r] = in.linear[c][r];
    for (int r = 0; r < 3; ++r) xfm[9 + r] = in.translation[r];
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(rtc_, g);
    rtcReleaseGeometry(g);
    setAt(instanceOfGeom_, id, uint32_t(ii));
  }
  if (!spheres_.empty()) {
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, unsigned(spheres_.size()));
    rtcSetGeometryUserData(g, spheres_.data());
    rtcSetGeometryBoundsFunction(g, sphereBounds, nullptr);
    rtcSetGeometryIntersectFunction(g, sphereIntersect);
    rtcSetGeometryOccludedFunction(g, sphereOccluded);
    rtcCommitGeometry(g);
    sphereGeomId_ = rtcAttachGeometry(rtc_, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(rtc_);
  const RTCError err = rtcGetDeviceError(device_);
  if (err != RTC_ERROR_NONE)
    throw SceneError(source_, "",
                     err == RTC_ERROR_OUT_OF_MEMORY ? std::string("out of memory building the BVH")
                                                    : "Embree failed to build the scene (error " +
                                                          std::to_string(int(err)) + ")");
}

RayRecorder* setThreadRayRecorder(RayRecorder* recorder) {
  RayRecorder* old = tRecorder;
  tRecorder = recorder;
  return old;
}

Scene::Scene() = default;

Scene::~Scene() {
  if (rtc_) rtcReleaseScene(rtc_);
  for (RTCScene s : meshScenes_)
    if (s) rtcReleaseScene(s);
  if (device_) rtcReleaseDevice(device_);
}

bool Scene::intersect(const Ray& ray, Hit& hit, float tMax) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = ray.o.x;
  rh.ray.org_y = ray.o.y;
  rh.ray.org_z = ray.o.z;
  rh.ray.dir_x = ray.d.x;
  rh.ray.dir_y = ray.d.y;
  rh.ray.dir_z = ray.d.z;
  rh.ray.tnear = 0.f;
  rh.ray.tfar = tMax;
  rh.ray.mask = 0xffffffffu;
  rh.ray.time = 0.f;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  if (tRecorder) [[unlikely]]
    recordRay(ray.o, ray.d, tMax, false);
  rtcIntersect1(rtc_, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  reconstruct(rh.hit.instID[0], rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v,
              vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), rh.ray.tfar, hit);
  return true;
}

namespace {
// Lane i of a 16-wide packet: the ray from o along d up to tfar.
// The context of a 16-wide packet: coherent only without instances (Embree 3.13.5's coherent
// traversal of instanced scenes does not return for some shadow packets, found on
// interior.glb's clang build; the incoherent mode traces the same rays).
RTCIntersectContext packetContext(bool coherent) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  if (coherent) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  return ctx;
}

inline void setLane(RTCRay16& r, int i, const vec3& o, const vec3& d, float tfar) {
  r.org_x[i] = o.x;
  r.org_y[i] = o.y;
  r.org_z[i] = o.z;
  r.dir_x[i] = d.x;
  r.dir_y[i] = d.y;
  r.dir_z[i] = d.z;
  r.tnear[i] = 0.f;
  r.tfar[i] = tfar;
  r.mask[i] = 0xffffffffu;
  r.time[i] = 0.f;
  r.flags[i] = 0;
}

}  // namespace

void Scene::intersect16(const Ray* rays, int n, Hit* hits, bool* found) const {
  RTCIntersectContext ctx = packetContext(instances_.empty());
  alignas(64) int valid[16];
  alignas(64) RTCRayHit16 rh;
  for (int i = 0; i < 16; ++i) {
    const bool on = i < n;
    const Ray& r = rays[on ? i : 0];
    valid[i] = on ? -1 : 0;
    setLane(rh.ray, i, r.o, r.d, INFINITY);
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    if (on && tRecorder) [[unlikely]]
      recordRay(r.o, r.d, INFINITY, false);
  }
  rtcIntersect16(valid, rtc_, &ctx, &rh);
  for (int i = 0; i < n; ++i) {
    found[i] = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
    if (found[i])
      reconstruct(rh.hit.instID[0][i], rh.hit.geomID[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i],
                  vec3(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]), rh.ray.tfar[i], hits[i]);
  }
}

void Scene::reconstruct(unsigned instID, unsigned geomID, unsigned primID, float u, float v,
                        const vec3& embreeNg, float t, Hit& hit) const {
  hit.t = t;
  hit.primitive = primID;
  hit.u = u;
  hit.v = v;
  if (instID == RTC_INVALID_GEOMETRY_ID && geomID == sphereGeomId_) {
    const Sphere& s = spheres_[primID];
    const vec3 n = glm::normalize(embreeNg);
    hit.p = s.center + s.radius * n;  // re-projected onto the sphere
    hit.error = sphereHitError(s.center, s.radius);
    hit.ng = hit.ns = n;
    hit.material = s.material;
    hit.light = s.light;
    hit.mesh = hit.instance = Hit::kNoMesh;
    return;
  }
  const MeshInstance* in = nullptr;
  if (instID != RTC_INVALID_GEOMETRY_ID) {
    hit.instance = instanceOfGeom_[instID];
    in = &instances_[hit.instance];
    hit.mesh = in->mesh;
  } else {
    hit.instance = Hit::kNoMesh;
    hit.mesh = meshOfGeom_[geomID];
  }
  const TriangleMesh& m = meshes_[hit.mesh];
  const glm::uvec3 tri = m.triangles[primID];
  const vec3 &p0 = m.positions[tri.x], &p1 = m.positions[tri.y], &p2 = m.positions[tri.z];
  const float w = 1.f - u - v;
  const vec3 p = w * p0 + u * p1 + v * p2;
  const vec3 cross = glm::cross(p1 - p0, p2 - p0);
  vec3 ns(0.f);
  if (!m.normals.empty()) ns = w * m.normals[tri.x] + u * m.normals[tri.y] + v * m.normals[tri.z];
  if (in) {
    // p = L p_mesh + t: its error is L's scaling of the mesh point's, plus the rounding of
    // the product and the sum (each component a dot product of 3 and one addition).
    hit.p = in->apply(p);
    const vec3 mag = glm::abs(in->linear[0] * p.x) + glm::abs(in->linear[1] * p.y) +
                     glm::abs(in->linear[2] * p.z) + glm::abs(in->translation);
    hit.error = in->errorScale * triangleHitError(p0, p1, p2, w, u, v) +
                floatGamma(5) * maxComponent(mag);
    hit.ng = glm::normalize(in->normalMatrix * cross);
    ns = in->normalMatrix * ns;
  } else {
    hit.p = p;
    hit.error = triangleHitError(p0, p1, p2, w, u, v);
    hit.ng = glm::normalize(cross);
  }
  hit.ns = hit.ng;
  if (!m.normals.empty()) {
    const float len = glm::length(ns);
    if (len > 0.f) hit.ns = glm::dot(ns, hit.ng) < 0.f ? -ns / len : ns / len;
  }
  hit.material = m.material;
  hit.light = m.light;
}

bool Scene::occluded(const ShadowRay& s) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  r.org_x = s.o.x;
  r.org_y = s.o.y;
  r.org_z = s.o.z;
  r.dir_x = s.d.x;
  r.dir_y = s.d.y;
  r.dir_z = s.d.z;
  r.tnear = 0.f;
  r.tfar = s.tfar;
  r.mask = 0xffffffffu;
  r.time = 0.f;
  r.flags = 0;
  if (tRecorder) [[unlikely]]
    recordRay(s.o, s.d, s.tfar, true);
  rtcOccluded1(rtc_, &ctx, &r);
  return r.tfar < 0.f;
}

void Scene::occluded16(const ShadowRay* rays, int n, bool* blocked) const {
  RTCIntersectContext ctx = packetContext(instances_.empty());
  alignas(64) int valid[16];
  alignas(64) RTCRay16 r;
  for (int i = 0; i < 16; ++i) {
    const bool on = i < n;
    const ShadowRay& s = rays[on ? i : 0];
    valid[i] = on ? -1 : 0;
    setLane(r, i, s.o, s.d, s.tfar);
    if (on && tRecorder) [[unlikely]]
      recordRay(s.o, s.d, s.tfar, true);
  }
  rtcOccluded16(valid, rtc_, &ctx, &r);
  for (int i = 0; i < n; ++i) blocked[i] = r.tfar[i] < 0.f;
}

}  // namespace paprsek
