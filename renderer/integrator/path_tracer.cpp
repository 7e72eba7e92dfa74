#include "integrator/path_tracer.h"

#include <bit>
#include <limits>
#include <optional>

#include "core/ray_offset.h"
#include "integrator/light_sampling.h"
#include "integrator/light_selection.h"
#include "materials/bsdf.h"
#include "sampling/mis.h"

namespace paprsek {

float PathTracer::survival(int depth, const vec3& beta, const vec3& weight,
                           const vec3& albedo) const {
  switch (s_.survival) {
    case Survival::MaxDepth:
      return 1.f;
    case Survival::Threshold:
      return maxComponent(beta * weight) >= s_.threshold ? 1.f : 0.f;
    case Survival::RrAlbedo:
      return depth < s_.rrStartDepth ? 1.f : std::min(1.f, maxComponent(albedo));
    case Survival::RrRatio:
      return depth < s_.rrStartDepth ? 1.f : std::min(1.f, maxComponent(weight));
    case Survival::RrThroughput:
      return depth < s_.rrStartDepth ? 1.f : std::min(1.f, maxComponent(beta * weight));
    case Survival::Adrrs:
    case Survival::Ears:
      return 1.f;  // decided as the vertex starts (traceLearned): no roulette after the BSDF
  }
  return 1.f;
}

namespace {

// `vertex` is the scattering vertex that gathered a contribution: 0 = the camera.
inline void addPart(PathSample& out, int vertex, bool viaLightSample, const vec3& c) {
  const Part part = vertex == 0   ? Part::Emitted
                    : vertex == 1 ? (viaLightSample ? Part::DirectLight : Part::DirectBsdf)
                                  : Part::Indirect;
  out.parts[int(part)] += c;
  out.L += c;
}

}  // namespace

// A path between two vertices.
struct PathTracer::State {
  Ray ray;
  int depth = 1;  // index of the vertex `ray` finds
  vec3 beta{1.f};
  bool afterNonGlossy = false;
  // The previous scattering vertex, for weighting emission found by its BSDF ray.
  vec3 prevP{0.f};
  vec3 prevN{0.f};          // its geometric normal, towards the side the path left by
  ReceiverLobe prevLobe;    // its BSDF's lobe, as light selection weighed it
  float prevPdfBsdf = 0.f;  // q * p_bsdf: the density of the path actually continuing there
  bool prevDelta = true;    // the camera, or a delta lobe: no light sample competed
  LightPicker prevPicker;
  // `--guiding` on the iterative path: the iteration's guide and where its training goes.
  const learning::GuideState* guide = nullptr;
  GuideTrail* trail = nullptr;
  // The last continuation's direction: its densities under the BSDF, the guide (< 0: the
  // guide was not read) and the mixture it was drawn from, f |cos| / mixture, and the guide's
  // cell that holds it (~0u: not looked up).
  float lastPdfBsdf = 0.f, lastPdfGuide = -1.f, lastPdfMix = 0.f;
  vec3 lastWeight{0.f};
  uint32_t lastGuideCell = ~0u;
};

// The training of the guide along one path traced iteratively: an entry per continuation from
// a guided vertex, whose radiance is what the path gathers after it (from the moment the
// continuation's ray arrives: every earlier shadow ray is resolved by then).
struct PathTracer::GuideTrail {
  struct Entry {
    uint32_t leaf, cell;
    float pdfBsdf, pdfGuide, pdfMix;
    vec3 beta, betaAfter, weight, L0;
  };
  std::vector<Entry> entries;
  bool open = false;
  void arrived(const vec3& L) {
    if (open) entries.back().L0 = L;
    open = false;
  }
};

namespace {

// A well-mixed hash of a point's bits.
inline uint32_t hashBits(const vec3& p) {
  uint32_t h = std::bit_cast<uint32_t>(p.x) * 0x9E3779B1u;
  h = (h ^ std::bit_cast<uint32_t>(p.y)) * 0x85EBCA77u;
  h = (h ^ std::bit_cast<uint32_t>(p.z)) * 0xC2B2AE3Du;
  return h ^ (h >> 16);
}

// The cell of bin `bin`'s tree that holds the last continuation's direction `wi`: the one the
// sampling looked up, if it did.
inline uint32_t lastCell(const learning::GuideState& guide, uint32_t bin, uint32_t cell,
                         const vec3& wi) {
  return cell != ~0u ? cell : guide.at(bin).leafCell(wi);
}

// What one continuation teaches the guide, `li` the radiance that came back along it.
learning::GuideRecord guideRecord(uint32_t leaf, uint32_t cell, const vec3& li, const vec3& beta,
                                  const vec3& weight, float pdfBsdf, float pdfGuide,
                                  float pdfMix) {
  const float e = luminance(beta * weight * li);
  return {leaf, cell, luminance(li) / pdfMix, e * e, pdfBsdf, pdfGuide, pdfMix};
}

}  // namespace

// A light sample waiting for its shadow ray: `contribution` counts if the ray is not blocked.
struct PathTracer::PendingShadow {
  ShadowRay ray;
  vec3 contribution;
  int depth;
};

void PathTracer::start(State& st, const Ray& ray, const LightPicker& cameraPicker) {
  st.ray = ray;
  st.prevPicker = cameraPicker;
}

void PathTracer::resolve(const PendingShadow& p, bool blocked, PathSample& out) {
  if (!blocked) addPart(out, p.depth, true, p.contribution);
}

// What arrive() found out about a vertex, for scatter() (once, or once per continuation).
struct PathTracer::Vertex {
  Bsdf bsdf{BsdfParams{}};
  Frame frame;
  vec3 p{0.f}, ng{0.f}, wo{0.f}, woWorld{0.f}, albedo{0.f}, origin{0.f}, pickN{0.f};
  float error = 0.f;
  bool transmits = false;
  ReceiverLobe lobe;
  LightPicker picker;
  const learning::DTree* guide = nullptr;  ///< `--guiding`, where it has learned: its tree here
  float bsdfShare = 1.f;                    ///< and the share of the directions the BSDF draws
};

bool PathTracer::arrive(State& st, const Hit* hitPtr, PathSampler& smp, PathSample& out,
                        Vertex& v, bool roulette) const {
  const auto& lights = scene_.lights();
  const int depth = st.depth;
  const Ray& ray = st.ray;
  // MIS weight of emission from light `l` at primitive `prim` reached by the previous vertex's
  // BSDF ray, given the light-sampling density of that direction: `pdfLight(whole)`, of the
  // whole light (`all`, a lone light under `power`) or of the picked emitter.
  const auto emissionWeight = [&](int32_t l, uint32_t prim, auto&& pdfLight) -> float {
    if (st.prevDelta) return 1.f;
    switch (lightTechnique(lights[l], s_)) {
      case LightTechnique::BsdfOnly:
        return 1.f;
      case LightTechnique::LightOnly:
        return 0.f;
      case LightTechnique::Mis:
        break;
    }
    const LightPicker& pk = st.prevPicker;
    const float pLight =
        pk.pmf(uint32_t(l), prim, st.prevP, st.prevN, st.prevLobe) * pdfLight(pk.wholeLights());
    return misWeight(st.prevPdfBsdf, pLight, s_.heuristic);
  };

  if (!hitPtr) {
    if (const EnvironmentMap* env = scene_.environment()) {
      const float w =
          emissionWeight(scene_.environmentLight(), 0, [&](bool) { return env->pdf(ray.d); });
      if (w > 0.f) addPart(out, depth - 1, false, st.beta * env->eval(ray.d) * w);
    }
    return false;
  }
  const Hit& hit = *hitPtr;

  if (hit.light >= 0) {
    const Light& light = lights[hit.light];
    vec3 Le = emittedRadiance(light, hit.ng, -ray.d);
    if (light.textured && !isBlack(Le))
      Le *= scene_.emissionScale(hit.mesh, hit.primitive, hit.u, hit.v);
    if (!isBlack(Le)) {
      const float w = emissionWeight(hit.light, hit.primitive, [&](bool whole) {
        if (whole || light.type != LightType::Mesh)
          return lightPdf(scene_, light, st.prevP, ray.d, hit.p, hit.ng, hit.primitive,
                          s_.lightSampling);
        return emitterPdf(scene_, Emitter{uint32_t(hit.light), hit.primitive}, st.prevP, ray.d,
                          hit.p, hit.ng, s_.lightSampling);
      });
      if (w > 0.f) addPart(out, depth - 1, false, st.beta * Le * w);
    }
  }

  if (depth > s_.maxDepth) {
    out.capped = !isBiased(s_.survival);
    return false;
  }
  // Two-sided: orient the normals towards the viewer. A textured or refracting material reads
  // its textures (and the side it is seen from) first.
  const vec3 woWorld = -ray.d;
  const bool front = glm::dot(hit.ng, woWorld) >= 0.f;
  vec3 ng = hit.ng, ns = hit.ns;
  const uint32_t mi = hit.material;
  std::optional<SurfaceShading> shading;
  if (scene_.needsShading(mi)) {
    shading = scene_.shade(hit, front);
    ns = shading->ns;
  }
  v.bsdf = Bsdf(shading ? shading->bsdf : scene_.materialBsdf(mi));
  const Bsdf& bsdf = v.bsdf;
  if (bsdf.isBlack()) return false;
  // The vertex's points, computed before the frame and the albedo that do not need them, so
  // that their chains of dependent multiplies overlap that work (sampler.h).
  smp.prepareVertex(depth, roulette);

  if (!front) ng = -ng, ns = -ns;
  Frame frame(ns);
  vec3 wo = frame.toLocal(woWorld);
  if (wo.z <= 0.f) {  // the shading normal faces away: fall back to the geometric one
    frame = Frame(ng);
    wo = frame.toLocal(woWorld);
  }
  v.frame = frame;
  v.wo = wo;
  v.woWorld = woWorld;
  v.ng = ng;
  v.p = hit.p;
  v.error = hit.error;
  v.albedo = bsdf.albedo(wo);
  if (depth == 1) {
    out.albedo = v.albedo;
    out.normal = frame.n;
  }
  v.origin = offsetRayOrigin(hit.p, ng, hit.error);
  // A refracting BSDF takes light from both sides: its rays may leave below the surface, and
  // light selection weighs lights without a side (normal 0).
  v.transmits = bsdf.hasTransmission();
  v.pickN = v.transmits ? vec3(0.f) : ng;
  v.picker = selector_.picker(st.afterNonGlossy);
  // Only the tree weighs by the lobe.
  const float lobeAlpha = bsdf.treeLobeAlpha();
  v.lobe = lobeAlpha > 0.f && s_.lights == LightSelection::Tree &&
                   s_.treeImportance == TreeImportance::Bsdf
               ? ReceiverLobe::ggx(woWorld, frame.n, lobeAlpha)
               : ReceiverLobe{};
  return true;
}

template <typename ShadowSink>
bool PathTracer::scatter(State& st, const Vertex& v, PathSampler& smp, PathSample& out,
                         ShadowSink&& shadow, Half half, float learnedQ) const {
  const auto& lights = scene_.lights();
  const int depth = st.depth;
  const Bsdf& bsdf = v.bsdf;
  const Frame& frame = v.frame;
  const vec3& wo = v.wo;
  const vec3& ng = v.ng;
  const vec3& albedo = v.albedo;
  const vec3& origin = v.origin;
  const bool transmits = v.transmits;
  const LightPicker& picker = v.picker;
  const vec3& beta = st.beta;
  const float bsdfShare = v.bsdfShare;

  // Light sampling (next-event estimation).
  if (half != Half::Bsdf && !bsdf.isDelta() && selector_.anySampled()) {
    // `k`: the how-manieth light of this vertex (dimensions of their own under `all`).
    // `e`: a picked emitter, or a whole light under `all`.
    const auto sampleOne = [&](const Emitter& e, float pick, uint32_t k) {
      const Light& light = lights[e.light];
      const vec2 u =
          smp.get2D(k == 0 ? dims::lightSample(depth) : dims::extraLightSample(depth, k));
      const LightSample ls = e.triangle == kWholeLight
                                 ? sampleLight(scene_, light, v.p, u, s_.lightSampling)
                                 : sampleEmitter(scene_, e, v.p, u, s_.lightSampling);
      const float side = glm::dot(ls.wi, ng);
      if (!(ls.pdf > 0.f) || isBlack(ls.Li) || side == 0.f || (side < 0.f && !transmits)) return;
      const vec3 wi = frame.toLocal(ls.wi);
      const vec3 f = bsdf.eval(wo, wi);
      if (isBlack(f)) return;
      const float cosI = std::abs(wi.z);
      float w = 1.f;
      if (!ls.delta && lightTechnique(light, s_) == LightTechnique::Mis) {
        // Guided: the density of the vertex's direction is the mixture's.
        const float pdfBsdf =
            v.guide ? bsdfShare * bsdf.pdf(wo, wi) + (1.f - bsdfShare) * v.guide->pdf(ls.wi)
                    : bsdf.pdf(wo, wi);
        const float q = !(pdfBsdf > 0.f) ? 0.f
                        : learnedQ > 0.f ? learnedQ
                                         : survival(depth, beta, f * cosI / pdfBsdf, albedo);
        w = misWeight(pick * ls.pdf, q * pdfBsdf, s_.heuristic);
      }
      if (w == 0.f) return;
      ++out.rays;
      const vec3 o = side > 0.f ? origin : offsetRayOrigin(v.p, -ng, v.error);
      shadow(PendingShadow{light.isInfinite() ? ShadowRay::toInfinity(o, ls.wi)
                                              : ShadowRay::segment(o, ls.point),
                           beta * f * ls.Li * (w * cosI / (pick * ls.pdf)), depth});
    };
    if (picker.all()) {
      uint32_t k = 0;
      for (const uint32_t li : selector_.sampledLights()) sampleOne(Emitter{li}, 1.f, k++);
    } else {
      // A single candidate needs no number (but the independent stream draws it regardless,
      // as it always has: its images stay bit for bit the same).
      const float u = picker.single() && smp.lowDiscrepancy() ? 0.5f
                                                               : smp.get1D(dims::lightPick(depth));
      const LightPick pk = picker.pick(u, v.p, v.pickN, v.lobe);
      if (pk.pmf > 0.f) sampleOne(pk.emitter, pk.pmf, 0);
    }
  }

  if (half == Half::Light) return false;
  // BSDF sampling: the same ray gathers direct light and continues the path.
  vec2 ub = smp.get2D(dims::bsdf(depth));
  std::optional<BsdfSample> bs;
  float pdfB = 0.f, pdfG = -1.f;
  uint32_t cell = ~0u;
  // Guided, the technique is chosen by the sample's first coordinate, which is then stretched
  // back over [0, 1): each technique's samples keep the stratification of the whole set (a
  // number of its own would leave each a random subset of it).
  constexpr float kBelowOne = 0x1.fffffep-1f;
  if (!v.guide) {
    bs = bsdf.needsLobeNumber() ? bsdf.sample(wo, ub, smp.get1D(dims::bsdfLobe(depth)))
                                : bsdf.sample(wo, ub);
    if (bs) pdfB = bs->pdf;
  } else if (ub.x < bsdfShare) {
    ub.x = std::min(ub.x / bsdfShare, kBelowOne);
    // Guided, from the BSDF: one-sample MIS, the density the mixture's. A delta lobe (which
    // the guide never reaches) is chosen with the BSDF's probability times bsdfShare.
    bs = bsdf.needsLobeNumber() ? bsdf.sample(wo, ub, smp.get1D(dims::bsdfLobe(depth)))
                                : bsdf.sample(wo, ub);
    if (bs && bs->delta) {
      bs->weight /= bsdfShare;
    } else if (bs) {
      pdfB = bs->pdf;
      pdfG = v.guide->pdf(frame.toWorld(bs->wi), cell);
      const float mix = bsdfShare * pdfB + (1.f - bsdfShare) * pdfG;
      bs->weight *= bs->pdf / mix;
      bs->pdf = mix;
    }
  } else {
    // Guided, from the guide.
    ub.x = std::min((ub.x - bsdfShare) / (1.f - bsdfShare), kBelowOne);
    const vec3 w = v.guide->sample(ub, pdfG, cell);
    const vec3 wiLocal = frame.toLocal(w);
    const vec3 f = bsdf.eval(wo, wiLocal);
    pdfB = bsdf.pdf(wo, wiLocal);
    const float mix = bsdfShare * pdfB + (1.f - bsdfShare) * pdfG;
    if (!isBlack(f) && mix > 0.f) bs = BsdfSample{wiLocal, f * std::abs(wiLocal.z) / mix, mix, false};
  }
  if (!bs) return false;
  // Unit up to rounding (an orthonormal frame and a unit wi): not renormalised.
  const vec3 wiWorld = frame.toWorld(bs->wi);
  // The shading normal must not send a reflection under the surface, nor a refraction above.
  const float sideOut = glm::dot(wiWorld, ng);
  if (bs->wi.z >= 0.f ? sideOut <= 0.f : sideOut >= 0.f) return false;
  // A learned factor was applied by the caller (traceLearned: it decided how many times this
  // runs); the density of the BSDF technique is then that many times p.
  const float q = learnedQ > 0.f ? learnedQ : survival(depth, beta, bs->weight, albedo);
  if (!(q > 0.f) || (learnedQ <= 0.f && q < 1.f && smp.get1D(dims::roulette(depth)) >= q))
    return false;
  st.beta *= bs->weight / q;
  st.lastPdfBsdf = pdfB;
  st.lastPdfGuide = pdfG;
  st.lastPdfMix = bs->pdf;
  st.lastWeight = bs->weight;
  st.lastGuideCell = cell;

  st.prevP = v.p;
  st.prevN = v.pickN;
  st.prevLobe = v.lobe;
  st.prevPdfBsdf = bs->pdf * q;
  st.prevDelta = bs->delta;
  st.prevPicker = picker;
  st.afterNonGlossy = st.afterNonGlossy || !bsdf.isGlossy();
  st.ray = Ray{sideOut > 0.f ? origin : offsetRayOrigin(v.p, -ng, v.error), wiWorld};
  ++st.depth;
  return true;
}

uint32_t PathTracer::attachGuide(const learning::GuideState& guide, Vertex& v,
                                 const vec3& p) const {
  if (v.bsdf.isDelta()) return ~0u;
  const uint32_t leaf = guide.binOf(p, v.ng);
  if (guide.trained()) {
    v.bsdfShare = guide.share(leaf);
    // A leaf whose BSDF draws everything still reads the guide's density under a learned
    // mix, at one vertex in 8 (chosen by a hash of its position): what a smaller share would
    // have cost is how it learns to change.
    if (v.bsdfShare < 1.f) {
      v.guide = &guide.at(leaf);
    } else if (s_.guideMix == GuideMix::Learned) {
      const uint32_t h = hashBits(p);
      if ((h & 7u) == 0u) v.guide = &guide.at(leaf);
    }
  }
  return leaf;
}

template <typename ShadowSink>
bool PathTracer::vertex(State& st, const Hit* hit, PathSampler& smp, PathSample& out,
                        ShadowSink&& shadow) const {
  if (st.trail) st.trail->arrived(out.L);
  Vertex v;
  if (!arrive(st, hit, smp, out, v, !isBiased(s_.survival) && st.depth >= s_.rrStartDepth))
    return false;
  if (!st.guide) return scatter(st, v, smp, out, shadow, Half::Both, 0.f);
  const uint32_t leaf = attachGuide(*st.guide, v, hit->p);
  const vec3 beta = st.beta;
  if (!scatter(st, v, smp, out, shadow, Half::Both, 0.f)) return false;
  if (st.trail && leaf != ~0u && !st.prevDelta && st.lastPdfMix > 0.f) {
    st.trail->entries.push_back({leaf, lastCell(*st.guide, leaf, st.lastGuideCell, st.ray.d),
                                 st.lastPdfBsdf, st.lastPdfGuide, st.lastPdfMix, beta, st.beta,
                                 st.lastWeight, vec3(0.f)});
    st.trail->open = true;
  }
  return true;
}

void PathTracer::trace(State& st, PathSampler& smp, PathSample& out) const {
  // Shadow rays are traced at once, one by one.
  const auto traceNow = [&](const PendingShadow& p) { resolve(p, scene_.occluded(p.ray), out); };
  for (;;) {
    Hit hit;
    ++out.rays;
    const bool found = scene_.intersect(st.ray, hit);
    if (!vertex(st, found ? &hit : nullptr, smp, out, traceNow)) break;
  }
}

void PathTracer::traceLearned(State& st, PathSampler& smp, PathSample& out, const LearnedPath& lp,
                              int budget, bool firstBranch, const Hit* firstHit) const {
  const auto traceNow = [&](const PendingShadow& p) { resolve(p, scene_.occluded(p.ray), out); };
  Hit hit;
  bool found;
  if (firstHit) {  // the camera ray, traced in a packet by the caller
    found = firstHit != &kEscaped;
    if (found) hit = *firstHit;
  } else {
    ++out.rays;
    found = scene_.intersect(st.ray, hit);
  }
  Vertex v;
  if (!arrive(st, found ? &hit : nullptr, smp, out, v, true)) return;
  const int depth = st.depth;

  // The guide's tree here, once it has learned (and the leaf it learns into).
  const uint32_t guideLeaf = lp.guide ? attachGuide(*lp.guide, v, hit.p) : ~0u;
  // The factor: learned where the cache knows the cell, else (the first iteration, or a
  // survival that does not learn) roulette by albedo. A delta vertex keeps its path (nothing
  // competes with its one direction).
  float n = 1.f;
  uint32_t key = ~0u;
  const learning::RrsState* state = lp.state;
  if (!v.bsdf.isDelta() && s_.survival != Survival::MaxDepth) {
    if (state && state->trained()) {
      const learning::RrsCell& cell = state->lookup(hit.p, st.ray.d, key);
      n = learning::rrsFactor(s_.survival, cell, st.beta / (lp.pixelEstimate + 0.01f),
                              state->imageFactor);
    } else {
      if (state) (void)state->lookup(hit.p, st.ray.d, key);  // learn from it all the same
      n = depth < s_.rrStartDepth ? 1.f : std::min(1.f, maxComponent(v.albedo));
    }
    n = learning::clampFactor(n, budget);
  }
  // The light sample once, weighed against n BSDF samples; then floor(n + u) continuations
  // (E = n), each weighted 1 / n (scatter).
  scatter(st, v, smp, out, traceNow, Half::Light, n);
  const int count = std::min(int(n + smp.get1D(dims::roulette(depth))), budget);
  if (firstBranch && lp.decisions) lp.decisions->push_back({depth, n, count});
  const int childBudget = std::max(1, budget / std::max(count, 1));
  const vec3 beta = st.beta;  // before this vertex's continuations
  for (int c = 0; c < count; ++c) {
    // The last continuation takes the path's state itself; the others a copy of it.
    State copy;
    if (c + 1 < count) copy = st;
    State& branch = c + 1 < count ? copy : st;
    PathSampler other;
    if (c > 0) other = smp.branch(depth, uint32_t(c));
    PathSampler& s = c == 0 ? smp : other;
    const vec3 L0 = out.L;
    const uint32_t rays0 = out.rays;
    const bool alive = scatter(branch, v, s, out, traceNow, Half::Bsdf, n);
    // What the guide learns from this continuation: its direction and density, and the
    // throughput that what comes back along it will carry.
    const vec3 wi = branch.ray.d, betaAfter = branch.beta, weight = branch.lastWeight;
    const float pdfB = branch.lastPdfBsdf, pdfG = branch.lastPdfGuide, pdf = branch.lastPdfMix;
    const uint32_t cell = branch.lastGuideCell;
    const bool guided = alive && lp.guideTraining && guideLeaf != ~0u && !branch.prevDelta;
    if (alive) traceLearned(branch, s, out, lp, childBudget, firstBranch && c == 0, nullptr);
    if (guided && pdf > 0.f) {
      const vec3 li = divideWherePositive(out.L - L0, betaAfter);
      lp.guideTraining->push_back(guideRecord(guideLeaf, lastCell(*lp.guide, guideLeaf, cell, wi),
                                              li, beta, weight, pdfB, pdfG, pdf));
    }
    if (lp.training && key != ~0u) {
      // Lr: the light this continuation brought back, before the path's throughput and the
      // 1 / n (so that it estimates the same whatever n was).
      lp.training->records.push_back(
          {key, float(out.rays - rays0), divideWherePositive((out.L - L0) * n, beta)});
    }
  }
}

namespace {

// The camera sample's cost, and its squared error relative to its pixel estimate.
void addPixelSums(const LearnedPath& lp, const PathSample& out) {
  if (!lp.training) return;
  learning::RrsPixelSums& px = lp.training->pixels;
  px.cost += out.rays;
  px.samples += 1;
  if (lp.state && lp.state->trained()) {
    const vec3 d = (out.L - lp.pixelEstimate) / (lp.pixelEstimate + 0.01f);
    const double e = (double(d.x) * d.x + double(d.y) * d.y + double(d.z) * d.z) / 3.0;
    if (std::isfinite(e)) {
      px.squareError += e;
      px.errorSamples += 1;
    }
  }
}

}  // namespace

PathTracer::GuideTrail* PathTracer::guideTrails() {
  static thread_local GuideTrail trails[kBlockLanes];
  return trails;
}

void PathTracer::followGuide(State& st, const LearnedPath& lp, GuideTrail& trail) {
  st.guide = lp.guide;
  trail.entries.clear();
  trail.open = false;
  st.trail = lp.guide && lp.guideTraining ? &trail : nullptr;
}

void PathTracer::teachGuide(const State& st, const LearnedPath& lp, const PathSample& out) {
  if (!st.trail) return;
  const auto& entries = st.trail->entries;
  // (An entry still open never arrived: nothing came back along it to learn from.)
  for (size_t i = 0; i + (st.trail->open ? 1 : 0) < entries.size(); ++i) {
    const GuideTrail::Entry& e = entries[i];
    lp.guideTraining->push_back(guideRecord(e.leaf, e.cell,
                                            divideWherePositive(out.L - e.L0, e.betaAfter),
                                            e.beta, e.weight, e.pdfBsdf, e.pdfGuide, e.pdfMix));
  }
}

PathSample PathTracer::LiLearned(Ray ray, PathSampler& smp, const LearnedPath& lp) const {
  PathSample out;
  State st;
  start(st, ray, selector_.picker(false));
  if (!learnsInIterations(s_)) {
    trace(st, smp, out);
    return out;
  }
  if (!isLearned(s_.survival)) {  // guiding alone: the path traced as always
    followGuide(st, lp, guideTrails()[0]);
    trace(st, smp, out);
    teachGuide(st, lp, out);
    return out;
  }
  traceLearned(st, smp, out, lp, learning::kMaxPaths, true, nullptr);
  addPixelSums(lp, out);
  return out;
}

void PathTracer::LiLearnedBlock(const Ray* rays, PathSampler* smp, const LearnedPath* lp, int n,
                                PathSample* out) const {
  n = std::min(n, kBlockLanes);
  if (!packets_ || !learnsInIterations(s_)) {
    for (int i = 0; i < n; ++i) out[i] = LiLearned(rays[i], smp[i], lp[i]);
    return;
  }
  if (!isLearned(s_.survival)) {  // guiding alone: the packets of LiBlock
    liPackets(rays, smp, n, out, lp);
    return;
  }
  Hit hits[kBlockLanes];
  bool found[kBlockLanes];
  scene_.intersect16(rays, n, hits, found);
  const LightPicker cameraPicker = selector_.picker(false);
  for (int i = 0; i < n; ++i) {
    out[i].clear();
    out[i].rays = 1;
    State st;
    start(st, rays[i], cameraPicker);
    traceLearned(st, smp[i], out[i], lp[i], learning::kMaxPaths, true,
                 found[i] ? &hits[i] : &kEscaped);
    addPixelSums(lp[i], out[i]);
  }
}

bool PathTracer::firstVertex(const Ray& ray, Hit& hit, Vertex& v) const {
  if (!scene_.intersect(ray, hit)) return false;
  // arrive() as for a camera ray, into scratch state: its shading, frame and BSDF.
  State st;
  start(st, ray, selector_.picker(false));
  PathSampler smp;  // not drawn from: arrive() only prepares points of low-discrepancy samplers
  PathSample scratch;
  return arrive(st, &hit, smp, scratch, v, false) && !v.bsdf.isDelta();
}

float PathTracer::firstVertexFactor(const Ray& ray, const learning::RrsState& state,
                                    const vec3& pixelEstimate) const {
  Hit hit;
  Vertex v;
  if (!state.trained() || !firstVertex(ray, hit, v)) return std::numeric_limits<float>::quiet_NaN();
  uint32_t key;
  const learning::RrsCell& cell = state.lookup(hit.p, ray.d, key);
  return learning::clampFactor(
      learning::rrsFactor(s_.survival, cell, vec3(1.f) / (pixelEstimate + 0.01f),
                          state.imageFactor),
      learning::kMaxPaths);
}

bool PathTracer::firstVertexDistributions(const Ray& ray, const learning::GuideState& guide,
                                          int w, int h, std::vector<float>& guidePdf,
                                          std::vector<float>& bsdfPdf) const {
  guidePdf.clear();
  bsdfPdf.clear();
  Hit hit;
  Vertex v;
  if (!guide.trained() || w < 1 || h < 1 || !firstVertex(ray, hit, v)) return false;
  const learning::DTree& tree = guide.at(guide.binOf(hit.p, v.ng));
  guidePdf.resize(size_t(w) * h);
  bsdfPdf.resize(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float theta = kPi * (float(y) + 0.5f) / float(h);
      const float phi = 2.f * kPi * (float(x) + 0.5f) / float(w);
      const vec3 d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                   std::cos(theta));
      guidePdf[size_t(y) * w + x] = tree.pdf(d);
      bsdfPdf[size_t(y) * w + x] = v.bsdf.pdf(v.wo, v.frame.toLocal(d));
    }
  return true;
}

