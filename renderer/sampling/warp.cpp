#include "sampling/warp.h"

#include "core/trig.h"

namespace paprsek {

vec2 squareToUniformDisk(vec2 u) {
  const vec2 o = 2.f * u - vec2(1.f);
  if (o.x == 0.f && o.y == 0.f) return vec2(0.f);
  // theta = pi/4 (y/x), or pi/2 - pi/4 (x/y) whose cosine and sine are the sine and cosine
  // of pi/4 (x/y): either way an angle in [-pi/4, pi/4]. Selects, not branches: which case
  // applies is a coin flip.
  const bool xMajor = std::abs(o.x) > std::abs(o.y);
  const float r = selectBits(xMajor, o.x, o.y), other = selectBits(xMajor, o.y, o.x);
  const SinCos sc = sinCosQuarter((kPi / 4.f) * (other / r));
  return r * vec2(selectBits(xMajor, sc.c, sc.s), selectBits(xMajor, sc.s, sc.c));
}

vec3 squareToCosineHemisphere(vec2 u) {
  const vec2 d = squareToUniformDisk(u);
  const float z = safeSqrt(1.f - d.x * d.x - d.y * d.y);
  return vec3(d.x, d.y, z);
}

vec3 squareToUniformSphere(vec2 u) {
  const float z = 1.f - 2.f * u.x;
  const float r = safeSqrt(1.f - z * z);
  const SinCos phi = sinCosTurns(u.y);
  return vec3(r * phi.c, r * phi.s, z);
}

vec3 squareToUniformCone(vec2 u, float oneMinusCosMax) {
  // 1 - cos(theta) is uniform in [0, oneMinusCosMax]; sin^2 = (1-cos)(1+cos) = m (2 - m).
  const float m = u.x * oneMinusCosMax;
  const float cosTheta = 1.f - m;
  const float sinTheta = safeSqrt(m * (2.f - m));
  const SinCos phi = sinCosTurns(u.y);
  return vec3(sinTheta * phi.c, sinTheta * phi.s, cosTheta);
}

vec2 squareToUniformTriangle(vec2 u) {
  const float su = std::sqrt(u.x);
  return vec2(1.f - su, u.y * su);
}

}  // namespace paprsek
