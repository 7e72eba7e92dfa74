// Samplers: where the integrator's random numbers come from. The integrator never draws from a
// raw generator; it asks a PathSampler, started at (pixel, sample index), for a number in a
// named dimension (core of the path: the camera's two, then per vertex the light pick, the
// light sample, the BSDF sample and the roulette; see `dims` below).
//
//  independent  a PCG32 stream per (pixel, sample index, seed), drawn in call order: the
//               lecture's estimator, bit for bit what paprsek drew before samplers existed.
//  correlated   the same, but every pixel draws the stream of pixel 0: the lecture's warning
//               (section 1) that correlated pixels have the same error per pixel but look worse.
//  sobol        Owen-scrambled Sobol' points, padded per dimension (Burley 2020, "Practical
//               Hash-based Owen Scrambling", JCGT 9(4)): every 1D or 2D draw takes Sobol'
//               dimensions 0 and 1 (a (0,2)-sequence) at a sample index shuffled by a nested
//               uniform (Owen) scramble of its bits, and Owen-scrambles each coordinate, with
//               seeds hashed from (seed, pixel, dimension). So every 2D draw of one pixel is a
//               scrambled (0,2)-sequence in the sample index, whose prefixes of 2^m samples are
//               (0,m,2)-nets; different dimensions and different pixels are independent.
//               Except in pairs: the direction that leaves a vertex and the light sample at
//               the next vertex (dims::pairOf) share the index shuffle, and the second takes
//               dimensions 0 and 1 at the index M s (qmc::kPairNetT), so the pair is one 4D
//               point of a (t, m, 4)-net (t <= 3 up to 4096 samples) whose two halves are
//               each a (0,2)-sequence. The product a next vertex's direct light integrates is
//               then stratified jointly, not only factor by factor (Burley 2020, section 5,
//               pads in 4D with Sobol' dimensions 0-3, whose dimensions 2-3 are no (0,2)-pair).
//               A vertex's roulette number is Sobol' dimension 2 at its BSDF sample's shuffled
//               index (dims::isRoulette), so (BSDF sample, roulette) is one 3D point: the paths
//               that survive the roulette keep well-spread directions, where a padded roulette
//               number would keep a random subset of them (10 % lower relMSE with roulette from
//               the first vertex on the Cornell box, docs/measurements/sampling-depth.md).
//  zsobol       the same points, but the sample index of pixel p is its sample index within a
//               block of 2^L indices placed at the pixel's Morton index, the whole index then
//               Owen-shuffled per dimension (a random permutation of every quadtree level, as in
//               Ahmed and Wronski 2020, "Screen-space blue-noise diffusion of Monte Carlo
//               sampling error via hierarchical ordering of pixels"; pbrt-v4's ZSobolSampler is
//               the same idea in base 4). Neighbouring pixels then take neighbouring blocks of
//               one sequence, so their errors are negatively correlated: blue noise. The
//               scrambles are shared by all pixels (hashed from seed and dimension only). 2^L is
//               the sample count the pattern is laid out for (RenderSettings::samplerSpp);
//               samples beyond it start a new block of 2^L with fresh scrambles.
//
// Every draw is a pure function of (seed, pixel, sample index, dimension), so an image does not
// depend on thread count or tile order, a branch that skips a draw never shifts another
// dimension, and disjoint sample ranges merge into exactly the render of their union.
#pragma once

#include <cstdint>

#include "core/rng.h"
#include "core/settings.h"

