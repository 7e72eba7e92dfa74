#include "sampling/spherical_triangle.h"

#include <cmath>

namespace paprsek {

SphericalTriangle makeSphericalTriangle(const vec3& x, const vec3& p0, const vec3& p1,
                                        const vec3& p2) {
  SphericalTriangle s;
  const dvec3 xd(x), q0(p0), q1(p1), q2(p2);
  s.d0 = q0 - xd;
  s.d1 = q1 - xd;
  s.d2 = q2 - xd;
  s.e01 = q1 - q0;
  s.e02 = q2 - q0;
  s.n = glm::cross(s.e01, s.e02);
  s.l0 = std::sqrt(glm::dot(s.d0, s.d0));
  s.l1 = std::sqrt(glm::dot(s.d1, s.d1));
  s.l2 = std::sqrt(glm::dot(s.d2, s.d2));
  s.triple = glm::dot(s.d0, s.n);  // = d0 . (d1 x d2), without its cancellation
  SphericalTriangleInfo& info = s.info;
  info.inFront = s.triple < 0.0;
  if (s.triple == 0.0 || !(s.l0 > 0.0) || !(s.l1 > 0.0) || !(s.l2 > 0.0)) return s;
  // Van Oosterom and Strackee, numerator and denominator divided by |d0||d1||d2|: the cosines
  // of the three arcs.
  const double r0 = 1.0 / s.l0, r1 = 1.0 / s.l1, r2 = 1.0 / s.l2;
  const double c01 = glm::dot(s.d0, s.d1) * (r0 * r1), c02 = glm::dot(s.d0, s.d2) * (r0 * r2),
               c12 = glm::dot(s.d1, s.d2) * (r1 * r2);
  const double omega =
      2.0 * std::atan2(std::abs(s.triple) * (r0 * r1 * r2), 1.0 + c01 + c02 + c12);
  if (!(omega > 0.0) || !std::isfinite(omega)) return s;
  info.solidAngle = omega;
  // Chords: |a - b|^2 = 2 - 2 cos(ab). Inexact (cancellation) for arcs below ~1e-8 rad, far
  // below where the criterion decides (the height is below the longest chord, and 1e-4).
  info.maxChord = std::sqrt(std::max(0.0, 2.0 - 2.0 * std::min({c01, c02, c12})));
  info.sampleable = 2.0 * omega >= kSphericalTriangleMinHeight * info.maxChord &&
                    omega >= 0.5 * kSphericalTriangleMinHeight * kSphericalTriangleMinHeight;
  return s;
}

SphericalTriangleSample sampleSphericalTriangle(const SphericalTriangle& s, vec2 u) {
  SphericalTriangleSample out;
  if (!s.info.sampleable) return out;
  const double omega = s.info.solidAngle;

  // Orient A B C counter-clockwise seen from x (A . (B x C) > 0): A = p0, and B, C are p1, p2
  // or p2, p1. Only the sampling uses this order; the barycentrics refer to p0, p1, p2.
  const bool swap = s.triple < 0.0;
  const dvec3& dB = swap ? s.d2 : s.d1;
  const dvec3& dC = swap ? s.d1 : s.d2;
  const dvec3& eB = swap ? s.e02 : s.e01;  // B - A
  const dvec3& eC = swap ? s.e01 : s.e02;  // C - A
  const double lB = swap ? s.l2 : s.l1, lC = swap ? s.l1 : s.l2;
  const double triple = std::abs(s.triple);

  // Cross products of directions from edges: d0 x dB = d0 x (B - A), no cancellation.
  const dvec3 nAB = glm::cross(s.d0, eB), nAC = glm::cross(s.d0, eC);
  const double lAB = std::sqrt(glm::dot(nAB, nAB)), lAC = std::sqrt(glm::dot(nAC, nAC));
  // Interior angle alpha at A (between the planes through x, A, B and x, A, C), in (0, pi):
  // sin ~ |d0| (d0 . (dB x dC)), cos ~ (d0 x dB) . (d0 x dC), both times |d0|^2 |dB| |dC|.
  const double sA = s.l0 * triple, cA = glm::dot(nAB, nAC);
  const double rA = 1.0 / std::sqrt(sA * sA + cA * cA);
  const double sinAlpha = sA * rA, cosAlpha = cA * rA;
  // tan(c / 2) = sin c / (1 + cos c) for the arc c = AB.
  const double tanHalfC = lAB / (s.l0 * lB + glm::dot(s.d0, dB));
  const double r0 = 1.0 / s.l0;
  const dvec3 A = s.d0 * r0, B = dB * (1.0 / lB);
  const dvec3 tAC = glm::cross(nAC, s.d0) * (r0 / lAC);  // unit tangent at A towards C

  // Sub-triangle A B C' of area E = u.x Omega: C' at arc b' from A along AC, with
  // tan(b'/2) = sin(E/2) / (tan(c/2) sin(alpha - E/2)).
  const double halfE = 0.5 * double(u.x) * omega;
  const double sinH = std::sin(halfE), cosH = std::cos(halfE);
  const double den = tanHalfC * (sinAlpha * cosH - cosAlpha * sinH);
  const double t = sinH / den;
  dvec3 Cp;
  if (den > 0.0 && std::isfinite(t)) {
    const double t2 = t * t;
    Cp = ((1.0 - t2) * A + (2.0 * t) * tAC) * (1.0 / (1.0 + t2));
  } else {
    Cp = dC * (1.0 / lC);  // the limit E -> Omega: C' = C
  }

  // On the arc from B to C': 1 - cos(phi) uniform in [0, 1 - cos(BC')], where
  // 1 - cos(BC') = |B - C'|^2 / 2 keeps its precision for short arcs.
  const dvec3 bc = Cp - B;
  const double m = double(u.y) * 0.5 * glm::dot(bc, bc);
  const double cosPhi = 1.0 - m, sinPhi = std::sqrt(std::max(0.0, m * (2.0 - m)));
  const dvec3 tangent = bc - glm::dot(bc, B) * B;  // C' - (C'.B) B
  const double tl = std::sqrt(glm::dot(tangent, tangent));
  // Unit up to rounding (B and the tangent are orthonormal): not renormalised.
  const dvec3 P = tl > 0.0 ? cosPhi * B + (sinPhi / tl) * tangent : B;

  // The point P finds on the triangle's plane, as barycentrics of p0, p1, p2.
  const double pn = glm::dot(P, s.n);
  if (pn == 0.0) return out;  // unreachable for a sampleable triangle
  const dvec3 q = (s.triple / pn) * P - s.d0;  // X - p0
  const double rnn = 1.0 / glm::dot(s.n, s.n);
  double b1 = glm::dot(glm::cross(q, s.e02), s.n) * rnn;
  double b2 = glm::dot(glm::cross(s.e01, q), s.n) * rnn;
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
