// Warps from the unit square to directions and points, each with its density. Every routine
// here has a chi-square test in tests/sampling_test.cpp.
#pragma once

#include "core/math.h"

namespace paprsek {

/// Concentric map of the square onto the unit disk (Shirley & Chiu 1997).
vec2 squareToUniformDisk(vec2 u);

/// Cosine-weighted hemisphere around +z (Malley's method); pdf = cos(theta) / pi.
vec3 squareToCosineHemisphere(vec2 u);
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
