// Sine and cosine for sampling, without libm's general range reduction: every angle a warp
// needs is either already in [-pi/4, pi/4] (the concentric disk map) or a fraction of a turn,
// which reduces to that interval exactly. On [-pi/4, pi/4] short minimax polynomials are
// accurate to a few ulp (tested against std::sin / std::cos in tests/sampling_test.cpp).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

#include "core/math.h"

namespace paprsek {

struct SinCos {
  float s, c;
};

/// c ? a : b by bit masks: SSE2 has no blend, and GCC turns a float ?: into a branch, which
/// mispredicts half the time when c is a coin flip.
inline float selectBits(bool c, float a, float b) {
  const uint32_t m = 0u - uint32_t(c);
  return std::bit_cast<float>((std::bit_cast<uint32_t>(a) & m) | (std::bit_cast<uint32_t>(b) & ~m));
}

/// -v if `flip`, else v: a sign-bit xor.
inline float flipSign(float v, bool flip) {
  return std::bit_cast<float>(std::bit_cast<uint32_t>(v) ^ (uint32_t(flip) << 31));
}

/// sin x and cos x for |x| <= pi/4: the minimax polynomials of Cephes' sinf and cosf
/// (S. L. Moshier, "Methods and Programs for Mathematical Functions", 1989), degree 7 and 8,
/// short chains of dependent operations (the warps are latency-bound).
inline SinCos sinCosQuarter(float x) {
  const float z = x * x;
  const float s =
      x + x * z * (-1.6666654611e-1f + z * (8.3321608736e-3f + z * -1.9515295891e-4f));
  const float c = 1.f - 0.5f * z +
                  z * z * (4.166664568298827e-2f + z * (-1.388731625493765e-3f +
                                                       z * 2.443315711809948e-5f));
  return {s, c};
}

/// sin and cos of 2 pi u for any finite u (meant for u in [0, 1]): u is reduced to the nearest
/// quarter turn k/4 and a remainder of at most an eighth of a turn, both exactly for |u| < 2^21.
inline SinCos sinCosTurns(float u) {
  const float t = 4.f * u;  // in quarter turns, exact
  int k = int(t + 0.5f);  // floor(t + 1/2), without SSE4.1's roundss
  k -= float(k) > t + 0.5f;
  const SinCos q = sinCosQuarter((t - float(k)) * (0.5f * kPi));  // t - k is exact
  // Quadrant k: (s, c), (c, -s), (-s, -c), (-c, s), without branches (k is random when u is).
  const bool swap = k & 1;
  const float a = selectBits(swap, q.c, q.s), b = selectBits(swap, q.s, q.c);
  return {flipSign(a, k & 2), flipSign(b, (k + 1) & 2)};
}

}  // namespace paprsek
