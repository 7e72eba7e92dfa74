// The light-transport techniques agree: the three direct-lighting modes, the unbiased survival
// strategies and the light-selection strategies converge to the same images (region z-tests
// between independent renders), the biased strategies lose energy by a measured amount, and
// analytic direct illumination (sphere and polygon lights) is matched by every technique.
#include <gtest/gtest.h>

#include "integrator/path_tracer.h"
#include "materials/bsdf.h"
#include "sampling/mis.h"
#include "stats.h"
#include "test_util.h"

namespace paprsek {
namespace {

// Regions x channels x comparisons stay below ~100 per test: |z| > 4.5 has probability
// 6.8e-6 each, so a false alarm is rarer than 1e-3 per test.
constexpr double kMaxZ = 4.5;

TEST(MisWeights, SumToOneForEveryPairAndHeuristic) {
  const float pdfs[] = {0.f, 1e-20f, 1e-6f, 0.3f, 1.f, 7.f, 1e6f, 1e20f, INFINITY};
  for (const MisHeuristic h : {MisHeuristic::Balance, MisHeuristic::Power})
    for (float a : pdfs)
      for (float b : pdfs) {
        if (a == 0 && b == 0) continue;
        const float wa = misWeight(a, b, h), wb = misWeight(b, a, h);
        EXPECT_NEAR(wa + wb, 1.f, 1e-6f) << a << " " << b;
        EXPECT_GE(wa, 0.f);
        if (a == 0) {
          EXPECT_EQ(wa, 0.f);
        }
      }
  EXPECT_FLOAT_EQ(misWeight(1.f, 3.f, MisHeuristic::Balance), 0.25f);
  EXPECT_FLOAT_EQ(misWeight(1.f, 3.f, MisHeuristic::Power), 0.1f);
}

// The survival probability a vertex uses for the MIS weight of a light sample (evaluated at
// that direction) equals the one it uses when the BSDF samples the same direction.
TEST(Survival, SameProbabilityForSampledAndEvaluatedDirections) {
  const auto scene = Scene::build(parseScene(embeddedDefaultScene(), "cornell", ""));
  MaterialDesc glossy;
  glossy.type = MaterialType::Ggx;
  glossy.specular = vec3(0.8f, 0.6f, 0.4f);
  glossy.alpha = 0.2f;
  MaterialDesc diffuse = test::lambert(vec3(0.7f, 0.5f, 0.3f));
  Pcg32 rng(5, 5);
  for (const Survival sv : {Survival::MaxDepth, Survival::Threshold, Survival::RrAlbedo,
                            Survival::RrRatio, Survival::RrThroughput}) {
    RenderSettings s;
    s.survival = sv;
    s.rrStartDepth = 2;
    s.threshold = 0.3f;
    const PathTracer pt(*scene, s);
    for (const MaterialDesc* m : {&glossy, &diffuse}) {
      const Bsdf bsdf(*m);
      for (int i = 0; i < 200; ++i) {
        const vec3 wo =
            glm::normalize(vec3(rng.next1D() - 0.5f, rng.next1D() - 0.5f, 0.2f + rng.next1D()));
        const auto bs = bsdf.sample(wo, rng.next2D());
        if (!bs) continue;
        const vec3 beta(0.2f + rng.next1D(), 0.5f, 0.9f * rng.next1D());
        const int depth = 1 + int(rng.next1D() * 4);
        const float q1 = pt.survival(depth, beta, bs->weight, bsdf.albedo(wo));
        const vec3 evalWeight = bsdf.eval(wo, bs->wi) * bs->wi.z / bsdf.pdf(wo, bs->wi);
        const float q2 = pt.survival(depth, beta, evalWeight, bsdf.albedo(wo));
        EXPECT_NEAR(q1, q2, 2e-3f) << name(sv);
        EXPECT_GE(q1, 0.f);
        EXPECT_LE(q1, 1.f);
        if (!isBiased(sv)) {
          EXPECT_GT(q1, 0.f) << "an unbiased strategy must never survive with 0";
        }
      }
    }
  }
}

FilmSnapshot renderWith(const std::shared_ptr<const Scene>& scene, int w, int h, int spp,
                        DirectTechnique d, Survival sv = Survival::RrAlbedo,
                        LightSelection ls = LightSelection::Power, uint64_t seed = 1,
                        int maxDepth = 64) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.spp = spp;
  s.direct = d;
  s.survival = sv;
  s.lights = ls;
  s.seed = seed;
  s.maxDepth = maxDepth;
  return test::render(scene, s);
}

// The lecture's figure 2 claim starts from this: the three techniques estimate the same image.
// Each technique has regions where it is heavy-tailed, and there the sample variance
// underestimates the true one until the rare events number in the hundreds; so the image is
// small, the sample count high and the regions large (each holds ~800k samples).
// One combination stays beyond reach: light sampling of the two largest lights as seen in the
// sharpest plate (alpha 0.0025), where a light sample lands in the BSDF lobe about once in 10^4
// and then contributes ~10^3 times the mean. Measured in the bottom-right region (rows 16-32,
// columns 36-48 of 48 x 32): MIS 0.3684 +- 0.0004; light-only 0.302 +- 0.0095 at 4096 spp and
// 0.355 +- 0.0134 at 32768 spp: the estimated error grows with the sample count, the signature
// of a variance the samples have not yet seen. The light-only comparison therefore leaves out
// the rows of that plate and the floor below it (24-32); the BSDF-vs-MIS comparison covers all.
TEST(DirectTechniques, AgreeOnVeachMis) {
  const auto scene = test::loadAsset("assets/scenes/veach-mis.json");
  const int w = 48, h = 32, spp = 4096;
  const FilmSnapshot mis = renderWith(scene, w, h, spp, DirectTechnique::Mis, Survival::RrAlbedo,
                                      LightSelection::Power, 1);
  const FilmSnapshot bsdf = renderWith(scene, w, h, spp, DirectTechnique::Bsdf, Survival::RrAlbedo,
                                       LightSelection::Power, 2);
  const FilmSnapshot light = renderWith(scene, w, h, spp, DirectTechnique::Light,
                                        Survival::RrAlbedo, LightSelection::Power, 3);
  std::string r1, r2, r3;
  EXPECT_LT(test::maxRegionZ(mis, bsdf, 4, 2, &r1), kMaxZ) << r1;
  EXPECT_LT(test::maxRegionZ(mis, light, 4, 2, &r2, 0, 24), kMaxZ) << r2;
  EXPECT_LT(test::maxRegionZ(bsdf, light, 4, 2, &r3, 0, 24), kMaxZ) << r3;
  EXPECT_EQ(mis.invalidSamples + bsdf.invalidSamples + light.invalidSamples, 0u);
}

// The power heuristic weights the same two techniques differently, so MIS with it estimates
// the same image as with the balance heuristic: on the Veach scene, where the weights matter
// most (four lights picked by power, so the pick probabilities enter every weight).
TEST(MisHeuristics, PowerAgreesWithBalanceOnVeachMis) {
  const auto scene = test::loadAsset("assets/scenes/veach-mis.json");
  const int w = 48, h = 32, spp = 1024;
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.spp = spp;
  s.seed = 4;
  const FilmSnapshot balance = test::render(scene, s);
  s.heuristic = MisHeuristic::Power;
  s.seed = 5;
  const FilmSnapshot power = test::render(scene, s);
  std::string r;
  EXPECT_LT(test::maxRegionZ(balance, power, 4, 2, &r), kMaxZ) << r;
  EXPECT_EQ(balance.invalidSamples + power.invalidSamples, 0u);
  // Decisive: the whole image's mean is known to 2 % (so a bias of a tenth shows at 5 standard
  // errors; the regions are each known to a few per cent).
  const auto e = test::regionMean(power, 0, 0, w, h);
  EXPECT_LT(e.standardError, 0.02 * e.mean);
}

// Every direct technique with every unbiased survival strategy (8 combinations at 1024 spp
// against MIS with rr-albedo at 2048: 2 x 2 regions x 3 channels x 8 = 96 z-tests).
TEST(DirectTechniques, AgreeOnTheCornellBoxWithEverySurvivalStrategy) {
  const auto scene = test::loadAsset("assets/scenes/cornell-box.json");
  const int w = 32, h = 32, spp = 1024;
  const FilmSnapshot ref = renderWith(scene, w, h, 2 * spp, DirectTechnique::Mis);
  uint64_t seed = 10;
  for (const DirectTechnique d :
       {DirectTechnique::Mis, DirectTechnique::Bsdf, DirectTechnique::Light})
    for (const Survival sv : {Survival::RrAlbedo, Survival::RrRatio, Survival::RrThroughput}) {
      if (d == DirectTechnique::Mis && sv == Survival::RrAlbedo) continue;  // the reference
      const FilmSnapshot f = renderWith(scene, w, h, spp, d, sv, LightSelection::Power, ++seed);
      std::string r;
      EXPECT_LT(test::maxRegionZ(ref, f, 2, 2, &r), kMaxZ)
          << name(d) << " " << name(sv) << ": " << r;
    }
}

TEST(LightSelection, StrategiesAgreeOnTheManyLightsScene) {
  const auto scene = test::loadAsset("assets/scenes/many-lights.json");
  ASSERT_GE(scene->lights().size(), 64u);
  const FilmSnapshot ref = renderWith(scene, 40, 25, 256, DirectTechnique::Mis, Survival::RrAlbedo,
                                      LightSelection::All, 20);
  uint64_t seed = 20;
  for (const LightSelection ls : {LightSelection::Uniform, LightSelection::Power,
                                  LightSelection::Heuristic, LightSelection::Tree}) {
    const FilmSnapshot f =
        renderWith(scene, 40, 25, 256, DirectTechnique::Mis, Survival::RrAlbedo, ls, ++seed);
    std::string r;
    EXPECT_LT(test::maxRegionZ(ref, f, 4, 3, &r), kMaxZ) << name(ls) << ": " << r;
  }
}

// Unbiased strategies agree with each other and with a long max-depth render; biased ones lose
// energy, and the test measures by how much and asserts the sign.
TEST(SurvivalStrategies, UnbiasedAgreeBiasedLoseEnergy) {
  const auto scene = test::loadAsset("assets/scenes/cornell-box.json");
  const int w = 24, h = 24, spp = 1024;
  const FilmSnapshot longDepth = renderWith(scene, w, h, spp, DirectTechnique::Mis,
                                            Survival::MaxDepth, LightSelection::Power, 30, 200);
  uint64_t seed = 30;
  for (const Survival sv : {Survival::RrAlbedo, Survival::RrRatio, Survival::RrThroughput}) {
    const FilmSnapshot f =
        renderWith(scene, w, h, spp, DirectTechnique::Mis, sv, LightSelection::Power, ++seed);
    std::string r;
    EXPECT_LT(test::maxRegionZ(longDepth, f, 3, 3, &r), kMaxZ) << name(sv) << ": " << r;
  }
  const auto whole = [&](const FilmSnapshot& f) { return test::regionMean(f, 0, 0, w, h, 1); };
  const auto ref = whole(longDepth);
  // max-depth 2 (direct light plus one bounce) and a high threshold both cut paths.
  const FilmSnapshot depth2 = renderWith(scene, w, h, spp, DirectTechnique::Mis, Survival::MaxDepth,
                                         LightSelection::Power, 40, 2);
  RenderSettings ts;
  ts.width = w, ts.height = h, ts.spp = spp, ts.seed = 41;
  ts.survival = Survival::Threshold;
  ts.threshold = 0.5f;  // cuts white-wall paths after two bounces
  const FilmSnapshot thresh = test::render(scene, ts);
  for (const auto* f : {&depth2, &thresh}) {
    const auto e = whole(*f);
    const double bias = e.mean - ref.mean;
    const double se = std::hypot(e.standardError, ref.standardError);
    EXPECT_LT(bias, -5 * se) << "a biased strategy must lose energy: "
                             << (f == &depth2 ? "max-depth 2" : "threshold 0.5") << " mean "
                             << e.mean << " vs " << ref.mean;
    RecordProperty(f == &depth2 ? "bias_max_depth_2" : "bias_threshold_0_5",
                   std::to_string(bias / ref.mean));
  }
}

// Analytic direct illumination. The camera looks at one point of a Lambertian receiver through
// a field of view so narrow that every sample lands on that point (max depth 1: direct only).
struct PointProbe {
  SceneDesc desc;
  double expected = 0;
};

PointProbe probe(const dvec3& point, const dvec3& viewFrom, double size = 20, float vfov = 1e-4f) {
  PointProbe p;
  p.desc = test::emptyScene(viewFrom, point, 2, 2, vfov);
  p.desc.materials.push_back(test::lambert(vec3(0.5f)));
  MeshDesc floor;  // receiver: a square of the plane y = point.y around the point
  floor.material = 0;
  const double y = point.y, h = size / 2, x = point.x, z = point.z;
  floor.positions = {{x - h, y, z - h}, {x - h, y, z + h}, {x + h, y, z + h}, {x + h, y, z - h}};
  floor.triangles = {{0, 1, 2}, {0, 2, 3}};
  p.desc.meshes.push_back(floor);
  return p;
}

// Every listed technique, and MIS with the power heuristic as well as the balance heuristic
// when MIS is listed, estimates p.expected within 5 standard errors (plus `rounding`, relative:
// float rounding of estimates whose variance is zero or nearly so). `spp` is sized for the
// noisiest technique listed; MIS with the power heuristic, low in variance wherever MIS is,
// takes a quarter of it (and must still be decisive).
void expectAllTechniquesMatch(const PointProbe& p, int spp,
                              std::initializer_list<DirectTechnique> modes, const char* what,
                              LightSampling lightSampling = LightSampling::Area,
                              double rounding = 1e-6) {
  const auto scene = Scene::build(p.desc);
  uint64_t seed = 50;
  std::vector<std::pair<DirectTechnique, MisHeuristic>> configs;
  for (const DirectTechnique d : modes) {
    configs.push_back({d, MisHeuristic::Balance});
    if (d == DirectTechnique::Mis) configs.push_back({d, MisHeuristic::Power});
  }
  for (const auto& [d, h] : configs) {
    RenderSettings s;
    s.direct = d;
    s.heuristic = h;
    s.maxDepth = 1;
    s.spp = h == MisHeuristic::Power ? std::max(1, spp / 4) : spp;
    s.seed = ++seed;
    s.lightSampling = lightSampling;
    const FilmSnapshot f = test::render(scene, s);
    const auto e = test::regionMean(f, 0, 0, 2, 2, 0);
    const std::string label =
        std::string(what) + " " + name(d) + " " + name(h) + " " + name(lightSampling);
    EXPECT_NEAR(e.mean, p.expected, 5 * e.standardError + rounding * p.expected)
        << label << " (se " << e.standardError << ")";
    EXPECT_LT(e.standardError, 0.02 * p.expected) << label << ": not decisive";
    EXPECT_EQ(f.invalidSamples, 0u) << label;
  }
}

// A sphere light of radius 0.5 at distance 3, 35 degrees off the receiver's normal.
PointProbe sphereLightProbe() {
  // E = pi L (r/d)^2 cos(theta) for a fully visible sphere; L_out = rho / pi * E.
  const double r = 0.5, d = 3.0, theta = glm::radians(35.0);
  PointProbe p = probe({0.2, 0, 0.1}, {0.2 - 2, 3, 0.1 + 1});
  MaterialDesc e;
  e.name = "light";
  e.emission = vec3(4.f);
  p.desc.materials.push_back(e);
  SphereDesc s;
  s.material = 1;
  s.radius = r;
  s.center = {0.2 + d * std::sin(theta), d * std::cos(theta), 0.1};
  p.desc.spheres.push_back(s);
  p.expected = 0.5 / M_PI * M_PI * 4.0 * (r / d) * (r / d) * std::cos(theta);
  return p;
}

TEST(Analytic, SphereLightIrradiance) {
  expectAllTechniquesMatch(sphereLightProbe(), 100000,
                           {DirectTechnique::Bsdf, DirectTechnique::Light, DirectTechnique::Mis},
                           "sphere");
}

// Lambert's formula for a polygon: E = L/2 sum_i angle_i (n . unit(v_i x v_{i+1})), v_i the
// vertices relative to the shading point (Arvo 1995 restates it).
double polygonIrradiance(const std::vector<dvec3>& verts, const dvec3& x, const dvec3& n,
                         double L) {
  double sum = 0;
  for (size_t i = 0; i < verts.size(); ++i) {
    const dvec3 a = glm::normalize(verts[i] - x),
                b = glm::normalize(verts[(i + 1) % verts.size()] - x);
    const double angle = std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
    sum += angle * glm::dot(n, glm::normalize(glm::cross(a, b)));
  }
  return 0.5 * L * std::abs(sum);
}

// A tilted quad (or its first triangle) emitter facing the receiver point.
PointProbe polygonLightProbe(bool triangle) {
  PointProbe p = probe({0, 0, 0}, {-2, 3, 2});
  MaterialDesc e;
  e.name = "light";
  e.emission = vec3(3.f);
  p.desc.materials.push_back(e);
  MeshDesc m;
  m.material = 1;
  m.positions = {{0.5, 2.0, -0.5}, {1.5, 1.5, -0.5}, {1.5, 1.5, 0.7}, {0.5, 2.0, 0.7}};
  if (triangle) m.positions.pop_back();
  // Front, (v1 - v0) x (v2 - v0), faces down towards the receiver.
  m.triangles = triangle ? std::vector<glm::uvec3>{{0, 1, 2}}
                         : std::vector<glm::uvec3>{{0, 1, 2}, {0, 2, 3}};
  p.desc.meshes.push_back(m);
  p.expected = 0.5 / M_PI * polygonIrradiance(m.positions, {0, 0, 0}, {0, 1, 0}, 3.0);
  return p;
}

TEST(Analytic, QuadAndTriangleLightIrradiance) {
  for (const bool triangle : {false, true}) {
    const PointProbe p = polygonLightProbe(triangle);
    expectAllTechniquesMatch(p, 100000,
                             {DirectTechnique::Bsdf, DirectTechnique::Light, DirectTechnique::Mis},
                             triangle ? "triangle" : "quad");
  }
}

// A point light of intensity I at distance d gives E = I cos(theta) / d^2. It is a delta light:
// light sampling finds it with weight 1 (also under MIS, whatever the heuristic), and its
// estimate has no variance at a single shading point, so it must match to float rounding.
// BSDF sampling never hits it: the BSDF-only image is black, exactly.
constexpr double kPointRounding = 1e-5;

PointProbe pointLightProbe() {
  PointProbe p = probe({0, 0, 0}, {-2, 3, 2});
  PointLightDesc l;
  l.position = {-1, 2, 0.5};
  l.intensity = vec3(5.f);
  p.desc.pointLights.push_back(l);
  const double d2 = 1 + 4 + 0.25, cosTheta = 2 / std::sqrt(d2);
  p.expected = 0.5 / M_PI * 5.0 * cosTheta / d2;
  return p;
}

TEST(Analytic, PointLightIrradiance) {
  const PointProbe p = pointLightProbe();
  expectAllTechniquesMatch(p, 256, {DirectTechnique::Light, DirectTechnique::Mis}, "point",
                           LightSampling::Area, kPointRounding);
  RenderSettings s;
  s.direct = DirectTechnique::Bsdf;
  s.maxDepth = 1;
  s.spp = 256;
  const FilmSnapshot f = test::render(Scene::build(p.desc), s);
  for (size_t i = 0; i < f.mean.size(); ++i)
    EXPECT_EQ(f.mean[i], vec3(0.f)) << "pixel " << i
                                    << ": BSDF sampling never hits a point light, so under "
                                       "direct=bsdf a scene lit only by one must render black";
}

// A spot light (glTF KHR_lights_punctual's falloff): E = I f(cos) cos(theta) / d^2 with the
// spec's f = saturate((cos - cos_outer) / (cos_inner - cos_outer))^2, computed here in double.
// The receiver sits inside the ramp between the cones (f = 0.39), so the falloff is tested
// where it is neither 0 nor 1; a delta light, so exact to rounding.
TEST(Analytic, SpotLightIrradiance) {
  PointProbe p = probe({0, 0, 0}, {-2, 3, 2});
  PointLightDesc l;
  l.position = {-1, 2, 0.5};
  l.intensity = vec3(5.f);
  l.spot = true;
  l.innerConeAngle = 0.2f;
  l.outerConeAngle = 0.6f;
  const dvec3 toPoint = glm::normalize(-l.position);
  // The axis 0.35 rad off the direction to the point, inside the ramp.
  const dvec3 side = glm::normalize(glm::cross(toPoint, dvec3(0, 0, 1)));
  const dvec3 axis = std::cos(0.35) * toPoint + std::sin(0.35) * side;
  l.direction = vec3(axis);
  p.desc.pointLights.push_back(l);
  const double cosO = std::cos(0.6), cosI = std::cos(0.2);
  const double t = std::clamp((glm::dot(glm::dvec3(vec3(axis)), toPoint) - cosO) / (cosI - cosO), 0.0, 1.0);
  ASSERT_GT(t, 0.1);
  ASSERT_LT(t, 0.9);
  const double d2 = 1 + 4 + 0.25, cosTheta = 2 / std::sqrt(d2);
  p.expected = 0.5 / M_PI * 5.0 * t * t * cosTheta / d2;
  expectAllTechniquesMatch(p, 256, {DirectTechnique::Light, DirectTechnique::Mis}, "spot",
                           LightSampling::Area, kPointRounding);
  // Outside the outer cone: black.
  p.desc.pointLights[0].direction = -p.desc.pointLights[0].direction;
  RenderSettings s;
  s.maxDepth = 1;
  s.spp = 16;
  const FilmSnapshot f = test::render(Scene::build(p.desc), s);
  for (const vec3& v : f.mean) EXPECT_EQ(v, vec3(0.f)) << "a spot lights nothing behind it";
}

// A directional light (a delta direction) of irradiance E normal to it: E cos(theta) on the
// receiver, at every distance; under the light tree too (it is picked among the infinitely
// distant lights, beside the environment).
TEST(Analytic, DirectionalLightIrradiance) {
  PointProbe p = probe({0, 0, 0}, {-2, 3, 2});
  DirectionalLightDesc l;
  const dvec3 travel = glm::normalize(dvec3(0.3, -1.0, 0.2));
  l.direction = vec3(travel);
  l.irradiance = vec3(2.f);
  p.desc.directionalLights.push_back(l);
  p.expected = 0.5 / M_PI * 2.0 * -travel.y;
  expectAllTechniquesMatch(p, 256, {DirectTechnique::Light, DirectTechnique::Mis}, "directional",
                           LightSampling::Area, kPointRounding);
  // With a point light beside it, picked by power under `power` and `tree`.
  PointLightDesc pl;
  pl.position = {-1, 2, 0.5};
  pl.intensity = vec3(5.f);
  p.desc.pointLights.push_back(pl);
  const double d2 = 1 + 4 + 0.25, cosTheta = 2 / std::sqrt(d2);
  p.expected += 0.5 / M_PI * 5.0 * cosTheta / d2;
  const auto scene = Scene::build(p.desc);
  for (const LightSelection ls : {LightSelection::Power, LightSelection::Tree, LightSelection::All}) {
    RenderSettings s;
    s.maxDepth = 1;
    s.spp = 4096;
    s.lights = ls;
    s.seed = 7;
    const FilmSnapshot f = test::render(scene, s);
    const auto e = test::regionMean(f, 0, 0, 2, 2, 0);
    EXPECT_NEAR(e.mean, p.expected, 5 * e.standardError + 1e-5 * p.expected) << name(ls);
    EXPECT_LT(e.standardError, 0.02 * p.expected) << name(ls);
  }
}

// A quad emitter whose emission an emissive texture scales (2 x 2 texels, nearest filtering:
// four constant quarters): every technique matches the irradiance integrated here by a
// midpoint rule over the quad (each quarter's emission times its polygon irradiance, exact).
// Light sampling reads the texture at the sampled point, BSDF sampling where the ray hits, and
// the pick probabilities use each triangle's mean emission.
TEST(Analytic, TexturedQuadLightIrradiance) {
  PointProbe p = probe({0, 0, 0}, {-2, 3, 2});
  Image img;
  img.width = img.height = 2;
  img.channels = 3;
  img.data = {255, 255, 255, 40, 40, 40, 128, 200, 60, 0, 0, 0};
  p.desc.images.push_back(img);
  TextureDesc td;
  td.filter = TextureFilter::Nearest;
  td.wrapS = td.wrapT = TextureWrap::ClampToEdge;
  p.desc.textures.push_back(td);
  MaterialDesc e;
  e.name = "light";
  e.type = MaterialType::MetallicRoughness;
  e.baseColor = vec3(0.f);
  e.metallic = 0.f;
  e.emission = vec3(3.f);
  e.emissiveTexture.texture = 0;
  p.desc.materials.push_back(e);
  MeshDesc m;
  m.material = 1;
  // Corners in uv order: (0,0), (1,0), (1,1), (0,1); glTF's v runs down the image.
  const dvec3 c[4] = {{0.5, 2.0, -0.5}, {1.5, 1.5, -0.5}, {1.5, 1.5, 0.7}, {0.5, 2.0, 0.7}};
  m.positions.assign(c, c + 4);
  m.uv0 = {{0.f, 0.f}, {1.f, 0.f}, {1.f, 1.f}, {0.f, 1.f}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  p.desc.meshes.push_back(m);
  // The probe reads channel 0 (red): each quarter's red emission times its irradiance.
  double expected0 = 0;
  for (int ty = 0; ty < 2; ++ty)
    for (int tx = 0; tx < 2; ++tx) {
      const auto at = [&](double u, double v) {
        return (1 - u) * (1 - v) * c[0] + u * (1 - v) * c[1] + u * v * c[2] + (1 - u) * v * c[3];
      };
      const double u0 = tx / 2.0, u1 = u0 + 0.5, v0 = ty / 2.0, v1 = v0 + 0.5;
      const std::vector<dvec3> quarter = {at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1)};
      const double r = srgbToLinear(img.data[size_t(3 * (ty * 2 + tx))] / 255.f);
      expected0 += polygonIrradiance(quarter, {0, 0, 0}, {0, 1, 0}, 3.0 * r);
    }
  p.expected = 0.5 / M_PI * expected0;
  expectAllTechniquesMatch(p, 100000,
                           {DirectTechnique::Bsdf, DirectTechnique::Light, DirectTechnique::Mis},
                           "textured quad");
  expectAllTechniquesMatch(p, 100000, {DirectTechnique::Light, DirectTechnique::Mis},
                           "textured quad", LightSampling::SolidAngle);
}

// A point light beside a sphere light: MIS and light sampling pick one of the two by power
// (so the pick probability enters the delta light's estimate and the sphere's MIS weights)
// and see both; BSDF sampling sees the sphere alone.
TEST(Analytic, PointLightBesideASphereLight) {
  PointProbe p = pointLightProbe();
  const double pointE = p.expected;
  MaterialDesc e;
  e.name = "light";
  e.emission = vec3(4.f);
  p.desc.materials.push_back(e);
  SphereDesc sphere;
  sphere.material = 1;
  sphere.radius = 0.5;
  const double d = 3.0, theta = glm::radians(35.0);
  sphere.center = {d * std::sin(theta), d * std::cos(theta), 0};
  p.desc.spheres.push_back(sphere);
  const double sphereE = 0.5 / M_PI * M_PI * 4.0 * (0.5 / d) * (0.5 / d) * std::cos(theta);
  p.expected = pointE + sphereE;
  expectAllTechniquesMatch(p, 50000, {DirectTechnique::Light, DirectTechnique::Mis},
                           "point and sphere");
  p.expected = sphereE;
  expectAllTechniquesMatch(p, 100000, {DirectTechnique::Bsdf}, "point and sphere, BSDF only");
}

// A mirror (tint C) in front of an emitter: the camera sees C Le through the delta lobe. No
// light sample competes at a delta vertex, so the emission its ray finds has MIS weight 1
// under every technique (light-only included: weighting it 0 would make mirrors black). With
// the max-depth strategy the path is deterministic and the value exact to float rounding;
// with roulette at the mirror it is unbiased within 5 standard errors.
TEST(Analytic, MirrorInFrontOfAnEmitterIsExact) {
  SceneDesc d = test::emptyScene({-3, 3, 0}, {0, 0, 0}, 2, 2, 1e-4f);
  MaterialDesc mirror;
  mirror.name = "mirror";
  mirror.type = MaterialType::Mirror;
  mirror.specular = vec3(0.9f, 0.6f, 0.3f);
  d.materials.push_back(mirror);
  const float le = 2.f;
  d.materials.push_back(test::lambert(vec3(0.f), vec3(le), /*twoSided=*/true));
  MeshDesc plate;
  plate.material = 0;
  plate.positions = {{-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}};
  plate.triangles = {{0, 1, 2}, {0, 2, 3}};
  d.meshes.push_back(plate);
  // The emitter: a 2 x 2 quad around (3, 3, 0), facing the mirror's centre, where the camera
  // ray reflects to.
  MeshDesc light;
  light.material = 1;
  const dvec3 c(3, 3, 0), u = glm::normalize(dvec3(1, -1, 0)), v(0, 0, 1);
  light.positions = {c - u - v, c + u - v, c + u + v, c - u + v};
  light.triangles = {{0, 1, 2}, {0, 2, 3}};
  d.meshes.push_back(light);
  const auto scene = Scene::build(d);
  uint64_t seed = 80;
  for (const Survival sv : {Survival::MaxDepth, Survival::RrAlbedo})
    for (const DirectTechnique t :
         {DirectTechnique::Bsdf, DirectTechnique::Light, DirectTechnique::Mis}) {
      RenderSettings rs;
      rs.direct = t;
      rs.survival = sv;
      rs.maxDepth = 1;
      rs.spp = 4096;
      rs.seed = ++seed;
      const FilmSnapshot f = test::render(scene, rs);
      EXPECT_EQ(f.invalidSamples, 0u) << name(t);
      for (int ch = 0; ch < 3; ++ch) {
        const double expected = double(mirror.specular[ch]) * le;
        const auto e = test::regionMean(f, 0, 0, 2, 2, ch);
        const std::string label =
            std::string(name(t)) + " " + name(sv) + " channel " + std::to_string(ch);
        if (sv == Survival::MaxDepth) {
          EXPECT_NEAR(e.mean, expected, 1e-6 * expected) << label;
          EXPECT_EQ(e.standardError, 0.0) << label << ": a delta path has no variance";
        } else {
          EXPECT_NEAR(e.mean, expected, 5 * e.standardError) << label;
          EXPECT_LT(e.standardError, 0.02 * expected) << label << ": not decisive";
        }
      }
    }
}

// The same quad and triangle under solid-angle sampling of the emitter (light_sampling.h):
// light-only and MIS (whose BSDF-hit weights need lightPdf of the hit triangle) match Lambert's
// formula. Seen from the receiver the emitters' bounding spheres have a half-angle of sine ~0.4,
// above kAutoMinBoundSine: `auto` samples both by solid angle too.
TEST(Analytic, QuadAndTriangleLightIrradianceUnderSolidAngleSampling) {
  for (const bool triangle : {false, true}) {
    const PointProbe p = polygonLightProbe(triangle);
    for (const LightSampling ls : {LightSampling::SolidAngle, LightSampling::Auto})
      expectAllTechniquesMatch(p, 40000, {DirectTechnique::Light, DirectTechnique::Mis},
                               triangle ? "triangle" : "quad", ls);
  }
}

// Area and solid-angle sampling of the Cornell box's light estimate the same image (and
// `auto`, which mixes them per shading point).
TEST(DirectTechniques, AreaAndSolidAngleLightSamplingAgreeOnTheCornellBox) {
  const auto scene = test::loadAsset("assets/scenes/cornell-box.json");
  RenderSettings s;
  s.width = s.height = 32;
  s.spp = 1024;
  s.seed = 80;
  const FilmSnapshot area = test::render(scene, s);
  uint64_t seed = 80;
  for (const LightSampling ls : {LightSampling::SolidAngle, LightSampling::Auto})
    for (const DirectTechnique d : {DirectTechnique::Mis, DirectTechnique::Light}) {
      RenderSettings t = s;
      t.lightSampling = ls;
      t.direct = d;
      t.seed = ++seed;
      const FilmSnapshot f = test::render(scene, t);
      std::string r;
      EXPECT_LT(test::maxRegionZ(area, f, 4, 4, &r), kMaxZ) << name(ls) << " " << name(d) << ": " << r;
      EXPECT_EQ(f.invalidSamples, 0u) << name(ls) << " " << name(d);
    }
}

// Under the low-discrepancy samplers a render's per-pixel variance is an independent-samples
// estimate, so these checks take their standard error from replicates: K renders of
// independent scrambles (seeds), whose means scatter around the true value. The mean of the
// replicates must match the analytic value within 5 standard errors of that mean (a t-bound
// with 15 degrees of freedom: p ~ 2e-4), and be decisive.
void expectUnbiasedUnderLowDiscrepancy(const PointProbe& p, int spp, const char* what,
                                       LightSampling lightSampling = LightSampling::Area) {
  const auto scene = Scene::build(p.desc);
  for (const SamplerType t : {SamplerType::Sobol, SamplerType::ZSobol})
    for (const DirectTechnique d : {DirectTechnique::Light, DirectTechnique::Mis}) {
      const int K = 16;
      double sum = 0, sum2 = 0;
      uint64_t invalid = 0;
      for (int k = 0; k < K; ++k) {
        RenderSettings s;
        s.sampler = t;
        s.direct = d;
        s.lightSampling = lightSampling;
        s.maxDepth = 1;
        s.spp = spp;
        s.seed = uint64_t(500 + k);
        const FilmSnapshot f = test::render(scene, s);
        const double m = test::regionMean(f, 0, 0, 2, 2, 0).mean;
        sum += m, sum2 += m * m;
        invalid += f.invalidSamples;
      }
      const double mean = sum / K, var = std::max(0.0, (sum2 - K * mean * mean) / (K - 1));
      const double se = std::sqrt(var / K);
      const std::string label =
          std::string(what) + " " + name(t) + " " + name(d) + " " + name(lightSampling);
      EXPECT_NEAR(mean, p.expected, 5 * se + 1e-6 * p.expected) << label << " (se " << se << ")";
      EXPECT_LT(se, 0.01 * p.expected) << label << ": not decisive";
      EXPECT_EQ(invalid, 0u) << label;
    }
}

TEST(Analytic, LightIrradianceIsUnbiasedUnderLowDiscrepancySamplers) {
  expectUnbiasedUnderLowDiscrepancy(sphereLightProbe(), 256, "sphere");
  for (const bool triangle : {false, true})
    for (const LightSampling ls : {LightSampling::Area, LightSampling::SolidAngle})
      expectUnbiasedUnderLowDiscrepancy(polygonLightProbe(triangle), 256,
                                        triangle ? "triangle" : "quad", ls);
}

// The three direct techniques still estimate one image under sobol (region z-scores from the
// per-pixel variance: an independent-samples estimate, which overstates sobol's error, so the
// bound is conservative), with each unbiased survival strategy.
TEST(DirectTechniques, AgreeOnTheCornellBoxUnderSobol) {
  const auto scene = test::loadAsset("assets/scenes/cornell-box.json");
  RenderSettings s;
  s.sampler = SamplerType::Sobol;
  s.width = s.height = 32;
  s.spp = 512;
  s.seed = 90;
  const FilmSnapshot mis = test::render(scene, s);
  uint64_t seed = 90;
  const std::pair<DirectTechnique, Survival> configs[] = {
      {DirectTechnique::Light, Survival::RrAlbedo},
      {DirectTechnique::Light, Survival::RrRatio},
      {DirectTechnique::Mis, Survival::RrThroughput},
      {DirectTechnique::Bsdf, Survival::RrAlbedo}};
  for (const auto& [d, sv] : configs) {
    RenderSettings t = s;
    t.direct = d;
    t.survival = sv;
    t.seed = ++seed;
    if (d == DirectTechnique::Bsdf) t.spp = 2048;  // BSDF-only is the noisiest by far
    const FilmSnapshot f = test::render(scene, t);
    std::string r;
    EXPECT_LT(test::maxRegionZ(mis, f, 4, 4, &r), kMaxZ) << name(d) << " " << name(sv) << ": " << r;
    EXPECT_EQ(f.invalidSamples, 0u) << name(d) << " " << name(sv);
  }
}

// Hard cases: zero NaN/Inf samples and the analytic value within its bounds.
TEST(HardCases, TinySphereLightFarAway) {
  const double r = 1e-4, d = 10.0;
  PointProbe p = probe({0, 0, 0}, {-1, 1, 0});
  MaterialDesc e;
  e.name = "light";
  e.emission = vec3(float(1.0 / (M_PI * (r / d) * (r / d))));  // E = 1 at normal incidence
  p.desc.materials.push_back(e);
  SphereDesc s;
  s.material = 1;
  s.radius = r;
  s.center = {0, d, 0};
  p.desc.spheres.push_back(s);
  p.expected = 0.5 / M_PI;
  // BSDF sampling hits a 1e-10 sr light essentially never: only light and MIS are decisive.
  expectAllTechniquesMatch(p, 4000, {DirectTechnique::Light, DirectTechnique::Mis}, "tiny sphere");
  expectUnbiasedUnderLowDiscrepancy(p, 1024, "tiny sphere");
}

TEST(HardCases, ShadingPointOneMicronFromAnEmitter) {
  // A sphere light of radius 1e-3 hangs 1e-6 above the receiver point: from there it fills a
  // cone of half-angle 87.4 degrees, E = pi L (r / (r + 1e-6))^2. The camera looks in under the
  // sphere at 1 degree of elevation (the gap stays open below 2.5 degrees).
  const double r = 1e-3, eps = 1e-6, elev = glm::radians(1.0);
  PointProbe p = probe({0, 0, 0}, {-0.01 * std::cos(elev), 0.01 * std::sin(elev), 0}, 4e-3, 1e-5f);
  MaterialDesc e;
  e.name = "light";
  e.emission = vec3(1.f);
  p.desc.materials.push_back(e);
  SphereDesc s;
  s.material = 1;
  s.radius = r;
  s.center = {0, r + eps, 0};
  p.desc.spheres.push_back(s);
  p.expected = 0.5 / M_PI * M_PI * (r / (r + eps)) * (r / (r + eps));
  expectAllTechniquesMatch(
      p, 20000, {DirectTechnique::Bsdf, DirectTechnique::Light, DirectTechnique::Mis}, "contact");
  expectUnbiasedUnderLowDiscrepancy(p, 1024, "contact");
}

TEST(HardCases, GrazingLightAt89Point9Degrees) {
  const double r = 1e-3, d = 1.0, theta = glm::radians(89.9);
  PointProbe p = probe({0, 0, 0}, {-1, 2, 1});
  MaterialDesc e;
  e.name = "light";
  e.emission = vec3(float(1.0 / (M_PI * (r / d) * (r / d) * std::cos(theta))));
  p.desc.materials.push_back(e);
  SphereDesc s;
  s.material = 1;
  s.radius = r;
  s.center = {d * std::sin(theta), d * std::cos(theta), 0};
  p.desc.spheres.push_back(s);
  p.expected = 0.5 / M_PI;
  expectAllTechniquesMatch(p, 4000, {DirectTechnique::Light, DirectTechnique::Mis}, "grazing");
  expectUnbiasedUnderLowDiscrepancy(p, 1024, "grazing");
}

TEST(HardCases, NearMirrorGgxAlpha1e4) {
  // A GGX plate (C = 0.5, alpha = 1e-4) inside a large uniform emitter: the reflected radiance
  // is C E(alpha, mu) L, and E -> 1 as alpha -> 0 (within 1e-6 here).
  SceneDesc d = test::emptyScene({-3, 3, 0}, {0, 0, 0}, 2, 2, 1e-4f);
  MaterialDesc plate;
  plate.name = "plate";
  plate.type = MaterialType::Ggx;
  plate.specular = vec3(0.5f);
  plate.alpha = 1e-4f;
  d.materials.push_back(plate);
  d.materials.push_back(test::lambert(vec3(0.f), vec3(2.f), true));
  MeshDesc m;
  m.material = 0;
  m.positions = {{-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  d.meshes.push_back(m);
  SphereDesc s;
  s.material = 1;
  s.radius = 100;
  d.spheres.push_back(s);
  const auto scene = Scene::build(d);
  uint64_t seed = 60;
  for (const DirectTechnique t :
       {DirectTechnique::Bsdf, DirectTechnique::Mis, DirectTechnique::Light}) {
    RenderSettings rs;
    rs.direct = t;
    rs.maxDepth = 1;
    rs.spp = 4000;
    rs.seed = ++seed;
    const FilmSnapshot f = test::render(scene, rs);
    EXPECT_EQ(f.invalidSamples, 0u) << name(t);
    const auto e = test::regionMean(f, 0, 0, 2, 2, 0);
    if (t != DirectTechnique::Light) {  // light sampling hits a 1e-8 sr lobe: not decisive
      EXPECT_NEAR(e.mean, 1.0, 5 * e.standardError + 1e-5) << name(t);
    }
  }
}

// Mesh emitters under solid-angle sampling: a quad 1e-3 above the receiver point (it fills
// nearly the whole hemisphere), a quad seen at 0.03 to 0.06 degrees from its own plane, and a
// tiny far quad that the fallback criterion sends to area sampling.
TEST(HardCases, MeshLightsUnderSolidAngleSampling) {
  struct Case {
    const char* name;
    std::vector<dvec3> quad;  // wound so that its front faces down, towards the receiver
    dvec3 viewFrom;
    float vfov;
    float emission;
    double relTol;  // beyond 5 standard errors
  };
  const Case cases[] = {
      {"contact", {{-0.05, 1e-3, -0.5}, {1, 1e-3, -0.5}, {1, 1e-3, 0.5}, {-0.05, 1e-3, 0.5}},
       {-0.01, 1e-4, 0}, 1e-5f, 1.f, 1e-6},
      {"grazing", {{1, 1e-3, -0.5}, {2, 1e-3, -0.5}, {2, 1e-3, 0.5}, {1, 1e-3, 0.5}},
       {-1, 1, 0.3}, 1e-4f, 1e6f, 1e-6},
      {"tiny-far", {{-5e-5, 10, -5e-5}, {5e-5, 10, -5e-5}, {5e-5, 10, 5e-5}, {-5e-5, 10, 5e-5}},
       {-1, 1, 0.3}, 1e-4f, 1e10f, 1e-5},
  };
  // tiny-far: every sample sees the same point to float precision (standard error 0); what is
  // left, 2.5e-6 relative, is the float rounding of the geometry, as under `area`.
  for (const Case& c : cases) {
    PointProbe p = probe({0, 0, 0}, c.viewFrom, 20, c.vfov);
    MaterialDesc e;
    e.name = "light";
    e.emission = vec3(c.emission);
    p.desc.materials.push_back(e);
    MeshDesc m;
    m.material = 1;
    m.positions = c.quad;
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    p.desc.meshes.push_back(m);
    p.expected = 0.5 / M_PI * polygonIrradiance(m.positions, {0, 0, 0}, {0, 1, 0}, c.emission);
    for (const LightSampling ls : {LightSampling::SolidAngle, LightSampling::Auto})
      expectAllTechniquesMatch(p, 20000, {DirectTechnique::Light, DirectTechnique::Mis}, c.name,
                               ls, c.relTol);
  }
}

TEST(HardCases, TranslatedAndScaledCornellBoxGivesTheSameImage) {
  SceneDesc base =
      loadSceneFile(std::string(PAPRSEK_SOURCE_DIR) + "/assets/scenes/cornell-box.json");
  SceneDesc far = base;
  const auto xf = [](const dvec3& p) { return p * 1e-3 + dvec3(1e5, -1e5, 1e5); };
  for (MeshDesc& m : far.meshes)
    for (dvec3& p : m.positions) p = xf(p);
  far.camera.eye = xf(far.camera.eye);
  far.camera.lookAt = xf(far.camera.lookAt);
  RenderSettings s;
  s.width = s.height = 32;
  s.spp = 256;
  s.seed = 70;
  const FilmSnapshot a = test::render(Scene::build(base), s);
  s.seed = 71;
  const FilmSnapshot b = test::render(Scene::build(far), s);
  std::string r;
  EXPECT_LT(test::maxRegionZ(a, b, 4, 4, &r), kMaxZ) << r;
  EXPECT_EQ(b.invalidSamples, 0u);
  // Solid-angle sampling of the light keeps its precision there too.
  s.seed = 72;
  s.lightSampling = LightSampling::SolidAngle;
  const FilmSnapshot c = test::render(Scene::build(far), s);
  EXPECT_LT(test::maxRegionZ(a, c, 4, 4, &r), kMaxZ) << "solid-angle: " << r;
  EXPECT_EQ(c.invalidSamples, 0u);
}

}  // namespace
}  // namespace paprsek
