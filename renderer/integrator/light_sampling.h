// Light sampling: a point on a light as seen from a shading point, and the density of such a
// sample. Emissive triangle meshes are sampled by area or by solid angle (see below), exact
// spheres by the solid angle of their visible cap (by area from inside), point lights (delta)
// and the environment by its map (lights/environment.h). Every pdf returned here is per solid
// angle at the reference point and excludes the light-pick probability, which light selection
// (light_selection.h) supplies. The lights are lights/light.h; this reads their shapes from the
// Scene, hence integrator/.
#pragma once

#include <cstdint>

#include "core/math.h"
#include "core/settings.h"
#include "lights/light.h"
#include "scene/scene.h"

namespace paprsek {

struct LightSample {
  vec3 wi{0.f};     ///< unit direction from the reference point to the light
  vec3 point{0.f};  ///< the sampled point, already offset off the light's surface
  vec3 Li{0.f};     ///< radiance arriving along wi (for a point light: I / d^2)
  float pdf = 0.f;  ///< solid angle density (1 for a delta light)
  bool delta = false;
};

/// Mesh lights under LightSampling::SolidAngle and ::Auto (the mode changes nothing else).
/// The triangles' solid angles, their fallback criterion and the sampling are in
/// sampling/spherical_triangle.h. Two strategies, chosen per shading point `ref`:
///  whole emitter  a mesh of at most kSolidAngleMeshMaxTriangles triangles picks a triangle
///                 with probability proportional to its solid angle w_i = Omega_i (0 for a
///                 triangle whose back faces ref on a one-sided emitter) and samples it
///                 uniformly: the density is 1 / sum w over the whole emitter. Used iff
///                 sum w > 0 and every triangle with w_i > 0 passes the fallback criterion.
///  per triangle   otherwise: the triangle is picked by area from u.x as under `area`; it is
///                 then sampled uniformly in its solid angle iff it passes the fallback
///                 criterion (and, under auto, the triangle's own bound test below), else by
///                 area.
/// Either way u.x picks the triangle and its remainder, rescaled to [0,1), drives the
/// triangle's first coordinate, so stratified 2D input stays stratified. Every choice is a
/// deterministic function of (ref, mesh, mode) that lightPdf repeats.
///
/// Auto: solid angle where the emitter is large against its distance, by its bounding sphere
/// (centre c, radius r, Light::boundCenter/boundRadius): iff r >= kAutoMinBoundSine |c - ref|
/// (ref inside the sphere included), else everything by area. For a planar emitter the area
/// sampler's density d^2 / (A cos) = d^3 / (A h) then varies across it by up to
/// ((D + r) / (D - r))^3 (3.4 at the threshold, D = |c - ref|) however grazing the view: it is
/// the spread of d, not the solid angle, that costs the area sampler (a grazing emitter has a
/// small solid angle and the widest spread). The per-triangle strategy applies the same test
/// to the picked triangle's sphere (centroid, farthest vertex). Below the threshold solid
/// angle does not pay for its cost (measured on the Cornell box, see the commit message).
inline constexpr uint32_t kSolidAngleMeshMaxTriangles = 8;
inline constexpr float kAutoMinBoundSine = 0.2f;

/// Samples a point on `light` as seen from `ref`. pdf == 0 means no sample. `mode` matters for
/// mesh lights only; LightSampling::Area is the sampler the renderer always had.
LightSample sampleLight(const Scene& scene, const Light& light, const vec3& ref, vec2 u,
                        LightSampling mode = LightSampling::Area);

/// Solid-angle density with which sampleLight(..., mode) would produce the direction `wi` from
/// `ref`, given that the ray (ref, wi) first hits the light at `hitPoint` with geometric normal
/// `hitNg` on primitive `hitPrimitive` (Hit::primitive: the mesh triangle; unused for other
/// lights and under `area`).
float lightPdf(const Scene& scene, const Light& light, const vec3& ref, const vec3& wi,
               const vec3& hitPoint, const vec3& hitNg, uint32_t hitPrimitive,
               LightSampling mode = LightSampling::Area);
/// The same under LightSampling::Area, which needs no primitive.
inline float lightPdf(const Scene& scene, const Light& light, const vec3& ref, const vec3& wi,
                      const vec3& hitPoint, const vec3& hitNg) {
  return lightPdf(scene, light, ref, wi, hitPoint, hitNg, 0, LightSampling::Area);
}

/// sampleLight and lightPdf for an emitter: for a mesh triangle, the point is sampled on that
/// triangle alone and the density is conditional on it (by area, or by its solid angle under
/// `solid-angle`, and under `auto` where the triangle's own bounding sphere passes auto's test;
/// the per-triangle strategy above without the pick); for any other emitter, the whole light's.
/// `e.light` indexes scene.lights().
LightSample sampleEmitter(const Scene& scene, const Emitter& e, const vec3& ref, vec2 u,
                          LightSampling mode = LightSampling::Area);
float emitterPdf(const Scene& scene, const Emitter& e, const vec3& ref, const vec3& wi,
                 const vec3& hitPoint, const vec3& hitNg, LightSampling mode = LightSampling::Area);

}  // namespace paprsek
