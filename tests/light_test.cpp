// Light sampling: sphere caps by solid angle (far, near, tiny), emissive triangle meshes by
// area, point lights, and the light-selection pmfs. Each sampler is chi-square tested, its pdf
// checked against lightPdf() at the surface point a traced ray finds, and its density
// integrated over the sphere of directions.
#include <gtest/gtest.h>

#include "core/rng.h"
#include "integrator/light_sampling.h"
#include "integrator/light_selection.h"
#include "lights/light.h"
#include "sampling/spherical_triangle.h"
#include "sampling/warp.h"
#include "stats.h"
#include "test_util.h"

namespace paprsek {
namespace {

constexpr double kAlpha = 1e-3;

std::shared_ptr<const Scene> sphereLightScene(dvec3 center, double radius) {
  SceneDesc d = test::emptyScene({0, 0, 10}, {0, 0, 0}, 8, 8);
  MaterialDesc e;
  e.name = "e";
  e.emission = vec3(1.f);
  d.materials.push_back(e);
  SphereDesc s;
  s.name = "light";
  s.material = 0;
  s.center = center;
  s.radius = radius;
  d.spheres.push_back(s);
  return Scene::build(d);
}

struct SphereCase {
  double distance, radius;
};

class SphereLightSampling : public ::testing::TestWithParam<SphereCase> {};

TEST_P(SphereLightSampling, UniformOverTheVisibleCapAndConsistentPdf) {
  const SphereCase c = GetParam();
  // Off-axis centre so the cone frame is not aligned with the world axes.
  const dvec3 dir = glm::normalize(dvec3(0.3, -0.5, 0.8));
  const auto scene = sphereLightScene(dir * c.distance, c.radius);
  const Light& light = scene->lights().at(0);
  const Sphere& sp = scene->spheres()[0];
  const vec3 ref = -vec3(scene->origin());  // world origin in local coordinates
  const glm::dvec3 axis = glm::normalize(glm::dvec3(sp.center) - glm::dvec3(ref));
  const double sin2Max = c.radius * c.radius / (c.distance * c.distance);
  const double omcMax = sin2Max / (1 + std::sqrt(1 - sin2Max));
  const Frame frame{vec3(axis)};

  constexpr int kA = 8, kP = 16, kN = 200000;
  std::vector<double> obs(kA * kP, 0.0), exp(obs.size(), double(kN) / obs.size());
  Pcg32 rng(11, uint64_t(c.radius * 1e6));
  int pdfMismatch = 0, traced = 0;
  for (int i = 0; i < kN; ++i) {
    const LightSample ls = sampleLight(*scene, light, ref, rng.next2D());
    ASSERT_GT(ls.pdf, 0.f);
    ASSERT_FALSE(ls.delta);
    ASSERT_EQ(ls.Li, vec3(1.f));
    const glm::dvec3 w(ls.wi);
    const glm::dvec3 cr = glm::cross(w, axis);
    const double omc = glm::dot(cr, cr) / (1 + glm::dot(w, axis));
    ASSERT_LE(omc, omcMax * 1.02 + 1e-12) << "direction outside the cone";
    // The sampled point lies on the sphere (up to the shadow-ray offset, which is 1/65536
    // near the local origin), along wi.
    const double r = glm::length(glm::dvec3(ls.point) - glm::dvec3(sp.center));
    ASSERT_NEAR(r, c.radius, 1e-3 * c.radius + 2e-5);
    const glm::dvec3 toP = glm::normalize(glm::dvec3(ls.point) - glm::dvec3(ref));
    ASSERT_LT(glm::length(glm::cross(toP, w)), 0.05 * std::sqrt(sin2Max) + 2e-5 / c.distance);
    const vec3 local = frame.toLocal(ls.wi);
    double phi = std::atan2(double(local.y), double(local.x));
    if (phi < 0) phi += 2 * M_PI;
    obs[size_t(std::min(kA - 1, int(omc / omcMax * kA))) * kP +
        std::min(kP - 1, int(phi / (2 * M_PI) * kP))] += 1;
    // pdf() at the point a traced ray finds agrees with the sampled pdf.
    if (i < 2000) {
      Hit hit;
      if (scene->intersect(Ray{ref, ls.wi}, hit) && hit.light == 0) {
        ++traced;
        const float p = lightPdf(*scene, light, ref, ls.wi, hit.p, hit.ng);
        if (std::abs(p - ls.pdf) > 1e-3f * ls.pdf) ++pdfMismatch;
      }
    }
  }
  EXPECT_GT(traced, 1900);
  EXPECT_EQ(pdfMismatch, 0);
  // The constant cone density integrates to one over the cap: pdf * 2 pi (1 - cos max) = 1.
  EXPECT_NEAR(
      double(lightPdf(*scene, light, ref, vec3(axis), vec3(0), vec3(0))) * 2 * M_PI * omcMax, 1.0,
      1e-4);
  const auto r = test::chiSquareTest(obs, exp);
  EXPECT_GT(r.pValue, test::sidak(kAlpha, 4)) << r.report;
}

INSTANTIATE_TEST_SUITE_P(Cases, SphereLightSampling,
                         ::testing::Values(SphereCase{10.0, 1.0},   // far
                                           SphereCase{1.02, 1.0},   // near: cap of ~80 deg
                                           SphereCase{10.0, 1e-4},  // tiny solid angle
                                           SphereCase{3.0, 0.9}));

TEST(SphereLight, InsideUsesAreaSamplingWithAConsistentPdf) {
  const auto scene = sphereLightScene({0, 0, 0}, 2.0);
  const Light& light = scene->lights()[0];
  const vec3 ref = vec3(0.5f, -0.3f, 0.2f) - vec3(scene->origin());
  Pcg32 rng(2, 2);
  // E[1 / pdf] over the sampler equals the solid angle of everything (4 pi) for a sampler that
  // covers all directions: checks the area-to-solid-angle conversion.
  test::RunningStats invPdf;
  for (int i = 0; i < 200000; ++i) {
    const LightSample ls = sampleLight(*scene, light, ref, rng.next2D());
    ASSERT_GT(ls.pdf, 0.f);
    invPdf.add(1.0 / ls.pdf);
    if (i < 1000) {
      Hit hit;
      ASSERT_TRUE(scene->intersect(Ray{ref, ls.wi}, hit));
      EXPECT_NEAR(lightPdf(*scene, light, ref, ls.wi, hit.p, hit.ng), ls.pdf, 2e-3f * ls.pdf);
    }
  }
  EXPECT_NEAR(invPdf.mean, 4 * M_PI, 5 * invPdf.standardError());
}

std::shared_ptr<const Scene> quadLightScene(bool twoSided) {
  SceneDesc d = test::emptyScene({0, 0, 10}, {0, 0, 0}, 8, 8);
  MaterialDesc e;
  e.name = "e";
  e.emission = vec3(2.f, 3.f, 4.f);
  e.twoSidedEmission = twoSided;
  d.materials.push_back(e);
  // A trapezoid in the plane y = 1, split into triangles of unequal area, wound so that its
  // front, n = (v1 - v0) x (v2 - v0), faces down (-y).
  MeshDesc m;
  m.name = "light";
  m.positions = {{-1, 1, -1}, {-1, 1, 1}, {2, 1, 1}, {0.5, 1, -1}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}};
  d.meshes.push_back(m);
  return Scene::build(d);
}

TEST(MeshLight, UniformByAreaWithAConsistentPdf) {
  const auto scene = quadLightScene(false);
  const Light& light = scene->lights()[0];
  const vec3 o = -vec3(scene->origin());
  const vec3 ref = o + vec3(0.2f, -0.5f, 0.1f);
  EXPECT_NEAR(light.area, 0.5 * (3.0 + 1.5) * 2.0, 1e-5);
  // Bin the sampled points over the trapezoid's bounding box in (x, z); expected counts from
  // the area of each cell inside the trapezoid (supersampled).
  constexpr int kX = 12, kZ = 8, kN = 300000, kSuper = 32;
  std::vector<double> obs(kX * kZ, 0.0), exp(kX * kZ, 0.0);
  const auto inside = [](double x, double z) {
    // Edges: x >= -1, z in [-1, 1], right edge from (0.5, -1) to (2, 1).
    const double right = 0.5 + (z + 1) * 0.75;
    return x >= -1 && x <= right && z >= -1 && z <= 1;
  };
  for (int i = 0; i < kX; ++i)
    for (int k = 0; k < kZ; ++k) {
      int in = 0;
      for (int a = 0; a < kSuper; ++a)
        for (int b = 0; b < kSuper; ++b)
          in += inside(-1 + 3.0 * (i + (a + 0.5) / kSuper) / kX,
                       -1 + 2.0 * (k + (b + 0.5) / kSuper) / kZ);
      exp[size_t(i) * kZ + k] =
          kN * (double(in) / (kSuper * kSuper)) * (3.0 / kX) * (2.0 / kZ) / light.area;
    }
  Pcg32 rng(4, 4);
  int mismatches = 0;
  for (int i = 0; i < kN; ++i) {
    const LightSample ls = sampleLight(*scene, light, ref, rng.next2D());
    ASSERT_GT(ls.pdf, 0.f);
    EXPECT_EQ(ls.Li, vec3(2.f, 3.f, 4.f));  // seen from below: the emitting side
    const vec3 p = ls.point - o;
    ASSERT_NEAR(p.y, 1.f, 1e-4f);
    obs[size_t(std::clamp(int((p.x + 1) / 3 * kX), 0, kX - 1)) * kZ +
        std::clamp(int((p.z + 1) / 2 * kZ), 0, kZ - 1)] += 1;
    if (i < 2000) {
      Hit hit;
      ASSERT_TRUE(scene->intersect(Ray{ref, ls.wi}, hit));
      ASSERT_EQ(hit.light, 0);
      const float pdf = lightPdf(*scene, light, ref, ls.wi, hit.p, hit.ng);
      if (std::abs(pdf - ls.pdf) > 1e-3f * ls.pdf) ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0);
  const auto r = test::chiSquareTest(obs, exp);
  EXPECT_GT(r.pValue, kAlpha) << r.report;

  // The solid-angle density integrates to one: E over uniform directions of 4 pi pdf(w) for
  // directions that hit the light.
  test::RunningStats integral;
  for (int i = 0; i < 400000; ++i) {
    const vec3 w = squareToUniformSphere(rng.next2D());
    Hit hit;
    double v = 0;
    if (scene->intersect(Ray{ref, w}, hit) && hit.light == 0)
      v = 4 * M_PI * lightPdf(*scene, light, ref, w, hit.p, hit.ng);
    integral.add(v);
  }
  EXPECT_NEAR(integral.mean, 1.0, 5 * integral.standardError());
}

TEST(MeshLight, OneSidedEmitsOnlyFromTheFront) {
  const auto one = quadLightScene(false), two = quadLightScene(true);
  const vec3 above = -vec3(one->origin()) + vec3(0.f, 3.f, 0.f);
  Pcg32 rng(1, 1);
  const LightSample a = sampleLight(*one, one->lights()[0], above, rng.next2D());
  const LightSample b = sampleLight(*two, two->lights()[0], above, rng.next2D());
  EXPECT_EQ(a.Li, vec3(0.f));
  EXPECT_EQ(b.Li, vec3(2.f, 3.f, 4.f));
  EXPECT_NEAR(one->lights()[0].power * 2, two->lights()[0].power, 1e-3f);
}

TEST(PointLight, IsADeltaLightWithInverseSquareFalloff) {
  SceneDesc d = test::emptyScene({0, 0, 10}, {0, 0, 0}, 8, 8);
  d.materials.push_back(test::lambert(vec3(0.5f)));
  PointLightDesc p;
  p.position = {1, 2, 3};
  p.intensity = vec3(8.f);
  d.pointLights.push_back(p);
  const auto scene = Scene::build(d);
  const vec3 ref = vec3(dvec3(1, 0, 3) - scene->origin());
  const LightSample ls = sampleLight(*scene, scene->lights()[0], ref, vec2(0.5f));
  EXPECT_TRUE(ls.delta);
  EXPECT_NEAR(ls.Li.x, 8.f / 4.f, 1e-5f);
  EXPECT_NEAR(ls.wi.y, 1.f, 1e-6f);
  EXPECT_EQ(lightPdf(*scene, scene->lights()[0], ref, ls.wi, ls.point, vec3(0, 1, 0)), 0.f);
}

std::shared_ptr<const Scene> manySpheres() {
  SceneDesc d = test::emptyScene({0, 0, 10}, {0, 0, 0}, 8, 8);
  for (int i = 0; i < 7; ++i) {
    MaterialDesc e;
    e.name = "e" + std::to_string(i);
    e.emission = vec3(float(1 << i));
    d.materials.push_back(e);
    SphereDesc s;
    s.material = uint32_t(i);
    s.center = {i * 3.0, 0, 0};
    s.radius = 0.1 * (i + 1);
    d.spheres.push_back(s);
  }
  return Scene::build(d);
}

LightSelector selectorFor(const Scene& scene, LightSelection mode,
                          DirectTechnique direct = DirectTechnique::Mis,
                          EnvSampling env = EnvSampling::Mis) {
  RenderSettings s;
  s.lights = mode;
  s.direct = direct;
  s.envSampling = env;
  return LightSelector(scene, s);
}

TEST(LightSelection, PickFrequenciesMatchThePmf) {
  const auto scene = manySpheres();
  const size_t n = scene->lights().size();
  // Power pmf is proportional to radiance x area.
  double total = 0;
  for (const Light& l : scene->lights()) total += l.power;
  const LightSelector power = selectorFor(*scene, LightSelection::Power);
  for (size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(power.distribution().pmf(uint32_t(i)), scene->lights()[i].power / total, 1e-6);
    const Sphere& s = scene->spheres()[i];
    EXPECT_NEAR(scene->lights()[i].power,
                kPi * 4 * kPi * s.radius * s.radius * luminance(scene->lights()[i].emission),
                1e-3 * scene->lights()[i].power);
  }
  for (const LightSelection mode :
       {LightSelection::Uniform, LightSelection::Power, LightSelection::Heuristic}) {
    const LightSelector selector = selectorFor(*scene, mode);
    const LightPicker picker = selector.picker(/*afterNonGlossy=*/true);
    ASSERT_FALSE(picker.all());
    std::vector<double> obs(n, 0.0), exp(n);
    Pcg32 rng(8, uint64_t(mode));
    constexpr int kN = 400000;
    const vec3 p(0.f), nrm(0.f);  // unused by these strategies
    for (int i = 0; i < kN; ++i) {
      const LightPick pk = picker.pick(rng.next1D(), p, nrm);
      const uint32_t k = pk.emitter.light;
      ASSERT_EQ(pk.emitter.triangle, kWholeLight);
      ASSERT_FLOAT_EQ(pk.pmf, picker.pmf(k, 0, p, nrm)) << "pick and pmf disagree";
      obs[k] += 1;
    }
    double sum = 0;
    for (size_t i = 0; i < n; ++i)
      exp[i] = kN * picker.pmf(uint32_t(i), 0, p, nrm), sum += picker.pmf(uint32_t(i), 0, p, nrm);
    EXPECT_NEAR(sum, 1.0, 1e-6);
    const auto r = test::chiSquareTest(obs, exp);
    EXPECT_GT(r.pValue, test::sidak(kAlpha, 3)) << name(mode) << "\n" << r.report;
  }
  // `all` and `heuristic` before the first non-glossy bounce shoot at every light, pmf 1.
  EXPECT_TRUE(selectorFor(*scene, LightSelection::All).picker(true).all());
  EXPECT_TRUE(selectorFor(*scene, LightSelection::Heuristic).picker(false).all());
  EXPECT_EQ(
      selectorFor(*scene, LightSelection::Heuristic).picker(false).pmf(3, 0, vec3(0.f), vec3(0.f)),
      1.f);
  EXPECT_EQ(selectorFor(*scene, LightSelection::All).sampledLights().size(), n);
}

// Lights a configuration never samples are left out of the selection: their share would be
// wasted shadow rays.
TEST(LightSelection, LeavesOutLightsTheTechniqueNeverSamples) {
  SceneDesc d = test::emptyScene({0, 0, 10}, {0, 0, 0}, 8, 8);
  d.background = vec3(0.5f);
  MaterialDesc e;
  e.name = "e";
  e.emission = vec3(3.f);
  d.materials.push_back(e);
  SphereDesc s;
  s.radius = 0.5;
  d.spheres.push_back(s);
  PointLightDesc p;
  p.position = {0, 3, 0};
  p.intensity = vec3(1.f);
  d.pointLights.push_back(p);
  const auto scene = Scene::build(d);
  ASSERT_EQ(scene->lights().size(), 3u);  // point, sphere, environment
  const auto count = [&](DirectTechnique dt, EnvSampling es) {
    return selectorFor(*scene, LightSelection::Power, dt, es).sampledLights().size();
  };
  EXPECT_EQ(count(DirectTechnique::Mis, EnvSampling::Mis), 3u);
  EXPECT_EQ(count(DirectTechnique::Mis, EnvSampling::Bsdf), 2u);
  EXPECT_EQ(count(DirectTechnique::Bsdf, EnvSampling::Map), 1u);   // only the environment
  EXPECT_EQ(count(DirectTechnique::Bsdf, EnvSampling::Bsdf), 0u);  // pure BSDF sampling
  const LightSelector sel =
      selectorFor(*scene, LightSelection::Power, DirectTechnique::Mis, EnvSampling::Bsdf);
  EXPECT_EQ(sel.distribution().pmf(scene->emitterIndex(uint32_t(scene->environmentLight()), 0)),
            0.f);
}

}  // namespace
}  // namespace paprsek

