// The scattering of one material at one shading point, in the local shading frame (z = shading
// normal, oriented towards wo: every surface is two-sided). `wo` points to the viewer, `wi` to
// the light, both away from the surface. `eval` returns f (no cosine); `pdf` is per solid angle;
// `sample` returns the weight f |cos wi| / pdf. A delta lobe (mirror) has eval = pdf = 0 and a
// sample flagged `delta`, so it is never MIS-weighted as if it had a density.
#pragma once

#include <optional>

#include "core/math.h"
#include "materials/ggx.h"
#include "materials/material_desc.h"
#include "sampling/warp.h"

namespace paprsek {

struct BsdfSample {
  vec3 wi;      ///< local
  vec3 weight;  ///< f |cos wi| / pdf (for a delta lobe: the lobe's tint)
  float pdf;    ///< solid angle (for a delta lobe: 1, not a density)
  bool delta;
};

/// TEMPORARY (integration branch): the BSDF helper's full version replaces this.
struct BsdfParams {
  MaterialType type = MaterialType::Lambert;
  vec3 albedo{0.f};
  vec3 specular{0.f};
  float alpha = 0.f;
  vec3 baseColor{1.f};
  float metallic = 0.f, roughness = 1.f, transmission = 0.f, ior = 1.5f, specularFactor = 1.f;
  vec3 specularColor{1.f};
  float eta = 1.5f;
  static BsdfParams of(const MaterialDesc& m, bool front = true) {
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
    p.eta = front ? m.ior : 1.f / m.ior;
    if (m.type == MaterialType::MetallicRoughness) {
      p.type = MaterialType::Lambert;
      p.albedo = m.baseColor * (1.f - m.metallic);
    }
    return p;
  }
};

class Bsdf {
 public:
  Bsdf(const MaterialDesc& m) : p_(BsdfParams::of(m)), m_(&p_) {}
  Bsdf(const BsdfParams& p) : p_(p), m_(&p_) {}
  Bsdf(const Bsdf& o) : p_(o.p_), m_(&p_) {}
  std::optional<BsdfSample> sample(const vec3& wo, vec2 u, float) const { return sample(wo, u); }
  bool needsLobeNumber() const { return false; }
  bool hasTransmission() const { return false; }
  float treeLobeAlpha() const { return m_->type == MaterialType::Ggx ? m_->alpha : 0.f; }

  vec3 eval(const vec3& wo, const vec3& wi) const;
  float pdf(const vec3& wo, const vec3& wi) const;
  std::optional<BsdfSample> sample(const vec3& wo, vec2 u) const;

  /// Directional reflectance rho(wo): the fraction of light from wo that is reflected at all.
  vec3 albedo(const vec3& wo) const;

  bool isDelta() const { return m_->type == MaterialType::Mirror; }
  /// Glossy or specular (for the `heuristic` light selection): anything but Lambert.
  bool isGlossy() const { return m_->type != MaterialType::Lambert; }
  /// Reflects nothing (a pure emitter): the path ends here.
  bool isBlack() const;

 private:
  BsdfParams p_;
  const BsdfParams* m_;
};

// Inline: the path tracer calls these four times per vertex, and the Lambertian cases are a
// few operations each.
inline bool Bsdf::isBlack() const {
  return m_->type == MaterialType::Lambert ? paprsek::isBlack(m_->albedo)
                                           : paprsek::isBlack(m_->specular);
}

inline vec3 Bsdf::eval(const vec3& wo, const vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return vec3(0.f);
  switch (m_->type) {
    case MaterialType::Lambert:
      return m_->albedo * kInvPi;
    case MaterialType::Ggx: {
      const vec3 h = glm::normalize(wo + wi);
      const float a = m_->alpha;
      return m_->specular * (ggx::D(h, a) * ggx::G1(wi, a) * ggx::G1(wo, a) / (4.f * wi.z * wo.z));
    }
    case MaterialType::Mirror:
      return vec3(0.f);
  }
  return vec3(0.f);
}

inline float Bsdf::pdf(const vec3& wo, const vec3& wi) const {
  if (wo.z <= 0.f || wi.z <= 0.f) return 0.f;
  switch (m_->type) {
    case MaterialType::Lambert:
      return wi.z * kInvPi;
    case MaterialType::Ggx: {
      // Visible-normal density D_wo(h) / (4 wo.h) = G1(wo) D(h) / (4 wo.z).
      const vec3 h = glm::normalize(wo + wi);
      return ggx::G1(wo, m_->alpha) * ggx::D(h, m_->alpha) / (4.f * wo.z);
    }
    case MaterialType::Mirror:
      return 0.f;
  }
  return 0.f;
}

inline std::optional<BsdfSample> Bsdf::sample(const vec3& wo, vec2 u) const {
  if (wo.z <= 0.f) return std::nullopt;
  switch (m_->type) {
    case MaterialType::Lambert: {
      const vec3 wi = squareToCosineHemisphere(u);
      if (wi.z <= 0.f) return std::nullopt;
      return BsdfSample{wi, m_->albedo, wi.z * kInvPi, false};
    }
    case MaterialType::Ggx: {
      const float a = m_->alpha;
      const vec3 h = ggx::sampleVisibleNormal(wo, a, u);
      const vec3 wi = 2.f * glm::dot(wo, h) * h - wo;
      if (wi.z <= 0.f) return std::nullopt;
      const float pdf = ggx::G1(wo, a) * ggx::D(h, a) / (4.f * wo.z);
      if (!(pdf > 0.f)) return std::nullopt;
      // f cos / pdf = C G1(wi): D and G1(wo) cancel exactly.
      return BsdfSample{wi, m_->specular * ggx::G1(wi, a), pdf, false};
    }
    case MaterialType::Mirror:
      return BsdfSample{reflectLocal(wo), m_->specular, 1.f, true};
  }
  return std::nullopt;
}

inline vec3 Bsdf::albedo(const vec3& wo) const {
  switch (m_->type) {
    case MaterialType::Lambert:
      return m_->albedo;
    case MaterialType::Ggx:
      return m_->specular * ggx::albedo(m_->alpha, wo.z);
    case MaterialType::Mirror:
      return m_->specular;
  }
  return vec3(0.f);
}

}  // namespace paprsek
