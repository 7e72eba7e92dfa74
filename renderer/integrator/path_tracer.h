// The path tracer: one estimator of pixel radiance in which every technique of the lecture is a
// setting. At each vertex it may send shadow rays to lights (light sampling) and always samples
// the BSDF once; that one BSDF ray both counts for direct light (MIS-weighted when it hits an
// emitter) and continues the path (lecture §9). `bsdf` and `light` modes force the MIS weights
// to 1 or 0, so the three modes cannot drift apart. The Russian-roulette survival probability
// and the light-pick probability enter the MIS weights.
#pragma once

#include <cstdint>

#include "core/path_sample.h"
#include "core/rng.h"
#include "core/settings.h"
#include "integrator/light_selection.h"
#include "learning/guide_cache.h"
#include "learning/rrs_cache.h"
#include "sampling/sampler.h"
#include "scene/scene.h"

namespace paprsek {

/// The context of one camera sample of a render that learns (`--survival adrrs|ears`,
/// `--guiding`).
struct LearnedPath {
  const learning::RrsState* state = nullptr;  ///< null or untrained: the first iteration's rule
  vec3 pixelEstimate{0.5f};                   ///< the pixel's (state->pixel(x, y))
  learning::RrsTraining* training = nullptr;  ///< where the continuations' statistics go
  const learning::GuideState* guide = nullptr;    ///< `--guiding`: the iteration's guide
  std::vector<learning::GuideRecord>* guideTraining = nullptr;  ///< and where it learns to
  /// If set: the factor and the number of continuations at each vertex of the path's first
  /// branch (the pixel inspector's view of one path).
  struct Decision {
    int depth;
    float factor;
    int continuations;
  };
  std::vector<Decision>* decisions = nullptr;
};

class PathTracer {
 public:
  /// Cheap to keep, not to build per sample: construct once per render configuration.
  PathTracer(const Scene& scene, const RenderSettings& settings)
      : scene_(scene),
        s_(resolved(scene, settings)),
        selector_(scene, s_),
        packets_(scene.packets()) {}

  /// One path along `ray` (a camera ray), drawing from `smp`.
  PathSample Li(Ray ray, PathSampler& smp) const;
  /// With an independent stream, left as far as the path drew it (tests, benchmarks).
  PathSample Li(Ray ray, Pcg32& rng) const;

  /// The paths of up to kBlockLanes coherent camera rays (a pixel block's rays for one sample
  /// index), each with its own sampler: the same estimator as Li for every lane, but the
  /// camera rays and the first vertex's shadow rays are traced as 16-wide Embree packets.
  /// Every sampler is drawn exactly as Li would draw it. Packet and single-ray hits
  /// can differ in the last bits of their distance and barycentrics, so a lane's sample can
  /// differ from Li's in the last bits. Without packet support in Embree: Li per lane.
  static constexpr int kBlockLanes = 16;
  void LiBlock(const Ray* rays, PathSampler* smp, int n, PathSample* out) const;
  void LiBlock(const Ray* rays, Pcg32* rngs, int n, PathSample* out) const;
  /// One path of a learned survival (`--survival adrrs|ears`; under the others, Li). Li and
  /// LiBlock call it with an empty context (the first iteration's rule, nothing recorded).
  PathSample LiLearned(Ray ray, PathSampler& smp, const LearnedPath& lp) const;
  /// The same for up to kBlockLanes coherent camera rays, traced as one packet (the rest of
  /// each path alone).
  void LiLearnedBlock(const Ray* rays, PathSampler* smp, const LearnedPath* lp, int n,
                      PathSample* out) const;
  /// The factor a learned survival gives a path at its first vertex along the camera ray `ray`
  /// (throughput 1, the pixel's estimate `pixelEstimate`); NaN where the ray finds no vertex
  /// that decides (it escapes, or the surface is black or a delta lobe).
  float firstVertexFactor(const Ray& ray, const learning::RrsState& state,
                          const vec3& pixelEstimate) const;
  /// What the guide and the BSDF would sample at the first vertex along `ray`: their
  /// solid-angle densities over a latitude-longitude grid of world directions (`w` x `h`,
  /// row 0 at +z, theta and phi at the cell centres) into `guidePdf` and `bsdfPdf`. False
  /// (both left empty) where the ray finds no vertex that samples a direction (it escapes,
  /// the surface is black or a delta lobe) or the guide has not learned yet.
  bool firstVertexDistributions(const Ray& ray, const learning::GuideState& guide, int w, int h,
                                std::vector<float>& guidePdf, std::vector<float>& bsdfPdf) const;
  /// The guide's share of the directions at the first vertex along `ray` (1 - the BSDF's share
  /// of its spatial leaf, GuideState::share); NaN where there is none to draw (as
  /// firstVertexDistributions: it escapes, the surface is black or a delta lobe, nothing
  /// learned yet).
  float firstVertexGuideShare(const Ray& ray, const learning::GuideState& guide) const;
  /// LiBlock without packets, as on an Embree that lacks them (for tests and comparisons).
  void disablePackets() { packets_ = false; }

