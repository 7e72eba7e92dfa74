// Sine and cosine for sampling, without libm's general range reduction: every angle a warp
// needs is either already in [-pi/4, pi/4] (the concentric disk map) or a fraction of a turn,
// which reduces to that interval exactly. On [-pi/4, pi/4] the Taylor polynomials through
// x^9 / 9! (sine) and x^10 / 10! (cosine) are within 2e-9 of the true values, below half an
// ulp of the results; what remains is the rounding of Horner's scheme (a few ulp at most,
// tested against std::sin / std::cos in tests/sampling_test.cpp).
#pragma once

#include <cmath>

#include "core/math.h"

namespace paprsek {

struct SinCos {
  float s, c;
};

/// sin x and cos x for |x| <= pi/4.
inline SinCos sinCosQuarter(float x) {
  const float x2 = x * x;
  const float s =
      x * (1.f + x2 * (-1.f / 6.f +
                       x2 * (1.f / 120.f + x2 * (-1.f / 5040.f + x2 * (1.f / 362880.f)))));
  const float c =
      1.f + x2 * (-0.5f + x2 * (1.f / 24.f +
                                x2 * (-1.f / 720.f + x2 * (1.f / 40320.f + x2 * (-1.f / 3628800.f)))));
  return {s, c};
}

/// sin and cos of 2 pi u for any finite u (meant for u in [0, 1]): u is reduced to the nearest
/// quarter turn k/4 and a remainder of at most an eighth of a turn, both exactly for |u| < 2^21.
inline SinCos sinCosTurns(float u) {
  const float t = 4.f * u;  // in quarter turns, exact
  int k = int(t + 0.5f);  // floor(t + 1/2), without SSE4.1's roundss
  k -= float(k) > t + 0.5f;
  const SinCos q = sinCosQuarter((t - float(k)) * (0.5f * kPi));  // t - k is exact
  switch (k & 3) {
    case 0:
      return {q.s, q.c};
    case 1:
      return {q.c, -q.s};
    case 2:
      return {-q.s, -q.c};
    default:
      return {-q.c, q.s};
  }
}

}  // namespace paprsek
