// Warps from the unit square to directions and points, each with its density. Every routine
// here has a chi-square test in tests/sampling_test.cpp.
#pragma once

#include "core/math.h"
#include "core/trig.h"

namespace paprsek {

/// Concentric map of the square onto the unit disk (Shirley & Chiu 1997).
inline vec2 squareToUniformDisk(vec2 u) {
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

/// Cosine-weighted hemisphere around +z (Malley's method); pdf = cos(theta) / pi.
inline vec3 squareToCosineHemisphere(vec2 u) {
  const vec2 d = squareToUniformDisk(u);
  const float z = safeSqrt(1.f - d.x * d.x - d.y * d.y);
  return vec3(d.x, d.y, z);
}
inline float cosineHemispherePdf(const vec3& w) { return w.z > 0.f ? w.z * kInvPi : 0.f; }

/// Uniform sphere; pdf = 1 / (4 pi).
vec3 squareToUniformSphere(vec2 u);

/// Uniform cone around +z given 1 - cos(theta_max) (passed directly so tiny cones keep their
/// precision); pdf = 1 / (2 pi (1 - cos theta_max)).
vec3 squareToUniformCone(vec2 u, float oneMinusCosMax);
inline float uniformConePdf(float oneMinusCosMax) { return kInv2Pi / oneMinusCosMax; }

/// Uniform barycentrics (b1, b2) on a triangle by the square-root parameterisation (Turk 1990);
/// the point is (1-b1-b2) v0 + b1 v1 + b2 v2.
vec2 squareToUniformTriangle(vec2 u);

}  // namespace paprsek
