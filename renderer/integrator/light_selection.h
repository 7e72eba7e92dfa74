// Which lights a path vertex sends shadow rays to, and with what probability (lecture §9).
// The same object answers `pmf` when a BSDF-sampled ray later hits a light, so the pick
// probability in the MIS weights is exactly the one used to pick.
#pragma once

#include "integrator/settings.h"
#include "scene/scene.h"

namespace paprsek {

class LightPicker {
 public:
  /// `afterNonGlossy`: the path already made a non-glossy (Lambertian) bounce before this vertex.
  LightPicker(const Scene& scene, LightSelection mode, bool afterNonGlossy) {
    switch (mode) {
      case LightSelection::All:
        dist_ = nullptr;
        break;
      case LightSelection::Uniform:
        dist_ = &scene.uniformDistribution();
        break;
      case LightSelection::Power:
        dist_ = &scene.powerDistribution();
        break;
      case LightSelection::Heuristic:
        dist_ = afterNonGlossy ? &scene.powerDistribution() : nullptr;
        break;
    }
  }
  /// True: one shadow ray to every light (each with pmf 1). False: one picked light.
  bool all() const { return dist_ == nullptr; }
  /// Picks one light; only when !all().
  uint32_t pick(float u, float* pmf) const {
    const uint32_t i = dist_->sample(u);
    *pmf = dist_->pmf(i);
    return i;
  }
  /// Probability that light `i` gets a shadow ray at this vertex.
  float pmf(uint32_t i) const { return dist_ ? dist_->pmf(i) : 1.f; }

 private:
  const Distribution1D* dist_ = nullptr;
};

}  // namespace paprsek
