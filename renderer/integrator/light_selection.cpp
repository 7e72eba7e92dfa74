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

LightSelection resolveLightSelection(const Scene& scene, LightSelection s) {
  if (s != LightSelection::Auto) return s;
  if (scene.firstInfiniteEmitter() > kAutoTreeMinEmitters) return LightSelection::Tree;
  // A glossy surface: a material on a shape whose BSDF is not Lambertian (or a pure emitter).
  std::vector<char> used(scene.materials().size(), 0);
  for (const TriangleMesh& m : scene.meshes()) used[m.material] = 1;
  for (const Sphere& sp : scene.spheres()) used[sp.material] = 1;
  for (size_t i = 0; i < used.size(); ++i) {
    if (!used[i]) continue;
    const Bsdf b(scene.materialBsdf(uint32_t(i)));
    if (!b.isBlack() && b.isGlossy()) return LightSelection::Tree;
  }
  return LightSelection::Power;
}

RenderSettings resolved(const Scene& scene, RenderSettings s) {
  s.lights = resolveLightSelection(scene, s.lights);
  return s;
}

LightSelector::LightSelector(const Scene& scene, const RenderSettings& settings)
    : scene_(&scene), mode_(resolveLightSelection(scene, settings.lights)) {
  const auto& lights = scene.lights();
  std::vector<char> sampled(lights.size(), 0);
  for (uint32_t i = 0; i < lights.size(); ++i) {
    const Light& l = lights[i];
    // Under `bsdf`, point lights contribute nothing: the lecture's point (they are never hit).
    sampled[i] = lightTechnique(l, settings) != LightTechnique::BsdfOnly &&
                 !(l.isDelta() && settings.direct == DirectTechnique::Bsdf);
    if (sampled[i]) sampled_.push_back(i);
  }
  if (sampled_.empty()) return;
  const auto& emitters = scene.emitters();
  const auto& powers = scene.emitterPowers();
  if (mode_ == LightSelection::Tree) {
    // Every light but the environment is sampled or none is (only `--direct` decides).
    for (uint32_t i = 0; i < lights.size(); ++i)
      if (!lights[i].isInfinite() && sampled[i]) treeSampled_ = true;
    treeSampled_ = treeSampled_ && !scene.lightTree().empty();
    // The infinitely distant lights' share of the power, as under `power`, and among them
    // each one's.
    const uint32_t first = scene.firstInfiniteEmitter();
    std::vector<double> inf;
    double pInf = 0.0;
    bool anyInf = false;
    for (uint32_t e = first; e < emitters.size(); ++e) {
      const bool s = sampled[emitters[e].light] != 0;
      anyInf = anyInf || s;
      inf.push_back(s ? std::max(double(powers[e]), 1e-12) : 0.0);
      pInf += inf.back();
    }
    if (anyInf) {
      double total = 0.0;
      if (treeSampled_)
        for (uint32_t e = 0; e < first; ++e) total += powers[e];
      pEnv_ = treeSampled_ ? float(pInf / std::max(pInf + total, 1e-30)) : 1.f;
      uint32_t n = 0;
      for (const double w : inf) n += w > 0.0;
      infSingle_ = n == 1 && inf[0] > 0.0;
      if (!infSingle_) infDist_ = Distribution1D(inf);
    }
    return;
  }
  if (mode_ == LightSelection::All) return;
  if (mode_ != LightSelection::Uniform && sampled_.size() == 1) {
    wholeSingle_ = true;
    return;
  }
  std::vector<double> w(emitters.size(), 0.0);
  for (size_t e = 0; e < emitters.size(); ++e) {
    if (!sampled[emitters[e].light]) continue;
    // An emitter whose luminance is zero still gets a small share so that it can be picked.
    w[e] = mode_ == LightSelection::Uniform ? 1.0 : std::max(double(powers[e]), 1e-12);
  }
  dist_ = Distribution1D(w);
}

}  // namespace paprsek