namespace paprsek {

namespace qmc {

constexpr uint32_t reverseBits32(uint32_t v) {
  v = __builtin_bswap32(v);
  v = ((v & 0x0f0f0f0fu) << 4) | ((v >> 4) & 0x0f0f0f0fu);
  v = ((v & 0x33333333u) << 2) | ((v >> 2) & 0x33333333u);
  v = ((v & 0x55555555u) << 1) | ((v >> 1) & 0x55555555u);
  return v;
}

/// A random permutation of 32-bit words in which output bit k is input bit k flipped by a
/// function of the bits below k only (Laine and Karras 2011; the constants of Burley 2020).
/// Applied to a bit-reversed value it is an Owen scramble: every bit of the fraction flipped by
/// a hash of the more significant ones.
inline uint32_t laineKarras32(uint32_t x, uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}
/// Byte tables (sampler.cpp). digits[b][v]: for byte b of a word t holding the value v,
/// where bit j of t is bit 31 - j of a Sobol' index, the index's contribution to dimensions 0
/// (high half) and 1 (low half; the Pascal matrix mod 2), both bit-reversed (bit 0 the most
/// significant digit of the fraction). Sobol' points are linear over GF(2): the xor of one
/// entry per byte. reverse8: the bits of a byte reversed.
struct Tables {
  uint64_t digits[4][256];
  uint64_t digitsSecond[4][256];  ///< the same for the second half of a pair (kPairMatrix)
  uint32_t digitsThird[4][256];   ///< Sobol' dimension 2, bit-reversed (the roulette's)
  uint8_t reverse8[256];
};
extern const Tables kTables;

/// Dimensions 0 and 1 of the index reverse(t), bit-reversed: (w0, w1) in (high, low) halves.
/// `second`: of the index M reverse(t) instead, M = kPairMatrix (the second half of a pair).
inline uint64_t sobolReversed(uint32_t t, bool second = false) {
  const auto& d = second ? kTables.digitsSecond : kTables.digits;
  return d[0][t & 255] ^ d[1][(t >> 8) & 255] ^ d[2][(t >> 16) & 255] ^ d[3][t >> 24];
}

/// Sobol' dimension 2 of the index reverse(t), bit-reversed.
inline uint32_t sobolThirdReversed(uint32_t t) {
  const auto& d = kTables.digitsThird;
  return d[0][t & 255] ^ d[1][(t >> 8) & 255] ^ d[2][(t >> 16) & 255] ^ d[3][t >> 24];
}

/// The fraction whose digits from the most significant on are bits 0, 1, ... of `w`, to 24
/// bits, as a float in [0, 1) (never rounds up to 1).
inline float reversedToUnitFloat(uint32_t w) {
  const auto& r = kTables.reverse8;
  const uint32_t v = (uint32_t(r[w & 255]) << 16) | (uint32_t(r[(w >> 8) & 255]) << 8) |
                     r[(w >> 16) & 255];
  return float(v) * 0x1p-24f;
}

/// The second half of a pair draws Sobol' dimensions 0 and 1 at the index M s, for a fixed
/// binary matrix M (sampler.cpp, kPairColumns) that is upper triangular with a unit diagonal:
/// it maps every aligned block of 2^m indices onto itself, so each half is a (0,2)-sequence
/// and sample ranges still split and merge exactly. M was chosen by a greedy random search
/// (column by column, the one giving the smallest t) for the 4D net (dims 0, 1 at s; dims 0, 1
/// at M s). kPairNetT[m]: its t at 2^m points (Sobol' dimensions 0-3 have 0 1 2 2 2 2 2 3 3 2
/// for m = 1..10). Columns beyond 16 are random: t is not tabulated there.
inline constexpr int kPairNetT[17] = {0, 0, 1, 1, 2, 2, 2, 3, 3, 3, 3, 3, 3, 4, 4, 4, 4};

/// Seeds of one dimension: the index shuffle's and the two coordinates' scrambles. The
/// second half of a pair shares the shuffle and scrambles its coordinates with seeds of its own.
struct DimSeeds {
  uint32_t shuffle, x, y;
};
inline DimSeeds dimSeeds(uint64_t h, bool second = false) {
  const uint64_t g = h * 0xd6e8feb86659fd93ull;
  if (second) {
    const uint64_t g2 = h * 0x9fb21c651e98df25ull;
    return {uint32_t(h), uint32_t(g), uint32_t(g2 >> 32)};
  }
  return {uint32_t(h), uint32_t(g >> 32), uint32_t(h >> 32)};
}

/// The nested uniform shuffle of the index whose bit reversal is `revIndex` (Burley 2020,
/// section 4: reverse, Laine-Karras, reverse), as t: the shuffled index is reverse(t), and the
/// tables take t.
inline uint32_t shuffledIndex(uint32_t revIndex, DimSeeds seeds) {
  return laineKarras32(revIndex, seeds.shuffle);
}
/// The points of one dimension pair: Sobol' dimensions 0 and 1 at the shuffled index reverse(t),
/// each coordinate Owen scrambled (Laine-Karras on the bit-reversed coordinate).
inline void point2DShuffled(uint32_t t, DimSeeds seeds, float* out, bool second = false) {
  const uint64_t w = sobolReversed(t, second);
  out[0] = reversedToUnitFloat(laineKarras32(uint32_t(w >> 32), seeds.x));
  out[1] = reversedToUnitFloat(laineKarras32(uint32_t(w), seeds.y));
}
inline void point2D(uint32_t revIndex, DimSeeds seeds, float* out, bool second = false) {
  point2DShuffled(shuffledIndex(revIndex, seeds), seeds, out, second);
}
/// The third coordinate of the point whose first two point2DShuffled(t, seeds) gives (the
/// first half of a pair): Sobol' dimension 2 at the same index, Owen scrambled with `scramble`.
inline float point3rdShuffled(uint32_t t, uint32_t scramble) {
  return reversedToUnitFloat(laineKarras32(sobolThirdReversed(t), scramble));
}
inline float point1D(uint32_t revIndex, DimSeeds seeds) {
  // Dimension 0 of the shuffled index, bit-reversed, is the shuffled index itself.
  const uint32_t t = laineKarras32(revIndex, seeds.shuffle);
  return reversedToUnitFloat(laineKarras32(reverseBits32(t), seeds.x));
}

/// Morton code of (x, y) < 2^16: x in the even bits, y in the odd ones.
inline uint32_t morton2(uint32_t x, uint32_t y) {
  const auto spread = [](uint32_t v) {
    v &= 0xffffu;
    v = (v | (v << 8)) & 0x00ff00ffu;
    v = (v | (v << 4)) & 0x0f0f0f0fu;
    v = (v | (v << 2)) & 0x33333333u;
    v = (v | (v << 1)) & 0x55555555u;
    return v;
  };
  return spread(x) | (spread(y) << 1);
}

}  // namespace qmc

/// The dimensions the integrator draws (ids, not positions: a draw that a branch skips costs
/// nothing and shifts nothing). Vertex `depth` >= 1 is the scattering vertex a path reaches
/// after `depth` rays.
namespace dims {
inline constexpr uint32_t kCamera = 0;  ///< 2D: the position in the pixel
inline constexpr uint32_t kPerVertex = 4;
constexpr uint32_t lightPick(int depth) { return 1 + kPerVertex * uint32_t(depth - 1); }  ///< 1D
constexpr uint32_t lightSample(int depth) { return 2 + kPerVertex * uint32_t(depth - 1); }  ///< 2D
constexpr uint32_t bsdf(int depth) { return 3 + kPerVertex * uint32_t(depth - 1); }         ///< 2D
constexpr uint32_t roulette(int depth) { return 4 + kPerVertex * uint32_t(depth - 1); }     ///< 1D
/// Low-discrepancy samplers draw roulette(d) as the third coordinate of bsdf(d) = dim - 1.
constexpr bool isRoulette(uint32_t dim) { return dim >= 4u && dim < 0x80000000u && (dim & 3u) == 0u; }
static_assert(isRoulette(roulette(5)) && bsdf(5) == roulette(5) - 1 && !isRoulette(kCamera) &&
              !isRoulette(lightPick(5)) && !isRoulette(lightSample(5)) && !isRoulette(bsdf(5)));
// PathSampler::prepareVertex relies on this order: light sample, BSDF sample, roulette.
static_assert(bsdf(7) == lightSample(7) + 1 && roulette(7) == lightSample(7) + 2);
/// 1D: the lobe a BSDF of several lobes samples at vertex `depth` (glTF's metallic-roughness
/// material); a padded dimension of its own.
constexpr uint32_t bsdfLobe(int depth) { return 0xC0000000u | uint32_t(depth); }
/// 2D: the sample of the k-th light (k >= 1) at one vertex under `--lights all`; the first
/// light takes lightSample(depth).
inline uint32_t extraLightSample(int depth, uint32_t k) {
  return 0x80000000u | ((uint32_t(depth) << 12) ^ k);
}

/// Low-discrepancy samplers draw the 2D dimensions in pairs, one 4D point per pair: the
/// direction that leaves vertex d (the camera's position in the pixel for d = 0, the BSDF
/// sample for d >= 1) with the light sample at vertex d + 1, the two draws whose product the
/// next vertex's direct light integrates. `group`: the pair's first dimension (its hash keys
/// the pair's scrambles); `second`: the draw is the pair's light sample.
struct Pair {
  uint32_t group;
  bool second;
};
inline Pair pairOf(uint32_t dim) {
  // lightSample(d) = 4d - 2 pairs with bsdf(d - 1) = 4d - 5, or with the camera for d = 1.
  if (dim < 0x80000000u && (dim & 3u) == 2u) return {dim == 2u ? kCamera : dim - 3u, true};
  return {dim, false};
}
}  // namespace dims

/// The numbers of one path: sample `index` of one pixel. Cheap to copy.
class PathSampler {
 public:
  PathSampler() = default;
  /// An independent stream (the `independent` and `correlated` samplers, and the tests).
  explicit PathSampler(const Pcg32& rng) : rng_(rng) {}

