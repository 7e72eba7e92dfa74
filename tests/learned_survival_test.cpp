// Learned roulette and splitting (`--survival adrrs|ears`, learning/rrs_cache.h): the spatial
// tree and the factors' arithmetic on bad input, the learner's reduction order, and renders:
// unbiased against known answers and against rr-albedo,
// bounded at the worst-case factor, and what holds for sample ranges and merges (the
// sessions: learned_session_test).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "film/snapshot_merge.h"
#include "integrator/path_tracer.h"
#include "learning/rrs_cache.h"
#include "learning/spatial_tree.h"
#include "scene/camera.h"
#include "stats.h"
#include "test_util.h"

namespace paprsek {
namespace {

using learning::RrsCell;
using learning::RrsLearner;
using learning::RrsRecord;
using learning::RrsState;
using learning::RrsTraining;
using learning::SpatialTree;

constexpr double kMaxZ = 4.5;  // region z-tests, as in technique_test.cpp

TEST(SpatialTree, DescendsToTheLeafThatHoldsThePointAndRefinesWhereTheWeightIs) {
  SpatialTree t(vec3(-1.f), vec3(1.f));
  EXPECT_EQ(t.nodeCount(), 1u);
  EXPECT_EQ(t.leafOf(vec3(0.3f)), 0u);
  // Weight 100 at the root, threshold 10: the root splits, and its children (100 / 8 = 12.5)
  // once more; the grandchildren (1.6) stay leaves.
  EXPECT_EQ(t.refine({100.0}, 10.0, 1000, 20), 1);
  EXPECT_EQ(t.nodeCount(), 1u + 8u + 64u);
  for (uint32_t n = 1; n < t.nodeCount(); ++n) EXPECT_LT(t.parent(n), n);
  // Points in different octants reach different leaves of depth 2; the path is root-first.
  const vec3 a(-0.9f, -0.9f, -0.9f), b(0.9f, 0.9f, 0.9f);
  std::vector<uint32_t> path;
  const uint32_t la = t.descend(a, [&](uint32_t n) { path.push_back(n); });
  ASSERT_EQ(path.size(), 3u);
  EXPECT_EQ(path.front(), 0u);
  EXPECT_EQ(path.back(), la);
  EXPECT_TRUE(t.isLeaf(la));
  EXPECT_EQ(t.depth(la), 2);
  EXPECT_NE(la, t.leafOf(b));
  // Outside the bounds, NaN and a flat box: the nearest cell, never out of range.
  EXPECT_EQ(t.leafOf(vec3(-50.f)), la);
  EXPECT_LT(t.leafOf(vec3(NAN)), t.nodeCount());
  SpatialTree flat(vec3(0.f, 0.f, 0.f), vec3(2.f, 0.f, 2.f));
  flat.refine({100.0}, 10.0, 1000, 20);
  EXPECT_NE(flat.leafOf(vec3(0.1f, 0.f, 0.1f)), flat.leafOf(vec3(1.9f, 0.f, 1.9f)));
  // The node cap holds.
  SpatialTree capped(vec3(0.f), vec3(1.f));
  capped.refine({1e9}, 1.0, 20, 20);
  EXPECT_LE(capped.nodeCount(), 20u);
}

TEST(RrsFactor, BadStatisticsNeverDivideByZeroNorEndEveryPath) {
  const vec3 beta(1.f);
  RrsCell empty;
  EXPECT_EQ(learning::rrsFactor(Survival::Ears, empty, beta, 3.f), 1.f);
  EXPECT_EQ(learning::rrsFactor(Survival::Adrrs, empty, beta, 3.f), 1.f);
  RrsCell zero;
  zero.samples = 100;  // learned that nothing comes back
  const float z = learning::rrsFactor(Survival::Ears, zero, beta, 3.f);
  EXPECT_EQ(z, 0.f);
  EXPECT_EQ(learning::clampFactor(z, 256), learning::kMinFactor);  // roulette, never 0
  for (const float bad : {NAN, INFINITY, -INFINITY})
    EXPECT_EQ(learning::clampFactor(bad, 256), 1.f) << bad;
  EXPECT_EQ(learning::clampFactor(1e9f, 256), learning::kMaxFactor);
  EXPECT_EQ(learning::clampFactor(1e9f, 3), 3.f);  // the path's remaining budget
  EXPECT_EQ(learning::clampFactor(1e9f, 0), 1.f);
  // EARS: the second moment says roulette or splitting; splitting only if the variance agrees.
  RrsCell c;
  c.samples = 100;
  c.factorR = vec3(4.f);
  c.factorS = vec3(0.25f);  // constant-ish Lr: split by moment, not by variance
  EXPECT_EQ(learning::rrsFactor(Survival::Ears, c, beta, 1.f), 1.f);
  c.factorS = vec3(2.25f);
  EXPECT_NEAR(learning::rrsFactor(Survival::Ears, c, beta, 1.f), 1.5f, 1e-6f);
  c.factorR = vec3(0.04f);
  EXPECT_NEAR(learning::rrsFactor(Survival::Ears, c, beta, 1.f), 0.2f, 1e-6f);
  EXPECT_NEAR(learning::rrsFactor(Survival::Ears, c, vec3(2.f), 1.f), 0.4f, 1e-6f);
  // ADRRS: the weight window [1/3, 5/3] around the expected contribution.
  c.lr = vec3(1.f);
  EXPECT_EQ(learning::rrsFactor(Survival::Adrrs, c, vec3(1.f), 1.f), 1.f);
  EXPECT_NEAR(learning::rrsFactor(Survival::Adrrs, c, vec3(0.1f), 1.f), 0.3f, 1e-6f);
  EXPECT_NEAR(learning::rrsFactor(Survival::Adrrs, c, vec3(5.f), 1.f), 3.f, 1e-6f);
}

TEST(RrsIterations, DoubleTheirSamples) {
  EXPECT_EQ(learning::rrsIterationEnd(0), 1);
  EXPECT_EQ(learning::rrsIterationEnd(1), 3);
  EXPECT_EQ(learning::rrsIterationEnd(2), 3);
  EXPECT_EQ(learning::rrsIterationEnd(3), 7);
  EXPECT_EQ(learning::rrsIterationEnd(14), 15);
  EXPECT_EQ(learning::rrsIterationEnd(15), 31);
}

// Two learners that receive the same tiles' training in different orders (as threads would
// deliver them) build the same state, bit for bit; NaN and Inf samples are dropped, and an
// iteration without any training leaves no NaN behind.
TEST(RrsLearner, ReducesInTileOrderAndDropsBadSamples) {
  const int tiles = 6;
  std::vector<RrsTraining> per(tiles);
  Pcg32 rng(7, 9);
  for (int t = 0; t < tiles; ++t) {
    for (int i = 0; i < 3000; ++i) {
      const uint32_t key = uint32_t(rng.next1D() * learning::kDirectionBins);
      per[t].records.push_back(
          {key, 1.f + 4.f * rng.next1D(), vec3(rng.next1D(), 0.5f * rng.next1D(), 1e-3f)});
    }
    per[t].records.push_back({3, 1.f, vec3(NAN)});
    per[t].records.push_back({4, INFINITY, vec3(1.f)});
    per[t].pixels.cost = 5000, per[t].pixels.samples = 1000;
  }
  const std::vector<vec3> mean(16 * 16, vec3(0.25f));
  RrsLearner a(Survival::Ears, vec3(0.f), vec3(1.f), 16, 16, tiles);
  RrsLearner b(Survival::Ears, vec3(0.f), vec3(1.f), 16, 16, tiles);
  for (int t = 0; t < tiles; ++t) {
    RrsTraining copy = per[t];
    a.absorb(t, copy);
    EXPECT_TRUE(copy.records.empty());
  }
  for (int t = tiles; t-- > 0;) {
    RrsTraining copy = per[t];
    b.absorb(t, copy);
  }
  a.rebuild(mean, 1);
  b.rebuild(mean, 1);
  const auto sa = a.state(), sb = b.state();
  EXPECT_EQ(sa->iteration, 1);
  ASSERT_EQ(sa->cells.size(), sb->cells.size());
  for (size_t i = 0; i < sa->cells.size(); ++i) {
    EXPECT_EQ(std::memcmp(&sa->cells[i], &sb->cells[i], sizeof(RrsCell)), 0) << i;
    EXPECT_TRUE(std::isfinite(sa->cells[i].factorR.x + sa->cells[i].factorS.x + sa->cells[i].lr.x));
  }
  EXPECT_EQ(sa->imageFactor, sb->imageFactor);
  EXPECT_GT(sa->cells[3].samples, 0.f);  // its good samples count, the NaN one not
  EXPECT_TRUE(std::isfinite(sa->cells[3].factorR.x));
  // An iteration that learned nothing (no tile sent anything): empty cells, factor 1.
  a.rebuild(mean, 3);
  const auto s2 = a.state();
  EXPECT_EQ(s2->iteration, 2);
  for (const RrsCell& c : s2->cells) EXPECT_EQ(c.samples, 0.f);
  EXPECT_EQ(s2->imageFactor, 1.f);  // no samples: no factor, and no NaN
  uint32_t key = 0;
  const RrsCell& looked = s2->lookup(vec3(0.5f), vec3(0.f, 0.f, 1.f), key);
  EXPECT_EQ(learning::rrsFactor(Survival::Ears, looked, vec3(1.f), s2->imageFactor), 1.f);
}

std::shared_ptr<const Scene> furnace(float albedo, float le) {
  SceneDesc d = test::emptyScene({0.1, -0.2, 0.05}, {1, 0.3, 0.2}, 8, 8, 60.f);
  d.materials.push_back(test::lambert(vec3(albedo), vec3(le), /*twoSided=*/true));
  SphereDesc s;
  s.material = 0;
  s.radius = 1.0;
  d.spheres.push_back(s);
  return Scene::build(d);
}

// A cache that says the same thing everywhere: `factor` relative to a pixel estimate of 0.5.
std::shared_ptr<RrsState> forgedState(Survival sv, float factorR, float factorS) {
  auto s = std::make_shared<RrsState>();
  s->strategy = sv;
  s->iteration = 1;
  s->tree = SpatialTree(vec3(-2.f), vec3(2.f));
  RrsCell c;
  c.samples = 1e6f;
  c.factorR = vec3(factorR);
  c.factorS = vec3(factorS);
  c.lr = vec3(factorR);
  s->cells.assign(learning::kDirectionBins, c);
  return s;
}

// The worst case: a cache that asks for the largest splitting everywhere, in a furnace where
// no path is ever absorbed. One camera sample still spawns at most kMaxPaths paths, so it
// traces at most kMaxPaths x (maxDepth + 1) x 2 rays (a ray and a shadow ray per vertex); the
// estimate stays unbiased. And the opposite: the smallest factor everywhere (heavy roulette).
TEST(LearnedSurvival, WorstCaseSplittingIsBoundedAndBothExtremesStayUnbiased) {
  const float a = 0.6f, le = 0.8f;
  const int maxDepth = 6;
  const auto scene = furnace(a, le);
  const double expected = le * (1 - std::pow(a, maxDepth + 1)) / (1 - a);
  for (const bool split : {true, false}) {
    RenderSettings s;
    s.survival = Survival::Ears;
    s.maxDepth = maxDepth;
    const PathTracer pt(*scene, s);
    const auto state = split ? forgedState(Survival::Ears, 1e8f, 1e8f) : forgedState(Survival::Ears, 0.f, 0.f);
    const Camera cam(scene->camera());
    test::RunningStats est;
    uint32_t maxRays = 0;
    std::vector<LearnedPath::Decision> decisions;
    const int n = split ? 200 : 1000000;
    for (int i = 0; i < n; ++i) {
      PathSampler smp(makeSampleRng(uint32_t(i % 64), uint32_t(i), 11));
      LearnedPath lp;
      lp.state = state.get();
      decisions.clear();
      lp.decisions = &decisions;
      const PathSample out = pt.LiLearned(cam.generateRay(4.f, 4.f), smp, lp);
      est.add((out.L.x + out.L.y + out.L.z) / 3.0);
      maxRays = std::max(maxRays, out.rays);
      if (split && i == 0) {
        ASSERT_FALSE(decisions.empty());
        EXPECT_EQ(decisions[0].continuations, int(learning::kMaxFactor));
      }
    }
    const char* what = split ? "largest splitting" : "smallest factor";
    EXPECT_LE(maxRays, uint32_t(learning::kMaxPaths * (maxDepth + 1) * 2)) << what;
    if (split) {
      EXPECT_GT(maxRays, uint32_t(learning::kMaxPaths)) << "the cap was never reached";
    }
    // (+ float rounding: split 20 ways at every vertex, the furnace's estimate barely varies)
    EXPECT_NEAR(est.mean, expected, 5 * est.standardError() + 2e-5 * expected)
        << what << " se " << est.standardError();
    EXPECT_LT(est.standardError(), 0.02 * expected) << what << ": not decisive";
  }
}


// The learned strategies against rr-albedo (the lecture's unbiased survival) on the committed
// scenes, region by region; no NaN or Inf.
void expectAgreesWithRrAlbedo(const char* asset, int w, int h, int spp, int regions) {
  const auto scene = test::loadAsset(asset);
  RenderSettings ref = test::learnedSettings(Survival::RrAlbedo, w, h, spp, 1);
  const FilmSnapshot r = test::render(scene, ref);
  uint64_t seed = 2;
  for (const Survival sv : {Survival::Ears, Survival::Adrrs}) {
    const FilmSnapshot f = test::render(scene, test::learnedSettings(sv, w, h, spp, ++seed));
    std::string worst;
    EXPECT_LT(test::maxRegionZ(r, f, regions, regions, &worst), kMaxZ)
        << asset << " " << name(sv) << ": " << worst;
    EXPECT_EQ(f.invalidSamples, 0u) << asset << " " << name(sv);
  }
}

TEST(LearnedSurvival, AgreesWithRrAlbedoOnTheCornellBox) {
  expectAgreesWithRrAlbedo("assets/scenes/cornell-box.json", 32, 32, 512, 4);
}
TEST(LearnedSurvival, AgreesWithRrAlbedoOnVeachMis) {
  expectAgreesWithRrAlbedo("assets/scenes/veach-mis.json", 48, 32, 512, 4);
}
TEST(LearnedSurvival, AgreesWithRrAlbedoUnderAnEnvironmentMap) {
  expectAgreesWithRrAlbedo("assets/scenes/env-courtyard.json", 40, 20, 512, 4);
}

// Direct light only (max depth 1) on a point that sees a tiny or a grazing sphere light: the
// light sample is weighed against n BSDF samples, whatever n the cache learned.
void expectProbeMatches(double r, double d, double thetaDeg, const char* what) {
  const double theta = glm::radians(thetaDeg);
  SceneDesc desc = test::emptyScene({-1, 2, 1}, {0, 0, 0}, 2, 2, 1e-4f);
  desc.materials.push_back(test::lambert(vec3(0.5f)));
  MeshDesc floor;
  floor.material = 0;
  floor.positions = {{-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}};
  floor.triangles = {{0, 1, 2}, {0, 2, 3}};
  desc.meshes.push_back(floor);
  MaterialDesc e;
  e.name = "light";
  e.emission = vec3(float(1.0 / (M_PI * (r / d) * (r / d) * std::cos(theta))));
  desc.materials.push_back(e);
  SphereDesc s;
  s.material = 1;
  s.radius = r;
  s.center = {d * std::sin(theta), d * std::cos(theta), 0};
  desc.spheres.push_back(s);
  const auto scene = Scene::build(desc);
  const double expected = 0.5 / M_PI;
  uint64_t seed = 70;
  for (const Survival sv : {Survival::Ears, Survival::Adrrs}) {
    RenderSettings st = test::learnedSettings(sv, 0, 0, 4096, ++seed);
    st.maxDepth = 1;
    const FilmSnapshot f = test::render(scene, st);
    const auto m = test::regionMean(f, 0, 0, 2, 2, 0);
    EXPECT_NEAR(m.mean, expected, 5 * m.standardError + 1e-6 * expected)
        << what << " " << name(sv) << " se " << m.standardError;
    EXPECT_LT(m.standardError, 0.02 * expected) << what << ": not decisive";
    EXPECT_EQ(f.invalidSamples, 0u);
  }
}

TEST(LearnedSurvival, TinyAndGrazingLightsStayUnbiased) {
  expectProbeMatches(1e-4, 10.0, 0.0, "tiny sphere");
  expectProbeMatches(1e-3, 1.0, 89.9, "grazing");
}

// Sample ranges: a learned render of [first, first + n) learns from its own samples only, so
// two ranges do not merge into the render of their union bit for bit (the rr-albedo ones do,
// sampler_test), but each is unbiased and their merge agrees with it within the noise.
TEST(LearnedSurvival, SampleRangesMergeUnbiasedNotExactly) {
  const auto scene = test::loadAsset("assets/scenes/cornell-box.json");
  RenderSettings s = test::learnedSettings(Survival::Ears, 24, 24, 256, 9);
  const FilmSnapshot whole = test::render(scene, s);
  s.seed = 10;
  const FilmSnapshot other = test::render(scene, s);
  s.seed = 9;
  s.spp = 128;
  const FilmSnapshot first = test::render(scene, s);
  s.firstSample = 128;
  const FilmSnapshot second = test::render(scene, s);
  const FilmSnapshot merged = mergeSnapshots({&first, &second});
  // The first range is the whole render's first half, bit for bit; the second learned anew.
  EXPECT_NE(std::memcmp(whole.mean.data(), merged.mean.data(), whole.mean.size() * sizeof(vec3)), 0);
  std::string worst;
  EXPECT_LT(test::maxRegionZ(other, merged, 3, 3, &worst), kMaxZ) << worst;
  EXPECT_EQ(merged.spp[0], 256u);
}

}  // namespace
}  // namespace paprsek
