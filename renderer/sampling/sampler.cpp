#include "sampling/sampler.h"

#include <array>
#include <bit>

namespace paprsek {
namespace qmc {
namespace {

// Column j of Sobol' dimension 1 is the binomial column: digit i (i = 0 the most significant
// of the fraction) is binom(j, i) mod 2, which Lucas' theorem makes 1 exactly when the bits of
// i are a subset of those of j. Bit-reversed: digit i is bit i.
constexpr uint32_t reversedColumn(uint32_t j) {
  uint32_t c = 0;
  for (uint32_t i = 0; i < 32; ++i)
    if ((i & j) == i) c |= 1u << i;
  return c;
}

// tables[b][v]: the xor of the columns of the index bits that byte b of `t` holds when its
// value is v; bit k of byte b of t is bit 8b + k of t, i.e. index bit 63 - 8b - k.
struct Tables {
  std::array<std::array<uint32_t, 256>, 8> t{};
  constexpr Tables() {
    for (uint32_t b = 0; b < 8; ++b)
      for (uint32_t v = 0; v < 256; ++v) {
        uint32_t x = 0;
        for (uint32_t k = 0; k < 8; ++k)
          if (v & (1u << k)) x ^= reversedColumn(63 - 8 * b - k);
        t[b][v] = x;
      }
  }
};
constexpr Tables kTables;

}  // namespace

uint32_t sobol1Reversed(uint64_t t) {
  const auto& T = kTables.t;
  return T[0][t & 255] ^ T[1][(t >> 8) & 255] ^ T[2][(t >> 16) & 255] ^ T[3][(t >> 24) & 255] ^
         T[4][(t >> 32) & 255] ^ T[5][(t >> 40) & 255] ^ T[6][(t >> 48) & 255] ^
         T[7][(t >> 56) & 255];
}

}  // namespace qmc

Sampler::Sampler(SamplerType type, uint64_t seed, int width, int height, int samplesPerPixel)
    : type_(type), seed_(seed), seedKey_(mix64(seed ^ 0x51a3b0c5d7e9f123ull)), width_(width) {
  (void)height;
  const uint32_t n = uint32_t(std::max(1, samplesPerPixel));
  log2Spp_ = std::min(30, int(std::bit_width(n - 1)));  // ceil(log2 n)
}

Sampler Sampler::forSettings(const RenderSettings& s, int width, int height) {
  const int n = s.samplerSpp > 0 ? s.samplerSpp : s.spp > 0 ? s.spp : kDefaultZSobolSpp;
  return Sampler(s.sampler, s.seed, width, height, n);
}

}  // namespace paprsek
