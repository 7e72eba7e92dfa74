// The light tree (`--lights tree`) and per-emitter selection: the pick pmf sums to one over
// every emitter, the tree's picks follow its pmf (chi-square), a light found by a BSDF ray gets
// exactly the probability with which the tree picks it, a triangle's own sampler agrees with
// its pdf, renders agree with `power`, and the edge cases (no light, one light, lights at one
// point, zero-power lights, an environment only) work.
#include <gtest/gtest.h>

#include <cstring>
#include <iostream>
#include <map>

#include "core/rng.h"
#include "integrator/light_sampling.h"
#include "integrator/light_selection.h"
#include "materials/ggx.h"
#include "sampling/warp.h"
#include "stats.h"
#include "test_util.h"

namespace paprsek {
namespace {

constexpr double kAlpha = 1e-3;
constexpr double kMaxZ = 4.5;  // region z-tests, as in technique_test.cpp

LightSelector selectorFor(const Scene& scene, LightSelection mode) {
  RenderSettings s;
  s.lights = mode;
  return LightSelector(scene, s);
}

// A GGX lobe at normal n for a random wo above it and a roughness in [0.01, 1], most of them
// small (sharp lobes).
ReceiverLobe randomLobe(const vec3& n, Pcg32& rng) {
  const Frame f(n);
  const vec3 wo = f.toWorld(squareToCosineHemisphere(rng.next2D()));
  const float u = rng.next1D();
  return ReceiverLobe::ggx(wo, n, 0.01f + 0.99f * u * u);
}

// A random shading point inside the scene's bounds and a random unit normal; `glossy`: with a
// random GGX lobe (else a cosine receiver).
struct Shading {
  vec3 p, n;
  ReceiverLobe lobe;
};
Shading randomShading(const Scene& scene, Pcg32& rng, bool glossy = false) {
  const vec3 lo = scene.boundsMin(), hi = scene.boundsMax();
  const vec3 t(rng.next1D(), rng.next1D(), rng.next1D());
  Shading s{lo + t * (hi - lo), squareToUniformSphere(rng.next2D()), {}};
  if (glossy) s.lobe = randomLobe(s.n, rng);
  return s;
}

double pmfSum(const Scene& scene, const LightPicker& picker, const Shading& s) {
  double sum = 0;
  for (const Emitter& e : scene.emitters())
    sum += picker.pmf(e.light, e.triangle == kWholeLight ? 0 : e.triangle, s.p, s.n, s.lobe);
  return sum;
}

TEST(LightTree, PmfSumsToOneOverEveryEmitter) {
  for (const char* asset :
       {"assets/scenes/many-lights.json", "assets/scenes/many-lights-rooms.json"}) {
    const auto scene = test::loadAsset(asset);
    for (const LightSelection mode :
         {LightSelection::Tree, LightSelection::Power, LightSelection::Uniform}) {
      const LightSelector sel = selectorFor(*scene, mode);
      const LightPicker picker = sel.picker(true);
      Pcg32 rng(15, uint64_t(mode));
      for (int i = 0; i < 24; ++i) {
        const Shading s = randomShading(*scene, rng, i % 2 == 1);
        EXPECT_NEAR(pmfSum(*scene, picker, s), 1.0, 1e-4)
            << asset << " " << name(mode) << " point " << i;
      }
    }
  }
  // Per-triangle selection: uniform gives every triangle of a mesh light the same share.
  const auto scene = test::loadAsset("assets/scenes/many-lights.json");
  const LightSelector uni = selectorFor(*scene, LightSelection::Uniform);
  EXPECT_EQ(scene->emitters().size(), 64u + 8u * 2u);
  EXPECT_FLOAT_EQ(uni.distribution().pmf(0), 1.f / float(scene->emitters().size()));
}

// Picks at a few shading points (cosine and GGX receivers) against pmf(); every pick's own pmf
// equals pmf() of its emitter bit for bit.
TEST(LightTree, PicksFollowThePmf) {
  const auto scene = test::loadAsset("assets/scenes/many-lights.json");
  const LightSelector sel = selectorFor(*scene, LightSelection::Tree);
  const LightPicker picker = sel.picker(true);
  const size_t n = scene->emitters().size();
  Pcg32 rng(16, 1);
  constexpr int kPoints = 6, kN = 200000;
  int tested = 0;
  for (int pt = 0; tested < kPoints && pt < 100; ++pt) {
    const Shading s = randomShading(*scene, rng, pt % 2 == 1);
    ++tested;
    std::vector<double> obs(n, 0.0), exp(n, 0.0);
    for (int i = 0; i < kN; ++i) {
      const LightPick pk = picker.pick(rng.next1D(), s.p, s.n, s.lobe);
      ASSERT_GT(pk.pmf, 0.f);
      const Emitter e = pk.emitter;
      const uint32_t prim = e.triangle == kWholeLight ? 0 : e.triangle;
      const uint32_t k = scene->emitterIndex(e.light, prim);
      ASSERT_EQ(pk.pmf, picker.pmf(e.light, prim, s.p, s.n, s.lobe)) << "pick and pmf disagree";
      obs[k] += 1;
    }
    for (size_t k = 0; k < n; ++k) {
      const Emitter& e = scene->emitters()[k];
      exp[k] = kN * double(picker.pmf(e.light, e.triangle == kWholeLight ? 0 : e.triangle, s.p,
                                      s.n, s.lobe));
    }
    const auto r = test::chiSquareTest(obs, exp);
    EXPECT_GT(r.pValue, test::sidak(kAlpha, kPoints)) << "point " << pt << "\n" << r.report;
  }
  EXPECT_EQ(tested, kPoints);
}

// A BSDF ray that hits an emitter: pmf(hit.light, hit.primitive) at the shading point equals
// the probability with which the tree picks that very emitter (triangle or sphere) there.
TEST(LightTree, PmfOfALightABsdfRayHitsIsItsPickProbability) {
  const auto scene = test::loadAsset("assets/scenes/many-lights-rooms.json");
  const LightSelector sel = selectorFor(*scene, LightSelection::Tree);
  const LightPicker picker = sel.picker(true);
  Pcg32 rng(17, 2);
  int hits = 0, checked = 0;
  for (int pt = 0; pt < 40; ++pt) {
    const Shading s = randomShading(*scene, rng, pt % 2 == 1);
    // The picks' probabilities per emitter, for comparison with pmf() of the hits.
    std::map<uint32_t, float> picked;
    for (int i = 0; i < 20000; ++i) {
      const LightPick pk = picker.pick(rng.next1D(), s.p, s.n, s.lobe);
      if (!(pk.pmf > 0.f)) break;
      const Emitter& e = pk.emitter;
      picked[scene->emitterIndex(e.light, e.triangle == kWholeLight ? 0 : e.triangle)] = pk.pmf;
    }
    for (int i = 0; i < 200; ++i) {
      Hit hit;
      const vec3 d = squareToUniformSphere(rng.next2D());
      if (glm::dot(d, s.n) <= 0.f || !scene->intersect(Ray{s.p, d}, hit) || hit.light < 0) continue;
      ++hits;
      const uint32_t k = scene->emitterIndex(uint32_t(hit.light), hit.primitive);
      const Emitter& e = scene->emitters()[k];
      ASSERT_EQ(e.light, uint32_t(hit.light));
      if (scene->lights()[e.light].type == LightType::Mesh) {
        ASSERT_EQ(e.triangle, hit.primitive);
      }
      const float pmf = picker.pmf(uint32_t(hit.light), hit.primitive, s.p, s.n, s.lobe);
      const auto it = picked.find(k);
      if (it == picked.end()) {
        // Never picked in 20000 tries: its probability must be small.
        EXPECT_LT(pmf, 1e-3f);
        continue;
      }
      ++checked;
      EXPECT_EQ(pmf, it->second);
    }
  }
  EXPECT_GT(hits, 100);
  EXPECT_GT(checked, 50);
}

// The sampler of one triangle (the emitter of per-triangle selection) agrees with emitterPdf
// at the point a ray along the sampled direction hits, under every light-sampling mode.
TEST(LightTree, TriangleSamplesAgreeWithTheirPdf) {
  const auto scene = test::loadAsset("assets/scenes/many-lights.json");
  Pcg32 rng(18, 3);
  for (const LightSampling mode :
       {LightSampling::Area, LightSampling::SolidAngle, LightSampling::Auto}) {
    int n = 0;
    for (const Emitter& e : scene->emitters()) {
      if (e.triangle == kWholeLight) continue;
      for (int i = 0; i < 200; ++i) {
        const vec3 ref(rng.next1D() * 20 - 10, rng.next1D() * 8, rng.next1D() * 10 - 5);
        const LightSample ls = sampleEmitter(*scene, e, ref, rng.next2D(), mode);
        if (!(ls.pdf > 0.f) || isBlack(ls.Li)) continue;
        Hit hit;
        if (!scene->intersect(Ray{ref, ls.wi}, hit) || hit.light != int32_t(e.light) ||
            hit.primitive != e.triangle)
          continue;
        ++n;
        const float p = emitterPdf(*scene, e, ref, ls.wi, hit.p, hit.ng, mode);
        EXPECT_NEAR(p, ls.pdf, 2e-3f * ls.pdf) << name(mode);
      }
    }
    EXPECT_GT(n, 1000) << name(mode);
  }
}

// The importance bound rules out an emitter only where it cannot light the point: a light
// sample that would count (radiance towards p, above p's horizon) always has a positive bound,
// for cosine and GGX receivers alike.
TEST(LightTree, NeverRulesOutAnEmitterThatCanShine) {
  const auto scene = test::loadAsset("assets/scenes/many-lights-rooms.json");
  const LightTree& tree = scene->lightTree();
  Pcg32 rng(20, 5);
  int shining = 0, ruledOut = 0;
  const size_t n = scene->emitters().size() - (scene->environmentLight() >= 0 ? 1 : 0);
  ASSERT_EQ(tree.leafCount(), n);
  for (int i = 0; i < 20000; ++i) {
    const Shading s = randomShading(*scene, rng, i % 2 == 1);
    const uint32_t k = uint32_t(std::min(size_t(rng.next1D() * n), n - 1));
    const Emitter& e = scene->emitters()[k];
    const LightSample ls = sampleEmitter(*scene, e, s.p, rng.next2D());
    const float imp = tree.leafImportance(k, s.p, s.n, s.lobe);
    if (imp == 0.f) ++ruledOut;
    if (!(ls.pdf > 0.f) || isBlack(ls.Li) || glm::dot(ls.wi, s.n) <= 0.f) continue;
    ++shining;
    EXPECT_GT(imp, 0.f) << "emitter " << e.light << "/" << e.triangle;
  }
  EXPECT_GT(shining, 3000);
  EXPECT_GT(ruledOut, 3000);  // the bound does rule out (back faces, under the horizon)
}

// ---- synthetic trees ------------------------------------------------------------------------

// Emitters in a 10 m box: small one-sided triangles with random normals, two-sided ones, full
// cones (spheres), points, some of no power; powers over five orders of magnitude.
std::vector<LightBounds> syntheticEmitters(size_t n, uint64_t seed) {
  Pcg32 rng(seed, 21);
  std::vector<LightBounds> out(n);
  for (size_t i = 0; i < n; ++i) {
    LightBounds& b = out[i];
    const vec3 c = 10.f * vec3(rng.next1D(), rng.next1D(), rng.next1D());
    const float size = i % 7 == 3 ? 0.f : 0.01f + 0.5f * rng.next1D();
    b.lo = c - vec3(size), b.hi = c + vec3(size);
    b.power = i % 11 == 5 ? 0.f : std::pow(10.f, 5.f * rng.next1D());
    const int kind = int(i % 4);
    if (kind == 0) continue;  // every direction
    b.axis = squareToUniformSphere(rng.next2D());
    b.cosTheta0 = kind == 3 ? std::cos(rng.next1D()) : 1.f;
    b.twoSided = kind == 2;
  }
  return out;
}

// The wide bound of every emitter, as the traversal computes it, is the scalar reference
// bound (up to rounding), and rules out (0) the same emitters except within rounding of the
// edge; for cosine and GGX receivers. Walked (flat count 0), the wide nodes' general bound;
// picked flat, the leaf blocks' bound of each kind (unoriented, a cone of angle 0, any cone).
TEST(LightTree, WideBoundIsTheScalarBound) {
  const std::vector<LightBounds> e = syntheticEmitters(500, 1);
  for (const uint32_t flat : {0u, LightTree::kFlatCount}) {
  SCOPED_TRACE("flat count " + std::to_string(flat));
  const LightTree tree(e, flat);
  Pcg32 rng(22, 1);
  int zeros = 0, mismatches = 0;
  for (int i = 0; i < 20000; ++i) {
    const vec3 p = vec3(-2.f) + 14.f * vec3(rng.next1D(), rng.next1D(), rng.next1D());
    const vec3 n = i % 5 == 0 ? vec3(0.f) : squareToUniformSphere(rng.next2D());
    const ReceiverLobe lobe = i % 5 == 2 || i % 5 == 4 ? randomLobe(n, rng) : ReceiverLobe{};
    const uint32_t k = uint32_t(std::min(size_t(rng.next1D() * e.size()), e.size() - 1));
    const float ref = LightTree::importance(e[k], p, n, true, lobe);
    const float scale = LightTree::importance(e[k], p, n, false);  // power / clamped d^2
    const float wide = tree.leafImportance(k, p, n, lobe);
    ASSERT_NEAR(wide, ref, 2e-4f * scale) << "emitter " << k << " point " << i;
    zeros += ref == 0.f;
    mismatches += (ref == 0.f) != (wide == 0.f);
  }
  EXPECT_GT(zeros, 2000);
  EXPECT_LT(mismatches, 20);
  }
}

// The GGX factor bounds D: for any wo and wi above the surface, D(h) / D(0) is at most
// ggxLobe(cos gamma), gamma the angle between wi and wo's mirror direction, and the bound is
// tight (attained in the plane of incidence).
TEST(LightTree, GgxLobeBoundsD) {
  Pcg32 rng(42, 7);
  const vec3 n(0, 0, 1);
  const auto hemisphere = [&] {
    vec3 v = squareToUniformSphere(rng.next2D());
    v.z = std::abs(v.z);
    return v;
  };
  double tightest = 0;
  int tested = 0;
  for (int i = 0; i < 200000; ++i) {
    const float alpha = 0.01f + 0.99f * rng.next1D() * rng.next1D();
    const vec3 wo = hemisphere();
    // Half of the directions near the mirror direction, where D is large.
    const vec3 m = 2.f * wo.z * n - wo;
    const vec3 wi = i % 2 ? hemisphere()
                          : glm::normalize(m + 0.3f * alpha * squareToUniformSphere(rng.next2D()));
    if (wi.z <= 0.f || wo.z <= 1e-3f) continue;
    ++tested;
    const vec3 h = glm::normalize(wo + wi);
    const float ratio = ggx::D(h, alpha) / ggx::D(n, alpha);
    // cos gamma in double, then a few float ulps towards 1: near the mirror direction of a sharp
    // lobe, 1 - cos gamma is a few 1e-6 and one ulp of a float cosine moves the bound by 1e-3.
    const double cosG = double(wi.x) * m.x + double(wi.y) * m.y + double(wi.z) * m.z;
    const float bound = LightTree::ggxLobe(float(std::min(1.0, cosG + 3e-7)), alpha * alpha);
    ASSERT_LE(ratio, bound * (1.f + 1e-4f) + 1e-6f)
        << "alpha " << alpha << " wo " << wo.x << " " << wo.y << " " << wo.z;
    if (ratio > 1e-3f) tightest = std::max(tightest, double(ratio / bound));
  }
  EXPECT_GT(tested, 150000);
  EXPECT_GT(tightest, 0.99);
}

// Trees of every small size (wide nodes with 1-8 occupied slots, lone emitters) and a large
// one, walked to the emitters (flat count 0), walked to nodes of at most 8 or 20 emitters and
// picked flat there (mostly blocks of mixed kinds, a few whole blocks of one), and by the
// default (whole blocks of unoriented and of Cone0 emitters, then mixed ones at 2,000
// emitters): the pmf sums to one, every pick's pmf is pmf() of its emitter bit for bit,
// zero-power emitters are never picked, and the picks follow the pmf (chi-square).
TEST(LightTree, SyntheticTreesPickByTheirPmf) {
  const size_t sizes[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 16, 17, 33, 64, 65, 100, 2000};
  const uint32_t flats[] = {0, 8, 20, LightTree::kFlatCount};
  const int kChi = 3 * int(std::size(sizes) * std::size(flats));
  for (const size_t count : sizes)
  for (const uint32_t flat : flats) {
    SCOPED_TRACE("flat count " + std::to_string(flat));
    const std::vector<LightBounds> e = syntheticEmitters(count, count);
    const LightTree tree(e, flat);
    ASSERT_EQ(tree.leafCount(), count);
    Pcg32 rng(23, count);
    for (int pt = 0; pt < 3; ++pt) {
      const vec3 p = vec3(-2.f) + 14.f * vec3(rng.next1D(), rng.next1D(), rng.next1D());
      const vec3 n = pt == 2 ? vec3(0.f) : squareToUniformSphere(rng.next2D());
      const ReceiverLobe lobe = pt == 1 ? randomLobe(n, rng) : ReceiverLobe{};
      std::vector<double> exp(count), obs(count, 0.0);
      double sum = 0;
      for (uint32_t k = 0; k < count; ++k) {
        exp[k] = tree.pmf(k, p, n, lobe);
        sum += exp[k];
        if (e[k].power == 0.f) {
          EXPECT_EQ(exp[k], 0.0);
        }
      }
      if (sum == 0.0) continue;  // only zero-power emitters (a tree of one of them)
      EXPECT_NEAR(sum, 1.0, 1e-5) << count << " emitters, point " << pt;
      const int kN = 20000 + 20 * int(count);
      for (int i = 0; i < kN; ++i) {
        const LightTree::Pick pk = tree.sample(rng.next1D(), p, n, lobe);
        ASSERT_GT(pk.pmf, 0.f);
        ASSERT_LT(pk.id, count);
        ASSERT_EQ(pk.pmf, tree.pmf(pk.id, p, n, lobe)) << count << " emitters";
        obs[pk.id] += 1;
      }
      for (double& x : exp) x *= kN;
      const auto r = test::chiSquareTest(obs, exp);
      EXPECT_GT(r.pValue, test::sidak(kAlpha, kChi)) << count << " emitters\n" << r.report;
    }
  }
}

// The AVX2 bounds (8 lanes) and the AVX-512 ones (the flat picks' leaf blocks two at a time,
// 16 lanes) give the same picks and pmfs bit for bit as the SSE ones (4 lanes, twice), which
// processors without AVX2 run. Where this processor or build lacks a path, the test says so
// and compares what it has.
TEST(LightTree, SimdPathsPickTheSameBitForBit) {
  using Simd = LightTree::Simd;
  // The path in use before, restored however the test ends (a failed ASSERT returns early).
  struct Restore {
    Simd had = LightTree::simd();
    ~Restore() { LightTree::useSimd(had); }
  } restore;
  const Simd best = LightTree::useSimd(Simd::Avx512);
  if (best != Simd::Avx512)
    std::cout << "[ note ] best vector path here: " << LightTree::simdName(best) << "\n";
  const std::vector<LightBounds> e = syntheticEmitters(3000, 7);
  for (const uint32_t flat : {0u, LightTree::kFlatCount}) {
  SCOPED_TRACE("flat count " + std::to_string(flat));
  const LightTree tree(e, flat);
  Pcg32 rng(41, 3);
  struct Run {
    std::vector<LightTree::Pick> picks;
    std::vector<float> pmfs, imps;
  };
  const auto run = [&](Simd simd, uint64_t seed) {
    EXPECT_EQ(LightTree::useSimd(simd), simd);
    Pcg32 r(seed, 5);
    Run out;
    for (int i = 0; i < 4000; ++i) {
      const vec3 p = vec3(-2.f) + 14.f * vec3(r.next1D(), r.next1D(), r.next1D());
      const vec3 n = i % 5 == 0 ? vec3(0.f) : squareToUniformSphere(r.next2D());
      const ReceiverLobe lobe = i % 3 == 1 ? randomLobe(n, r) : ReceiverLobe{};
      out.picks.push_back(tree.sample(r.next1D(), p, n, lobe));
      const uint32_t k = uint32_t(std::min(size_t(r.next1D() * e.size()), e.size() - 1));
      out.pmfs.push_back(tree.pmf(k, p, n, lobe));
      out.imps.push_back(tree.leafImportance(k, p, n, lobe));
    }
    return out;
  };
  const uint64_t seed = rng.nextUint();
  const Run sse = run(Simd::Sse, seed);
  for (Simd simd = Simd::Avx2; simd <= best; simd = Simd(int(simd) + 1)) {
    SCOPED_TRACE(LightTree::simdName(simd));
    const Run a = run(simd, seed);
    int picked = 0;
    for (size_t i = 0; i < a.picks.size(); ++i) {
      ASSERT_EQ(a.picks[i].id, sse.picks[i].id) << i;
      ASSERT_EQ(std::memcmp(&a.picks[i].pmf, &sse.picks[i].pmf, 4), 0) << i;
      ASSERT_EQ(std::memcmp(&a.pmfs[i], &sse.pmfs[i], 4), 0) << i;
      ASSERT_EQ(std::memcmp(&a.imps[i], &sse.imps[i], 4), 0) << i;
      picked += a.picks[i].pmf > 0.f;
    }
    EXPECT_GT(picked, 3900);
  }
  }
}

// Picked flat, an emitter's pmf is its own importance (as the walk's last level weighs it)
// over the sum of all: a tree of 200 emitters under the default flat count is one flat node,
// and the same tree walked (flat count 0) picks differently.
TEST(LightTree, FlatPicksFollowTheEmittersOwnImportances) {
  const std::vector<LightBounds> e = syntheticEmitters(200, 11);
  static_assert(LightTree::kFlatCount >= 200);
  const LightTree flat(e), walked(e, 0);
  Pcg32 rng(43, 1);
  double walkDiff = 0;
  for (int pt = 0; pt < 30; ++pt) {
    const vec3 p = vec3(-2.f) + 14.f * vec3(rng.next1D(), rng.next1D(), rng.next1D());
    const vec3 n = squareToUniformSphere(rng.next2D());
    const ReceiverLobe lobe = pt % 2 == 1 ? randomLobe(n, rng) : ReceiverLobe{};
    double sum = 0;
    std::vector<double> imp(e.size());
    for (uint32_t k = 0; k < e.size(); ++k) sum += imp[k] = flat.leafImportance(k, p, n, lobe);
    if (!(sum > 0.0)) continue;
    for (uint32_t k = 0; k < e.size(); ++k) {
      EXPECT_NEAR(flat.pmf(k, p, n, lobe), imp[k] / sum, 1e-6 + 1e-5 * imp[k] / sum)
          << "point " << pt << " emitter " << k;
      walkDiff += std::abs(double(walked.pmf(k, p, n, lobe)) - imp[k] / sum);
    }
  }
  EXPECT_GT(walkDiff, 0.1);  // the walk's products are not the emitters' shares
}

FilmSnapshot renderWith(const std::shared_ptr<const Scene>& scene, int w, int h, int spp,
                        LightSelection ls, uint64_t seed) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.spp = spp;
  s.lights = ls;
  s.treeImportance = TreeImportance::Bsdf;  // the commands' default
  s.seed = seed;
  return test::render(scene, s);
}

TEST(LightTree, AgreesWithPowerOnTheManyLightsScenes) {
  {
    const auto scene = test::loadAsset("assets/scenes/many-lights.json");
    const FilmSnapshot p = renderWith(scene, 40, 25, 256, LightSelection::Power, 31);
    const FilmSnapshot t = renderWith(scene, 40, 25, 256, LightSelection::Tree, 32);
    std::string r;
    EXPECT_LT(test::maxRegionZ(p, t, 4, 3, &r), kMaxZ) << r;
  }
  {
    const auto scene = test::loadAsset("assets/scenes/many-lights-rooms.json");
    const FilmSnapshot p = renderWith(scene, 32, 20, 512, LightSelection::Power, 33);
    const FilmSnapshot t = renderWith(scene, 32, 20, 256, LightSelection::Tree, 34);
    std::string r;
    EXPECT_LT(test::maxRegionZ(p, t, 4, 2, &r), kMaxZ) << r;
  }
}

// Veach's MIS scene (glossy plates of four roughnesses, four lights of four sizes): the tree
// weighing GGX receivers by their lobe (the default) renders what the cosine-weighted tree
// renders, within the bound; a pick pmf that disagreed with the one the MIS weights read at the
// next hit would bias the plates' highlights.
TEST(LightTree, BsdfAndCosineImportanceAgreeOnVeachMis) {
  const auto scene = test::loadAsset("assets/scenes/veach-mis.json");
  RenderSettings s;
  s.width = 48;
  s.height = 32;
  s.spp = 256;
  s.lights = LightSelection::Tree;
  s.treeImportance = TreeImportance::Bsdf;
  s.seed = 35;
  const FilmSnapshot b = test::render(scene, s);
  s.treeImportance = TreeImportance::Cosine;
  s.seed = 36;
  const FilmSnapshot c = test::render(scene, s);
  std::string r;
  EXPECT_LT(test::maxRegionZ(b, c, 4, 4, &r), kMaxZ) << r;
}

// ---- edge scenes ---------------------------------------------------------------------------

SceneDesc floorScene() {
  SceneDesc d = test::emptyScene({0, 3, 6}, {0, 0, 0}, 8, 8);
  test::addMaterial(d, test::lambert(vec3(0.6f)));
  MeshDesc m;
  m.positions = {{-5, 0, -5}, {-5, 0, 5}, {5, 0, 5}, {5, 0, -5}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  d.meshes.push_back(m);
  return d;
}

bool finite(const FilmSnapshot& f) {
  for (const vec3& m : f.mean)
    if (!isFinite(m)) return false;
  return true;
}

TEST(LightTreeEdges, NoLight) {
  const auto scene = Scene::build(floorScene());
  EXPECT_TRUE(scene->lightTree().empty());
  EXPECT_FALSE(selectorFor(*scene, LightSelection::Tree).anySampled());
  const FilmSnapshot f = renderWith(scene, 8, 8, 4, LightSelection::Tree, 1);
  for (const vec3& m : f.mean) EXPECT_EQ(m, vec3(0.f));
}

TEST(LightTreeEdges, OneLight) {
  SceneDesc d = floorScene();
  const uint32_t e = test::addMaterial(d, test::lambert(vec3(0.f), vec3(4.f)));
  SphereDesc s;
  s.material = e;
  s.center = {0, 2, 0};
  s.radius = 0.3;
  d.spheres.push_back(s);
  const auto scene = Scene::build(d);
  const LightSelector sel = selectorFor(*scene, LightSelection::Tree);
  const LightPicker picker = sel.picker(true);
  EXPECT_TRUE(picker.single());
  const LightPick pk = picker.pick(0.7f, vec3(1, 0, 1), vec3(0, 1, 0));
  EXPECT_EQ(pk.pmf, 1.f);
  EXPECT_EQ(pk.emitter.light, 0u);
  // Under the floor's horizon the sphere cannot light the point, but it is the only emitter.
  EXPECT_EQ(picker.pick(0.7f, vec3(1, 0, 1), vec3(0, -1, 0)).pmf, 1.f);
  // Under power a lone light is picked whole, without a pick number.
  const LightSelector pw = selectorFor(*scene, LightSelection::Power);
  EXPECT_TRUE(pw.picker(true).single());
  EXPECT_TRUE(pw.picker(true).wholeLights());
  EXPECT_EQ(pw.picker(true).pick(0.3f, vec3(0), vec3(0, 1, 0)).emitter.triangle, kWholeLight);
  EXPECT_FALSE(picker.wholeLights());
  const FilmSnapshot p = renderWith(scene, 16, 16, 256, LightSelection::Power, 2);
  const FilmSnapshot t = renderWith(scene, 16, 16, 256, LightSelection::Tree, 3);
  std::string r;
  EXPECT_LT(test::maxRegionZ(p, t, 2, 2, &r), kMaxZ) << r;
}

// Point lights at one position (the build cannot split them in space) and zero-power lights
// (never picked, pmf 0): the pmf is the power share and sums to one.
TEST(LightTreeEdges, LightsAtOnePointAndZeroPowerLights) {
  SceneDesc d = floorScene();
  for (int i = 0; i < 9; ++i) {
    PointLightDesc pl;
    pl.position = {0.5, 2, 0.5};
    pl.intensity = vec3(i % 3 == 0 ? 0.f : float(i));
    d.pointLights.push_back(pl);
  }
  const auto scene = Scene::build(d);
  ASSERT_EQ(scene->lightTree().leafCount(), 9u);
  const LightSelector sel = selectorFor(*scene, LightSelection::Tree);
  const LightPicker picker = sel.picker(true);
  double total = 0;
  for (const Light& l : scene->lights()) total += l.power;
  Pcg32 rng(19, 4);
  for (int i = 0; i < 20; ++i) {
    const vec3 p(rng.next1D() * 8 - 4, 0.f, rng.next1D() * 8 - 4);
    const vec3 n(0, 1, 0);
    double sum = 0;
    for (uint32_t l = 0; l < 9; ++l) {
      const float pmf = picker.pmf(l, 0, p, n);
      sum += pmf;
      EXPECT_NEAR(pmf, scene->lights()[l].power / total, 1e-5);
      if (scene->lights()[l].power == 0.f) {
        EXPECT_EQ(pmf, 0.f);
      }
    }
    EXPECT_NEAR(sum, 1.0, 1e-5);
    for (int k = 0; k < 100; ++k) {
      const LightPick pk = picker.pick(rng.next1D(), p, n);
      ASSERT_GT(pk.pmf, 0.f);
      EXPECT_GT(scene->lights()[pk.emitter.light].power, 0.f);
    }
  }
  // Only zero-power lights: nothing is picked and the image is black, without NaN.
  SceneDesc z = floorScene();
  PointLightDesc pl;
  pl.position = {0, 2, 0};
  z.pointLights.push_back(pl);
  z.pointLights.push_back(pl);
  const auto zs = Scene::build(z);
  EXPECT_EQ(
      selectorFor(*zs, LightSelection::Tree).picker(true).pick(0.3f, vec3(0), vec3(0, 1, 0)).pmf,
      0.f);
  const FilmSnapshot f = renderWith(zs, 8, 8, 4, LightSelection::Tree, 5);
  for (const vec3& m : f.mean) EXPECT_EQ(m, vec3(0.f));
}

TEST(LightTreeEdges, EnvironmentOnly) {
  SceneDesc d = floorScene();
  d.background = vec3(0.5f, 0.6f, 0.7f);
  const auto scene = Scene::build(d);
  EXPECT_TRUE(scene->lightTree().empty());
  const LightSelector sel = selectorFor(*scene, LightSelection::Tree);
  EXPECT_EQ(sel.environmentProbability(), 1.f);
  const LightPick pk = sel.picker(true).pick(0.4f, vec3(0), vec3(0, 1, 0));
  EXPECT_EQ(pk.pmf, 1.f);
  EXPECT_EQ(int32_t(pk.emitter.light), scene->environmentLight());
  const FilmSnapshot p = renderWith(scene, 16, 16, 128, LightSelection::Power, 6);
  const FilmSnapshot t = renderWith(scene, 16, 16, 128, LightSelection::Tree, 7);
  EXPECT_TRUE(finite(t));
  std::string r;
  EXPECT_LT(test::maxRegionZ(p, t, 2, 2, &r), kMaxZ) << r;
}

// An environment beside local lights takes its share of the power; the rest goes to the tree.
TEST(LightTreeEdges, EnvironmentBesideTheTree) {
  SceneDesc d = floorScene();
  d.background = vec3(0.2f);
  const uint32_t e = test::addMaterial(d, test::lambert(vec3(0.f), vec3(20.f)));
  SphereDesc s;
  s.material = e;
  s.center = {1, 1, 0};
  s.radius = 0.2;
  d.spheres.push_back(s);
  const auto scene = Scene::build(d);
  const LightSelector sel = selectorFor(*scene, LightSelection::Tree);
  const double pe = scene->lights()[scene->environmentLight()].power;
  const double ps = scene->lights()[0].power;
  EXPECT_NEAR(sel.environmentProbability(), pe / (pe + ps), 1e-6);
  const LightPicker picker = sel.picker(true);
  const Shading sh{vec3(0), vec3(0, 1, 0)};
  EXPECT_NEAR(pmfSum(*scene, picker, sh), 1.0, 1e-6);
  const FilmSnapshot p = renderWith(scene, 16, 16, 128, LightSelection::Power, 8);
  const FilmSnapshot t = renderWith(scene, 16, 16, 128, LightSelection::Tree, 9);
  std::string r;
  EXPECT_LT(test::maxRegionZ(p, t, 2, 2, &r), kMaxZ) << r;
}

}  // namespace
}  // namespace paprsek
