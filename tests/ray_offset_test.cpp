// Spawned rays never re-hit their own surface (as pbrt-v4's shapes_test demands), for triangles
// and spheres from 1e-4 to 1e4 in size and up to 1e5 from the local origin.
#include <gtest/gtest.h>

#include <bit>
#include <limits>

#include "core/ray_offset.h"
#include "core/rng.h"
#include "sampling/warp.h"
#include "test_util.h"

namespace paprsek {
namespace {

// The inline float steps are std::nextafter towards +-infinity, bit for bit.
TEST(NextFloat, MatchesNextafter) {
  const float special[] = {0.f, -0.f, std::numeric_limits<float>::denorm_min(),
                           -std::numeric_limits<float>::denorm_min(),
                           std::numeric_limits<float>::min(), -std::numeric_limits<float>::min(),
                           std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(),
                           INFINITY, -INFINITY, 1.f, -1.f, 0x1.fffffep-1f};
  const auto same = [](float a, float b) {
    return std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b);
  };
  for (const float v : special) {
    EXPECT_TRUE(same(nextFloatUp(v), std::nextafter(v, INFINITY))) << v;
    EXPECT_TRUE(same(nextFloatDown(v), std::nextafter(v, -INFINITY))) << v;
  }
  EXPECT_TRUE(std::isnan(nextFloatUp(NAN)));
  EXPECT_TRUE(std::isnan(nextFloatDown(NAN)));
  Pcg32 rng(1, 2);
  for (int i = 0; i < 100000; ++i) {
    const float v = std::bit_cast<float>(rng.nextUint());
    if (std::isnan(v)) continue;
    ASSERT_TRUE(same(nextFloatUp(v), std::nextafter(v, INFINITY))) << v;
    ASSERT_TRUE(same(nextFloatDown(v), std::nextafter(v, -INFINITY))) << v;
  }
}

// The branchless step of offsetRayOrigin is the branchy definition, bit for bit.
TEST(NextFloat, StepTowardsSignIsNextFloatUpOrDown) {
  const auto reference = [](float v, float n) {
    return n > 0.f ? nextFloatUp(v) : n < 0.f ? nextFloatDown(v) : v;
  };
  const auto bits = [](float f) { return std::bit_cast<uint32_t>(f); };
  const float special[] = {0.f, -0.f, std::numeric_limits<float>::denorm_min(),
                           -std::numeric_limits<float>::denorm_min(),
                           std::numeric_limits<float>::min(), -std::numeric_limits<float>::max(),
                           std::numeric_limits<float>::max(), INFINITY, -INFINITY, NAN, -NAN,
                           1.f, -1.f, 0.5f, -3e-20f};
  Pcg32 rng(3, 4);
  std::vector<float> values(std::begin(special), std::end(special));
  for (int i = 0; i < 20000; ++i) values.push_back(std::bit_cast<float>(rng.nextUint()));
  for (const float n : special)
    for (const float v : values)
      ASSERT_EQ(bits(stepTowardsSign(v, n)), bits(reference(v, n))) << v << " towards " << n;
  for (int i = 0; i < 200000; ++i) {
    const float v = std::bit_cast<float>(rng.nextUint()), n = std::bit_cast<float>(rng.nextUint());
    ASSERT_EQ(bits(stepTowardsSign(v, n)), bits(reference(v, n))) << v << " towards " << n;
  }
}

struct Placement {
  double scale, distance;
};

class SelfIntersection : public ::testing::TestWithParam<Placement> {};

// A triangle of size `scale` at `distance` from the scene's local origin (a dummy triangle on
// the opposite side keeps the bounds centre at the world origin).
TEST_P(SelfIntersection, TrianglesAreNeverHitAgain) {
  const Placement pl = GetParam();
  Pcg32 rng(uint64_t(pl.scale * 1e4), uint64_t(pl.distance));
  int reHits = 0, spawned = 0;
  for (int tri = 0; tri < 20; ++tri) {
    SceneDesc d = test::emptyScene({0, 0, 1}, {0, 0, 0}, 4, 4);
    d.materials.push_back(test::lambert(vec3(0.5f)));
    MaterialDesc other = test::lambert(vec3(0.5f));
    other.name = "dummy";
    d.materials.push_back(other);
    const dvec3 c = dvec3(squareToUniformSphere(rng.next2D())) * pl.distance;
    MeshDesc m;
    m.material = 0;
    for (int k = 0; k < 3; ++k)
      m.positions.push_back(c + dvec3(squareToUniformSphere(rng.next2D())) * pl.scale);
    m.triangles = {{0, 1, 2}};
    MeshDesc dummy = m;
    dummy.material = 1;
    for (dvec3& p : dummy.positions) p = -p;
    d.meshes = {m, dummy};
    const auto scene = Scene::build(d);
    ASSERT_EQ(scene->meshes().size(), 2u) << "a test triangle must be representable in float";
    const TriangleMesh& tm = scene->meshes()[0];
    const vec3 p0 = tm.positions[0], p1 = tm.positions[1], p2 = tm.positions[2];
    const vec3 n = glm::normalize(glm::cross(p1 - p0, p2 - p0));
    for (int i = 0; i < 50; ++i) {
      // Aim at a random interior point from a random side, so Embree supplies the hit.
      const vec2 b = squareToUniformTriangle(rng.next2D());
      const vec3 target = (1 - b.x - b.y) * p0 + b.x * p1 + b.y * p2;
      const float side = rng.next1D() < 0.5f ? 1.f : -1.f;
      vec3 toward = glm::normalize(squareToCosineHemisphere(rng.next2D()));
      const Frame f(side * n);
      const vec3 dirIn = -f.toWorld(toward);
      Hit hit;
      if (!scene->intersect(Ray{target - dirIn * float(pl.scale), dirIn}, hit) || hit.material != 0)
        continue;
      const vec3 ng = glm::dot(hit.ng, dirIn) < 0 ? hit.ng : -hit.ng;
      const vec3 o = offsetRayOrigin(hit.p, ng, hit.error);
      for (int k = 0; k < 20; ++k) {
        const vec3 w = Frame(ng).toWorld(squareToCosineHemisphere(rng.next2D()));
        Hit again;
        ++spawned;
        if (scene->intersect(Ray{o, glm::normalize(w)}, again) && again.material == 0) ++reHits;
        // Shadow rays towards a point just off the same side do not hit the surface either.
      }
      // Grazing: almost in the plane.
      const vec3 t = glm::normalize(p1 - p0);
      Hit again;
      ++spawned;
      if (scene->intersect(Ray{o, glm::normalize(t + 1e-4f * ng)}, again) && again.material == 0)
        ++reHits;
    }
  }
  EXPECT_GT(spawned, 10000);
  EXPECT_EQ(reHits, 0) << "of " << spawned;
}

TEST_P(SelfIntersection, SpheresAreNeverHitAgainFromOutsideAndCrossedFromInside) {
  const Placement pl = GetParam();
  Pcg32 rng(uint64_t(pl.scale * 1e3) + 5, uint64_t(pl.distance) + 5);
  int reHits = 0, spawned = 0, shortInside = 0;
  for (int s = 0; s < 10; ++s) {
    SceneDesc d = test::emptyScene({0, 0, 1}, {0, 0, 0}, 4, 4);
    d.materials.push_back(test::lambert(vec3(0.5f)));
    const dvec3 c = dvec3(squareToUniformSphere(rng.next2D())) * pl.distance;
    SphereDesc sp;
    sp.center = c;
    sp.radius = pl.scale;
    d.spheres = {sp};
    if (pl.distance > 3 * pl.scale) {  // a dummy opposite keeps the bounds centre at 0
      SphereDesc dummy = sp;
      dummy.center = -c;
      d.spheres.push_back(dummy);
    }
    const auto scene = Scene::build(d);
    const Sphere& local = scene->spheres()[0];
    for (int i = 0; i < 200; ++i) {
      const vec3 n = squareToUniformSphere(rng.next2D());
      const vec3 target = local.center + local.radius * n;
      const vec3 dirIn = -Frame(n).toWorld(squareToCosineHemisphere(rng.next2D()));
      Hit hit;
      if (!scene->intersect(Ray{target - dirIn * (2.f * local.radius), dirIn}, hit)) continue;
      if (glm::length(hit.p - local.center) > 1.5f * local.radius) continue;  // the dummy
      // Outward: never hits this sphere again.
      const vec3 out = offsetRayOrigin(hit.p, hit.ng, hit.error);
      for (int k = 0; k < 10; ++k) {
        const vec3 w = Frame(hit.ng).toWorld(squareToCosineHemisphere(rng.next2D()));
        Hit again;
        ++spawned;
        if (scene->intersect(Ray{out, w}, again) &&
            glm::length(again.p - local.center) < 1.5f * local.radius)
          ++reHits;
      }
      // Inward (the furnace case): the ray crosses the sphere and hits its far side, not itself.
      const vec3 in = offsetRayOrigin(hit.p, -hit.ng, hit.error);
      const vec3 w = Frame(-hit.ng).toWorld(squareToCosineHemisphere(rng.next2D()));
      Hit far;
      ++spawned;
      if (!scene->intersect(Ray{in, w}, far) ||
          far.t < 1e-3f * local.radius * std::abs(glm::dot(w, hit.ng)))
        ++shortInside;
    }
  }
  EXPECT_GT(spawned, 10000);
  EXPECT_EQ(reHits, 0) << "of " << spawned;
  EXPECT_EQ(shortInside, 0) << "of " << spawned;
}

INSTANTIATE_TEST_SUITE_P(Scales, SelfIntersection,
                         ::testing::Values(Placement{1e-4, 0}, Placement{1e-4, 1}, Placement{1, 0},
                                           Placement{1, 1e3}, Placement{1, 1e5},
                                           Placement{1e4, 1e5}, Placement{1e3, 10}));

}  // namespace
}  // namespace paprsek
