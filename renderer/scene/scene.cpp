#include "scene/scene.h"

#include <chrono>
#include <cstdio>
#include <limits>

#include "core/ray_offset.h"
#include "scene/ray_recorder.h"
#include "scene/scene_error.h"

namespace paprsek {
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

// Light powers feed the selection distribution: keep them finite in float (a huge emitter over
// a huge area would overflow), so its cumulative sums stay well defined.
float finitePower(double p) { return float(std::min(p, 1e30)); }

// The calling thread's ray recorder (benchmarks only); see ray_recorder.h. The append is out
// of line and cold so the tracing functions pay only the load and the branch.
thread_local RayRecorder* tRecorder = nullptr;

[[gnu::noinline, gnu::cold]] void recordRay(const vec3& org, const vec3& dir, float tfar,
                                            bool shadow) {
  tRecorder->rays.push_back({org, dir, tfar, shadow});
}

std::string where(const std::string& field, const std::string& name) {
  if (!field.empty()) return field;
  return "'" + name + "'";
}

}  // namespace

std::shared_ptr<const Scene> Scene::build(const SceneDesc& desc) {
  std::shared_ptr<Scene> s(new Scene());
  s->source_ = desc.source;
  s->materials_ = desc.materials;
  s->renderDefaults_ = desc.renderDefaults;
  s->warnings_ = desc.warnings;
  if (s->materials_.empty()) throw SceneError(desc.source, "materials", "no materials");

  // Bounds of all geometry in double; their centre becomes the local origin.
  dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  for (const MeshDesc& m : desc.meshes)
    for (const dvec3& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  for (const SphereDesc& sp : desc.spheres)
    lo = glm::min(lo, sp.center - sp.radius), hi = glm::max(hi, sp.center + sp.radius);
  for (const PointLightDesc& pl : desc.pointLights)
    lo = glm::min(lo, pl.position), hi = glm::max(hi, pl.position);
  if (!(lo.x <= hi.x)) lo = hi = dvec3(0.0);
  s->origin_ = 0.5 * (lo + hi);
  s->boundsMin_ = vec3(lo - s->origin_);
  s->boundsMax_ = vec3(hi - s->origin_);
  const auto local = [&](const dvec3& p) { return vec3(p - s->origin_); };

  for (size_t mi = 0; mi < desc.meshes.size(); ++mi) {
    const MeshDesc& md = desc.meshes[mi];
    if (md.material >= s->materials_.size())
      throw SceneError(desc.source, where(md.field, md.name) + ".material", "no such material");
    TriangleMesh m;
    m.name = md.name;
    m.material = md.material;
    m.positions.reserve(md.positions.size());
    for (const dvec3& p : md.positions) m.positions.push_back(local(p));
    const bool hasNormals = !md.normals.empty();
    if (hasNormals && md.normals.size() != md.positions.size())
      throw SceneError(desc.source, where(md.field, md.name) + ".normals",
                       "normal count differs from vertex count");
    size_t skipped = 0;
    for (const glm::uvec3& t : md.triangles) {
      if (t.x >= md.positions.size() || t.y >= md.positions.size() || t.z >= md.positions.size())
        throw SceneError(desc.source, where(md.field, md.name) + ".triangles",
                         "vertex index out of range");
      // Degenerate in double or after rounding to float: either way it cannot be hit or sampled.
      const dvec3 cd =
          glm::cross(md.positions[t.y] - md.positions[t.x], md.positions[t.z] - md.positions[t.x]);
      const vec3 cf =
          glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
      if (!(glm::length(cd) > 0.0) || !(glm::length(cf) > 0.f)) {
        ++skipped;
        continue;
      }
      m.triangles.push_back(t);
    }
    if (skipped)
      s->warnings_.push_back(desc.source + ": " + where(md.field, md.name) + ": skipped " +
                             std::to_string(skipped) + " degenerate triangle(s)");
    if (hasNormals) {
      m.normals.reserve(md.normals.size());
      for (vec3 n : md.normals) {
        const float len = glm::length(n);
        m.normals.push_back(len > 0.f && std::isfinite(len) ? n / len : vec3(0.f));
      }
    }
    if (m.triangles.empty()) {
      if (s->materials_[m.material].isEmissive())
        throw SceneError(desc.source, where(md.field, md.name),
                         "emitter has zero area (no non-degenerate triangles)");
      s->warnings_.push_back(desc.source + ": " + where(md.field, md.name) +
                             ": mesh has no usable triangles, ignored");
      continue;
    }
    s->meshes_.push_back(std::move(m));
  }

  for (const SphereDesc& sd : desc.spheres) {
    if (sd.material >= s->materials_.size())
      throw SceneError(desc.source, where(sd.field, sd.name) + ".material", "no such material");
    if (!(sd.radius > 0.0) || !std::isfinite(sd.radius))
      throw SceneError(desc.source, where(sd.field, sd.name) + ".radius",
                       "radius must be positive and finite");
    Sphere sp;
    sp.name = sd.name;
    sp.material = sd.material;
    sp.center = local(sd.center);
    sp.radius = float(sd.radius);
    if (!(sp.radius > 0.f))
      throw SceneError(desc.source, where(sd.field, sd.name) + ".radius",
                       "radius underflows single precision");
    s->spheres_.push_back(sp);
  }

  for (const PointLightDesc& pd : desc.pointLights) {
    Light l;
    l.type = LightType::Point;
    l.position = local(pd.position);
    l.intensity = pd.intensity;
    l.power = finitePower(4.0 * M_PI * luminance(pd.intensity));
    s->lights_.push_back(l);
  }

  // Camera in local coordinates.
  s->camera_.eye = local(desc.camera.eye);
  s->camera_.lookAt = local(desc.camera.lookAt);
  s->camera_.up = desc.camera.up;
  s->camera_.vfovDeg = desc.camera.vfovDeg;
  s->camera_.width = desc.camera.width;
  s->camera_.height = desc.camera.height;
  // The loader checked the view in double; the camera works in float local coordinates.
  const vec3 view = s->camera_.lookAt - s->camera_.eye;
  if (!(glm::length(view) > 0.f) || !isFinite(view))
    throw SceneError(desc.source, "camera.look_at",
                     "is too close to camera.eye for single precision");
  if (!(glm::length(glm::cross(glm::normalize(view), glm::normalize(s->camera_.up))) > 1e-6f))
    throw SceneError(desc.source, "camera.up", "is parallel to the viewing direction");

  // The environment: the map (if any) plus the constant background, as one light.
  if (desc.environment || !isBlack(desc.background)) {
    if (desc.environment) {
      std::vector<vec3> texels = desc.environment->texels;
      for (vec3& t : texels) t += desc.background;
      s->env_ = std::make_unique<EnvironmentMap>(desc.environment->width, desc.environment->height,
                                                 std::move(texels), desc.environment->rotationDeg);
    } else {
      s->env_ = std::make_unique<EnvironmentMap>(1, 1, std::vector<vec3>{desc.background}, 0.f);
    }
  }

  s->buildLights();
  s->buildEmbree();
  return s;
}

void Scene::buildLights() {
  for (size_t mi = 0; mi < meshes_.size(); ++mi) {
    TriangleMesh& m = meshes_[mi];
    const MaterialDesc& mat = materials_[m.material];
    if (!mat.isEmissive()) continue;
    Light l;
    l.type = LightType::Mesh;
    l.shape = uint32_t(mi);
    l.emission = mat.emission;
    l.twoSided = mat.twoSidedEmission;
    std::vector<double> areas;
    areas.reserve(m.triangles.size());
    l.normals.reserve(m.triangles.size());
    double total = 0.0;
    for (const glm::uvec3& t : m.triangles) {
      const vec3 &p0 = m.positions[t.x], &p1 = m.positions[t.y], &p2 = m.positions[t.z];
      l.normals.push_back(glm::normalize(glm::cross(p1 - p0, p2 - p0)));
      const double a = 0.5 * glm::length(glm::cross(dvec3(m.positions[t.y] - m.positions[t.x]),
                                                    dvec3(m.positions[t.z] - m.positions[t.x])));
      areas.push_back(a);
      total += a;
    }
    l.triangles = Distribution1D(areas);
    l.triangleAreas.assign(areas.begin(), areas.end());
    l.area = float(total);
    // Bounding sphere: centre of the vertices' box, radius to the farthest vertex (rounded up).
    dvec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::uvec3& t : m.triangles)
      for (const uint32_t v : {t.x, t.y, t.z}) {
        lo = glm::min(lo, dvec3(m.positions[v]));
        hi = glm::max(hi, dvec3(m.positions[v]));
      }
    if (!m.triangles.empty()) {
      l.boundCenter = vec3(0.5 * (lo + hi));  // the radius is measured from the float centre
      double r = 0.0;
      for (const glm::uvec3& t : m.triangles)
        for (const uint32_t v : {t.x, t.y, t.z})
          r = std::max(r, glm::length(dvec3(m.positions[v]) - dvec3(l.boundCenter)));
      l.boundRadius = float(r * (1.0 + 1e-5));
    }
    l.power = finitePower(M_PI * l.area * luminance(l.emission) * (l.twoSided ? 2.0 : 1.0));
    m.light = int32_t(lights_.size());
    lights_.push_back(std::move(l));
  }
  for (size_t si = 0; si < spheres_.size(); ++si) {
    Sphere& sp = spheres_[si];
    const MaterialDesc& mat = materials_[sp.material];
    if (!mat.isEmissive()) continue;
    Light l;
    l.type = LightType::Sphere;
    l.shape = uint32_t(si);
    l.emission = mat.emission;
    l.twoSided = mat.twoSidedEmission;
    l.area = 4.f * kPi * sp.radius * sp.radius;
    l.power = finitePower(M_PI * l.area * luminance(l.emission) * (l.twoSided ? 2.0 : 1.0));
    sp.light = int32_t(lights_.size());
    lights_.push_back(std::move(l));
  }
  if (env_ && env_->integratedLuminance() > 0.0) {
    // Flux through the disk of the bounding sphere: pi R^2 x integral of L over the sphere.
    Light l;
    l.type = LightType::Environment;
    const double r = std::max(double(boundingRadius()), 1e-6);
    l.power = finitePower(M_PI * r * r * env_->integratedLuminance());
    envLight_ = int32_t(lights_.size());
    lights_.push_back(std::move(l));
  }
  buildEmitters();
}

