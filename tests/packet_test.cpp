// Packets (Scene::intersect16 / occluded16, PathTracer::LiBlock): 16 coherent rays traced
// together must find what the single-ray calls find, and a block of paths must be the same
// estimator as Li lane by lane, consuming every generator exactly as Li does.
#include <gtest/gtest.h>

#include "core/rng.h"
#include "integrator/path_tracer.h"
#include "test_util.h"

namespace paprsek {
namespace {

// Embree's packet and single-ray kernels may differ in the last bits of t and of the
// barycentrics; everything discrete must agree.
void expectSameHit(const Hit& a, const Hit& b) {
  EXPECT_EQ(a.material, b.material);
  EXPECT_EQ(a.light, b.light);
  EXPECT_EQ(a.primitive, b.primitive);
  EXPECT_NEAR(a.t, b.t, 1e-4f * std::max(1.f, a.t));
  EXPECT_LT(glm::length(a.p - b.p), 1e-4f * std::max(1.f, glm::length(a.p)));
  EXPECT_EQ(a.ng, b.ng);
}

void checkPackets(const Scene& scene) {
  // The Embree the install script installs traces packets (else LiBlock falls back to Li).
  ASSERT_TRUE(scene.packets());
  const Camera cam(scene.camera());
  Pcg32 rng(3, 5);
  const vec3 lo = scene.boundsMin(), hi = scene.boundsMax();
  int hits = 0, blocked = 0, total = 0;
  for (int round = 0; round < 200; ++round) {
    const int n = round % 3 == 0 ? 16 : 1 + int(rng.nextUint() % 16);  // partial packets too
    Ray rays[16];
    ShadowRay shadows[16];
    for (int i = 0; i < n; ++i) {
      // Alternately camera rays and rays between random points of the bounds.
      if (round % 2 == 0) {
        rays[i] =
            cam.generateRay(rng.next1D() * float(cam.width()), rng.next1D() * float(cam.height()));
      } else {
        const vec3 a = lo + (hi - lo) * vec3(rng.next1D(), rng.next1D(), rng.next1D());
        const vec3 b = lo + (hi - lo) * vec3(rng.next1D(), rng.next1D(), rng.next1D());
        rays[i] = Ray{a, glm::normalize(b - a)};
      }
      const vec3 to = lo + (hi - lo) * vec3(rng.next1D(), rng.next1D(), rng.next1D());
      shadows[i] = i % 4 == 3 ? ShadowRay::toInfinity(rays[i].o, rays[i].d)
                              : ShadowRay::segment(rays[i].o, to);
    }
    Hit packetHits[16];
    bool found[16], packetBlocked[16];
    scene.intersect16(rays, n, packetHits, found);
    scene.occluded16(shadows, n, packetBlocked);
    for (int i = 0; i < n; ++i) {
      Hit h;
      const bool f = scene.intersect(rays[i], h);
      ASSERT_EQ(found[i], f) << "ray " << i << " of " << n;
      if (f) expectSameHit(packetHits[i], h);
      EXPECT_EQ(packetBlocked[i], scene.occluded(shadows[i])) << "shadow ray " << i;
      hits += f;
      blocked += packetBlocked[i];
      ++total;
    }
  }
  // The rays exercise both outcomes.
  EXPECT_GT(hits, total / 10);
  EXPECT_LT(hits, total);
  EXPECT_GT(blocked, total / 20);
  EXPECT_LT(blocked, total);
}

TEST(Packets, IntersectAndOccludedAgreeWithSingleRaysOnTriangles) {
  checkPackets(*test::loadAsset("assets/scenes/cornell-box.json"));
}

TEST(Packets, IntersectAndOccludedAgreeWithSingleRaysOnSpheres) {
  const auto scene = test::loadAsset("assets/scenes/veach-mis.json");
  ASSERT_FALSE(scene->spheres().empty());
  checkPackets(*scene);
}

// The first n camera rays (sample 0) of the 4 x 4 block at (bx, by), as renderTile makes
// them; `single` gets a copy of each generator after the jitter, for Li.
void cameraBlock(const Camera& cam, int bx, int by, int n, uint64_t seed, Ray* rays, Pcg32* rngs,
                 Pcg32* single) {
  for (int i = 0; i < n; ++i) {
    const int x = bx + i % 4, y = by + i / 4;
    rngs[i] = makeSampleRng(uint32_t(y * cam.width() + x), 0, seed);
    const vec2 j = rngs[i].next2D();
    rays[i] = cam.generateRay(float(x) + j.x, float(y) + j.y);
    single[i] = rngs[i];
  }
}

// LiBlock against Li on the same camera rays and generators: the same paths lane by lane
// (up to Embree's last bits, which may send a rare path elsewhere), and afterwards every
// generator in the same state.
void checkBlock(const Scene& scene, const RenderSettings& settings) {
  const PathTracer tracer(scene, settings);
  const Camera cam(scene.camera());
  int lanes = 0, same = 0;
  double sumBlock = 0, sumSingle = 0;
  for (int by = 0; by + 4 <= cam.height(); by += 12)
    for (int bx = 0; bx + 4 <= cam.width(); bx += 12) {
      const int n = (bx / 12) % 4 == 3 ? 7 : 16;  // a partial block now and then
      Ray rays[16];
      Pcg32 rngs[16], single[16];
      cameraBlock(cam, bx, by, n, settings.seed, rays, rngs, single);
      PathSample out[16];
      tracer.LiBlock(rays, rngs, n, out);
      for (int i = 0; i < n; ++i) {
        const PathSample ref = tracer.Li(rays[i], single[i]);
        ++lanes;
        sumBlock += luminance(out[i].L);
        sumSingle += luminance(ref.L);
        const bool sameState = rngs[i].nextUint() == single[i].nextUint();
        const float tol = 1e-4f * std::max(1.f, maxComponent(ref.L));
        bool sameValue = out[i].rays == ref.rays && out[i].capped == ref.capped &&
                         glm::all(glm::lessThanEqual(glm::abs(out[i].L - ref.L), vec3(tol)));
        for (int p = 0; p < kPartCount; ++p)
          sameValue = sameValue && glm::all(glm::lessThanEqual(
                                       glm::abs(out[i].parts[p] - ref.parts[p]), vec3(tol)));
        same += sameState && sameValue && out[i].albedo == ref.albedo;
      }
    }
  ASSERT_GT(lanes, 500);
  EXPECT_GE(same, lanes - lanes / 200) << same << " of " << lanes << " lanes agree";
  EXPECT_GT(sumBlock, 0.0);
  EXPECT_NEAR(sumBlock, sumSingle, 1e-3 * sumSingle);
}

TEST(Packets, BlockOfPathsIsLiLaneByLane) {
  const auto cornell = test::loadAsset("assets/scenes/cornell-box.json");
  RenderSettings s;
  checkBlock(*cornell, s);
  s.lights = LightSelection::All;
  s.direct = DirectTechnique::Light;
  checkBlock(*cornell, s);
}

TEST(Packets, BlockOfPathsIsLiLaneByLaneWithManyShadowRaysPerVertex) {
  // Veach MIS: spheres and four lights; with `all`, every first vertex queues several shadow
  // rays, so the packets of shadow rays fill and flush mid-block.
  const auto veach = test::loadAsset("assets/scenes/veach-mis.json");
  RenderSettings s;
  s.lights = LightSelection::All;
  checkBlock(*veach, s);
  s.lights = LightSelection::Power;
  checkBlock(*veach, s);
}

TEST(Packets, BlockOfPathsIsLiLaneByLaneUnderAnEnvironment) {
  // Shadow rays to infinity in packets.
  SceneDesc d = loadSceneFile(std::string(PAPRSEK_SOURCE_DIR) + "/assets/scenes/env-studio.json");
  const auto scene = Scene::build(d);
  ASSERT_NE(scene->environment(), nullptr);
  RenderSettings s;
  checkBlock(*scene, s);
}

// Where Embree has no packets LiBlock falls back to Li per lane: then every lane is Li bit
// for bit, and the generators end in the same state.
TEST(Packets, WithoutPacketsTheBlockIsLiExactly) {
  const auto scene = test::loadAsset("assets/scenes/veach-mis.json");
  RenderSettings s;
  s.lights = LightSelection::All;
  PathTracer tracer(*scene, s);
  tracer.disablePackets();
  const Camera cam(scene->camera());
  int lanes = 0, lit = 0;
  for (int by = 0; by + 4 <= cam.height(); by += 24)
    for (int bx = 0; bx + 4 <= cam.width(); bx += 24) {
      Ray rays[16];
      Pcg32 rngs[16], single[16];
      cameraBlock(cam, bx, by, 16, s.seed, rays, rngs, single);
      PathSample out[16];
      tracer.LiBlock(rays, rngs, 16, out);
      for (int i = 0; i < 16; ++i, ++lanes) {
        const PathSample ref = tracer.Li(rays[i], single[i]);
        ASSERT_EQ(out[i].L, ref.L) << "lane " << i << " of block " << bx << "," << by;
        for (int p = 0; p < kPartCount; ++p) ASSERT_EQ(out[i].parts[p], ref.parts[p]);
        ASSERT_EQ(out[i].rays, ref.rays);
        ASSERT_EQ(rngs[i].nextUint(), single[i].nextUint());
        lit += maxComponent(ref.L) > 0.f;
      }
    }
  EXPECT_GT(lanes, 300);
  EXPECT_GT(lit, lanes / 4);
}

}  // namespace
}  // namespace paprsek
