// The scattering of one material at one shading point, in the local shading frame (z = shading
// normal, oriented towards wo: every surface is two-sided). `wo` points to the viewer, `wi` to
// the light, both away from the surface; wi.z < 0 is transmission (only a BSDF that
// hasTransmission() gives it a nonzero value). `eval` returns f (no cosine); `pdf` is per solid
// angle; `sample` returns the weight f |cos wi| / pdf. A delta lobe (mirror, smooth glass) has
// eval = pdf = 0 and a sample flagged `delta`, so it is never MIS-weighted as if it had a
// density. The camera path carries radiance: a transmission's f includes the 1 / eta^2 of
// radiance crossing into another medium (pbrt-v4's TransportMode::Radiance).
//
// Lambert, Ggx and Mirror are inline here (the path tracer calls eval, pdf and sample per
// vertex, and the Lambertian cases are a few operations each); glTF's metallic-roughness model
// (MaterialType::MetallicRoughness) is in materials/pbr.cpp, behind namespace pbr below.
#pragma once

#include <optional>

#include "core/math.h"
#include "materials/ggx.h"
#include "materials/material_desc.h"
#include "sampling/warp.h"

namespace paprsek {

struct BsdfSample {
  vec3 wi;      ///< local
  vec3 weight;  ///< f |cos wi| / pdf (for a delta lobe: the lobe's value over its probability)
  /// solid angle (for a delta lobe: not a density but the probability that sample() chose
  /// that lobe; 1 for the mirror)
  float pdf;
  bool delta;
};

/// A BSDF's parameters at one shading point: the material's, with its textures applied.
struct BsdfParams {
  MaterialType type = MaterialType::Lambert;
  vec3 albedo{0.f};    ///< Lambert
  vec3 specular{0.f};  ///< Ggx / Mirror tint
  float alpha = 0.f;   ///< Ggx
  // MetallicRoughness (MaterialDesc's fields of the same names; clamped where they are used)
  vec3 baseColor{1.f};
  float metallic = 0.f, roughness = 1.f, transmission = 0.f, ior = 1.5f, specularFactor = 1.f;
  vec3 specularColor{1.f};
  /// IOR beyond the surface over IOR on wo's side: front hit ior, back hit 1/ior. The
  /// metallic-roughness BSDF reads the refraction and F0 = ((eta - 1) / (eta + 1))^2 from it
  /// (the same F0 on both sides), not from `ior`.
  float eta = 1.5f;
  /// The material's factors, untextured; `front`: wo on the side the normal points to.
  static BsdfParams of(const MaterialDesc& m, bool front = true);
};

/// glTF 2.0 metallic-roughness (materials/pbr.cpp); p.type == MetallicRoughness.
namespace pbr {
vec3 eval(const BsdfParams& p, const vec3& wo, const vec3& wi);
float pdf(const BsdfParams& p, const vec3& wo, const vec3& wi);
std::optional<BsdfSample> sample(const BsdfParams& p, const vec3& wo, vec2 u, float uc);
/// Without a lobe number: the lobe is chosen by u.x, which is then rescaled onto [0, 1) for
/// the lobe's own sampling (unbiased; the lobe's first dimension keeps fewer bits).
std::optional<BsdfSample> sample(const BsdfParams& p, const vec3& wo, vec2 u);
vec3 albedo(const BsdfParams& p, const vec3& wo);
bool needsLobeNumber(const BsdfParams& p);
bool hasTransmission(const BsdfParams& p);
float treeLobeAlpha(const BsdfParams& p);
bool isDelta(const BsdfParams& p);
bool isGlossy(const BsdfParams& p);
bool isBlack(const BsdfParams& p);
/// Below this GGX alpha the specular reflection and refraction are delta lobes.
inline constexpr float kSmoothAlpha = 1e-4f;
}  // namespace pbr

class Bsdf {
 public:
  Bsdf(const MaterialDesc& m) : p_(BsdfParams::of(m)) {}
  Bsdf(const BsdfParams& p) : p_(p) {}

  const BsdfParams& params() const { return p_; }

  vec3 eval(const vec3& wo, const vec3& wi) const;
  /// Solid angle density of sample()'s non-delta outcomes, lobe choice included.
  float pdf(const vec3& wo, const vec3& wi) const;
  std::optional<BsdfSample> sample(const vec3& wo, vec2 u) const;
  /// uc in [0, 1) chooses the lobe where there is more than one (needsLobeNumber()).
  std::optional<BsdfSample> sample(const vec3& wo, vec2 u, float uc) const;
  /// sample() uses uc: more than one lobe.
  bool needsLobeNumber() const {
    return p_.type == MaterialType::MetallicRoughness && pbr::needsLobeNumber(p_);
  }
  /// wi may lie below the surface (wi.z < 0).
  bool hasTransmission() const {
    return p_.type == MaterialType::MetallicRoughness && pbr::hasTransmission(p_);
  }
  /// GGX alpha for the light tree's lobe bound (ReceiverLobe::ggx), 0: the cosine receiver.
  float treeLobeAlpha() const;

  /// Directional reflectance rho(wo), the estimate the roulette survives with: positive
  /// wherever f can be nonzero, at most 1.
  vec3 albedo(const vec3& wo) const;

  /// Every lobe is a delta lobe.
  bool isDelta() const;
  /// Glossy or specular (for the `heuristic` light selection): anything but a pure Lambertian.
  bool isGlossy() const;
  /// Reflects and transmits nothing (a pure emitter): the path ends here.
  bool isBlack() const;

