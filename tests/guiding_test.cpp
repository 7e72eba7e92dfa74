// Path guiding (`--guiding sd-tree`, learning/guide_cache.h): the learner's reduction order and
// bad training data, and guided renders unbiased against known answers and against unguided
// renders of the committed scenes (region z-tests), alone and with EARS; no NaN or Inf.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"
#include "learning/guide_cache.h"
#include "test_util.h"

namespace paprsek {
namespace {

using learning::GuideLearner;
using learning::GuideRecord;

constexpr double kMaxZ = 4.5;  // region z-tests, as in technique_test.cpp

// Tiles delivered in two orders build the same guide; NaN, Inf and negative weights are
// dropped; an iteration that learned nothing keeps the trees.
TEST(GuideLearner, ReducesInTileOrderAndDropsBadSamples) {
  const int tiles = 5;
  std::vector<std::vector<GuideRecord>> per(tiles);
  Pcg32 rng(5, 6);
  const learning::DTree uniform;
  for (int t = 0; t < tiles; ++t) {
    for (int i = 0; i < 4000; ++i) {
      const vec3 d = learning::squareToDirection(vec2(0.8f + 0.2f * rng.next1D(), rng.next1D()));
      per[t].push_back({0, uniform.leafCell(d), 1.f + rng.next1D()});
    }
    per[t].push_back({0, 0, NAN});
    per[t].push_back({0, 1, -2.f});
    per[t].push_back({0, 2, INFINITY});
  }
  GuideLearner a(vec3(0.f), vec3(1.f), tiles), b(vec3(0.f), vec3(1.f), tiles);
  for (int t = 0; t < tiles; ++t) {
    auto copy = per[t];
    a.absorb(t, copy);
    EXPECT_TRUE(copy.empty());
  }
  for (int t = tiles; t-- > 0;) {
    auto copy = per[t];
    b.absorb(t, copy);
  }
  a.rebuild();
  b.rebuild();
  const auto sa = a.state(), sb = b.state();
  EXPECT_TRUE(sa->trained());
  // 20,000 samples in the root: it split (kGuideSplitSamples 12,000 after iteration 0), children start from its tree.
  EXPECT_GT(sa->tree.nodeCount(), 1u);
  ASSERT_EQ(sa->trees.size(), sb->trees.size());
  for (int i = 0; i < 200; ++i) {
    const vec3 d = learning::squareToDirection(rng.next2D());
    for (size_t n = 0; n < sa->trees.size(); ++n) {
      EXPECT_EQ(sa->trees[n].pdf(d), sb->trees[n].pdf(d));
      EXPECT_TRUE(std::isfinite(sa->trees[n].pdf(d)));
    }
  }
  // All the energy was in cos theta > 0.6, recorded into the root's four quadrants (the tree
  // of iteration 0), the upper two (u >= 1/2). The box filter spreads each over u in
  // [1/4, 5/4), clipped at 1: 2/3 stays in the upper half, a third goes to u in [1/4, 1/2),
  // which lies in the lower quadrants, spread over them. So the guide samples the upper half
  // at (2/3) / (1/2) of the square's density and the lower at (1/3) / (1/2) (each iteration
  // resolves one level more).
  const uint32_t leaf = sa->binOf(vec3(0.5f), vec3(1.f, 0.f, 0.f));  // node 0 split: a child
  EXPECT_NEAR(sa->at(leaf).pdf(vec3(0.f, 0.f, 1.f)), 1.0 / (3.0 * M_PI), 0.02 / (3.0 * M_PI));
  EXPECT_NEAR(sa->at(leaf).pdf(vec3(0.f, 0.f, -1.f)), 1.0 / (6.0 * M_PI), 0.02 / (6.0 * M_PI));
  a.rebuild();  // nothing recorded
  const auto s2 = a.state();
  EXPECT_EQ(s2->iteration, 2);
  EXPECT_EQ(s2->at(leaf).pdf(vec3(0.f, 0.f, 1.f)), sa->at(leaf).pdf(vec3(0.f, 0.f, 1.f)));
}

// The share's second moments: samples whose contribution follows the guide's density make the
// guide's largest share the best, samples that follow the BSDF's make the BSDF alone the best;
// records where the guide was not read, and bad ones, are left out.
TEST(GuideShare, PicksTheShareOfLeastSecondMoment) {
  using learning::ShareSums;
  Pcg32 rng(3, 4);
  ShareSums followsGuide, followsBsdf;
  for (int i = 0; i < 2000; ++i) {
    // Two densities over a toy domain, each sample drawn from the 50/50 mixture: F = p_guide
    // (or p_bsdf), so e = F / mix.
    const float pb = 0.05f + rng.next1D(), pg = 0.05f + rng.next1D();
    const float mix = 0.5f * pb + 0.5f * pg;
    followsGuide.add({0, 0, 1.f, (pg / mix) * (pg / mix), pb, pg, mix});
    followsBsdf.add({0, 0, 1.f, (pb / mix) * (pb / mix), pb, pg, mix});
  }
  EXPECT_EQ(followsGuide.best(), learning::kShareGrid.front());
  EXPECT_EQ(followsBsdf.best(), 1.f);
  EXPECT_EQ(followsGuide.samples, 2000);
  ShareSums skipped = followsGuide;
  skipped.add({0, 0, 1.f, 1.f, 0.5f, -1.f, 0.5f});  // the guide not read: not a sample
  EXPECT_EQ(skipped.samples, 2000);
  skipped.add({0, 0, 1.f, NAN, 0.5f, 0.5f, 0.5f});  // counts, adds nothing
  skipped.add({0, 0, 1.f, 1.f, 0.5f, 0.5f, INFINITY});
  for (size_t j = 0; j < learning::kShareGrid.size(); ++j)
    EXPECT_EQ(skipped.moment[j], followsGuide.moment[j]);
  // A direction only the guide can draw (p_bsdf 0) that carried light: the BSDF alone would
  // miss it, an infinite moment.
  ShareSums onlyGuide;
  onlyGuide.add({0, 0, 1.f, 1.f, 0.f, 1.f, 0.5f});
  EXPECT_TRUE(std::isinf(onlyGuide.moment.back()));
  EXPECT_LT(onlyGuide.best(), 1.f);
}

// Under a learned mix the first trained iteration keeps the initial share, the next takes the
// least-moment share of the leaf (from kShareMinSamples samples on); a fixed mix never moves.
TEST(GuideShare, LearnerLearnsItPerLeafFromTheSecondIteration) {
  const learning::DTree uniform;
  const auto feed = [&](GuideLearner& g, float pb, float pg) {
    std::vector<GuideRecord> recs;
    Pcg32 rng(8, 9);
    for (int i = 0; i < 1000; ++i) {
      const vec3 d = learning::squareToDirection(rng.next2D());
      const float mix = 0.5f * pb + 0.5f * pg;
      recs.push_back({0, uniform.leafCell(d), 1.f, (pg / mix) * (pg / mix), pb, pg, mix});
    }
    g.absorb(0, recs);
    g.rebuild();
  };
  GuideLearner learned(vec3(0.f), vec3(1.f), 1, 0.5f, true), fixed(vec3(0.f), vec3(1.f), 1, 0.5f);
  for (GuideLearner* g : {&learned, &fixed}) {
    feed(*g, 0.2f, 2.f);  // iteration 0 (untrained): no share learned
    EXPECT_EQ(g->state()->share(0), 0.5f);
    feed(*g, 0.2f, 2.f);  // the contributions follow the guide
  }
  EXPECT_EQ(learned.state()->share(0), learning::kShareGrid.front());
  EXPECT_EQ(fixed.state()->share(0), 0.5f);
}

RenderSettings guided(Survival sv, int w, int h, int spp, uint64_t seed) {
  RenderSettings s = test::learnedSettings(sv, w, h, spp, seed);
  s.guiding = Guiding::SdTree;
  return s;
}

// Camera inside a closed sphere of albedo a emitting Le everywhere: L = Le / (1 - a).
TEST(Guiding, FurnaceIsUnbiased) {
  SceneDesc d = test::emptyScene({0.1, -0.2, 0.05}, {1, 0.3, 0.2}, 8, 8, 60.f);
  d.materials.push_back(test::lambert(vec3(0.6f), vec3(0.8f), /*twoSided=*/true));
  SphereDesc sphere;
  sphere.material = 0;
  sphere.radius = 1.0;
  d.spheres.push_back(sphere);
  const auto scene = Scene::build(d);
  uint64_t seed = 20;
  for (const Survival sv : {Survival::RrAlbedo, Survival::Ears}) {
    RenderSettings s = guided(sv, 0, 0, 1024, ++seed);
    s.maxDepth = 1000;
    const FilmSnapshot f = test::render(scene, s);
    const auto r = test::regionMean(f, 0, 0, f.width, f.height, 0);
    EXPECT_NEAR(r.mean, 2.0, 5 * r.standardError) << name(sv) << " se " << r.standardError;
    EXPECT_LT(r.standardError, 0.01 * 2.0);
    EXPECT_EQ(f.invalidSamples, 0u);
  }
}

void expectAgreesWithUnguided(const char* asset, int w, int h, int spp) {
  const auto scene = test::loadAsset(asset);
  const FilmSnapshot r = test::render(scene, test::learnedSettings(Survival::RrAlbedo, w, h, spp, 1));
  uint64_t seed = 2;
  for (const Survival sv : {Survival::RrAlbedo, Survival::Ears}) {
    const FilmSnapshot f = test::render(scene, guided(sv, w, h, spp, ++seed));
    std::string worst;
    EXPECT_LT(test::maxRegionZ(r, f, 4, 4, &worst), kMaxZ) << asset << " " << name(sv) << ": " << worst;
    EXPECT_EQ(f.invalidSamples, 0u) << asset << " " << name(sv);
  }
}

TEST(Guiding, AgreesWithUnguidedOnTheCornellBox) {
  expectAgreesWithUnguided("assets/scenes/cornell-box.json", 32, 32, 512);
}
TEST(Guiding, AgreesWithUnguidedOnVeachMis) {
  expectAgreesWithUnguided("assets/scenes/veach-mis.json", 48, 32, 512);
}
TEST(Guiding, AgreesWithUnguidedUnderAnEnvironmentMap) {
  expectAgreesWithUnguided("assets/scenes/env-courtyard.json", 40, 20, 512);
}
TEST(Guiding, AgreesWithUnguidedOnTheManyLightsRooms) {
  expectAgreesWithUnguided("assets/scenes/many-lights-rooms.json", 40, 25, 256);
}
// The caustic scene, where the guide takes most directions (shares down to 0.05), under a
// learned and a fixed mix, and with a stochastic survival that ends guided paths by roulette.
TEST(Guiding, AgreesWithUnguidedOnTheCausticScene) {
  const auto scene = test::loadAsset("assets/scenes/caustic.json");
  const FilmSnapshot r = test::render(scene, test::learnedSettings(Survival::RrAlbedo, 40, 30, 512, 1));
  uint64_t seed = 2;
  for (const GuideMix mix : {GuideMix::Learned, GuideMix::Fixed}) {
    RenderSettings s = guided(Survival::RrThroughput, 40, 30, 512, ++seed);
    s.guideMix = mix;
    s.guideProbability = mix == GuideMix::Fixed ? 0.8f : 0.5f;
    const FilmSnapshot f = test::render(scene, s);
    std::string worst;
    EXPECT_LT(test::maxRegionZ(r, f, 4, 4, &worst), kMaxZ) << name(mix) << ": " << worst;
    EXPECT_EQ(f.invalidSamples, 0u) << name(mix);
  }
}

// A guide probability of 0 (a BSDF share of 1 in every leaf): the image is the unguided one,
// bit for bit, and the guide still learns from every vertex, its spatial tree as fine as under
// probability 0.5 (9 nodes each here).
TEST(Guiding, AShareOfOneRendersTheUnguidedImageAndStillLearns) {
  const auto scene = test::loadAsset("assets/scenes/cornell-box.json");
  RenderSettings s = guided(Survival::RrAlbedo, 48, 48, 128, 9);
  s.guideMix = GuideMix::Fixed;
  s.guideProbability = 0.f;
  RenderSession session(scene, s, scene->camera());
  session.start();
  session.wait();
  const FilmSnapshot f = session.snapshot();
  const auto guide = session.guideState();
  session.stop();
  s.guiding = Guiding::Off;
  const FilmSnapshot r = test::render(scene, s);
  s.guiding = Guiding::SdTree;
  ASSERT_EQ(f.mean.size(), r.mean.size());
  for (size_t i = 0; i < f.mean.size(); ++i) ASSERT_EQ(f.mean[i], r.mean[i]) << "pixel " << i;
  ASSERT_TRUE(guide && guide->trained());
  // The spatial tree grew as far as under a guide that draws half the directions.
  s.guiding = Guiding::SdTree;
  s.guideProbability = 0.5f;
  RenderSession half(scene, s, scene->camera());
  half.start();
  half.wait();
  const size_t halfNodes = half.guideState()->tree.nodeCount();
  half.stop();
  EXPECT_GT(halfNodes, 1u);
  EXPECT_GE(2 * guide->tree.nodeCount(), halfNodes) << "spatial nodes at probability 0.5";
  // Some leaf's tree learned a distribution of its own: not uniform over the sphere.
  double maxPdf = 0.0;
  Pcg32 rng(4, 5);
  for (const learning::DTree& t : guide->trees)
    for (int i = 0; i < 16; ++i)
      maxPdf = std::max(maxPdf, double(t.pdf(learning::squareToDirection(rng.next2D()))));
  EXPECT_GT(maxPdf, 2.0 / (4.0 * M_PI));
}

// The viewer's guide-share view (RenderSession::setGuideShareImage): a floor lit from behind
// the camera, a mirror ball on it, the black sky above. After four iterations the image has
// the film's size; it is NaN exactly where the centre ray escapes or first hits the mirror
// (a delta lobe); elsewhere it is the guide's share of the directions, 1 - the BSDF's share of
// the hit's leaf under the iteration's guide, in [0, 0.95]. Only when asked, only when guided.
TEST(GuidingSession, GuideShareImageForTheViewer) {
  const int w = 32, h = 24;
  SceneDesc d = test::emptyScene({0, 1.6, 4.2}, {0, 0.5, 0}, w, h, 45.f);
  const uint32_t floor = test::addMaterial(d, test::lambert(vec3(0.7f)));
  MaterialDesc mirror;
  mirror.name = "mirror";
  mirror.type = MaterialType::Mirror;
  mirror.specular = vec3(0.9f);
  const uint32_t ball = test::addMaterial(d, mirror);
  const uint32_t lamp = test::addMaterial(d, test::lambert(vec3(0.f), vec3(200.f)));
  MeshDesc plane;
  plane.material = floor;
  plane.positions = {{-2.5, 0, -2}, {-2.5, 0, 2.5}, {2.5, 0, 2.5}, {2.5, 0, -2}};
  plane.triangles = {{0, 1, 2}, {0, 2, 3}};
  d.meshes.push_back(plane);
  SphereDesc sphere;
  sphere.material = ball;
  sphere.center = {0.3, 0.6, 0};
  sphere.radius = 0.6;
  d.spheres.push_back(sphere);
  SphereDesc light;  // above and behind the camera: never seen
  light.material = lamp;
  light.center = {-1, 3.5, 5.5};
  light.radius = 0.3;
  d.spheres.push_back(light);
  const auto scene = Scene::build(d);

  RenderSettings s = guided(Survival::RrAlbedo, w, h, 16, 7);
  RenderSession session(scene, s, scene->camera());
  session.setGuideShareImage(true);
  session.start();
  session.wait();
  EXPECT_EQ(session.stats().learnedIterations, 4);  // 1 + 2 + 4 + 8 = 15 of 16 spp
  const auto image = session.guideShareImage();
  const auto guide = session.guideState();
  ASSERT_TRUE(image);
  ASSERT_TRUE(guide && guide->trained());
  ASSERT_EQ(image->size(), size_t(w * h));
  EXPECT_EQ(session.capture(CaptureSource::Film, 0).guideShare, image) << "what the viewer fetches";
  const Camera cam(scene->camera());
  int escaped = 0, mirrored = 0, onFloor = 0, learned = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      SCOPED_TRACE(testing::Message() << "pixel " << x << ", " << y);
      const float v = (*image)[size_t(y) * w + x];
      Hit hit;
      const Ray ray = cam.generateRay(float(x) + 0.5f, float(y) + 0.5f);
      const bool found = scene->intersect(ray, hit);
      if (!found || hit.material == ball) {
        EXPECT_TRUE(std::isnan(v)) << v;
        ++(found ? mirrored : escaped);
        continue;
      }
      ASSERT_EQ(hit.material, floor);
      ++onFloor;
      ASSERT_FALSE(std::isnan(v));
      EXPECT_GE(v, 0.f);
      EXPECT_LE(v, 0.95f);
      // The bin of the floor's side the camera sees.
      const vec3 n = glm::dot(hit.ng, ray.d) < 0.f ? hit.ng : -hit.ng;
      EXPECT_EQ(v, 1.f - guide->share(guide->binOf(hit.p, n)));
      if (v != 1.f - s.guideProbability) ++learned;  // a leaf that learned its own share
    }
  EXPECT_GT(escaped, 0);
  EXPECT_GT(mirrored, 0);
  EXPECT_GT(onFloor, w * h / 4);
  EXPECT_GT(learned, 0) << "no leaf learned a share of its own";
  session.stop();

  // Not asked for, or not guided: no image.
  RenderSession quiet(scene, s, scene->camera());
  quiet.start();
  quiet.wait();
  EXPECT_FALSE(quiet.guideShareImage());
  quiet.stop();
  s.guiding = Guiding::Off;
  RenderSession plain(scene, s, scene->camera());
  plain.setGuideShareImage(true);
  plain.start();
  plain.wait();
  EXPECT_FALSE(plain.guideShareImage());
  EXPECT_FALSE(plain.capture(CaptureSource::Film, 0).guideShare);
  plain.stop();
}

}  // namespace
}  // namespace paprsek
