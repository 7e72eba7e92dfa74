// Light sampling: sphere caps by solid angle (far, near, tiny), emissive triangle meshes by
// area, point lights, and the light-selection pmfs. Each sampler is chi-square tested, its pdf
// checked against lightPdf() at the surface point a traced ray finds, and its density
// integrated over the sphere of directions.
#include <gtest/gtest.h>

#include "core/rng.h"
#include "integrator/light_selection.h"
#include "lights/light.h"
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
    EXPECT_NEAR(power.powerDistribution().pmf(uint32_t(i)), scene->lights()[i].power / total, 1e-6);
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
    for (int i = 0; i < kN; ++i) {
      float pmf;
      const uint32_t k = picker.pick(rng.next1D(), &pmf);
      ASSERT_FLOAT_EQ(pmf, picker.pmf(k)) << "pick and pmf disagree";
      obs[k] += 1;
    }
    double sum = 0;
    for (size_t i = 0; i < n; ++i)
      exp[i] = kN * picker.pmf(uint32_t(i)), sum += picker.pmf(uint32_t(i));
    EXPECT_NEAR(sum, 1.0, 1e-6);
    const auto r = test::chiSquareTest(obs, exp);
    EXPECT_GT(r.pValue, test::sidak(kAlpha, 3)) << name(mode) << "\n" << r.report;
  }
  // `all` and `heuristic` before the first non-glossy bounce shoot at every light, pmf 1.
  EXPECT_TRUE(selectorFor(*scene, LightSelection::All).picker(true).all());
  EXPECT_TRUE(selectorFor(*scene, LightSelection::Heuristic).picker(false).all());
  EXPECT_EQ(selectorFor(*scene, LightSelection::Heuristic).picker(false).pmf(3), 1.f);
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
  EXPECT_EQ(sel.powerDistribution().pmf(uint32_t(scene->environmentLight())), 0.f);
}

}  // namespace
}  // namespace paprsek
