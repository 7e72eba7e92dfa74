// Pinhole camera: eye, look-at point, up vector and vertical field of view. Pixel (0,0) is the
// top-left of the image; a pixel position (x, y) in [0,w) x [0,h) maps to one primary ray.
#pragma once

#include "core/math.h"

namespace paprsek {

struct CameraDesc {
  vec3 eye{0.f, 0.f, 0.f};
  vec3 lookAt{0.f, 0.f, -1.f};
  vec3 up{0.f, 1.f, 0.f};
  float vfovDeg = 40.f;
  int width = 512;
  int height = 512;
  bool operator==(const CameraDesc&) const = default;
};

struct Ray {
  vec3 o;
  vec3 d;  // unit length
};

class Camera {
 public:
  Camera() : Camera(CameraDesc{}) {}
  explicit Camera(const CameraDesc& desc);

  const CameraDesc& desc() const { return desc_; }
  int width() const { return desc_.width; }
  int height() const { return desc_.height; }

  /// Primary ray through the continuous image position (x, y), y down.
  Ray generateRay(float x, float y) const {
    const float sx = (2.f * x * invW_ - 1.f) * tanHalfX_;
    const float sy = (1.f - 2.f * y * invH_) * tanHalfY_;
    return Ray{desc_.eye, glm::normalize(forward_ + sx * right_ + sy * up_)};
  }

  /// Continuous image position of a direction from the eye, or false if it is behind.
  bool project(const vec3& dir, vec2& pixel) const;

  vec3 forward() const { return forward_; }
  vec3 right() const { return right_; }
  vec3 up() const { return up_; }

 private:
  CameraDesc desc_;
  vec3 forward_, right_, up_;
  float tanHalfX_, tanHalfY_, invW_, invH_;
};

}  // namespace paprsek