 private:
  BsdfParams p_;
};

inline BsdfParams BsdfParams::of(const MaterialDesc& m, bool front) {
  BsdfParams p;
  p.type = m.type;
  p.albedo = m.albedo;
  p.specular = m.specular;
  p.alpha = m.alpha;
  p.baseColor = m.baseColor;
  p.metallic = m.metallic;
  p.roughness = m.roughness;
  p.transmission = m.transmission;
  p.ior = m.ior;
  p.specularFactor = m.specularFactor;
  p.specularColor = m.specularColor;
  // ior 0 (KHR_materials_specular's specular-glossiness conversion: F0 = 1) stays 0 on both
  // sides rather than becoming infinite.
  p.eta = front || !(m.ior > 0.f) ? m.ior : 1.f / m.ior;
  return p;
}

// Inline: the path tracer calls these four times per vertex, and the Lambertian cases are a
// few operations each.
inline bool Bsdf::isBlack() const {
  switch (p_.type) {
    case MaterialType::Lambert:
      return paprsek::isBlack(p_.albedo);
    case MaterialType::MetallicRoughness:
      return pbr::isBlack(p_);
    default:
      return paprsek::isBlack(p_.specular);
  }
}

inline bool Bsdf::isDelta() const {
  return p_.type == MaterialType::Mirror ||
         (p_.type == MaterialType::MetallicRoughness && pbr::isDelta(p_));
}

inline bool Bsdf::isGlossy() const {
  return p_.type != MaterialType::Lambert &&
         (p_.type != MaterialType::MetallicRoughness || pbr::isGlossy(p_));
}

inline float Bsdf::treeLobeAlpha() const {
  switch (p_.type) {
    case MaterialType::Ggx:
      return p_.alpha;
    case MaterialType::MetallicRoughness:
      return pbr::treeLobeAlpha(p_);
    default:
      return 0.f;
  }
}

inline vec3 Bsdf::eval(const vec3& wo, const vec3& wi) const {
  if (p_.type == MaterialType::MetallicRoughness) return pbr::eval(p_, wo, wi);
  if (wo.z <= 0.f || wi.z <= 0.f) return vec3(0.f);
  switch (p_.type) {
    case MaterialType::Lambert:
      return p_.albedo * kInvPi;
    case MaterialType::Ggx: {
      const vec3 h = glm::normalize(wo + wi);
      const float a = p_.alpha;
      return p_.specular * (ggx::D(h, a) * ggx::G1(wi, a) * ggx::G1(wo, a) / (4.f * wi.z * wo.z));
    }
    default:
      return vec3(0.f);
  }
}

inline float Bsdf::pdf(const vec3& wo, const vec3& wi) const {
  if (p_.type == MaterialType::MetallicRoughness) return pbr::pdf(p_, wo, wi);
  if (wo.z <= 0.f || wi.z <= 0.f) return 0.f;
  switch (p_.type) {
    case MaterialType::Lambert:
      return wi.z * kInvPi;
    case MaterialType::Ggx: {
      // Visible-normal density D_wo(h) / (4 wo.h) = G1(wo) D(h) / (4 wo.z).
      const vec3 h = glm::normalize(wo + wi);
      return ggx::G1(wo, p_.alpha) * ggx::D(h, p_.alpha) / (4.f * wo.z);
    }
    default:
      return 0.f;
  }
}

inline std::optional<BsdfSample> Bsdf::sample(const vec3& wo, vec2 u) const {
  if (p_.type == MaterialType::MetallicRoughness) return pbr::sample(p_, wo, u);
  if (wo.z <= 0.f) return std::nullopt;
  switch (p_.type) {
    case MaterialType::Lambert: {
      const vec3 wi = squareToCosineHemisphere(u);
      if (wi.z <= 0.f) return std::nullopt;
      return BsdfSample{wi, p_.albedo, wi.z * kInvPi, false};
    }
    case MaterialType::Ggx: {
      const float a = p_.alpha;
      const vec3 h = ggx::sampleVisibleNormal(wo, a, u);
      const vec3 wi = 2.f * glm::dot(wo, h) * h - wo;
      if (wi.z <= 0.f) return std::nullopt;
      const float pdf = ggx::G1(wo, a) * ggx::D(h, a) / (4.f * wo.z);
      if (!(pdf > 0.f)) return std::nullopt;
      // f cos / pdf = C G1(wi): D and G1(wo) cancel exactly.
      return BsdfSample{wi, p_.specular * ggx::G1(wi, a), pdf, false};
    }
    case MaterialType::Mirror:
      return BsdfSample{reflectLocal(wo), p_.specular, 1.f, true};
    default:
      return std::nullopt;
  }
}

inline std::optional<BsdfSample> Bsdf::sample(const vec3& wo, vec2 u, float uc) const {
  if (p_.type == MaterialType::MetallicRoughness) return pbr::sample(p_, wo, u, uc);
  return sample(wo, u);  // one lobe: uc unused
}

inline vec3 Bsdf::albedo(const vec3& wo) const {
  switch (p_.type) {
    case MaterialType::Lambert:
      return p_.albedo;
    case MaterialType::Ggx:
      return p_.specular * ggx::albedo(p_.alpha, wo.z);
    case MaterialType::Mirror:
      return p_.specular;
    case MaterialType::MetallicRoughness:
      return pbr::albedo(p_, wo);
  }
  return vec3(0.f);
}

}  // namespace paprsek
