// Random numbers: a PCG32 generator (O'Neill 2014) seeded per (pixel, sample index, seed) through
// a 64-bit hash, so every pixel's sample sequence is independent and a render does not depend on
// thread count or tile order.
#pragma once

#include <cstdint>

#include "core/math.h"

namespace paprsek {

/// SplitMix64 finaliser: a bijective 64-bit mixer with good avalanche.
inline uint64_t mix64(uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

class Pcg32 {
 public:
  Pcg32() { seed(0x853c49e6748fea9bull, 0xda3e39cb94b95bdbull); }
  Pcg32(uint64_t state, uint64_t stream) { seed(state, stream); }

  void seed(uint64_t initState, uint64_t stream) {
    state_ = 0u;
    inc_ = (stream << 1u) | 1u;
    nextUint();
    state_ += initState;
    nextUint();
  }

  uint32_t nextUint() {
    const uint64_t old = state_;
    state_ = old * 0x5851f42d4c957f2dull + inc_;
    const uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31));
  }

  /// Uniform float in [0, 1): 24 random mantissa bits, never rounds up to 1.
  float next1D() { return static_cast<float>(nextUint() >> 8) * 0x1p-24f; }
  vec2 next2D() {
    const float a = next1D();
    return vec2(a, next1D());
  }
  /// The generator's position, as one word (to derive other streams from).
  uint64_t fingerprint() const { return state_ ^ (inc_ * 0x9e3779b97f4a7c15ull); }

 private:
  uint64_t state_ = 0, inc_ = 1;
};

/// The generator of one camera sample: independent for every (pixel, sample index, seed).
inline Pcg32 makeSampleRng(uint32_t pixelIndex, uint32_t sampleIndex, uint64_t seed) {
  const uint64_t key = (static_cast<uint64_t>(pixelIndex) << 32) | sampleIndex;
  const uint64_t s = mix64(key ^ mix64(seed + 0x9e3779b97f4a7c15ull));
  return Pcg32(s, mix64(s + 0x632be59bd9b4e019ull));
}

}  // namespace paprsek
