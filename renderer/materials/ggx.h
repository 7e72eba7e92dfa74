// The GGX (Trowbridge-Reitz) microfacet pieces the glossy material needs, in the local shading
// frame: the isotropic normal distribution D, the separable Smith masking G1, and sampling of
// the distribution of visible normals (Heitz 2018, "Sampling the GGX Distribution of Visible
// Normals", JCGT 7(4)). Every formula is written in terms of x^2 + y^2 rather than 1 - z^2, so
// it keeps its precision for alpha down to 1e-4 and directions near the normal.
#pragma once

#include "core/math.h"

namespace paprsek::ggx {

/// D(h) = alpha^2 / (pi (alpha^2 cos^2 + sin^2)^2) for a unit half vector h (h.z > 0).
inline float D(const vec3& h, float alpha) {
  if (h.z <= 0.f) return 0.f;
  const float a2 = alpha * alpha;
  const float denom = a2 * h.z * h.z + h.x * h.x + h.y * h.y;
  return a2 / (kPi * denom * denom);
}

/// Smith G1(w) = 2 / (1 + sqrt(1 + alpha^2 tan^2 theta)).
inline float G1(const vec3& w, float alpha) {
  if (w.z == 0.f) return 0.f;
  const float a2t2 = alpha * alpha * (w.x * w.x + w.y * w.y) / (w.z * w.z);
  return 2.f / (1.f + std::sqrt(1.f + a2t2));
}

/// A microfacet normal distributed as D_wo(h) = G1(wo) max(0, wo.h) D(h) / wo.z (wo.z > 0).
vec3 sampleVisibleNormal(const vec3& wo, float alpha, vec2 u);

/// Directional albedo E(alpha, cos theta_o) = integral of D G1(wi) G1(wo) / (4 cos_o) over wi
/// for a white specular colour: the reflectance rho that `rr-albedo` survives with. Tabulated
/// once (32 x 32, bilinear).
float albedo(float alpha, float cosThetaO);

}  // namespace paprsek::ggx