void Scene::buildEmitters() {
  // One selection entry per triangle of a mesh light, per other light; and the light tree
  // over all of them but the environment (which lights() holds last).
  std::vector<LightBounds> bounds;
  for (uint32_t li = 0; li < lights_.size(); ++li) {
    const Light& l = lights_[li];
    emitterBase_.push_back(uint32_t(emitters_.size()));
    const double sides = l.twoSided ? 2.0 : 1.0;
    switch (l.type) {
      case LightType::Mesh: {
        const TriangleMesh& m = meshes_[l.shape];
        const float lum = luminance(l.emission);
        for (uint32_t ti = 0; ti < m.triangles.size(); ++ti) {
          emitters_.push_back({li, ti});
          const float power = finitePower(M_PI * l.triangleAreas[ti] * lum * sides);
          emitterPowers_.push_back(power);
          const glm::uvec3 t = m.triangles[ti];
          const vec3 &p0 = m.positions[t.x], &p1 = m.positions[t.y], &p2 = m.positions[t.z];
          LightBounds b;
          b.lo = glm::min(p0, glm::min(p1, p2));
          b.hi = glm::max(p0, glm::max(p1, p2));
          b.power = power;
          b.twoSided = l.twoSided;
          if (isFinite(l.normals[ti])) b.axis = l.normals[ti], b.cosTheta0 = 1.f;
          bounds.push_back(b);
        }
        break;
      }
      case LightType::Sphere: {
        const Sphere& sp = spheres_[l.shape];
        emitters_.push_back({li, kWholeLight});
        emitterPowers_.push_back(l.power);
        LightBounds b;
        b.lo = sp.center - vec3(sp.radius);
        b.hi = sp.center + vec3(sp.radius);
        b.power = l.power;
        bounds.push_back(b);
        break;
      }
      case LightType::Point: {
        emitters_.push_back({li, kWholeLight});
        emitterPowers_.push_back(l.power);
        LightBounds b;
        b.lo = b.hi = l.position;
        b.power = l.power;
        bounds.push_back(b);
        break;
      }
      case LightType::Environment:
        emitters_.push_back({li, kWholeLight});
        emitterPowers_.push_back(l.power);
        break;
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  lightTree_ = LightTree(bounds);
  lightTreeSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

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

  for (size_t mi = 0; mi < meshes_.size(); ++mi) {
    const TriangleMesh& m = meshes_[mi];
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.positions.size()));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.triangles.size()));
    if (!vb || !ib) throw SceneError(source_, m.name, "out of memory building the BVH");
    for (size_t i = 0; i < m.positions.size(); ++i)
      for (int k = 0; k < 3; ++k) vb[3 * i + k] = m.positions[i][k];
    for (size_t i = 0; i < m.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) ib[3 * i + k] = m.triangles[i][k];
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(rtc_, g);
    rtcReleaseGeometry(g);
    if (meshOfGeom_.size() <= id) meshOfGeom_.resize(id + 1, UINT32_MAX);
    meshOfGeom_[id] = uint32_t(mi);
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

