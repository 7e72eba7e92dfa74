#include "sampling/warp.h"

namespace paprsek {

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
