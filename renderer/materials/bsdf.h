// The scattering of one material at one shading point, in the local shading frame (z = shading
// normal, oriented towards wo: every surface is two-sided). `wo` points to the viewer, `wi` to
// the light, both away from the surface. `eval` returns f (no cosine); `pdf` is per solid angle;
// `sample` returns the weight f |cos wi| / pdf. A delta lobe (mirror) has eval = pdf = 0 and a
// sample flagged `delta`, so it is never MIS-weighted as if it had a density.
#pragma once

#include <optional>

#include "core/math.h"
#include "scene/scene_desc.h"

namespace paprsek {

struct BsdfSample {
  vec3 wi;      ///< local
  vec3 weight;  ///< f |cos wi| / pdf (for a delta lobe: the lobe's tint)
  float pdf;    ///< solid angle (for a delta lobe: 1, not a density)
  bool delta;
};

class Bsdf {
 public:
  Bsdf(const MaterialDesc& m) : m_(&m) {}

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
  const MaterialDesc* m_;
};

}  // namespace paprsek
