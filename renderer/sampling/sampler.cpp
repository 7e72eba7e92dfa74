#include "sampling/sampler.h"

#include <array>
#include <algorithm>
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

// kPairMatrix (sampler.h), column j: the image of index bit j, bit-reversed (bit p: output
// index bit p). Upper triangular with a unit diagonal (bit j set, bits above j clear).
constexpr uint32_t kPairColumns[32] = {
    0x00000001u,0x00000003u,0x00000004u,0x0000000fu,0x00000011u,0x00000031u,0x00000066u,0x000000e0u,0x00000125u,0x000002c4u,0x000006cfu,0x00000e72u,0x0000134au,0x00002e6eu,0x00007616u,0x0000aa67u,0x0001bc04u,0x00028d89u,0x00048a7fu,0x000e4841u,0x001c00ccu,0x003399c3u,0x007f3a65u,0x00bb8fa7u,0x015f9eefu,0x036df0e1u,0x0635c31cu,0x0b56a734u,0x1c166590u,0x2b5ebb04u,0x6c195e4eu,0xb20eaffau};

// Dimension 1's columns, and those of dimension 1 at the index M i (the xor of dimension 1's
// columns of M's column j), computed once: evaluating them per table entry would exceed a
// compiler's constant-evaluation step limit (clang's 2^20).
constexpr std::array<uint32_t, 32> kColumns1 = [] {
  std::array<uint32_t, 32> c{};
  for (uint32_t j = 0; j < 32; ++j) c[j] = reversedColumn(j);
  return c;
}();
constexpr std::array<uint32_t, 32> kPairColumns1 = [] {
  std::array<uint32_t, 32> c{};
  for (uint32_t j = 0; j < 32; ++j)
    for (uint32_t p = 0; p < 32; ++p)
      if (kPairColumns[j] & (1u << p)) c[j] ^= kColumns1[p];
  return c;
}();

// Sobol' dimension 2 (Joe and Kuo's third: the primitive polynomial x^2 + x + 1, m1 = 1,
// m2 = 3, so m_k = 2 m_(k-1) ^ 4 m_(k-2) ^ m_(k-2)): column j is the fraction m_(j+1) / 2^(j+1),
// bit-reversed (digit i, the most significant first, is bit i).
constexpr std::array<uint32_t, 32> kColumns2 = [] {
  uint64_t m[33] = {0, 1, 3};
  for (int k = 3; k <= 32; ++k) m[k] = (2 * m[k - 1]) ^ (4 * m[k - 2]) ^ m[k - 2];
  std::array<uint32_t, 32> c{};
  for (uint32_t j = 0; j < 32; ++j) c[j] = reverseBits32(uint32_t(m[j + 1] << (31 - j)));
  return c;
}();
// The same recurrence for dimension 1 (x + 1, m1 = 1: m_k = 2 m_(k-1) ^ m_(k-1)) gives the
// binomial columns above: a check of the convention.
static_assert([] {
  uint64_t m = 1;
  for (uint32_t j = 0; j < 32; ++j, m = (2 * m) ^ m)
    if (reverseBits32(uint32_t(m << (31 - j))) != kColumns1[j]) return false;
  return true;
}());

constexpr uint32_t reverse8(uint32_t v) {
  uint32_t r = 0;
  for (uint32_t k = 0; k < 8; ++k) r |= ((v >> k) & 1u) << (7 - k);
  return r;
}

// Bit k of byte b of t is index bit 31 - 8b - k, whose column is 1 << (31 - 8b - k) in
// dimension 0 (the radical inverse, bit-reversed: digit i is index bit i) and
// reversedColumn(31 - 8b - k) in dimension 1.
constexpr Tables makeTables() {
  Tables t{};
  for (uint32_t b = 0; b < 4; ++b)
    for (uint32_t v = 0; v < 256; ++v) {
      uint64_t x = 0, y = 0;
      uint32_t z = 0;
      for (uint32_t k = 0; k < 8; ++k)
        if (v & (1u << k)) {
          const uint32_t j = 31 - 8 * b - k;
          x ^= (uint64_t(1u << j) << 32) | kColumns1[j];
          y ^= (uint64_t(kPairColumns[j]) << 32) | kPairColumns1[j];
          z ^= kColumns2[j];
        }
      t.digits[b][v] = x;
      t.digitsSecond[b][v] = y;
      t.digitsThird[b][v] = z;
    }
  for (uint32_t v = 0; v < 256; ++v) t.reverse8[v] = uint8_t(reverse8(v));
  return t;
}

}  // namespace

constinit const Tables kTables = makeTables();

}  // namespace qmc

Sampler::Sampler(SamplerType type, uint64_t seed, int width, int height, int samplesPerPixel)
    : type_(type), seed_(seed), seedKey_(mix64(seed ^ 0x51a3b0c5d7e9f123ull)), width_(width) {
  const uint32_t n = uint32_t(std::max(1, samplesPerPixel));
  log2Spp_ = int(std::bit_width(n - 1));  // ceil(log2 n)
  // zsobol's index (Morton code << log2Spp | sample) must fit the 32 bits of the Sobol' index:
  // at 4096 x 4096 blocks of at most 256 samples, each later block freshly scrambled.
  const uint32_t side = uint32_t(std::max({1, width, height}));
  const int mortonBits = 2 * int(std::bit_width(side - 1));
  log2Spp_ = std::max(0, std::min(log2Spp_, 32 - mortonBits));
}

Sampler Sampler::forSettings(const RenderSettings& s, int width, int height) {
  const int n = s.samplerSpp > 0 ? s.samplerSpp : s.spp > 0 ? s.spp : kDefaultZSobolSpp;
  return Sampler(s.sampler, s.seed, width, height, n);
}

}  // namespace paprsek