  float get1D(uint32_t dim) {
    if (!qmc_) return rng_.next1D();
    if (preparedRoulette_ && dim == preparedBase_ + 2u) return prepared_[4];  // its roulette
    return point1D(dim);
  }
  vec2 get2D(uint32_t dim) {
    if (!qmc_) return rng_.next2D();
    if (const uint32_t k = dim - preparedBase_; k < 2u)  // lightSample or bsdf of that vertex
      return vec2(prepared_[2 * k], prepared_[2 * k + 1]);
    vec2 v;
    point2D(dim, &v.x);
    return v;
  }

  /// Low-discrepancy samplers: computes the light sample and BSDF sample of vertex `depth`
  /// (and its roulette number if `roulette`) now, for get2D/get1D to return. Called as the
  /// vertex starts, before the shading work that does not need them: each point is a chain of a
  /// dozen dependent multiplies and table loads (about 70 cycles), which stalled the shading
  /// that used it at once -- 10 % of the render's time where its instructions were 6 % -- and
  /// overlaps that work this way.
  /// The values are the same as drawn on demand (a pure function of the dimension), so nothing
  /// changes but when they are computed. The independent samplers draw in call order: no effect.
  void prepareVertex(int depth, bool roulette) {
    if (!qmc_) return;
    point2D(dims::lightSample(depth), prepared_);
    // The BSDF sample and the roulette share the shuffled index (one 3D point).
    const qmc::DimSeeds seeds = qmc::dimSeeds(dimHash(dims::bsdf(depth)));
    const uint32_t t = qmc::shuffledIndex(revIndex_, seeds);
    qmc::point2DShuffled(t, seeds, prepared_ + 2);
    preparedRoulette_ = roulette;
    if (roulette) prepared_[4] = rouletteAt(t, dims::roulette(depth));
    preparedBase_ = dims::lightSample(depth);
  }

