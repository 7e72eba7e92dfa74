// glTF 2.0's metallic-roughness BSDF (the specification's appendix B), with
// KHR_materials_specular, KHR_materials_ior and KHR_materials_transmission:
//
//   material   = mix(dielectric, metal, metallic)
//   metal      = specular_brdf(alpha) * (baseColor + (1 - baseColor) (1 - |v.h|)^5)
//   dielectric = s Fd * specular_brdf(alpha) + (1 - s max(Fd)) * mix(diffuse, btdf, transmission)
//   Fd         = f0 + (1 - f0) (1 - |v.h|)^5,  f0 = min(((eta - 1) / (eta + 1))^2 specularColor, 1)
//   diffuse    = baseColor / pi,  specular_brdf = D G1(wi) G1(wo) / (4 |n.wi| |n.wo|)
//
// s = specularFactor (the layer's weight, and its F90), alpha = roughness^2, GGX D and
// separable Smith G1 (materials/ggx.h); h = normalize(wo + wi) for every reflected pair,
// including the diffuse one's weight, as the specification writes it. (The specification notes
// that this coupling of diffuse and specular does not conserve energy: at grazing angles the
// opaque dielectric reflects a little more than it receives. tests/pbr_bsdf_test.cpp measures
// how much.)
//
// The btdf is a rough dielectric (Walter et al. 2007, "Microfacet Models for Refraction through
// Rough Surfaces"), tinted by baseColor: with eta = IOR beyond over IOR on wo's side and the
// generalised half vector h = +-normalize(eta wi + wo) (h.z > 0),
//   btdf = |wi.h| |wo.h| D G1(wi) G1(wo) / (|wi.z| |wo.z| (wo.h + eta wi.h)^2),
// which is Walter's radiance BTDF (pbrt-v4's TransportMode::Radiance): its 1 / eta^2 radiance
// scaling is already in it (for a smooth surface it integrates to T / eta^2), and it obeys
// f(wo, wi) / n_o^2 = f(wi, wo) / n_i^2 (n_o, n_i: the IORs on wo's and on wi's side).
//
// Fresnel of the transmissive part. On a front hit (eta >= 1) the transmissive part reflects
// with s Fd and transmits with (1 - s max(Fd)), Fd at |wo.h|: the specification's formula, and
// per microfacet the reflected and transmitted shares sum to at most 1. Seen from inside
// (eta < 1) Schlick's approximation must be evaluated at the cosine on the outside (the
// rarer medium's), cos_t by Snell's law, and is 1 (times s) under total internal reflection:
// the same F for a pair of directions from either side, which the reciprocity of the BTDF
// needs. The opaque part of the dielectric (weight 1 - transmission) uses Fd at |wo.h| on both
// sides: an opaque two-sided surface looks the same from its back. (Schlick with f0 from eta,
// not the exact dielectric Fresnel: the specification's choice, and F0 is the same from both
// sides.)
//
// Lobes, chosen by uc with probabilities from wo alone (estimated weights): the specular
// reflection (GGX visible-normal sampling; metal and dielectric layer together), the diffuse
// (cosine hemisphere) and the transmission (visible normals, refracted). A sample's weight is
// f cos / pdf over every non-delta lobe (one-sample MIS over the lobes, the balance heuristic),
// and pdf() is that density exactly. For alpha < kSmoothAlpha the reflection and the refraction
// are delta lobes (weight = the lobe's value / its probability), as is the refraction when
// |eta - 1| < kPassThroughEta (light goes straight through, wi = -wo, whatever the roughness).
#include <algorithm>

#include "materials/bsdf.h"

namespace paprsek::pbr {

namespace {

/// Below this |eta - 1| the refraction does not bend light: a delta lobe wi = -wo.
constexpr float kPassThroughEta = 1e-3f;

float avg(const vec3& c) { return (c.x + c.y + c.z) * (1.f / 3.f); }

/// (1 - c)^5, c clamped to [0, 1].
float schlickWeight(float c) {
  const float a = 1.f - std::clamp(c, 0.f, 1.f), a2 = a * a;
  return a2 * a2 * a;
}

/// The parameters as the BSDF uses them: clamped, and the derived ones.
struct Mr {
  vec3 base;    ///< baseColor in [0, 1]
  vec3 f0;      ///< dielectric F0 colour: min(((eta - 1) / (eta + 1))^2 specularColor, 1)
  float m, t, s, alpha, eta;
  bool smooth;       ///< alpha < kSmoothAlpha: delta reflection and refraction
  bool refracts;     ///< the transmission lobe exists (some light can pass)
  bool passThrough;  ///< the refraction is a delta lobe wi = -wo
  bool diffuse;      ///< the diffuse lobe exists