float PathTracer::firstVertexGuideShare(const Ray& ray, const learning::GuideState& guide) const {
  Hit hit;
  Vertex v;
  if (!guide.trained() || !firstVertex(ray, hit, v)) return std::numeric_limits<float>::quiet_NaN();
  return 1.f - guide.share(guide.binOf(hit.p, v.ng));
}

PathSample PathTracer::Li(Ray ray, PathSampler& smp) const {
  if (learnsInIterations(s_)) return LiLearned(ray, smp, LearnedPath{});
  PathSample out;
  State st;
  start(st, ray, selector_.picker(false));
  trace(st, smp, out);
  return out;
}

PathSample PathTracer::Li(Ray ray, Pcg32& rng) const {
  PathSampler smp(rng);
  const PathSample out = Li(ray, smp);
  rng = smp.rng();
  return out;
}

void PathTracer::LiBlock(const Ray* rays, Pcg32* rngs, int n, PathSample* out) const {
  n = std::min(n, kBlockLanes);
  PathSampler smp[kBlockLanes];
  for (int i = 0; i < n; ++i) smp[i] = PathSampler(rngs[i]);
  LiBlock(rays, smp, n, out);
  for (int i = 0; i < n; ++i) rngs[i] = smp[i].rng();
}

void PathTracer::LiBlock(const Ray* rays, PathSampler* smp, int n, PathSample* out) const {
  n = std::min(n, kBlockLanes);
  if (!packets_ || learnsInIterations(s_)) {
    for (int i = 0; i < n; ++i) out[i] = Li(rays[i], smp[i]);
    return;
  }
  liPackets(rays, smp, n, out, nullptr);
}