  bool lowDiscrepancy() const { return qmc_; }
  /// The numbers of the k-th extra continuation (k >= 1) that a path splits into at vertex
  /// `depth` (learned splitting, learning/rrs_cache.h); the first continuation keeps this
  /// sampler. Low-discrepancy samplers give it the same sample index under scrambles of its
  /// own (hashed from this sampler's, depth and k): over a pixel's samples, the k-th
  /// continuations from depth `depth` are then one more scrambled Sobol' sequence, as well
  /// spread as the first. The independent samplers give it a stream hashed from this one's
  /// position. Either way a function of the sampler, so a render stays the same for a seed.
  PathSampler branch(int depth, uint32_t k) const {
    const uint64_t tag = mix64((uint64_t(uint32_t(depth)) << 32) | k);
    if (qmc_) {
      PathSampler p = *this;
      p.key_ = mix64(key_ ^ tag);
      p.preparedBase_ = ~0u - 1u;
      p.preparedRoulette_ = false;
      return p;
    }
    const uint64_t h = mix64(rng_.fingerprint() ^ tag);
    return PathSampler(Pcg32(h, mix64(h + 0x632be59bd9b4e019ull)));
  }
  /// The generator of an independent sampler, as far as it has been drawn.
  const Pcg32& rng() const { return rng_; }

