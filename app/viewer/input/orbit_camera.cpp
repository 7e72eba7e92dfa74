#include "viewer/input/orbit_camera.h"

namespace paprsek::viewer {

OrbitCamera::OrbitCamera(const CameraDesc& start, const vec3& target)
    : start_(start), startTarget_(target) {
  up_ = glm::normalize(start.up);
  reset();
}

void OrbitCamera::reset() {
  target_ = startTarget_;
  const vec3 toTarget = target_ - start_.eye;
  distance_ = std::max(glm::length(toTarget), 1e-6f);
  const vec3 f = toTarget / distance_;
  // Horizontal axes: e1 along the view direction's horizontal part, e2 = up x e1 completes a
  // right-handed frame (yaw grows from e1 towards e2).
  vec3 h = f - glm::dot(f, up_) * up_;
  if (glm::length(h) < 1e-6f) h = Frame(up_).s;  // looking straight along up
  e1_ = glm::normalize(h);
  e2_ = glm::cross(up_, e1_);
  yaw_ = 0.f;
  pitch_ = std::asin(std::clamp(glm::dot(f, up_), -1.f, 1.f));
}

vec3 OrbitCamera::forward() const {
  const float c = std::cos(pitch_);
  return c * (std::cos(yaw_) * e1_ + std::sin(yaw_) * e2_) + std::sin(pitch_) * up_;
}

CameraDesc OrbitCamera::desc() const {
  CameraDesc d = start_;
  d.lookAt = target_;
  d.eye = target_ - distance_ * forward();
  d.up = up_;
  return d;
}

void OrbitCamera::orbit(float dxPixels, float dyPixels) {
  // Yaw grows from e1 towards e2 = up x e1, i.e. to the left of the view: a positive yaw turns
  // the view left, so the eye swings right. Dragging right must swing the eye left.
  yaw_ -= dxPixels * kRadiansPerPixel;
  yaw_ = std::remainder(yaw_, 2.f * kPi);
  // Dragging down (dy > 0) raises the eye, i.e. lowers the view direction's pitch.
  pitch_ = std::clamp(pitch_ - dyPixels * kRadiansPerPixel, -kMaxPitch, kMaxPitch);
}

void OrbitCamera::pan(float dxPixels, float dyPixels, float viewHeightPixels) {
  const Camera cam(desc());
  const float worldPerPixel = 2.f * distance_ * std::tan(0.5f * glm::radians(start_.vfovDeg)) /
                              std::max(viewHeightPixels, 1.f);
  // The scene follows the cursor: the camera moves the opposite way (screen y is down).
  target_ += worldPerPixel * (-dxPixels * cam.right() + dyPixels * cam.up());
}

void OrbitCamera::dolly(float steps) {
  distance_ = std::clamp(distance_ * std::pow(kDollyPerStep, steps), 1e-4f, 1e7f);
}

void OrbitCamera::frame(const vec3& boundsMin, const vec3& boundsMax) {
  target_ = 0.5f * (boundsMin + boundsMax);
  const float radius = std::max(0.5f * glm::length(boundsMax - boundsMin), 1e-4f);
  const float tanHalfY = std::tan(0.5f * glm::radians(start_.vfovDeg));
  const float tanHalfX = tanHalfY * float(start_.width) / float(std::max(start_.height, 1));
  const float halfFov = std::atan(std::min(tanHalfX, tanHalfY));
  distance_ = radius / std::sin(halfFov);
}

vec3 orbitTarget(const CameraDesc& camera, const vec3& boundsMin, const vec3& boundsMax) {
  const vec3 centre = 0.5f * (boundsMin + boundsMax);
  const float radius = std::max(0.5f * glm::length(boundsMax - boundsMin), 1e-3f);
  const vec3 f = glm::normalize(camera.lookAt - camera.eye);
  const float t = glm::dot(centre - camera.eye, f);
  return camera.eye + f * (t > 1e-3f * radius ? t : radius);
}

}  // namespace paprsek::viewer
