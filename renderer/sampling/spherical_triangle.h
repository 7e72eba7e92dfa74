// The solid angle a planar triangle subtends at a point, and uniform sampling of that solid
// angle (the spherical triangle: the planar one projected onto the unit sphere around the
// point). Used by integrator/light_sampling.cpp for `--light-sampling solid-angle|auto`.
//
// Formulas:
//  - solid angle: Van Oosterom and Strackee, "The Solid Angle of a Plane Triangle", IEEE Trans.
//    Biomedical Engineering 30(2), 1983:
//      tan(Omega / 2) = |a . (b x c)| / (|a||b||c| + (a.b)|c| + (a.c)|b| + (b.c)|a|),
//    with a, b, c the vertices relative to the point, evaluated by atan2 so Omega in [0, 2 pi].
//  - sampling: Arvo, "Stratified Sampling of Spherical Triangles", SIGGRAPH 1995. u.x chooses
//    the sub-triangle A B C' of area u.x Omega (C' on the arc AC), u.y the point on the arc
//    from B to C' with 1 - cos(angle from B) uniform in [0, 1 - cos(arc BC')]. Instead of
//    Arvo's cos(arc AC') (which loses everything to cancellation for small triangles) the arc
//    AC' = b' comes from the classical formula for the spherical excess E of a triangle given
//    two sides and the included angle (Todhunter, "Spherical Trigonometry", 1886, chapter on
//    the area of a spherical triangle):
//      tan(E / 2) = tan(b'/2) tan(c/2) sin(alpha) / (1 + tan(b'/2) tan(c/2) cos(alpha)),
//    solved for the sub-triangle area E = u.x Omega:
//      tan(b'/2) = sin(E/2) / (tan(c/2) sin(alpha - E/2)).
//    The map is continuous, area preserving (its solid-angle Jacobian is the constant Omega)
//    and monotone in u.x (sub-triangle area) and in u.y (position along the arc), so
//    stratified and low-discrepancy points stay stratified on the sphere. No rejection.
//
// Precision: everything is evaluated in double from the float vertices and point, and every
// quantity that cancels for small or distant triangles is formed from edge vectors
// (p1 - p0, p2 - p0) instead of differences of directions: the triple product is
// (p0 - x) . ((p1 - p0) x (p2 - p0)), the cross products of directions are (p0 - x) x edge.
// What is left is the float direction the caller finally uses: a unit float vector is only
// good to a few 1e-8 rad, so a triangle must be many times wider than that.
//
// Fallback criterion (solidAngleSampleable): solid-angle sampling is used for a triangle seen
// from x iff
//      2 Omega / maxChord >= h = kSphericalTriangleMinHeight = 1e-4 rad  and  Omega >= h^2 / 2,
// where maxChord is the longest chord between the unit vertex directions (from the arcs'
// cosines, sqrt(2 - 2 cos); the floor on Omega, 5e-9 sr, keeps the criterion clear of that
// formula's cancellation for arcs below 1e-8 rad; a triangle of height h has Omega >= h^2/2
// anyway unless it is a sliver, which fails the first test). 2 Omega / maxChord is
// the triangle's height over its longest side (exact for small triangles), i.e. its narrowest
// angular width: tiny, distant, thin (sliver) and grazing triangles all fail it. At the
// threshold the float direction's error (~1e-7 rad) is 1e-3 of the width. Otherwise the
// caller samples by area (tiny triangles then have a nearly constant area density anyway).
// A point in the triangle's plane (Omega = 0) always fails.
#pragma once

#include "core/math.h"

namespace paprsek {

inline constexpr double kSphericalTriangleMinHeight = 1e-4;

struct SphericalTriangleInfo {
  double solidAngle = 0.0;  ///< Omega in [0, 2 pi] sr
  double maxChord = 0.0;    ///< longest |d_i/|d_i| - d_j/|d_j||, in [0, 2]
  bool sampleable = false;  ///< the fallback criterion above
  bool inFront = false;     ///< x is on the side (p1 - p0) x (p2 - p0) points to
};

/// The triangle (p0, p1, p2) as seen from `x`: vertices relative to x and edges in double,
/// and its info. Built once per (point, triangle) and shared by the pick and the sampling.
struct SphericalTriangle {
  dvec3 d0, d1, d2;  ///< p_i - x
  dvec3 e01, e02;    ///< p1 - p0, p2 - p0 (from the vertices: no cancellation when x is far)
  dvec3 n;           ///< e01 x e02
  double l0, l1, l2;  ///< |d_i|
  double triple;      ///< d0 . n: negative when x is in front of the winding
  SphericalTriangleInfo info;
};

/// Out of line on purpose: sampleLight and lightPdf both decide with it and must decide
/// identically.
SphericalTriangle makeSphericalTriangle(const vec3& x, const vec3& p0, const vec3& p1,
                                        const vec3& p2);

/// Solid angle of the triangle (p0, p1, p2) seen from `x` (Van Oosterom and Strackee 1983).
/// 0 when x is in the triangle's plane or the triangle is degenerate.
inline double triangleSolidAngle(const vec3& x, const vec3& p0, const vec3& p1,
                                 const vec3& p2) {
  return makeSphericalTriangle(x, p0, p1, p2).info.solidAngle;
}

/// The solid angle, the longest chord and the fallback criterion.
inline SphericalTriangleInfo sphericalTriangleInfo(const vec3& x, const vec3& p0, const vec3& p1,
                                                   const vec3& p2) {
  return makeSphericalTriangle(x, p0, p1, p2).info;
}

struct SphericalTriangleSample {
  dvec3 direction{0.0};  ///< unit, from x towards the triangle
  double b1 = 0, b2 = 0;  ///< barycentrics of the point `direction` finds on the planar
                          ///< triangle: (1 - b1 - b2) p0 + b1 p1 + b2 p2 (clamped onto it)
  double pdf = 0;         ///< 1 / Omega per steradian; 0: not sampleable (no sample)
};

/// Uniform direction in the spherical triangle (Arvo 1995, see above) for u in [0,1)^2.
/// Returns pdf 0 when the triangle fails the fallback criterion.
SphericalTriangleSample sampleSphericalTriangle(const SphericalTriangle& t, vec2 u);
inline SphericalTriangleSample sampleSphericalTriangle(const vec3& x, const vec3& p0,
                                                       const vec3& p1, const vec3& p2, vec2 u) {
  return sampleSphericalTriangle(makeSphericalTriangle(x, p0, p1, p2), u);
}

}  // namespace paprsek