 private:
  friend class Sampler;
  float point1D(uint32_t dim) const {
    if (dims::isRoulette(dim))  // bsdf(d) is the first half of its pair: its own group
      return rouletteAt(qmc::shuffledIndex(revIndex_, qmc::dimSeeds(dimHash(dim - 1))), dim);
    return qmc::point1D(revIndex_, qmc::dimSeeds(dimHash(dim)));
  }
  /// Roulette `dim`: the third coordinate at its BSDF sample's shuffled index t, with a scramble
  /// of its own.
  float rouletteAt(uint32_t t, uint32_t dim) const {
    return qmc::point3rdShuffled(t, qmc::dimSeeds(dimHash(dim)).x);
  }
  void point2D(uint32_t dim, float* out) const {
    const dims::Pair pair = dims::pairOf(dim);
    qmc::point2D(revIndex_, qmc::dimSeeds(dimHash(pair.group), pair.second), out, pair.second);
  }
  uint64_t dimHash(uint32_t dim) const {
    // key_ is already a hash: one multiply and xor-shift mixes the dimension in.
    uint64_t h = (key_ ^ (uint64_t(dim) * 0x9e3779b97f4a7c15ull)) * 0xbf58476d1ce4e5b9ull;
    return h ^ (h >> 31);
  }

  Pcg32 rng_;
  uint32_t revIndex_ = 0;  ///< the bit-reversed Sobol' index before the shuffle
  uint64_t key_ = 0;       ///< hashed (seed, pixel) for sobol; (seed, block) for zsobol
  /// prepareVertex's: light sample (0, 1) and BSDF sample (2, 3) of the vertex whose light
  /// sample dimension is preparedBase_, and its roulette number (4). No dimension is ~0u - 1.
  float prepared_[5] = {};
  uint32_t preparedBase_ = ~0u - 1u;
  bool preparedRoulette_ = false;
  bool qmc_ = false;
};

/// One render's sampler: type, seed and image size. Thread-safe (const after construction).
class Sampler {
 public:
  /// `samplesPerPixel`: the count zsobol lays its blue noise out for (rounded up to a power of
  /// two; others ignore it). `width`/`height`: the image (zsobol orders its pixels).
  Sampler(SamplerType type, uint64_t seed, int width, int height, int samplesPerPixel);
  /// As a render of `s` at `width` x `height` uses it (zsobol's count: s.samplerSpp, else the
  /// spp target, else kDefaultZSobolSpp).
  static Sampler forSettings(const RenderSettings& s, int width, int height);
  static constexpr int kDefaultZSobolSpp = 1024;

  PathSampler start(uint32_t x, uint32_t y, uint32_t sampleIndex) const {
    PathSampler p;
    const uint32_t pixel = y * uint32_t(width_) + x;
    switch (type_) {
      case SamplerType::Independent:
        p.rng_ = makeSampleRng(pixel, sampleIndex, seed_);
        break;
      case SamplerType::Correlated:
        p.rng_ = makeSampleRng(0, sampleIndex, seed_);
        break;
      case SamplerType::Sobol:
        p.qmc_ = true;
        p.revIndex_ = qmc::reverseBits32(sampleIndex);
        p.key_ = mix64(seedKey_ ^ (uint64_t(pixel) * 0x9e3779b97f4a7c15ull));
        break;
      case SamplerType::ZSobol: {
        p.qmc_ = true;
        const uint64_t block = sampleIndex >> log2Spp_;
        const uint32_t inBlock = sampleIndex & ((1u << log2Spp_) - 1u);
        p.revIndex_ = qmc::reverseBits32((qmc::morton2(x, y) << log2Spp_) | inBlock);
        p.key_ = mix64(seedKey_ ^ (block * 0x9e3779b97f4a7c15ull));
        break;
      }
    }
    return p;
  }

  /// zsobol's layout: log2 of the samples per pixel it is laid out for.
  int log2SamplesPerPixel() const { return log2Spp_; }

 private:
  SamplerType type_;
  uint64_t seed_;
  uint64_t seedKey_;
  int width_;
  int log2Spp_ = 0;
};

}  // namespace paprsek