Scene::~Scene() {
  if (rtc_) rtcReleaseScene(rtc_);
  if (device_) rtcReleaseDevice(device_);
}

size_t Scene::triangleCount() const {
  size_t n = 0;
  for (const TriangleMesh& m : meshes_) n += m.triangles.size();
  return n;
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
  reconstruct(rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v,
              vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), rh.ray.tfar, hit);
  return true;
}

namespace {
// Lane i of a 16-wide packet: the ray from o along d up to tfar.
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
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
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
      reconstruct(rh.hit.geomID[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i],
                  vec3(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]), rh.ray.tfar[i], hits[i]);
  }
}

void Scene::reconstruct(unsigned geomID, unsigned primID, float u, float v, const vec3& embreeNg,
                        float t, Hit& hit) const {
  hit.t = t;
  hit.primitive = primID;
  if (geomID == sphereGeomId_) {
    const Sphere& s = spheres_[primID];
    const vec3 n = glm::normalize(embreeNg);
    hit.p = s.center + s.radius * n;  // re-projected onto the sphere
    hit.error = sphereHitError(s.center, s.radius);
    hit.ng = hit.ns = n;
    hit.material = s.material;
    hit.light = s.light;
    return;
  }
  const TriangleMesh& m = meshes_[meshOfGeom_[geomID]];
  const glm::uvec3 tri = m.triangles[primID];
  const vec3 &p0 = m.positions[tri.x], &p1 = m.positions[tri.y], &p2 = m.positions[tri.z];
  const float w = 1.f - u - v;
  hit.p = w * p0 + u * p1 + v * p2;
  hit.error = triangleHitError(p0, p1, p2, w, u, v);
  hit.ng = glm::normalize(glm::cross(p1 - p0, p2 - p0));
  hit.ns = hit.ng;
  if (!m.normals.empty()) {
    const vec3 n = w * m.normals[tri.x] + u * m.normals[tri.y] + v * m.normals[tri.z];
    const float len = glm::length(n);
    if (len > 0.f) hit.ns = glm::dot(n, hit.ng) < 0.f ? -n / len : n / len;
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
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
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