  /// Probability that a path at scattering vertex `depth` with throughput `beta` continues in a
  /// direction whose BSDF weight is `weight` (f |cos| / pdf), at a surface of reflectance
  /// `albedo`. 1 where nothing ends the path; 0 where the strategy stops it.
  float survival(int depth, const vec3& beta, const vec3& weight, const vec3& albedo) const;

  const RenderSettings& settings() const { return s_; }
  const LightSelector& selector() const { return selector_; }

 private:
  struct State;
  struct PendingShadow;
  struct Vertex;
  struct GuideTrail;
  /// LiBlock's packets; with `lp` (guiding under a survival that does not learn), each lane
  /// guided by lp[i].guide and teaching lp[i].guideTraining.
  void liPackets(const Ray* rays, PathSampler* smp, int n, PathSample* out,
                 const LearnedPath* lp) const;
  /// The calling thread's trails, one per lane.
  static GuideTrail* guideTrails();
  /// Sets `st` up to sample with lp's guide and record into `trail` (if lp trains one), and
  /// after the path ended, hands what it recorded to lp.guideTraining.
  static void followGuide(State& st, const LearnedPath& lp, GuideTrail& trail);
  static void teachGuide(const State& st, const LearnedPath& lp, const PathSample& out);
  /// The guide's tree and share at a vertex at `p` (none at a delta BSDF or before it has
  /// learned); returns the bin it learns into (GuideState::binOf; ~0u: none).
  uint32_t attachGuide(const learning::GuideState& guide, Vertex& v, const vec3& p) const;
  /// Sets up a default-constructed `st` for a path leaving the camera along `ray`, in place
  /// (assigning a State from a temporary costs partial-store forwarding stalls). `cameraPicker`
  /// is selector_.picker(false), fetched once by the caller.
  static void start(State& st, const Ray& ray, const LightPicker& cameraPicker);
  /// The rest of a path from `st` on, one ray at a time.
  void trace(State& st, PathSampler& smp, PathSample& out) const;
  /// Handles the vertex that `st.ray` found (`hit`, or null: it escaped) and samples the path's
  /// continuation into `st.ray`. Light samples that need a shadow ray are handed to `shadow`
  /// (a PendingShadow), which must trace it and call `resolve` before the next vertex of this
  /// path. Returns false when the path ends.
  template <typename ShadowSink>
  bool vertex(State& st, const Hit* hit, PathSampler& smp, PathSample& out, ShadowSink&& shadow) const;
  /// vertex() in two halves: arrive() weighs the emission `st.ray` found and sets up the
  /// shading into `v` (false: the path ends there); scatter() takes the light sample and the
  /// BSDF sample from it, as often as the vertex is estimated. `roulette`: prepare the
  /// roulette number with the vertex's points.
  bool arrive(State& st, const Hit* hit, PathSampler& smp, PathSample& out, Vertex& v,
              bool roulette) const;
  /// `half`: both halves, or the light sample or the BSDF sample alone. `learnedQ` > 0: the
  /// vertex runs its BSDF half that many times in expectation (the caller's roulette and
  /// splitting): no roulette here, the BSDF technique's density is learnedQ x p.
  enum class Half { Both, Light, Bsdf };
  template <typename ShadowSink>
  bool scatter(State& st, const Vertex& v, PathSampler& smp, PathSample& out, ShadowSink&& shadow,
               Half half, float learnedQ) const;
  /// The rest of a path under a learned survival: at each vertex one light sample and
  /// floor(n + u) BSDF continuations, each a branch of its own (recursively); `budget` the
  /// paths it may still spawn. `firstHit`: the camera ray's hit, traced by the caller
  /// (&kEscaped: it escaped); null: trace st.ray.
  void traceLearned(State& st, PathSampler& smp, PathSample& out, const LearnedPath& lp,
                    int budget, bool firstBranch, const Hit* firstHit) const;
  static inline const Hit kEscaped{};
  /// The first vertex along a camera ray as arrive() sets it up (false: no hit, or a black
  /// or delta surface): for the viewer's probes of the learned caches.
  bool firstVertex(const Ray& ray, Hit& hit, Vertex& v) const;
  static void resolve(const PendingShadow& p, bool blocked, PathSample& out);

  const Scene& scene_;
  RenderSettings s_;
  LightSelector selector_;
  bool packets_;
};

}  // namespace paprsek
