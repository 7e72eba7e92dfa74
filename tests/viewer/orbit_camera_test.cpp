// The orbit camera's maths: it starts exactly at the scene camera, orbits on a sphere around
// its target with the documented senses, pans so the target follows the cursor, dollies
// without crossing the target, frames a box so that the box is in view, and resets.
#include <gtest/gtest.h>

#include "snapshot/render_view.h"
#include "viewer/input/orbit_camera.h"

namespace paprsek::viewer {
namespace {

CameraDesc cornellCamera() {
  CameraDesc c;
  c.eye = vec3(0.f, 0.f, -1080.f);
  c.lookAt = vec3(0.f, 0.f, -1079.f);  // the file's look_at: one unit ahead
  c.up = vec3(0.f, 1.f, 0.f);
  c.vfovDeg = 39.3f;
  c.width = 320;
  c.height = 240;
  return c;
}

void expectNear(const vec3& a, const vec3& b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(OrbitCamera, StartsExactlyAtTheSceneCamera) {
  const CameraDesc c = cornellCamera();
  const OrbitCamera o(c, vec3(0.f, 0.f, 0.f));
  const CameraDesc d = o.desc();
  expectNear(d.eye, c.eye, 1e-3f);
  expectNear(glm::normalize(d.lookAt - d.eye), glm::normalize(c.lookAt - c.eye), 1e-6f);
  EXPECT_EQ(d.width, c.width);
  EXPECT_EQ(d.vfovDeg, c.vfovDeg);
  EXPECT_NEAR(o.distance(), 1080.f, 1e-3f);
}

// The reference check (snapshot/render_view.h) against the orbit camera: the scene's camera rebuilt
// by the orbit (its look_at moved to the target), a camera that went round and back, and one
// after R all count as the reference's view; the smallest orbit, pan and dolly steps do not.
TEST(OrbitCamera, TheReferenceCheckToleratesRoundingButNoMove) {
  const CameraDesc c = cornellCamera();
  const dvec3 origin(278.0, 273.0, 280.0);
  const RenderView ref = renderViewOf("f", origin, c);
  const auto differs = [&](const OrbitCamera& o) {
    return renderViewDifference(ref, renderViewOf("f", origin, o.desc()));
  };
  OrbitCamera o(c, vec3(0.f, 0.f, 0.f));
  EXPECT_EQ(differs(o), "");
  for (int i = 0; i < 10; ++i) o.orbit(37.f, -11.f);
  for (int i = 0; i < 10; ++i) o.orbit(-37.f, 11.f);
  EXPECT_EQ(differs(o), "") << "round and back";
  o.orbit(1.f, 0.f);
  EXPECT_NE(differs(o).find("camera.eye"), std::string::npos);
  o.reset();
  EXPECT_EQ(differs(o), "");
  o.pan(1.f, 0.f, 240.f);
  EXPECT_NE(differs(o), "");
  o.reset();
  o.dolly(0.1f);
  EXPECT_NE(differs(o).find("camera.eye"), std::string::npos);
}

TEST(OrbitCamera, StartsAtATiltedCameraToo) {
  CameraDesc c = cornellCamera();
  c.eye = vec3(3.f, 7.f, -2.f);
  c.lookAt = vec3(-1.f, 0.5f, 4.f);
  const OrbitCamera o(c, c.lookAt);
  expectNear(o.desc().eye, c.eye, 1e-4f);
  expectNear(o.forward(), glm::normalize(c.lookAt - c.eye), 1e-6f);
}

TEST(OrbitCamera, OrbitKeepsDistanceAndTurnsTheDocumentedWay) {
  const CameraDesc c = cornellCamera();
  OrbitCamera o(c, vec3(0.f));
  const Camera before(o.desc());
  o.orbit(40.f, 0.f);  // drag right: the eye swings to the camera's left
  const CameraDesc d = o.desc();
  EXPECT_NEAR(glm::length(d.eye - o.target()), 1080.f, 1e-2f);
  EXPECT_NEAR(d.eye.y, c.eye.y, 1e-3f) << "a horizontal drag keeps the height";
  EXPECT_LT(glm::dot(d.eye - c.eye, before.right()), -1.f);

  OrbitCamera p(c, vec3(0.f));
  p.orbit(0.f, 40.f);  // drag down: the eye rises
  EXPECT_GT(p.desc().eye.y, c.eye.y + 1.f);
  EXPECT_NEAR(glm::length(p.desc().eye - p.target()), 1080.f, 1e-2f);
}

TEST(OrbitCamera, AFullTurnComesBack) {
  const CameraDesc c = cornellCamera();
  OrbitCamera o(c, vec3(0.f));
  const float pixelsPerTurn = 2.f * kPi / OrbitCamera::kRadiansPerPixel;
  for (int i = 0; i < 10; ++i) o.orbit(pixelsPerTurn / 10.f, 0.f);
  expectNear(o.desc().eye, c.eye, 0.5f);
}

TEST(OrbitCamera, PitchStopsShortOfThePoles) {
  OrbitCamera o(cornellCamera(), vec3(0.f));
  o.orbit(0.f, 1e6f);
  EXPECT_NEAR(o.pitch(), -OrbitCamera::kMaxPitch, 1e-6f);
  const Camera cam(o.desc());
  EXPECT_TRUE(isFinite(cam.right()) && isFinite(cam.up()));
  EXPECT_NEAR(glm::length(cam.right()), 1.f, 1e-4f);
  o.orbit(0.f, -2e6f);
  EXPECT_NEAR(o.pitch(), OrbitCamera::kMaxPitch, 1e-6f);
}

// The point at the target's depth must follow the cursor: project the old target through the
// panned camera; it moved by the drag, measured in image pixels (image shown 480 px high).
TEST(OrbitCamera, PanMovesTheTargetWithTheCursor) {
  const CameraDesc c = cornellCamera();
  OrbitCamera o(c, vec3(0.f));
  const vec3 oldTarget = o.target();
  const float viewHeight = 480.f, dx = 30.f, dy = -12.f;
  o.pan(dx, dy, viewHeight);
  const Camera cam(o.desc());
  vec2 px;
  ASSERT_TRUE(cam.project(oldTarget - cam.desc().eye, px));
  const float imagePerScreen = float(c.height) / viewHeight;
  EXPECT_NEAR(px.x - 0.5f * c.width, dx * imagePerScreen, 1e-2f);
  EXPECT_NEAR(px.y - 0.5f * c.height, dy * imagePerScreen, 1e-2f);
  expectNear(o.forward(), glm::normalize(c.lookAt - c.eye), 1e-6f);
}

TEST(OrbitCamera, DollyScalesTheDistanceAndNeverCrosses) {
  OrbitCamera o(cornellCamera(), vec3(0.f));
  o.dolly(1.f);
  EXPECT_NEAR(o.distance(), 1080.f * OrbitCamera::kDollyPerStep, 1e-2f);
  o.dolly(-1.f);
  EXPECT_NEAR(o.distance(), 1080.f, 1e-2f);
  o.dolly(1e4f);
  EXPECT_GT(o.distance(), 0.f);
  EXPECT_GT(glm::dot(o.target() - o.desc().eye, o.forward()), 0.f);
}

TEST(OrbitCamera, FrameFitsTheBoxInView) {
  OrbitCamera o(cornellCamera(), vec3(0.f));
  o.orbit(123.f, -45.f);
  const vec3 lo(-5.f, 100.f, 30.f), hi(20.f, 130.f, 90.f);
  o.frame(lo, hi);
  expectNear(o.target(), 0.5f * (lo + hi), 1e-4f);
  const Camera cam(o.desc());
  for (int i = 0; i < 8; ++i) {
    const vec3 corner((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
    vec2 px;
    ASSERT_TRUE(cam.project(corner - cam.desc().eye, px));
    EXPECT_GE(px.x, 0.f);
    EXPECT_LE(px.x, float(cam.width()));
    EXPECT_GE(px.y, 0.f);
    EXPECT_LE(px.y, float(cam.height()));
  }
}

TEST(OrbitCamera, ResetRestoresTheStart) {
  const CameraDesc c = cornellCamera();
  OrbitCamera o(c, vec3(0.f));
  const CameraDesc start = o.desc();
  o.orbit(50.f, 20.f);
  o.pan(5.f, 5.f, 300.f);
  o.dolly(3.f);
  o.reset();
  EXPECT_EQ(o.desc(), start);
}

TEST(OrbitCamera, TargetIsOnTheViewAxisNearTheBoundsCentre) {
  const CameraDesc c = cornellCamera();
  const vec3 t = orbitTarget(c, vec3(-280.f, -270.f, -280.f), vec3(280.f, 270.f, 280.f));
  expectNear(t, vec3(0.f, 0.f, 0.f), 1e-3f);
  // Centre behind the eye: one bounds radius ahead instead.
  const vec3 behind = orbitTarget(c, vec3(-1.f, -1.f, -2001.f), vec3(1.f, 1.f, -1999.f));
  EXPECT_GT(behind.z, c.eye.z);
}

}  // namespace
}  // namespace paprsek::viewer