  explicit Mr(const BsdfParams& p) {
    base = glm::clamp(p.baseColor, vec3(0.f), vec3(1.f));
    m = std::clamp(p.metallic, 0.f, 1.f);
    t = std::clamp(p.transmission, 0.f, 1.f);
    s = std::clamp(p.specularFactor, 0.f, 1.f);
    const float r = std::clamp(p.roughness, 0.f, 1.f);
    alpha = r * r;
    smooth = !(alpha >= kSmoothAlpha);
    eta = p.eta;
    const bool etaValid = eta > 0.f && std::isfinite(eta);
    const float f = etaValid ? (eta - 1.f) / (eta + 1.f) : 1.f;
    f0 = glm::min(f * f * glm::max(p.specularColor, vec3(0.f)), vec3(1.f));
    // The base (diffuse and transmission) has weight 1 - s max(Fd), Fd between f0 and 1:
    // nothing at all when s = 1 and some channel of f0 is 1.
    const bool baseLives = m < 1.f && !paprsek::isBlack(base) && !(s >= 1.f && maxComponent(f0) >= 1.f);
    diffuse = baseLives && t < 1.f;
    refracts = baseLives && t > 0.f && etaValid;
    passThrough = std::abs(eta - 1.f) < kPassThroughEta;
  }

