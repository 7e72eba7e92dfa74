#include "sampling/spherical_triangle.h"

#include <cmath>

namespace paprsek {
namespace {

// The triangle relative to x, in double. d_i = p_i - x; the edges come from the vertices
// directly so that they keep their precision when x is far away.
struct Setup {
  dvec3 d0, d1, d2, e01, e02, n;  // n = e01 x e02 (twice the area times the winding normal)
  double l0, l1, l2;
  double triple;  // d0 . (d1 x d2) = d0 . n: negative when x is in front of the winding
};

Setup makeSetup(const vec3& x, const vec3& p0, const vec3& p1, const vec3& p2) {
  Setup s;
  const dvec3 xd(x), q0(p0), q1(p1), q2(p2);
  s.d0 = q0 - xd;
  s.d1 = q1 - xd;
  s.d2 = q2 - xd;
  s.e01 = q1 - q0;
  s.e02 = q2 - q0;
  s.n = glm::cross(s.e01, s.e02);
  s.l0 = glm::length(s.d0);
  s.l1 = glm::length(s.d1);
  s.l2 = glm::length(s.d2);
  s.triple = glm::dot(s.d0, s.n);
  return s;
}

double solidAngleOf(const Setup& s) {
  if (s.triple == 0.0 || !(s.l0 > 0.0) || !(s.l1 > 0.0) || !(s.l2 > 0.0)) return 0.0;
  const double den = s.l0 * s.l1 * s.l2 + glm::dot(s.d0, s.d1) * s.l2 +
                     glm::dot(s.d0, s.d2) * s.l1 + glm::dot(s.d1, s.d2) * s.l0;
  const double omega = 2.0 * std::atan2(std::abs(s.triple), den);
  return std::isfinite(omega) ? omega : 0.0;
}

SphericalTriangleInfo infoOf(const Setup& s) {
  SphericalTriangleInfo info;
  info.solidAngle = solidAngleOf(s);
  info.inFront = s.triple < 0.0;
  if (!(info.solidAngle > 0.0)) return info;
  const dvec3 a = s.d0 / s.l0, b = s.d1 / s.l1, c = s.d2 / s.l2;
  info.maxChord =
      std::max({glm::length(a - b), glm::length(b - c), glm::length(c - a)});
  info.sampleable = 2.0 * info.solidAngle >= kSphericalTriangleMinHeight * info.maxChord;
  return info;
}

}  // namespace

double triangleSolidAngle(const vec3& x, const vec3& p0, const vec3& p1, const vec3& p2) {
  return solidAngleOf(makeSetup(x, p0, p1, p2));
}

SphericalTriangleInfo sphericalTriangleInfo(const vec3& x, const vec3& p0, const vec3& p1,
                                            const vec3& p2) {
  return infoOf(makeSetup(x, p0, p1, p2));
}

SphericalTriangleSample sampleSphericalTriangle(const vec3& x, const vec3& p0, const vec3& p1,
                                                const vec3& p2, vec2 u) {
  SphericalTriangleSample out;
  const Setup s = makeSetup(x, p0, p1, p2);
  const SphericalTriangleInfo info = infoOf(s);
  if (!info.sampleable) return out;
  const double omega = info.solidAngle;

  // Orient A B C counter-clockwise seen from x (A . (B x C) > 0): A = p0, and B, C are p1, p2
  // or p2, p1. Only the sampling uses this order; the barycentrics refer to p0, p1, p2.
  const bool swap = s.triple < 0.0;
  const dvec3& dB = swap ? s.d2 : s.d1;
  const dvec3& eB = swap ? s.e02 : s.e01;  // B - A
  const dvec3& eC = swap ? s.e01 : s.e02;  // C - A
  const double lB = swap ? s.l2 : s.l1;
  const double triple = std::abs(s.triple);

  // Cross products of directions from edges: d0 x dB = d0 x (B - A), no cancellation.
  const dvec3 nAB = glm::cross(s.d0, eB), nAC = glm::cross(s.d0, eC);
  // Interior angle alpha at A (between the planes through x, A, B and x, A, C), in (0, pi):
  // sin ~ |d0| (d0 . (dB x dC)), cos ~ (d0 x dB) . (d0 x dC), both scaled by |d0|^2 |dB| |dC|.
  const double alpha = std::atan2(s.l0 * triple, glm::dot(nAB, nAC));
  // tan(c / 2) = sin c / (1 + cos c) for the arc c = AB.
  const double tanHalfC = glm::length(nAB) / (s.l0 * lB + glm::dot(s.d0, dB));
  const dvec3 A = s.d0 / s.l0, B = dB / lB;
  const dvec3 tAC = glm::normalize(glm::cross(nAC, s.d0));  // unit tangent at A towards C

  // Sub-triangle A B C' of area E = u.x Omega: C' at arc b' from A along AC, with
  // tan(b'/2) = sin(E/2) / (tan(c/2) sin(alpha - E/2)).
  const double halfE = 0.5 * double(u.x) * omega;
  const double den = tanHalfC * std::sin(alpha - halfE);
  const double t = std::sin(halfE) / den;
  dvec3 Cp;
  if (den > 0.0 && std::isfinite(t)) {
    const double t2 = t * t;
    Cp = ((1.0 - t2) * A + (2.0 * t) * tAC) / (1.0 + t2);
  } else {
    Cp = (swap ? s.d1 : s.d2) / (swap ? s.l1 : s.l2);  // the limit E -> Omega: C' = C
  }

  // On the arc from B to C': 1 - cos(phi) uniform in [0, 1 - cos(BC')], where
  // 1 - cos(BC') = |B - C'|^2 / 2 keeps its precision for short arcs.
  const dvec3 bc = Cp - B;
  const double m = double(u.y) * 0.5 * glm::dot(bc, bc);
  const double cosPhi = 1.0 - m, sinPhi = std::sqrt(std::max(0.0, m * (2.0 - m)));
  const dvec3 tangent = bc - glm::dot(bc, B) * B;  // C' - (C'.B) B
  const double tl = glm::length(tangent);
  const dvec3 P = tl > 0.0 ? glm::normalize(cosPhi * B + (sinPhi / tl) * tangent) : B;

  // The point P finds on the triangle's plane, as barycentrics of p0, p1, p2.
  const double pn = glm::dot(P, s.n);
  if (pn == 0.0) return out;  // unreachable for a sampleable triangle
  const dvec3 q = (s.triple / pn) * P - s.d0;  // X - p0
  const double nn = glm::dot(s.n, s.n);
  double b1 = glm::dot(glm::cross(q, s.e02), s.n) / nn;
  double b2 = glm::dot(glm::cross(s.e01, q), s.n) / nn;
  b1 = std::max(0.0, b1);
  b2 = std::max(0.0, b2);
  if (b1 + b2 > 1.0) {
    const double sum = b1 + b2;
    b1 /= sum;
    b2 /= sum;
  }
  if (!std::isfinite(b1) || !std::isfinite(b2)) return out;
  out.direction = P;
  out.b1 = b1;
  out.b2 = b2;
  out.pdf = 1.0 / omega;
  return out;
}

}  // namespace paprsek
