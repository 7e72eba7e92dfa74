#include "integrator/light_selection.h"

namespace paprsek {

LightTechnique lightTechnique(const Light& light, const RenderSettings& s) {
  if (light.isDelta()) return LightTechnique::LightOnly;  // a BSDF ray never hits a point light
  if (light.isInfinite()) {
    switch (s.envSampling) {
      case EnvSampling::Mis:
        return LightTechnique::Mis;
      case EnvSampling::Bsdf:
        return LightTechnique::BsdfOnly;
      case EnvSampling::Map:
        return LightTechnique::LightOnly;
    }
  }
  switch (s.direct) {
    case DirectTechnique::Mis:
      return LightTechnique::Mis;
    case DirectTechnique::Bsdf:
      return LightTechnique::BsdfOnly;
    case DirectTechnique::Light:
      return LightTechnique::LightOnly;
  }
  return LightTechnique::Mis;
}

LightSelector::LightSelector(const Scene& scene, const RenderSettings& settings)
    : mode_(settings.lights) {
  const auto& lights = scene.lights();
  std::vector<double> ones(lights.size(), 0.0), power(lights.size(), 0.0);
  for (uint32_t i = 0; i < lights.size(); ++i) {
    const Light& l = lights[i];
    // Under `bsdf`, point lights contribute nothing: the lecture's point (they are never hit).
    const bool sampled = lightTechnique(l, settings) != LightTechnique::BsdfOnly &&
                         !(l.isDelta() && settings.direct == DirectTechnique::Bsdf);
    if (!sampled) continue;
    sampled_.push_back(i);
    ones[i] = 1.0;
    // A light whose luminance is zero still gets a small share so that it can be picked.
    power[i] = std::max(double(l.power), 1e-12);
  }
  if (!sampled_.empty()) {
    uniform_ = Distribution1D(ones);
    power_ = Distribution1D(power);
  }
}

LightPicker LightSelector::picker(bool afterNonGlossy) const {
  switch (mode_) {
    case LightSelection::All:
      return LightPicker(nullptr);
    case LightSelection::Uniform:
      return LightPicker(&uniform_);
    case LightSelection::Power:
      return LightPicker(&power_);
    case LightSelection::Heuristic:
      return LightPicker(afterNonGlossy ? &power_ : nullptr);
  }
  return LightPicker(nullptr);
}

}  // namespace paprsek