void PathTracer::liPackets(const Ray* rays, PathSampler* smp, int n, PathSample* out,
                           const LearnedPath* lp) const {
  // States and samples filled in place: assigned whole from temporaries they cost partial-store
  // forwarding stalls, measured 25 % of this function before.
  State st[kBlockLanes];
  Hit hits[kBlockLanes];
  bool found[kBlockLanes], alive[kBlockLanes];
  const LightPicker cameraPicker = selector_.picker(false);
  for (int i = 0; i < n; ++i) {
    out[i].clear();
    out[i].rays = 1;
    start(st[i], rays[i], cameraPicker);
    if (lp) followGuide(st[i], lp[i], guideTrails()[i]);
  }
  scene_.intersect16(rays, n, hits, found);

  // The first vertex of every lane; its shadow rays are gathered into packets of 16 (a lane
  // may add several, with `--lights all`), traced when full and after the last lane. A lane's
  // contributions still arrive in its own order: nothing else is added to it until its next
  // vertex.
  PendingShadow pending[kBlockLanes];
  int lane[kBlockLanes];
  int queued = 0;
  const auto flush = [&] {
    ShadowRay sr[kBlockLanes];
    bool blocked[kBlockLanes];
    for (int k = 0; k < queued; ++k) sr[k] = pending[k].ray;
    scene_.occluded16(sr, queued, blocked);
    for (int k = 0; k < queued; ++k) resolve(pending[k], blocked[k], out[lane[k]]);
    queued = 0;
  };
  for (int i = 0; i < n; ++i) {
    const auto enqueue = [&](const PendingShadow& p) {
      if (queued == kBlockLanes) flush();
      pending[queued] = p;
      lane[queued++] = i;
    };
    alive[i] = vertex(st[i], found[i] ? &hits[i] : nullptr, smp[i], out[i], enqueue);
  }
  if (queued) flush();

  // The rest of each path, alone: its rays are incoherent, packets would not pay.
  for (int i = 0; i < n; ++i) {
    if (alive[i]) trace(st[i], smp[i], out[i]);
    if (lp) teachGuide(st[i], lp[i], out[i]);
  }
}

}  // namespace paprsek
