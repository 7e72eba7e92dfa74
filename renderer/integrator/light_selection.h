// Which lights a path vertex sends shadow rays to, and with what probability (lecture §9).
// A LightSelector is built once per RenderSettings: it leaves out the lights that this
// configuration never samples (point and area lights under `--direct bsdf`, the environment
// under `--env-sampling bsdf`) and holds the uniform and power distributions over the
// emitters of the rest (Scene::emitters(): each triangle of a mesh light is one), or uses the
// scene's light tree. The LightPicker of a vertex answers `pmf` when a BSDF-sampled ray later
// hits a light, so the pick probability in the MIS weights is exactly the one used to pick.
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

  /// Lights that get shadow rays at all (under `all`, one ray each).
  const std::vector<uint32_t>& sampledLights() const { return sampled_; }
  bool anySampled() const { return !sampled_.empty(); }
  /// `afterNonGlossy`: the path made a non-glossy (Lambertian) bounce before this vertex.
  LightPicker picker(bool afterNonGlossy) const;
  /// `uniform`, `power`, `heuristic`: the distribution over Scene::emitters() they pick by.
  const Distribution1D& distribution() const { return dist_; }
  /// `tree`: the probability of picking the environment (else the tree picks).
  float environmentProbability() const { return pEnv_; }

 private:
  friend class LightPicker;
  const Scene* scene_;
  LightSelection mode_;
  std::vector<uint32_t> sampled_;
  Distribution1D dist_;      // over emitters; zero for emitters of lights not sampled
  bool treeSampled_ = false;  // `tree`: the tree's emitters are sampled
  float pEnv_ = 0.f;
};

/// One picked emitter and the probability of picking it.
struct LightPick {
  Emitter emitter;
  float pmf = 0.f;  ///< 0: no emitter can light the point (nothing picked)
};

class LightPicker {
 public:
  LightPicker() = default;  ///< all() (a path state before PathTracer::start sets it)
  /// True: one shadow ray to every sampled light (each with pmf 1). False: one picked emitter.
  bool all() const { return kind_ == Kind::All; }
  /// One candidate only (only when !all()): pick() ignores its number.
  bool single() const;
  /// Picks one emitter for the shading point p with unit normal n (oriented to the side the
  /// light must arrive from); only when !all().
  LightPick pick(float u, const vec3& p, const vec3& n) const;
  /// Probability that the emitter of light `light` at primitive `primitive` (a Hit's) gets a
  /// shadow ray at the vertex (p, n), for a sampled light.
  float pmf(uint32_t light, uint32_t primitive, const vec3& p, const vec3& n) const;

 private:
  friend class LightSelector;
  enum class Kind : uint8_t { All, Distribution, Tree };
  LightPicker(const LightSelector* s, Kind k) : sel_(s), kind_(k) {}
  const LightSelector* sel_ = nullptr;
  Kind kind_ = Kind::All;
};

}  // namespace paprsek
