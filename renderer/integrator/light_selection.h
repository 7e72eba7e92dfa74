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

/// `auto` resolved for `scene` (settings.h): `tree` where it has more than
/// kAutoTreeMinEmitters emitters at a finite distance or a glossy surface, `power` otherwise;
/// any other selection as it is.
LightSelection resolveLightSelection(const Scene& scene, LightSelection s);
/// `s` with its light selection resolved for `scene`.
RenderSettings resolved(const Scene& scene, RenderSettings s);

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
  /// `tree`: the probability of picking one of the infinitely distant lights (directional
  /// lights and the environment, by their power among them; else the tree picks).
  float environmentProbability() const { return pEnv_; }

 private:
  friend class LightPicker;
  const Scene* scene_;
  LightSelection mode_;
  std::vector<uint32_t> sampled_;
  Distribution1D dist_;       // over emitters; zero for emitters of lights not sampled
  bool treeSampled_ = false;  // `tree`: the tree's emitters are sampled
  // `power`, `heuristic` with one sampled light: it is picked whole (its triangles by area,
  // the same distribution as by power, without a number drawn for the pick).
  bool wholeSingle_ = false;
  float pEnv_ = 0.f;
  // `tree`: the infinitely distant emitters (from Scene::firstInfiniteEmitter() on) by power;
  // `infSingle_`: there is one (no number needed to choose among them).
  Distribution1D infDist_;
  bool infSingle_ = true;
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
  /// The picks are whole lights, sampled by sampleLight (all(), or a lone light under `power`).
  bool wholeLights() const { return kind_ == Kind::All || sel_->wholeSingle_; }
  /// Picks one emitter for the shading point p with unit normal n (oriented to the side the
  /// light must arrive from) and BSDF lobe `lobe` (`tree` weighs by it); only when !all().
  LightPick pick(float u, const vec3& p, const vec3& n, const ReceiverLobe& lobe = {}) const;
  /// Probability that the emitter of light `light` at primitive `primitive` (a Hit's) gets a
  /// shadow ray at the vertex (p, n, lobe), for a sampled light.
  float pmf(uint32_t light, uint32_t primitive, const vec3& p, const vec3& n,
            const ReceiverLobe& lobe = {}) const;

 private:
  friend class LightSelector;
  enum class Kind : uint8_t { All, Distribution, Tree };
  LightPicker(const LightSelector* s, Kind k) : sel_(s), kind_(k) {}
  const LightSelector* sel_ = nullptr;
  Kind kind_ = Kind::All;
};

// Inline: a vertex calls these once or twice, and for one light they are a few instructions.
inline LightPicker LightSelector::picker(bool afterNonGlossy) const {
  switch (mode_) {
    case LightSelection::All:
      return LightPicker(this, LightPicker::Kind::All);
    case LightSelection::Uniform:
    case LightSelection::Power:
      return LightPicker(this, LightPicker::Kind::Distribution);
    case LightSelection::Heuristic:
      return LightPicker(this,
                         afterNonGlossy ? LightPicker::Kind::Distribution : LightPicker::Kind::All);
    case LightSelection::Tree:
      return LightPicker(this, LightPicker::Kind::Tree);
    case LightSelection::Auto:  // resolved in the constructor
      break;
  }
  return LightPicker(this, LightPicker::Kind::All);
}

inline bool LightPicker::single() const {
  if (kind_ == Kind::Distribution) return sel_->wholeSingle_ || sel_->dist_.size() == 1;
  if (!sel_->treeSampled_) return sel_->infSingle_;  // the infinitely distant lights only
  if (sel_->pEnv_ == 1.f) return sel_->infSingle_;
  return sel_->pEnv_ == 0.f && sel_->scene_->lightTree().leafCount() == 1;
}

inline LightPick LightPicker::pick(float u, const vec3& p, const vec3& n,
                                   const ReceiverLobe& lobe) const {
  const Scene& scene = *sel_->scene_;
  if (kind_ == Kind::Distribution) {
    if (sel_->wholeSingle_) return {Emitter{sel_->sampled_[0]}, 1.f};
    const uint32_t i = sel_->dist_.sample(u);
    return {scene.emitters()[i], sel_->dist_.pmf(i)};
  }
  const float pEnv = sel_->pEnv_;
  if (pEnv > 0.f && (u < pEnv || !sel_->treeSampled_)) {
    const uint32_t first = scene.firstInfiniteEmitter();
    if (sel_->infSingle_) return {scene.emitters()[first], pEnv};
    const float ui = std::min(u / pEnv, 0x1.fffffep-1f);
    const uint32_t i = sel_->infDist_.sample(ui);
    return {scene.emitters()[first + i], pEnv * sel_->infDist_.pmf(i)};
  }
  if (!sel_->treeSampled_) return {};
  u = std::min((u - pEnv) / (1.f - pEnv), 0x1.fffffep-1f);
  const LightTree::Pick t = scene.lightTree().sample(u, p, n, lobe);
  return {scene.emitters()[t.id], t.pmf * (1.f - pEnv)};
}

inline float LightPicker::pmf(uint32_t light, uint32_t primitive, const vec3& p, const vec3& n,
                              const ReceiverLobe& lobe) const {
  if (kind_ == Kind::All) return 1.f;
  const Scene& scene = *sel_->scene_;
  switch (kind_) {
    case Kind::All:
      return 1.f;
    case Kind::Distribution:
      if (sel_->wholeSingle_) return light == sel_->sampled_[0] ? 1.f : 0.f;
      return sel_->dist_.pmf(scene.emitterIndex(light, primitive));
    case Kind::Tree:
      if (scene.lights()[light].isInfinite()) {
        if (sel_->infSingle_) return sel_->pEnv_;
        return sel_->pEnv_ *
               sel_->infDist_.pmf(scene.emitterIndex(light, primitive) - scene.firstInfiniteEmitter());
      }
      if (!sel_->treeSampled_) return 0.f;
      return (1.f - sel_->pEnv_) *
             scene.lightTree().pmf(scene.emitterIndex(light, primitive), p, n, lobe);
  }
  return 1.f;
}

}  // namespace paprsek
