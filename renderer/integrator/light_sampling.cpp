#include "integrator/light_sampling.h"

#include "core/ray_offset.h"
#include "core/trig.h"
#include "sampling/spherical_triangle.h"
#include "sampling/warp.h"

namespace paprsek {
namespace {

// Visible cap of a sphere seen from outside: sin^2(theta_max) = r^2 / d^2 and
// 1 - cos(theta_max) = sin^2 / (1 + cos), exact and free of cancellation for tiny spheres.
struct Cone {
  float sin2Max, cosMax, oneMinusCosMax;
};
Cone sphereCone(float r2, float d2) {
  Cone c;
  c.sin2Max = r2 / d2;
  c.cosMax = safeSqrt(1.f - c.sin2Max);
  c.oneMinusCosMax = c.sin2Max / (1.f + c.cosMax);
  return c;
}

// The point with barycentrics b on triangle ti as a light sample: direction, radiance and the
// shadow-ray end. `area` > 0: the pdf is the density 1 / area converted to solid angle (the
// `area` sampler, bit for bit as it always was, with the whole light's area); 0: the caller
// sets it.
LightSample meshPoint(const Light& light, const TriangleMesh& m, uint32_t ti, vec2 b,
                      const vec3& ref, float area) {
  LightSample ls;
  const glm::uvec3 t = m.triangles[ti];
  const vec3 &p0 = m.positions[t.x], &p1 = m.positions[t.y], &p2 = m.positions[t.z];
  const vec3 p = (1.f - b.x - b.y) * p0 + b.x * p1 + b.y * p2;
  const vec3& n = light.normals[ti];
  const vec3 d = p - ref;
  const float dist2 = glm::dot(d, d);
  if (!(dist2 > 0.f)) return ls;
  const float dist = std::sqrt(dist2);
  ls.wi = d / dist;
  const float cosL = -glm::dot(n, ls.wi);
  if (cosL == 0.f) return ls;
  ls.pdf = area > 0.f ? dist2 / (std::abs(cosL) * area) : 1.f;
  if (!std::isfinite(ls.pdf)) {
    ls.pdf = 0.f;
    return ls;
  }
  ls.Li = emittedRadiance(light, n, -ls.wi);
  if (light.textured && !isBlack(ls.Li)) {
    const vec2 uv =
        light.emissionRef.transform(m.uv(ti, b.x, b.y, light.emissionRef.texCoord));
    ls.Li *= vec3(light.emissionTexture.sample(uv, true));
  }
  ls.point = offsetRayOrigin(p, cosL > 0.f ? n : -n,
                             triangleHitError(p0, p1, p2, 1.f - b.x - b.y, b.x, b.y));
  return ls;
}

SphericalTriangle sphericalTriangle(const TriangleMesh& m, uint32_t ti, const vec3& ref) {
  const glm::uvec3 t = m.triangles[ti];
  return makeSphericalTriangle(ref, m.positions[t.x], m.positions[t.y], m.positions[t.z]);
}

// Auto's test (light_sampling.h): the sphere (c, r) is seen under a half-angle of sine >= the threshold.
bool autoBoundTest(const vec3& c, float r, const vec3& ref) {
  const vec3 d = c - ref;
  return r * r >= (kAutoMinBoundSine * kAutoMinBoundSine) * glm::dot(d, d);
}

// Whether triangle ti (per-triangle strategy) is sampled by solid angle.
bool bySolidAngle(const SphericalTriangleInfo& info, const TriangleMesh& m, uint32_t ti,
                  const vec3& ref, LightSampling mode) {
  if (!info.sampleable) return false;
  if (mode == LightSampling::SolidAngle) return true;
  const glm::uvec3 t = m.triangles[ti];
  const vec3 &p0 = m.positions[t.x], &p1 = m.positions[t.y], &p2 = m.positions[t.z];
  const vec3 c = (p0 + p1 + p2) * (1.f / 3.f);
  const float r2 = std::max({glm::dot(p0 - c, p0 - c), glm::dot(p1 - c, p1 - c),
                             glm::dot(p2 - c, p2 - c)});
  return autoBoundTest(c, std::sqrt(r2), ref);
}

// The whole-emitter strategy of light_sampling.h: the weights w_i when it applies at ref; `keep`
// (optional, kSolidAngleMeshMaxTriangles entries) receives the triangles for sampling.
struct WholeEmitter {
  bool use = false;
  uint32_t n = 0;
  double w[kSolidAngleMeshMaxTriangles];
  double total = 0.0;
};
WholeEmitter wholeEmitter(const Light& light, const TriangleMesh& m, const vec3& ref,
                          LightSampling mode, SphericalTriangle* keep = nullptr) {
  WholeEmitter e;
  if (mode == LightSampling::Area || m.triangles.size() > kSolidAngleMeshMaxTriangles) return e;
  e.n = uint32_t(m.triangles.size());
  for (uint32_t i = 0; i < e.n; ++i) {
    const SphericalTriangle st = sphericalTriangle(m, i, ref);
    const SphericalTriangleInfo& info = st.info;
    if (keep) keep[i] = st;
    e.w[i] = light.twoSided || info.inFront ? info.solidAngle : 0.0;
    if (e.w[i] > 0.0 && !info.sampleable) return e;  // use stays false
    e.total += e.w[i];
  }
  e.use = e.total > 0.0;
  return e;
}

// A solid-angle sample of triangle ti with the given pdf (pick probability / Omega_i).
LightSample solidAngleMeshSample(const Light& light, const TriangleMesh& m, uint32_t ti,
                                 const SphericalTriangle& tri, const vec3& ref, vec2 u,
                                 float pdf) {
  const SphericalTriangleSample st = sampleSphericalTriangle(tri, u);
  if (!(st.pdf > 0.0)) return {};
  LightSample ls = meshPoint(light, m, ti, vec2(float(st.b1), float(st.b2)), ref, 0.f);
  if (ls.pdf > 0.f) ls.pdf = pdf;
  return ls;
}

// The sampler `mode` asks for, with `auto` resolved to `area` where the emitter's bounding
// sphere fails auto's test.
LightSampling effectiveMode(const Light& light, const vec3& ref, LightSampling mode) {
  return mode == LightSampling::Auto && !autoBoundTest(light.boundCenter, light.boundRadius, ref)
             ? LightSampling::Area
             : mode;
}

LightSample sampleMesh(const Scene& scene, const Light& light, const vec3& ref, vec2 u,
                       LightSampling mode) {
  const TriangleMesh& m = scene.meshes()[light.shape];
  mode = effectiveMode(light, ref, mode);
  if (mode != LightSampling::Area) {
    SphericalTriangle tris[kSolidAngleMeshMaxTriangles];
    const WholeEmitter e = wholeEmitter(light, m, ref, mode, tris);
    if (e.use) {
      // Pick i with probability w_i / total from u.x, and rescale u.x inside its bin.
      const double x = double(u.x) * e.total;
      uint32_t last = e.n - 1;
      while (e.w[last] == 0.0) --last;  // total > 0: some weight is positive
      uint32_t i = 0;
      double below = 0.0;
      while (i < last && (e.w[i] == 0.0 || below + e.w[i] <= x)) below += e.w[i++];
      const float ux = std::min(float((x - below) / e.w[i]), 0x1.fffffep-1f);
      return solidAngleMeshSample(light, m, i, tris[i], ref, vec2(std::max(ux, 0.f), u.y),
                                  float(1.0 / e.total));
    }
  }
  float ux;
  const uint32_t ti = light.triangles.sample(u.x, &ux);
  if (mode != LightSampling::Area) {
    const SphericalTriangle tri = sphericalTriangle(m, ti, ref);
    if (bySolidAngle(tri.info, m, ti, ref, mode))
      return solidAngleMeshSample(light, m, ti, tri, ref, vec2(ux, u.y),
                                  float(double(light.triangles.pmf(ti)) / tri.info.solidAngle));
  }
  return meshPoint(light, m, ti, squareToUniformTriangle(vec2(ux, u.y)), ref, light.area);
}

// The density 1 / area (a light, mesh or a sphere seen from inside, or one triangle)
// converted to solid angle.
float areaPdf(float area, const vec3& ref, const vec3& wi, const vec3& hitPoint,
              const vec3& hitNg) {
  const vec3 d = hitPoint - ref;
  const float cosL = std::abs(glm::dot(hitNg, wi));
  if (cosL == 0.f) return 0.f;
  const float pdf = glm::dot(d, d) / (cosL * area);
  return std::isfinite(pdf) ? pdf : 0.f;
}

float meshPdf(const Scene& scene, const Light& light, const vec3& ref, const vec3& wi,
              const vec3& hitPoint, const vec3& hitNg, uint32_t ti, LightSampling mode) {
  mode = effectiveMode(light, ref, mode);
  if (mode != LightSampling::Area) {
    const TriangleMesh& m = scene.meshes()[light.shape];
    if (ti >= m.triangles.size()) return 0.f;
    const WholeEmitter e = wholeEmitter(light, m, ref, mode);
    if (e.use) return e.w[ti] > 0.0 ? float(1.0 / e.total) : 0.f;
    const SphericalTriangleInfo info = sphericalTriangle(m, ti, ref).info;
    if (bySolidAngle(info, m, ti, ref, mode))
      return float(double(light.triangles.pmf(ti)) / info.solidAngle);
  }
  return areaPdf(light.area, ref, wi, hitPoint, hitNg);
}

LightSample sampleSphere(const Scene& scene, const Light& light, const vec3& ref, vec2 u) {
  LightSample ls;
  const Sphere& s = scene.spheres()[light.shape];
  const vec3 toC = s.center - ref;
  const float d2 = glm::dot(toC, toC);
  const float r2 = s.radius * s.radius;
  if (d2 <= r2 * (1.f + 1e-5f)) {
    // Inside (or on) the sphere: uniform area sampling, converted to solid angle.
    const vec3 n = squareToUniformSphere(u);
    const vec3 p = s.center + s.radius * n;
    const vec3 d = p - ref;
    const float dist2 = glm::dot(d, d);
    if (!(dist2 > 0.f)) return ls;
    ls.wi = d / std::sqrt(dist2);
    const float cosL = std::abs(glm::dot(n, ls.wi));
    if (cosL == 0.f) return ls;
    ls.pdf = dist2 / (cosL * light.area);
    if (!std::isfinite(ls.pdf)) return LightSample{};
    ls.Li = emittedRadiance(light, n, -ls.wi);
    ls.point =
        offsetRayOrigin(p, glm::dot(n, ls.wi) < 0.f ? n : -n, sphereHitError(s.center, s.radius));
    return ls;
  }
  // Outside: uniform over the cone of the visible cap. The direction is drawn in the frame of
  // the centre direction; the point on the sphere follows from the angle alpha at the centre
  // between -z and the surface normal (Sphere::Sample of pbrt-v4 states the same relation),
  // cos(alpha) = sin^2(theta) / sin(theta_max) + cos(theta) sqrt(1 - sin^2(theta) /
  // sin^2(theta_max)).
  const float d = std::sqrt(d2);
  const Cone c = sphereCone(r2, d2);
  const float m = u.x * c.oneMinusCosMax;  // 1 - cos(theta)
  const float cosT = 1.f - m;
  const float sin2T = m * (2.f - m);
  const float sinMax = std::sqrt(c.sin2Max);
  const float cosA = sin2T / sinMax + cosT * safeSqrt(1.f - sin2T / c.sin2Max);
  const float sinA = safeSqrt(1.f - cosA * cosA);
  const SinCos phi = sinCosTurns(u.y);
  const float cp = phi.c, sp = phi.s;
  const Frame f(toC / d);
  const float sinT = std::sqrt(sin2T);
  ls.wi = glm::normalize(f.toWorld(vec3(sinT * cp, sinT * sp, cosT)));
  // The surface normal leans towards the same azimuth as wi.
  const vec3 n = glm::normalize(f.toWorld(vec3(sinA * cp, sinA * sp, -cosA)));
  const vec3 p = s.center + s.radius * n;
  ls.pdf = uniformConePdf(c.oneMinusCosMax);
  ls.Li = emittedRadiance(light, n, -ls.wi);
  ls.point = offsetRayOrigin(p, n, sphereHitError(s.center, s.radius));
  return ls;
}

}  // namespace

LightSample sampleLight(const Scene& scene, const Light& light, const vec3& ref, vec2 u,
                        LightSampling mode) {
  switch (light.type) {
    case LightType::Mesh:
      return sampleMesh(scene, light, ref, u, mode);
    case LightType::Sphere:
      return sampleSphere(scene, light, ref, u);
    case LightType::Environment: {
      LightSample ls;
      const EnvironmentSample es = scene.environment()->sample(u);
      ls.wi = es.direction;
      ls.Li = es.radiance;
      ls.pdf = es.pdf;
      return ls;
    }
    case LightType::Point: {
      LightSample ls;
      const vec3 d = light.position - ref;
      const float dist2 = glm::dot(d, d);
      if (!(dist2 > 0.f)) return ls;
      ls.wi = d / std::sqrt(dist2);
      ls.point = light.position;
      ls.Li = light.intensity * (spotFalloff(light, -ls.wi) / dist2);
      ls.pdf = 1.f;
      ls.delta = true;
      return ls;
    }
    case LightType::Directional: {
      LightSample ls;
      ls.wi = -light.direction;
      ls.Li = light.intensity;
      ls.pdf = 1.f;
      ls.delta = true;
      return ls;
    }
  }
  return {};
}

float lightPdf(const Scene& scene, const Light& light, const vec3& ref, const vec3& wi,
               const vec3& hitPoint, const vec3& hitNg, uint32_t hitPrimitive,
               LightSampling mode) {
  switch (light.type) {
    case LightType::Mesh:
      return meshPdf(scene, light, ref, wi, hitPoint, hitNg, hitPrimitive, mode);
    case LightType::Sphere: {
      const Sphere& s = scene.spheres()[light.shape];
      const vec3 toC = s.center - ref;
      const float d2 = glm::dot(toC, toC);
      const float r2 = s.radius * s.radius;
      if (d2 <= r2 * (1.f + 1e-5f)) return areaPdf(light.area, ref, wi, hitPoint, hitNg);
      return uniformConePdf(sphereCone(r2, d2).oneMinusCosMax);
    }
    case LightType::Environment:
      return scene.environment()->pdf(wi);
    case LightType::Point:
    case LightType::Directional:
      return 0.f;
  }
  return 0.f;
}

LightSample sampleEmitter(const Scene& scene, const Emitter& e, const vec3& ref, vec2 u,
                          LightSampling mode) {
  const Light& light = scene.lights()[e.light];
  if (e.triangle == kWholeLight) return sampleLight(scene, light, ref, u, mode);
  const TriangleMesh& m = scene.meshes()[light.shape];
  const uint32_t ti = e.triangle;
  if (mode != LightSampling::Area) {
    const SphericalTriangle tri = sphericalTriangle(m, ti, ref);
    if (bySolidAngle(tri.info, m, ti, ref, mode))
      return solidAngleMeshSample(light, m, ti, tri, ref, u, float(1.0 / tri.info.solidAngle));
  }
  return meshPoint(light, m, ti, squareToUniformTriangle(u), ref, light.triangleAreas[ti]);
}

float emitterPdf(const Scene& scene, const Emitter& e, const vec3& ref, const vec3& wi,
                 const vec3& hitPoint, const vec3& hitNg, LightSampling mode) {
  const Light& light = scene.lights()[e.light];
  if (e.triangle == kWholeLight) return lightPdf(scene, light, ref, wi, hitPoint, hitNg, 0, mode);
  const TriangleMesh& m = scene.meshes()[light.shape];
  const uint32_t ti = e.triangle;
  if (ti >= m.triangles.size()) return 0.f;
  if (mode != LightSampling::Area) {
    const SphericalTriangleInfo info = sphericalTriangle(m, ti, ref).info;
    if (bySolidAngle(info, m, ti, ref, mode)) return float(1.0 / info.solidAngle);
  }
  return areaPdf(light.triangleAreas[ti], ref, wi, hitPoint, hitNg);
}

}  // namespace paprsek
