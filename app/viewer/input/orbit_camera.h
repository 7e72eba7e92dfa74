// The viewer's orbit camera: the eye moves on a sphere around a target point. Orbiting turns it
// about the scene's up vector (yaw) and towards it (pitch, clamped short of the poles); panning
// moves target and eye together in the view plane so the point at the target's depth follows
// the cursor; dollying scales the distance exponentially, so it never crosses the target.
// Pure maths (no window, no GL): unit-tested in tests/viewer/orbit_camera_test.cpp.
#pragma once

#include "scene/camera.h"

namespace paprsek::viewer {

class OrbitCamera {
 public:
  static constexpr float kRadiansPerPixel = 0.006f;
  static constexpr float kDollyPerStep = 0.9f;     ///< distance factor per wheel step inwards
  static constexpr float kMaxPitch = 1.55334303f;  ///< 89 degrees

  OrbitCamera() = default;
  /// Starts exactly at `start` (its field of view and resolution are kept), orbiting `target`,
  /// a point in front of the eye.
  OrbitCamera(const CameraDesc& start, const vec3& target);

  /// A drag of (dx, dy) screen pixels (y down): dragging right turns the scene to the right
  /// (the eye goes left), dragging down tilts its top towards the viewer (the eye goes up).
  void orbit(float dxPixels, float dyPixels);
  /// A drag of (dx, dy) screen pixels over an image shown `viewHeightPixels` high on screen.
  void pan(float dxPixels, float dyPixels, float viewHeightPixels);
  /// Wheel steps; positive moves towards the target.
  void dolly(float steps);
  /// Looks at the centre of the box from the current direction, just far enough away that its
  /// bounding sphere fits the view.
  void frame(const vec3& boundsMin, const vec3& boundsMax);
  /// Back to the starting camera.
  void reset();

  CameraDesc desc() const;
  vec3 target() const { return target_; }
  float distance() const { return distance_; }
  float yaw() const { return yaw_; }
  float pitch() const { return pitch_; }
  vec3 forward() const;

 private:
  CameraDesc start_;
  vec3 startTarget_{0.f};
  vec3 up_{0.f, 1.f, 0.f}, e1_{1.f, 0.f, 0.f}, e2_{0.f, 0.f, 1.f};  // world frame
  vec3 target_{0.f};
  float distance_ = 1.f, yaw_ = 0.f, pitch_ = 0.f;
};

/// A good orbit target for a scene camera: the point on its view axis nearest to the centre of
/// the scene's bounds (for the Cornell box: the middle of the box, not its back wall); when that
/// centre is behind the eye, a point one bounds radius ahead.
vec3 orbitTarget(const CameraDesc& camera, const vec3& boundsMin, const vec3& boundsMax);

}  // namespace paprsek::viewer
