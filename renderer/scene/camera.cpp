#include "scene/camera.h"

namespace paprsek {

Camera::Camera(const CameraDesc& desc) : desc_(desc) {
  forward_ = glm::normalize(desc.lookAt - desc.eye);
  right_ = glm::normalize(glm::cross(forward_, desc.up));
  up_ = glm::cross(right_, forward_);
  tanHalfY_ = std::tan(0.5f * glm::radians(desc.vfovDeg));
  tanHalfX_ = tanHalfY_ * float(desc.width) / float(desc.height);
  invW_ = 1.f / float(desc.width);
  invH_ = 1.f / float(desc.height);
}

bool Camera::project(const vec3& dir, vec2& pixel) const {
  const float z = glm::dot(dir, forward_);
  if (z <= 0.f) return false;
  const float sx = glm::dot(dir, right_) / z / tanHalfX_;
  const float sy = glm::dot(dir, up_) / z / tanHalfY_;
  pixel = vec2((sx + 1.f) * 0.5f * float(desc_.width), (1.f - sy) * 0.5f * float(desc_.height));
  return true;
}

}  // namespace paprsek
