// Hit reconstruction (Scene::intersect): the point lies on the triangle's plane, the geometric
// normal is bit for bit the normalised cross product of the triangle's edges, and material
// and emitter come from the right mesh, the primitive index from the triangle hit.
#include <gtest/gtest.h>

#include "core/rng.h"
#include "test_util.h"

namespace paprsek {
namespace {

TEST(SceneHit, ReconstructsPointNormalAndMaterialFromTheTriangle) {
  SceneDesc d = test::emptyScene({0, 0, 5}, {0, 0, 0}, 8, 8);
  const uint32_t grey = test::addMaterial(d, test::lambert(vec3(0.5f)));
  const uint32_t lamp = test::addMaterial(d, test::lambert(vec3(0.f), vec3(1.f)));
  // Two meshes at different depths, tilted so the triangles' normals differ.
  for (int k = 0; k < 2; ++k) {
    MeshDesc m;
    m.name = k ? "lamp" : "floor";
    m.material = k ? lamp : grey;
    const double z = k ? 1.0 : -1.0, s = k ? 0.5 : 3.0;
    m.positions = {{-s, -s, z - 0.3}, {s, -s, z}, {s, s, z + 0.2}, {-s, s, z}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    d.meshes.push_back(m);
  }
  const auto scene = Scene::build(d);
  Pcg32 rng(7, 11);
  int lampHits = 0, floorHits = 0;
  for (int i = 0; i < 2000; ++i) {
    const vec3 target(6.f * rng.next1D() - 3.f, 6.f * rng.next1D() - 3.f, -1.f);
    const Ray ray{vec3(0.f, 0.f, 5.f) - vec3(scene->origin()),
                  glm::normalize(target - vec3(0.f, 0.f, 5.f))};
    Hit hit;
    if (!scene->intersect(ray, hit)) continue;
    const TriangleMesh* mesh = nullptr;
    for (const TriangleMesh& m : scene->meshes())
      if (m.material == hit.material) mesh = &m;
    ASSERT_NE(mesh, nullptr);
    bool matched = false;
    ASSERT_LT(hit.primitive, mesh->triangles.size());
    for (uint32_t ti = 0; ti < mesh->triangles.size(); ++ti) {
      const glm::uvec3& t = mesh->triangles[ti];
      const vec3 &p0 = mesh->positions[t.x], &p1 = mesh->positions[t.y], &p2 = mesh->positions[t.z];
      const vec3 ng = glm::normalize(glm::cross(p1 - p0, p2 - p0));
      if (ng != hit.ng) continue;
      matched = true;
      EXPECT_EQ(hit.primitive, ti) << "the primitive index names the triangle that was hit";
      EXPECT_LT(std::abs(glm::dot(hit.p - p0, ng)), 1e-5f);
    }
    EXPECT_TRUE(matched) << "normal " << hit.ng.x << " " << hit.ng.y << " " << hit.ng.z;
    EXPECT_EQ(hit.ns, hit.ng);  // no vertex normals
    EXPECT_EQ(hit.light, mesh->light);
    (hit.material == lamp ? lampHits : floorHits)++;
  }
  EXPECT_GT(lampHits, 50);
  EXPECT_GT(floorHits, 50);
}

}  // namespace
}  // namespace paprsek
