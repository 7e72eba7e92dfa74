// Robust spawn points for secondary rays. A hit point reconstructed on its surface (from
// barycentrics, or projected onto a sphere) carries an absolute error bound that scales with
// the magnitudes of the coordinates it was computed from (pbrt-v4 derives such bounds,
// "Pharr, Jakob & Humphreys, Physically Based Rendering, 4th ed., sec. 6.8"). A spawned ray
// starts beyond that bound along the geometric normal, rounded away from the surface, so it
// can neither re-hit its own surface nor leak through a nearby one; tiny and far-from-origin
// geometry alike get offsets proportional to their own precision, not a fixed epsilon.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/math.h"

namespace paprsek {

/// gamma(n) = n u / (1 - n u), u = 2^-24: the bound on n rounded float operations.
inline constexpr float floatGamma(int n) {
  constexpr float u = 0x1p-24f;
  return float(n) * u / (1.f - float(n) * u);
}

/// Absolute error bound of p = b0 p0 + b1 p1 + b2 p2 (component-wise max).
inline float triangleHitError(const vec3& p0, const vec3& p1, const vec3& p2, float b0, float b1,
                              float b2) {
  const vec3 m = glm::abs(b0 * p0) + glm::abs(b1 * p1) + glm::abs(b2 * p2);
  return floatGamma(7) * maxComponent(m);
}

/// Absolute error bound of p = c + r n with n a unit vector.
inline float sphereHitError(const vec3& center, float radius) {
  return floatGamma(6) * (maxComponent(glm::abs(center)) + radius);
}

/// The next float above `v` (towards +infinity), as std::nextafter(v, INFINITY) but inline:
/// one step of the bit pattern (+infinity and NaN stay).
inline float nextFloatUp(float v) {
  if (!(v < INFINITY)) return v;  // +infinity, NaN
  if (v == 0.f) return std::numeric_limits<float>::denorm_min();
  const uint32_t bits = std::bit_cast<uint32_t>(v);
  return std::bit_cast<float>(v > 0.f ? bits + 1u : bits - 1u);
}
/// The next float below `v` (towards -infinity).
inline float nextFloatDown(float v) { return -nextFloatUp(-v); }

/// n > 0 ? nextFloatUp(v) : n < 0 ? nextFloatDown(v) : v, bit for bit, without branches
/// (the signs of a hit's normal components change from hit to hit, and the branches
/// mispredicted).
inline float stepTowardsSign(float v, float n) {
  const uint32_t vb = std::bit_cast<uint32_t>(v);
  const uint32_t nSign = std::bit_cast<uint32_t>(n) & 0x80000000u;
  const uint32_t mag = vb & 0x7fffffffu;
  // The magnitude grows when v has n's sign; +-0 takes n's sign and grows to +-denorm_min.
  const bool zero = mag == 0u;
  const bool grow = zero || (vb & 0x80000000u) == nSign;
  const uint32_t base = zero ? nSign : vb;
  const uint32_t stepped = grow ? base + 1u : base - 1u;
  // Unchanged: n zero or NaN, v NaN, or v already the infinity in n's direction.
  const bool keep = !(n > 0.f || n < 0.f) || mag > 0x7f800000u || (mag == 0x7f800000u && grow);
  return std::bit_cast<float>(keep ? vb : stepped);
}

/// p moved to the side of the unit normal `n` by a safe multiple of its error bound.
inline vec3 offsetRayOrigin(const vec3& p, const vec3& n, float error) {
  const float d = 4.f * error * (std::abs(n.x) + std::abs(n.y) + std::abs(n.z));
  const vec3 o = p + d * n;
  // Round away from the surface.
  return vec3(stepTowardsSign(o.x, n.x), stepTowardsSign(o.y, n.y), stepTowardsSign(o.z, n.z));
}

}  // namespace paprsek
