#include "integrator/path_tracer.h"

#include "core/ray_offset.h"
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
  }
  return 1.f;
}

PathSample PathTracer::Li(Ray ray, Pcg32& rng) const {
  PathSample out;
  const auto& lights = scene_.lights();
  const EnvironmentMap* env = scene_.environment();

  // `vertex` is the scattering vertex that gathered a contribution: 0 = the camera.
  const auto add = [&](int vertex, bool viaLightSample, const vec3& c) {
    const Part part = vertex == 0   ? Part::Emitted
                      : vertex == 1 ? (viaLightSample ? Part::DirectLight : Part::DirectBsdf)
                                    : Part::Indirect;
    out.parts[int(part)] += c;
    out.L += c;
  };

  vec3 beta(1.f);
  bool afterNonGlossy = false;
  // The previous scattering vertex, for weighting emission found by its BSDF ray.
  vec3 prevP(0.f);
  float prevPdfBsdf = 0.f;  // q * p_bsdf: the density of the path actually continuing there
  bool prevDelta = true;    // the camera, or a delta lobe: no light sample competed
  LightPicker prevPicker = selector_.picker(false);
  // MIS weight of emission from light `l` reached by the previous vertex's BSDF ray, given the
  // light-sampling density of that direction (without the pick probability).
  const auto emissionWeight = [&](int32_t l, auto&& pdfLight) -> float {
    if (prevDelta) return 1.f;
    switch (lightTechnique(lights[l], s_)) {
      case LightTechnique::BsdfOnly:
        return 1.f;
      case LightTechnique::LightOnly:
        return 0.f;
      case LightTechnique::Mis:
        break;
    }
    return misWeight(prevPdfBsdf, prevPicker.pmf(uint32_t(l)) * pdfLight(), s_.heuristic);
  };

  for (int depth = 1;; ++depth) {  // depth: index of the vertex this ray finds
    Hit hit;
    ++out.rays;
    if (!scene_.intersect(ray, hit)) {
      if (env) {
        const float w = emissionWeight(scene_.environmentLight(), [&] { return env->pdf(ray.d); });
        if (w > 0.f) add(depth - 1, false, beta * env->eval(ray.d) * w);
      }
      break;
    }

    if (hit.light >= 0) {
      const Light& light = lights[hit.light];
      const vec3 Le = emittedRadiance(light, hit.ng, -ray.d);
      if (!isBlack(Le)) {
        const float w = emissionWeight(
            hit.light, [&] { return lightPdf(scene_, light, prevP, ray.d, hit.p, hit.ng); });
        if (w > 0.f) add(depth - 1, false, beta * Le * w);
      }
    }

    if (depth > s_.maxDepth) {
      out.capped = !isBiased(s_.survival);
      break;
    }
    const MaterialDesc& mat = scene_.materials()[hit.material];
    const Bsdf bsdf(mat);
    if (bsdf.isBlack()) break;

    // Two-sided: orient the normals towards the viewer.
    const vec3 woWorld = -ray.d;
    vec3 ng = hit.ng, ns = hit.ns;
    if (glm::dot(ng, woWorld) < 0.f) ng = -ng, ns = -ns;
    Frame frame(ns);
    vec3 wo = frame.toLocal(woWorld);
    if (wo.z <= 0.f) {  // the shading normal faces away: fall back to the geometric one
      frame = Frame(ng);
      wo = frame.toLocal(woWorld);
    }
    const vec3 albedo = bsdf.albedo(wo);
    if (depth == 1) {
      out.albedo = albedo;
      out.normal = frame.n;
    }
    const vec3 origin = offsetRayOrigin(hit.p, ng, hit.error);

    // Light sampling (next-event estimation).
    const LightPicker picker = selector_.picker(afterNonGlossy);
    if (!bsdf.isDelta() && selector_.anySampled()) {
      const auto sampleOne = [&](uint32_t li, float pick) {
        const Light& light = lights[li];
        const LightSample ls = sampleLight(scene_, light, hit.p, rng.next2D());
        if (!(ls.pdf > 0.f) || isBlack(ls.Li) || glm::dot(ls.wi, ng) <= 0.f) return;
        const vec3 wi = frame.toLocal(ls.wi);
        const vec3 f = bsdf.eval(wo, wi);
        if (isBlack(f)) return;
        const float cosI = std::abs(wi.z);
        float w = 1.f;
        if (!ls.delta && lightTechnique(light, s_) == LightTechnique::Mis) {
          const float pdfBsdf = bsdf.pdf(wo, wi);
          const float q = pdfBsdf > 0.f ? survival(depth, beta, f * cosI / pdfBsdf, albedo) : 0.f;
          w = misWeight(pick * ls.pdf, q * pdfBsdf, s_.heuristic);
        }
        if (w == 0.f) return;
        ++out.rays;
        if (light.isInfinite() ? scene_.occludedToInfinity(origin, ls.wi)
                               : scene_.occluded(origin, ls.point))
          return;
        add(depth, true, beta * f * ls.Li * (w * cosI / (pick * ls.pdf)));
      };
      if (picker.all()) {
        for (const uint32_t li : selector_.sampledLights()) sampleOne(li, 1.f);
      } else {
        float pick;
        const uint32_t li = picker.pick(rng.next1D(), &pick);
        sampleOne(li, pick);
      }
    }

    // BSDF sampling: the same ray gathers direct light and continues the path.
    const auto bs = bsdf.sample(wo, rng.next2D());
    if (!bs) break;
    const vec3 wiWorld = glm::normalize(frame.toWorld(bs->wi));
    if (glm::dot(wiWorld, ng) <= 0.f) break;  // shading normal points under the surface
    const float q = survival(depth, beta, bs->weight, albedo);
    if (!(q > 0.f) || (q < 1.f && rng.next1D() >= q)) break;
    beta *= bs->weight / q;

    prevP = hit.p;
    prevPdfBsdf = bs->pdf * q;
    prevDelta = bs->delta;
    prevPicker = picker;
    afterNonGlossy = afterNonGlossy || !bsdf.isGlossy();
    ray = Ray{origin, wiWorld};
  }
  return out;
}

}  // namespace paprsek