  vec3 fMetal(float c) const { return base + (vec3(1.f) - base) * schlickWeight(c); }
  /// The dielectric layer's reflectance s Fd at |wo.h| = c.
  vec3 fDiel(float c) const { return s * (f0 + (vec3(1.f) - f0) * schlickWeight(c)); }
  /// The transmissive part's reflectance: fDiel at the cosine on the outside (see the top).
  vec3 fDielT(float c) const {
    if (eta >= 1.f || !refracts) return fDiel(c);
    const float sin2t = (1.f - c * c) / (eta * eta);
    if (sin2t >= 1.f) return vec3(s);  // total internal reflection
    return fDiel(std::sqrt(1.f - sin2t));
  }
  /// The specular reflection lobe's tint at |wo.h| = c (times specular_brdf).
  vec3 reflectTint(float c) const {
    vec3 d = (1.f - t) * fDiel(c);
    if (t > 0.f) d += t * fDielT(c);
    return m * fMetal(c) + (1.f - m) * d;
  }
  /// The transmission's tint (times btdf) at |wo.h| = c.
  vec3 transmitTint(float c) const {
    return ((1.f - m) * t * (1.f - maxComponent(fDielT(c)))) * base;
  }
  bool anyReflection() const { return m > 0.f || s > 0.f; }
};

/// Lobe-choice probabilities, from wo alone.
struct Lobes {
  float r = 0.f, d = 0.f, t = 0.f;  ///< reflection, diffuse, transmission; sum 1 or all 0
};

Lobes lobes(const Mr& q, float cosO) {
  // Schlick's weight at wo.z kept off 0 and 1: a lobe that f can use keeps a probability.
  const float w = std::clamp(schlickWeight(cosO), 0.02f, 0.9f);
  const vec3 fd = q.s * (q.f0 + (vec3(1.f) - q.f0) * w);
  // The transmissive part's at the outside's cosine (fDielT): seen from inside beyond the
  // critical angle almost everything is reflected.
  vec3 fdT = fd;
  if (q.refracts && q.eta < 1.f) {
    const float sin2t = (1.f - cosO * cosO) / (q.eta * q.eta);
    const float wt = sin2t >= 1.f ? 1.f : schlickWeight(std::sqrt(1.f - sin2t));
    fdT = q.s * (q.f0 + (vec3(1.f) - q.f0) * std::clamp(wt, 0.02f, 0.98f));
  }
  const float base = (1.f - q.m) * avg(q.base);
  Lobes l;
  if (q.anyReflection())
    l.r = q.m * avg(q.base + (vec3(1.f) - q.base) * w) +
          (1.f - q.m) * ((1.f - q.t) * maxComponent(fd) + q.t * maxComponent(fdT));
  if (q.diffuse) l.d = (1.f - q.t) * std::max(0.f, 1.f - maxComponent(fd)) * base;
  if (q.refracts) l.t = q.t * std::max(0.f, 1.f - maxComponent(fdT)) * base;
  const float sum = l.r + l.d + l.t;
  if (!(sum > 0.f)) return {};
  const float inv = 1.f / sum;
  l.r *= inv, l.d *= inv, l.t *= inv;
  return l;
}

/// The rough transmission's generalised half vector (h.z > 0) and its cosines; false: no
/// refraction takes wo to wi.
bool transmissionHalf(const Mr& q, const vec3& wo, const vec3& wi, vec3& h, float& cosO,
                      float& cosI) {
  h = q.eta * wi + wo;
  const float len2 = glm::dot(h, h);
  if (!(len2 > 0.f)) return false;
  h *= 1.f / std::sqrt(len2);
  if (h.z < 0.f) h = -h;
  cosO = glm::dot(wo, h);
  cosI = glm::dot(wi, h);
  return cosO > 0.f && cosI < 0.f;
}

bool roughTransmission(const Mr& q) { return q.refracts && !q.smooth && !q.passThrough; }

vec3 evalImpl(const Mr& q, const vec3& wo, const vec3& wi) {
  if (wi.z > 0.f) {
    const vec3 h = glm::normalize(wo + wi);
    const float c = glm::dot(wo, h);
    vec3 f(0.f);
    if (q.diffuse)
      f = ((1.f - q.m) * (1.f - q.t) * (1.f - maxComponent(q.fDiel(c))) * kInvPi) * q.base;
    if (!q.smooth && q.anyReflection()) {
      const float a = q.alpha;
      const float spec = ggx::D(h, a) * ggx::G1(wi, a) * ggx::G1(wo, a) / (4.f * wi.z * wo.z);
      f += spec * q.reflectTint(c);
    }
    return f;
  }
  if (!(wi.z < 0.f) || !roughTransmission(q)) return vec3(0.f);
  vec3 h;
  float co, ci;
  if (!transmissionHalf(q, wo, wi, h, co, ci)) return vec3(0.f);
  const float a = q.alpha, denom = co + q.eta * ci;
  const float btdf = ggx::D(h, a) * ggx::G1(wi, a) * ggx::G1(wo, a) * co * -ci /
                     (wo.z * -wi.z * denom * denom);
  return btdf * q.transmitTint(co);
}

float pdfImpl(const Mr& q, const Lobes& l, const vec3& wo, const vec3& wi) {
  if (wi.z > 0.f) {
    float p = l.d * wi.z * kInvPi;
    if (!q.smooth && l.r > 0.f) {
      // Visible normals: D_wo(h) / (4 wo.h) = G1(wo) D(h) / (4 wo.z).
      const vec3 h = glm::normalize(wo + wi);
      p += l.r * ggx::G1(wo, q.alpha) * ggx::D(h, q.alpha) / (4.f * wo.z);
    }
    return p;
  }
  if (!(wi.z < 0.f) || !roughTransmission(q) || !(l.t > 0.f)) return 0.f;
  vec3 h;
  float co, ci;
  if (!transmissionHalf(q, wo, wi, h, co, ci)) return 0.f;
  // D_wo(h) = G1(wo) wo.h D(h) / wo.z times dh / dwi = eta^2 |wi.h| / (wo.h + eta wi.h)^2.
  const float denom = co + q.eta * ci;
  return l.t * ggx::G1(wo, q.alpha) * ggx::D(h, q.alpha) * co / wo.z * q.eta * q.eta * -ci /
         (denom * denom);
}

std::optional<BsdfSample> sampleImpl(const Mr& q, const Lobes& l, const vec3& wo, vec2 u,
                                     float uc) {
  vec3 wi;
  // The last lobe with a probability takes what rounding leaves of [0, 1).
  if (uc < l.r || (l.d <= 0.f && l.t <= 0.f)) {
    if (q.smooth)
      return BsdfSample{reflectLocal(wo), q.reflectTint(wo.z) / l.r, l.r, true};
    const vec3 h = ggx::sampleVisibleNormal(wo, q.alpha, u);
    wi = 2.f * glm::dot(wo, h) * h - wo;
    if (wi.z <= 0.f) return std::nullopt;
  } else if (uc < l.r + l.d || l.t <= 0.f) {
    wi = squareToCosineHemisphere(u);
    if (wi.z <= 0.f) return std::nullopt;
  } else {
    if (q.smooth || q.passThrough) {
      float cosT = wo.z;
      wi = -wo;
      if (!q.passThrough) {
        const float sin2t = (1.f - wo.z * wo.z) / (q.eta * q.eta);
        if (sin2t >= 1.f) return std::nullopt;  // total internal reflection: nothing passes
        cosT = std::sqrt(1.f - sin2t);
        wi = vec3(-wo.x / q.eta, -wo.y / q.eta, -cosT);
      }
      const vec3 value = q.transmitTint(wo.z) / (q.eta * q.eta);
      return BsdfSample{wi, value / l.t, l.t, true};
    }
    const vec3 h = ggx::sampleVisibleNormal(wo, q.alpha, u);
    const float c = glm::dot(wo, h);
    if (!(c > 0.f)) return std::nullopt;
    const float sin2t = (1.f - c * c) / (q.eta * q.eta);
    if (sin2t >= 1.f) return std::nullopt;  // total internal reflection at this microfacet
    wi = (c / q.eta - std::sqrt(1.f - sin2t)) * h - wo / q.eta;
    if (!(wi.z < 0.f)) return std::nullopt;
  }
  const float p = pdfImpl(q, l, wo, wi);
  if (!(p > 0.f)) return std::nullopt;
  const vec3 f = evalImpl(q, wo, wi);
  return BsdfSample{wi, f * (std::abs(wi.z) / p), p, false};
}

}  // namespace

vec3 eval(const BsdfParams& p, const vec3& wo, const vec3& wi) {
  if (!(wo.z > 0.f)) return vec3(0.f);
  return evalImpl(Mr(p), wo, wi);
}

float pdf(const BsdfParams& p, const vec3& wo, const vec3& wi) {
  if (!(wo.z > 0.f)) return 0.f;
  const Mr q(p);
  return pdfImpl(q, lobes(q, wo.z), wo, wi);
}

std::optional<BsdfSample> sample(const BsdfParams& p, const vec3& wo, vec2 u, float uc) {
  if (!(wo.z > 0.f)) return std::nullopt;
  const Mr q(p);
  const Lobes l = lobes(q, wo.z);
  if (!(l.r + l.d + l.t > 0.f)) return std::nullopt;
  return sampleImpl(q, l, wo, u, uc);
}

std::optional<BsdfSample> sample(const BsdfParams& p, const vec3& wo, vec2 u) {
  if (!(wo.z > 0.f)) return std::nullopt;
  const Mr q(p);
  const Lobes l = lobes(q, wo.z);
  if (!(l.r + l.d + l.t > 0.f)) return std::nullopt;
  // u.x picks the lobe, then is stretched over [0, 1) again within it.
  const float uc = u.x;
  const auto stretch = [&](float lo, float w) {
    if (w > 0.f) u.x = std::min((uc - lo) / w, 0x1.fffffep-1f);
  };
  if (uc < l.r || (l.d <= 0.f && l.t <= 0.f))
    stretch(0.f, l.r);
  else if (uc < l.r + l.d || l.t <= 0.f)
    stretch(l.r, l.d);
  else
    stretch(l.r + l.d, l.t);
  u.x = std::max(u.x, 0.f);
  return sampleImpl(q, l, wo, u, uc);
}

vec3 albedo(const BsdfParams& p, const vec3& wo) {
  const Mr q(p);
  if (isBlack(p)) return vec3(0.f);
  const float c = std::clamp(wo.z, 0.f, 1.f);
  const float e = q.smooth ? 1.f : ggx::albedo(q.alpha, c);
  // Schlick's weight kept off 0: f reflects at grazing microfacets even where F(wo.z) = F0.
  const float w = std::max(schlickWeight(c), 0.02f);
  const vec3 fm = q.base + (vec3(1.f) - q.base) * w;
  const vec3 fd = q.s * (q.f0 + (vec3(1.f) - q.f0) * w);
  const vec3 rho = q.m * e * fm + (1.f - q.m) * (e * fd + std::max(0.f, 1.f - maxComponent(fd)) * q.base);
  return glm::clamp(rho, vec3(1e-3f), vec3(1.f));
}

bool needsLobeNumber(const BsdfParams& p) {
  const Mr q(p);
  return int(q.anyReflection()) + int(q.diffuse) + int(q.refracts) > 1;
}

bool hasTransmission(const BsdfParams& p) { return Mr(p).refracts; }

float treeLobeAlpha(const BsdfParams& p) {
  // A pure metal: f |cos wi| = F D G / (4 cos wo) with F <= 1, what the tree's GGX bound
  // assumes. Anything with a diffuse or transmitted part: the cosine receiver.
  const Mr q(p);
  return q.m >= 1.f && !q.smooth ? q.alpha : 0.f;
}

bool isDelta(const BsdfParams& p) {
  const Mr q(p);
  return q.smooth && !q.diffuse;
}

bool isGlossy(const BsdfParams& p) {
  const Mr q(p);
  return q.anyReflection() || q.refracts;
}

bool isBlack(const BsdfParams& p) {
  const Mr q(p);
  return !q.anyReflection() && !q.diffuse && !q.refracts;
}

}  // namespace paprsek::pbr
