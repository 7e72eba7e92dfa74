// Which lights a path vertex sends shadow rays to, and with what probability (lecture §9).
// A LightSelector is built once per RenderSettings: it leaves out the lights that this
// configuration never samples (point and area lights under `--direct bsdf`, the environment
// under `--env-sampling bsdf`) and holds the uniform and power distributions over the rest.
// The LightPicker of a vertex answers `pmf` when a BSDF-sampled ray later hits a light, so the
// pick probability in the MIS weights is exactly the one used to pick.
#pragma once

#include <vector>

#include "core/settings.h"
#include "sampling/distribution1d.h"
#include "scene/scene.h"

namespace paprsek {

/// How one light's direct contribution is estimated: the MIS combination, or one technique.
enum class LightTechnique : uint8_t { Mis, BsdfOnly, LightOnly };

LightTechnique lightTechnique(const Light& light, const RenderSettings& s);

class LightPicker;

class LightSelector {
 public:
  LightSelector(const Scene& scene, const RenderSettings& settings);

  /// Lights that get shadow rays at all.
  const std::vector<uint32_t>& sampledLights() const { return sampled_; }
  bool anySampled() const { return !sampled_.empty(); }
  /// `afterNonGlossy`: the path made a non-glossy (Lambertian) bounce before this vertex.
  LightPicker picker(bool afterNonGlossy) const;
  const Distribution1D& uniformDistribution() const { return uniform_; }
  const Distribution1D& powerDistribution() const { return power_; }

 private:
  LightSelection mode_;
  std::vector<uint32_t> sampled_;
  Distribution1D uniform_, power_;  // over all lights; zero for lights not sampled
};

class LightPicker {
 public:
  LightPicker() = default;  ///< no distribution: all() (a path state before PathTracer::start sets it)
  /// True: one shadow ray to every sampled light (each with pmf 1). False: one picked light.
  bool all() const { return dist_ == nullptr; }
  /// One candidate only (only when !all()): pick() ignores its number.
  bool single() const { return dist_->size() == 1; }
  /// Picks one light; only when !all().
  uint32_t pick(float u, float* pmf) const {
    const uint32_t i = dist_->sample(u);
    *pmf = dist_->pmf(i);
    return i;
  }
  /// Probability that light `i` gets a shadow ray at this vertex (for a sampled light).
  float pmf(uint32_t i) const { return dist_ ? dist_->pmf(i) : 1.f; }

 private:
  friend class LightSelector;
  explicit LightPicker(const Distribution1D* d) : dist_(d) {}
  const Distribution1D* dist_ = nullptr;
};

}  // namespace paprsek
