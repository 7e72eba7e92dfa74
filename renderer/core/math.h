// Small vector helpers on top of GLM: orthonormal frames, luminance, safe square roots.
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>

namespace paprsek {

using glm::dvec3;
using glm::vec2;
using glm::vec3;

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 0.31830988618379067154f;
inline constexpr float kInv2Pi = 0.15915494309189533577f;
inline constexpr float kInv4Pi = 0.07957747154594766788f;

/// Rec.709 luminance of linear RGB.
inline float luminance(const vec3& c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }
inline float maxComponent(const vec3& c) { return std::max(c.x, std::max(c.y, c.z)); }
inline bool isBlack(const vec3& c) { return c.x == 0.f && c.y == 0.f && c.z == 0.f; }
inline bool isFinite(const vec3& c) {
  return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z);
}
/// a / b per component, 0 where b is not positive.
inline vec3 divideWherePositive(const vec3& a, const vec3& b) {
  return vec3(b.x > 0.f ? a.x / b.x : 0.f, b.y > 0.f ? a.y / b.y : 0.f,
              b.z > 0.f ? a.z / b.z : 0.f);
}
inline float safeSqrt(float x) { return std::sqrt(std::max(0.f, x)); }
inline float sqr(float x) { return x * x; }

/// Orthonormal frame with z along a unit normal (Duff et al. 2017, "Building an Orthonormal
/// Basis, Revisited"): branchless and valid for every unit normal.
struct Frame {
  vec3 s, t, n;
  Frame() : s(1, 0, 0), t(0, 1, 0), n(0, 0, 1) {}
  explicit Frame(const vec3& normal) : n(normal) {
    const float sign = std::copysign(1.f, n.z);
    const float a = -1.f / (sign + n.z);
    const float b = n.x * n.y * a;
    s = vec3(1.f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    t = vec3(b, sign + n.y * n.y * a, -n.y);
  }
  vec3 toLocal(const vec3& v) const { return vec3(glm::dot(v, s), glm::dot(v, t), glm::dot(v, n)); }
  vec3 toWorld(const vec3& v) const { return s * v.x + t * v.y + n * v.z; }
};

// Local shading-frame trigonometry (z is the normal).
inline float cosTheta(const vec3& w) { return w.z; }
inline float absCosTheta(const vec3& w) { return std::abs(w.z); }
inline float sin2Theta(const vec3& w) { return std::max(0.f, w.x * w.x + w.y * w.y); }
inline float tan2Theta(const vec3& w) { return sin2Theta(w) / (w.z * w.z); }

inline vec3 reflectLocal(const vec3& w) { return vec3(-w.x, -w.y, w.z); }

}  // namespace paprsek