// ---- Solid-angle sampling of mesh lights (light_sampling.h, spherical_triangle.h) ----------

namespace paprsek {
namespace {

// A planar light in y = 1 facing down, cut into a 4 x 4 grid of unequal quads (32 triangles:
// more than kSolidAngleMeshMaxTriangles, so the per-triangle strategy applies).
std::shared_ptr<const Scene> gridLightScene() {
  SceneDesc d = test::emptyScene({0, 0, 10}, {0, 0, 0}, 8, 8);
  MaterialDesc e;
  e.name = "e";
  e.emission = vec3(1.f, 2.f, 3.f);
  d.materials.push_back(e);
  MeshDesc m;
  m.name = "grid";
  const double xs[] = {-1, -0.6, 0, 0.3, 1.2}, zs[] = {-1, -0.2, 0.1, 0.7, 1};
  for (const double z : zs)
    for (const double x : xs) m.positions.push_back({x, 1, z});
  for (uint32_t j = 0; j < 4; ++j)
    for (uint32_t i = 0; i < 4; ++i) {
      const uint32_t a = j * 5 + i, b = a + 1, c = a + 6, dd = a + 5;
      m.triangles.push_back({a, c, dd});
      m.triangles.push_back({a, b, c});
    }
  d.meshes.push_back(m);
  return Scene::build(d);
}

bool sameSample(const LightSample& a, const LightSample& b) {
  return a.wi == b.wi && a.point == b.point && a.Li == b.Li && a.pdf == b.pdf &&
         a.delta == b.delta;
}

TEST(MeshLightSolidAngle, DefaultModeIsTheAreaSampler) {
  const auto scene = quadLightScene(false);
  const Light& light = scene->lights()[0];
  const vec3 ref = -vec3(scene->origin()) + vec3(0.2f, -0.5f, 0.1f);
  Pcg32 rng(1, 2);
  for (int i = 0; i < 1000; ++i) {
    const vec2 u = rng.next2D();
    const LightSample a = sampleLight(*scene, light, ref, u);
    ASSERT_TRUE(sameSample(a, sampleLight(*scene, light, ref, u, LightSampling::Area)));
    Hit hit;
    ASSERT_TRUE(scene->intersect(Ray{ref, a.wi}, hit));
    ASSERT_EQ(lightPdf(*scene, light, ref, a.wi, hit.p, hit.ng),
              lightPdf(*scene, light, ref, a.wi, hit.p, hit.ng, hit.primitive, LightSampling::Area));
  }
}

// Auto's rule (light_sampling.h) on the emitter's bounding sphere, which holds every vertex:
// where the sphere is seen under a half-angle of sine below kAutoMinBoundSine, `auto` gives the
// samples of `area`; above it (for the quad, where both triangles pass the fallback criterion),
// those of `solid-angle`.
TEST(MeshLightSolidAngle, AutoFollowsTheBoundingSphereRule) {
  for (const auto& scene : {quadLightScene(false), gridLightScene()}) {
    const Light& light = scene->lights()[0];
    const TriangleMesh& m = scene->meshes()[0];
    ASSERT_GT(light.boundRadius, 0.f);
    for (const vec3& p : m.positions)
      EXPECT_LE(glm::length(dvec3(p) - dvec3(light.boundCenter)), double(light.boundRadius));
    Pcg32 rng(14, 15);
    int area = 0, solid = 0;
    for (int i = 0; i < 400; ++i) {
      const vec3 ref = light.boundCenter + (1.f + 20.f * rng.next1D()) *
                                               squareToUniformSphere(rng.next2D());
      const float D = glm::length(light.boundCenter - ref);
      bool sampleable = true;
      for (const glm::uvec3& t : m.triangles)
        sampleable = sampleable &&
                     sphericalTriangleInfo(ref, m.positions[t.x], m.positions[t.y],
                                           m.positions[t.z]).sampleable;
      const vec2 u = rng.next2D();
      const LightSample a = sampleLight(*scene, light, ref, u, LightSampling::Auto);
      if (light.boundRadius < 0.99f * kAutoMinBoundSine * D) {
        ++area;
        EXPECT_TRUE(sameSample(a, sampleLight(*scene, light, ref, u, LightSampling::Area)));
      } else if (light.boundRadius > 1.01f * kAutoMinBoundSine * D && sampleable &&
                 m.triangles.size() <= kSolidAngleMeshMaxTriangles) {
        ++solid;
        EXPECT_TRUE(sameSample(a, sampleLight(*scene, light, ref, u, LightSampling::SolidAngle)));
      }
    }
    EXPECT_GT(area, 100);
    if (m.triangles.size() <= kSolidAngleMeshMaxTriangles) {
      EXPECT_GT(solid, 20);
    }
  }
}

struct SaCase {
  const char* name;
  bool grid, twoSided;
  vec3 ref;  // relative to the world origin
  LightSampling mode;
};

void PrintTo(const SaCase& c, std::ostream* os) { *os << c.name; }

class MeshLightSolidAngleSampling : public ::testing::TestWithParam<SaCase> {};

// Chi-square of the sampled points over cells of every triangle (each cut into 16 congruent
// sub-triangles) against the densities the strategy of light_sampling.h implies: the cell's
// solid angle over the emitter's (whole-emitter strategy), or the triangle's area pick
// probability times the cell's share of the triangle's solid angle (or of its area, for
// triangles `auto` leaves to area sampling). Then: the sampled pdf equals lightPdf at the point
// a ray along the sampled direction hits, and lightPdf integrates to one over the sphere.
TEST_P(MeshLightSolidAngleSampling, MatchesTheStrategyDensityAndLightPdf) {
  const SaCase c = GetParam();
  const auto scene = c.grid ? gridLightScene() : quadLightScene(c.twoSided);
  const Light& light = scene->lights()[0];
  const TriangleMesh& m = scene->meshes()[0];
  const vec3 o = -vec3(scene->origin()), ref = o + c.ref;
  const uint32_t nt = uint32_t(m.triangles.size());
  constexpr int kS = 4, kN = 300000;
  // Per-triangle selection probability and whether the triangle is sampled by solid angle,
  // by the rules of light_sampling.h (auto: bounding spheres of the emitter and of each
  // triangle).
  const auto boundTest = [&](const vec3& centre, float r) {
    return r >= kAutoMinBoundSine * glm::length(centre - ref);
  };
  const bool autoArea =
      c.mode == LightSampling::Auto && !boundTest(light.boundCenter, light.boundRadius);
  std::vector<double> omega(nt), pick(nt);
  std::vector<bool> sa(nt);
  double total = 0;
  bool whole = nt <= kSolidAngleMeshMaxTriangles && !autoArea;
  for (uint32_t t = 0; t < nt; ++t) {
    const glm::uvec3 tri = m.triangles[t];
    const SphericalTriangleInfo info = sphericalTriangleInfo(
        ref, m.positions[tri.x], m.positions[tri.y], m.positions[tri.z]);
    omega[t] = info.solidAngle;
    const bool weighted = light.twoSided || info.inFront;
    if (weighted) total += omega[t];
    if (weighted && !info.sampleable) whole = false;
    const vec3 &p0 = m.positions[tri.x], &p1 = m.positions[tri.y], &p2 = m.positions[tri.z];
    const vec3 centroid = (p0 + p1 + p2) * (1.f / 3.f);
    const float rt = std::sqrt(std::max({glm::dot(p0 - centroid, p0 - centroid),
                                         glm::dot(p1 - centroid, p1 - centroid),
                                         glm::dot(p2 - centroid, p2 - centroid)}));
    sa[t] = !autoArea && info.sampleable &&
            (c.mode == LightSampling::SolidAngle || boundTest(centroid, rt));
  }
  whole = whole && total > 0;
  int saTriangles = 0;
  for (uint32_t t = 0; t < nt; ++t) {
    const glm::uvec3 tri = m.triangles[t];
    const bool weighted = light.twoSided ||
                          sphericalTriangleInfo(ref, m.positions[tri.x], m.positions[tri.y],
                                                m.positions[tri.z]).inFront;
    if (whole) sa[t] = true;
    pick[t] = whole ? (weighted ? omega[t] / total : 0.0) : light.triangles.pmf(t);
    saTriangles += sa[t];
  }
  if (c.mode == LightSampling::Auto && c.grid) {
    EXPECT_GT(saTriangles, 0) << "the case should mix both samplers";
    EXPECT_LT(saTriangles, int(nt)) << "the case should mix both samplers";
  }
  // Cells: sub-triangle (i, j, down) of triangle t at index t * kS^2 + ...
  std::vector<double> exp(size_t(nt) * kS * kS, 0.0), obs(exp.size(), 0.0);
  for (uint32_t t = 0; t < nt; ++t) {
    const glm::uvec3 tri = m.triangles[t];
    const dvec3 P0(m.positions[tri.x]), P1(m.positions[tri.y]), P2(m.positions[tri.z]);
    const auto at = [&](double b1, double b2) {
      return vec3((1 - b1 - b2) * P0 + b1 * P1 + b2 * P2);
    };
    int k = 0;
    for (int i = 0; i < kS; ++i)
      for (int j = 0; i + j < kS; ++j)
        for (int down = 0; down < 2; ++down) {
          if (down && i + j >= kS - 1) continue;
          const double a = double(i) / kS, b = double(j) / kS, h = 1.0 / kS;
          const double cell = down ? triangleSolidAngle(ref, at(a + h, b), at(a + h, b + h),
                                                        at(a, b + h))
                                   : triangleSolidAngle(ref, at(a, b), at(a + h, b), at(a, b + h));
          const double share = sa[t] ? cell / omega[t] : 1.0 / (kS * kS);
          exp[size_t(t) * kS * kS + size_t(k++)] = kN * pick[t] * share;
        }
  }
  const auto cellOf = [&](const vec3& p, uint32_t* triOut) -> int {
    for (uint32_t t = 0; t < nt; ++t) {
      const glm::uvec3 tri = m.triangles[t];
      const dvec3 P0(m.positions[tri.x]), e1 = dvec3(m.positions[tri.y]) - P0,
                  e2 = dvec3(m.positions[tri.z]) - P0, q = dvec3(p) - P0;
      const dvec3 n = glm::cross(e1, e2);
      const double b1 = glm::dot(glm::cross(q, e2), n) / glm::dot(n, n),
                   b2 = glm::dot(glm::cross(e1, q), n) / glm::dot(n, n);
      if (b1 < -1e-6 || b2 < -1e-6 || b1 + b2 > 1 + 1e-6) continue;
      const double fi = std::clamp(b1 * kS, 0.0, kS - 1e-9), fj = std::clamp(b2 * kS, 0.0, kS - 1e-9);
      int i = int(fi), j = int(fj);
      if (i + j > kS - 1) j = kS - 1 - i;
      const bool down = (fi - i) + (fj - j) > 1.0 && i + j < kS - 1;
      int k = 0;
      for (int ii = 0; ii < kS; ++ii)
        for (int jj = 0; ii + jj < kS; ++jj)
          for (int dn = 0; dn < 2; ++dn) {
            if (dn && ii + jj >= kS - 1) continue;
            if (ii == i && jj == j && dn == int(down)) {
              *triOut = t;
              return int(t) * kS * kS + k;
            }
            ++k;
          }
    }
    return -1;
  };
  Pcg32 rng(31, uint64_t(int64_t(c.ref.x * 1000 + c.grid)));
  int mismatches = 0, otherTriangle = 0, traced = 0;
  for (int i = 0; i < kN; ++i) {
    const LightSample ls = sampleLight(*scene, light, ref, rng.next2D(), c.mode);
    ASSERT_GT(ls.pdf, 0.f);
    ASSERT_TRUE(std::isfinite(ls.pdf));
    ASSERT_TRUE(isFinite(ls.wi) && isFinite(ls.point) && isFinite(ls.Li));
    uint32_t t = 0;
    const int cell = cellOf(ls.point, &t);  // barycentrics ignore the offset off the plane
    ASSERT_GE(cell, 0) << "sampled point off the light";
    obs[size_t(cell)] += 1;
    if (i < 3000) {
      Hit hit;
      ASSERT_TRUE(scene->intersect(Ray{ref, ls.wi}, hit));
      ASSERT_EQ(hit.light, 0);
      ++traced;
      if (hit.primitive != t) {
        ++otherTriangle;  // a direction on a shared edge: the neighbour's density applies
        continue;
      }
      const float pdf =
          lightPdf(*scene, light, ref, ls.wi, hit.p, hit.ng, hit.primitive, c.mode);
      // Solid-angle densities are reproduced exactly; area ones up to the hit point's rounding.
      if (std::abs(pdf - ls.pdf) > (sa[t] ? 0.f : 1e-3f * ls.pdf)) ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_LE(otherTriangle, 3);
  const auto r = test::chiSquareTest(obs, exp);
  EXPECT_GT(r.pValue, test::sidak(kAlpha, 5)) << c.name << "\n" << r.report;

  test::RunningStats integral;
  for (int i = 0; i < 400000; ++i) {
    const vec3 w = squareToUniformSphere(rng.next2D());
    Hit hit;
    double v = 0;
    if (scene->intersect(Ray{ref, w}, hit) && hit.light == 0) {
      const float p = lightPdf(*scene, light, ref, w, hit.p, hit.ng, hit.primitive, c.mode);
      ASSERT_TRUE(std::isfinite(p));
      v = 4 * M_PI * p;
    }
    integral.add(v);
  }
  EXPECT_NEAR(integral.mean, 1.0, 5 * integral.standardError()) << c.name;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MeshLightSolidAngleSampling,
    ::testing::Values(SaCase{"quad", false, false, {0.2f, -0.5f, 0.1f}, LightSampling::SolidAngle},
                      SaCase{"quad-auto", false, false, {0.2f, -0.5f, 0.1f}, LightSampling::Auto},
                      SaCase{"quad-two-sided-above", false, true, {0.4f, 1.3f, -0.2f},
                             LightSampling::SolidAngle},
                      SaCase{"grid", true, false, {0.2f, 0.2f, 0.1f}, LightSampling::SolidAngle},
                      SaCase{"grid-auto", true, false, {0.2f, -1.0f, 0.1f}, LightSampling::Auto}),
    [](const auto& info) {
      std::string s = info.param.name;
      std::replace(s.begin(), s.end(), '-', '_');
      return s;
    });

// Triangles failing the fallback criterion are sampled by area: the very samples `area` gives.
// `auto` is area where the emitter's bounding sphere is small against its distance.
TEST(MeshLightSolidAngle, FallbackAndAutoReproduceTheChosenSamplerBitForBit) {
  const auto quad = quadLightScene(false);
  const auto grid = gridLightScene();
  struct Case {
    const Scene* scene;
    vec3 ref;
    LightSampling mode;
    LightSampling same;  // the mode whose samples must be reproduced
  };
  const Case cases[] = {
      {quad.get(), {0.2f, -3e4f, 0.1f}, LightSampling::SolidAngle, LightSampling::Area},  // distant
      {quad.get(), {5.f, 1.f - 1e-5f, 0.f}, LightSampling::SolidAngle, LightSampling::Area},  // grazing
      {grid.get(), {5.f, 1.f - 1e-5f, 0.f}, LightSampling::SolidAngle, LightSampling::Area},
      {quad.get(), {0.2f, -20.f, 0.1f}, LightSampling::Auto, LightSampling::Area},  // small
      {quad.get(), {0.2f, -0.5f, 0.1f}, LightSampling::Auto, LightSampling::SolidAngle},
      {grid.get(), {0.2f, -20.f, 0.1f}, LightSampling::Auto, LightSampling::Area},
      {grid.get(), {-0.8f, 0.9f, -0.8f}, LightSampling::Auto, LightSampling::SolidAngle},
  };
  for (const Case& c : cases) {
    const Light& light = c.scene->lights()[0];
    const vec3 ref = -vec3(c.scene->origin()) + c.ref;
    // The criterion as documented, for the record of which case is which.
    const TriangleMesh& m = c.scene->meshes()[0];
    double total = 0;
    bool allSampleable = true, noneSampleable = true;
    for (const glm::uvec3& t : m.triangles) {
      const auto info = sphericalTriangleInfo(ref, m.positions[t.x], m.positions[t.y], m.positions[t.z]);
      total += info.solidAngle;
      allSampleable = allSampleable && info.sampleable;
      noneSampleable = noneSampleable && !info.sampleable;
    }
    if (c.mode == LightSampling::SolidAngle) {
      EXPECT_TRUE(noneSampleable) << c.ref.y;
    }
    const float D = glm::length(light.boundCenter - ref);
    if (c.mode == LightSampling::Auto && c.same == LightSampling::Area) {
      EXPECT_LT(light.boundRadius, kAutoMinBoundSine * D) << c.ref.y;
    }
    if (c.mode == LightSampling::Auto && c.same == LightSampling::SolidAngle) {
      EXPECT_GE(light.boundRadius, kAutoMinBoundSine * D);
      EXPECT_GT(total, 0.0);
    }
    Pcg32 rng(9, uint64_t(int64_t(c.ref.y * 100)));  // via int64_t: y may be negative
    int differ = 0, finite = 0;
    for (int i = 0; i < 2000; ++i) {
      const vec2 u = rng.next2D();
      const LightSample a = sampleLight(*c.scene, light, ref, u, c.mode);
      const LightSample b = sampleLight(*c.scene, light, ref, u, c.same);
      differ += !sameSample(a, b);
      finite += std::isfinite(a.pdf) && isFinite(a.wi) && isFinite(a.Li);
    }
    if (c.same == LightSampling::SolidAngle && c.scene == grid.get()) {
      // Near the grid's corner only the near triangles pass the bound test: the picked
      // triangle decides between the samplers.
      EXPECT_GT(differ, 0) << "auto near the grid's corner mixes samplers";
      EXPECT_LT(differ, 2000) << "auto near the grid's corner mixes samplers";
    } else {
      EXPECT_EQ(differ, 0) << c.ref.x << " " << c.ref.y;
    }
    EXPECT_EQ(finite, 2000);
  }
}

// Behind a one-sided emitter (nothing to gain, Li = 0) and in its plane: finite pdfs, never
// NaN/Inf, and lightPdf agrees with the samples.
TEST(MeshLightSolidAngle, BehindAndInThePlaneOfTheEmitterStayFinite) {
  const auto scene = quadLightScene(false);
  const Light& light = scene->lights()[0];
  const vec3 o = -vec3(scene->origin());
  for (const LightSampling mode : {LightSampling::SolidAngle, LightSampling::Auto}) {
    for (const vec3 r : {vec3(0.2f, 1.5f, 0.1f), vec3(0.2f, 1.f + 1e-6f, 0.1f),
                         vec3(4.f, 1.f, 0.3f), vec3(0.f, 1.f, 0.f), vec3(-1.f, 1.f, -1.f)}) {
      const vec3 ref = o + r;
      Pcg32 rng(12, uint64_t(r.y * 1e6));
      for (int i = 0; i < 2000; ++i) {
        const LightSample ls = sampleLight(*scene, light, ref, rng.next2D(), mode);
        ASSERT_TRUE(std::isfinite(ls.pdf) && ls.pdf >= 0.f);
        ASSERT_TRUE(isFinite(ls.wi) && isFinite(ls.Li) && isFinite(ls.point));
        if (r.y >= 1.f) {
          ASSERT_EQ(ls.Li, vec3(0.f)) << "the back of a one-sided emitter is dark";
        }
        const vec3 w = squareToUniformSphere(rng.next2D());
        Hit hit;
        if (scene->intersect(Ray{ref, w}, hit) && hit.light == 0) {
          const float p = lightPdf(*scene, light, ref, w, hit.p, hit.ng, hit.primitive, mode);
          ASSERT_TRUE(std::isfinite(p) && p >= 0.f);
        }
      }
    }
  }
}

}  // namespace
}  // namespace paprsek
