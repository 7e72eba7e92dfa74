// The samplers (sampling/sampler.h): the independent one is the old PCG32 stream bit for bit;
// sobol and zsobol points are stratified in every dimension the integrator draws (one point in
// each elementary interval of every shape, for every prefix of 2^m samples); sobol pixels are
// independent, correlated pixels are not, zsobol neighbours are negatively correlated (blue
// noise); low-discrepancy estimates are unbiased; renders stay deterministic across thread
// counts and merge exactly from sample ranges under every sampler.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "film/snapshot_merge.h"
#include "metrics/reference_noise.h"
#include "sampling/sampler.h"
#include "scene/scene_loader.h"
#include "snapshot/render_merge.h"
#include "snapshot/snapshot.h"
#include "test_util.h"

namespace paprsek {
namespace {

// Every dimension id the integrator draws at depths 1, 2, 3 and 40, and under `--lights all`.
std::vector<uint32_t> integratorDims2D() {
  std::vector<uint32_t> d = {dims::kCamera};
  for (int depth : {1, 2, 3, 40}) {
    d.push_back(dims::lightSample(depth));
    d.push_back(dims::bsdf(depth));
    d.push_back(dims::extraLightSample(depth, 1));
    d.push_back(dims::extraLightSample(depth, 71));
  }
  return d;
}
std::vector<uint32_t> integratorDims1D() {
  std::vector<uint32_t> d;
  for (int depth : {1, 2, 3, 40}) {
    d.push_back(dims::lightPick(depth));
    d.push_back(dims::roulette(depth));
  }
  return d;
}

TEST(Samplers, IndependentIsTheOldPcg32StreamBitForBit) {
  const Sampler s(SamplerType::Independent, 77, 50, 30, 64);
  for (uint32_t y : {0u, 7u, 29u})
    for (uint32_t x : {0u, 13u, 49u})
      for (uint32_t i : {0u, 1u, 1000u}) {
        PathSampler p = s.start(x, y, i);
        Pcg32 old = makeSampleRng(y * 50 + x, i, 77);
        EXPECT_FALSE(p.lowDiscrepancy());
        // The dimension ids do not matter: numbers come in call order.
        for (int k = 0; k < 20; ++k) {
          ASSERT_EQ(p.get2D(dims::bsdf(k + 1)), old.next2D());
          ASSERT_EQ(p.get1D(dims::roulette(k + 1)), old.next1D());
        }
      }
}

TEST(Samplers, CorrelatedPixelsDrawOneStream) {
  const Sampler s(SamplerType::Correlated, 5, 64, 64, 64);
  for (uint32_t i : {0u, 3u, 99u}) {
    PathSampler a = s.start(0, 0, i), b = s.start(17, 40, i), c = s.start(0, 0, i + 1);
    const vec2 va = a.get2D(0);
    EXPECT_EQ(va, b.get2D(0));
    EXPECT_NE(va, c.get2D(0));
  }
}

// One point in every elementary interval [i 2^-a, (i+1) 2^-a) x [j 2^-b, (j+1) 2^-b) with
// a + b = m, for the 2^m points.
::testing::AssertionResult isNet2D(const std::vector<vec2>& pts, int m) {
  for (int a = 0; a <= m; ++a) {
    const int b = m - a;
    std::vector<int> count(size_t(1) << m, 0);
    for (const vec2& p : pts) {
      const uint32_t i = uint32_t(std::ldexp(double(p.x), a)),
                     j = uint32_t(std::ldexp(double(p.y), b));
      ++count[(size_t(i) << b) | j];
    }
    for (size_t c = 0; c < count.size(); ++c)
      if (count[c] != 1)
        return ::testing::AssertionFailure()
               << "interval " << c << " of shape 2^-" << a << " x 2^-" << b << " holds "
               << count[c] << " of " << pts.size() << " points";
  }
  return ::testing::AssertionSuccess();
}
::testing::AssertionResult isStratified1D(const std::vector<float>& pts, int m) {
  std::vector<int> count(size_t(1) << m, 0);
  for (float p : pts) ++count[size_t(std::ldexp(double(p), m))];
  for (size_t c = 0; c < count.size(); ++c)
    if (count[c] != 1)
      return ::testing::AssertionFailure()
             << "interval " << c << " of 2^" << m << " holds " << count[c] << " points";
  return ::testing::AssertionSuccess();
}

class LowDiscrepancy : public ::testing::TestWithParam<SamplerType> {};

TEST_P(LowDiscrepancy, EveryPrefixOfEveryDimensionIsStratified) {
  constexpr int kMaxLog = 9;  // 512 samples; zsobol laid out for exactly that many
  const Sampler s(GetParam(), 3, 640, 480, 1 << kMaxLog);
  for (const glm::uvec2 px : {glm::uvec2(0, 0), glm::uvec2(1, 0), glm::uvec2(333, 250),
                              glm::uvec2(639, 479)}) {
    for (const uint32_t d : integratorDims2D()) {
      std::vector<vec2> pts;
      for (uint32_t i = 0; i < (1u << kMaxLog); ++i) pts.push_back(s.start(px.x, px.y, i).get2D(d));
      for (int m = 0; m <= kMaxLog; ++m) {
        const std::vector<vec2> prefix(pts.begin(), pts.begin() + (size_t(1) << m));
        ASSERT_TRUE(isNet2D(prefix, m)) << "pixel " << px.x << "," << px.y << " dim " << d;
      }
      // A later aligned block is a net too (samples 256..511 of a render that began at 256).
      const std::vector<vec2> second(pts.begin() + 256, pts.end());
      ASSERT_TRUE(isNet2D(second, 8)) << "dim " << d;
    }
    for (const uint32_t d : integratorDims1D()) {
      std::vector<float> pts;
      for (uint32_t i = 0; i < (1u << kMaxLog); ++i) pts.push_back(s.start(px.x, px.y, i).get1D(d));
      for (int m = 0; m <= kMaxLog; ++m)
        ASSERT_TRUE(isStratified1D({pts.begin(), pts.begin() + (size_t(1) << m)}, m)) << d;
    }
  }
}

// zsobol's layout rounds the count up to a power of two, and shrinks where the Morton code and
// the sample index would not fit the 32-bit Sobol' index; draws stay in [0, 1) up to the last
// pixel and past the layout.
// prepareVertex computes a vertex's points ahead of the ray cast: get2D/get1D then return the
// values they return on demand, for every dimension, and the independent stream is untouched.
TEST_P(LowDiscrepancy, PreparedVertexPointsAreThePointsDrawnOnDemand) {
  const Sampler s(GetParam(), 9, 40, 30, 64);
  for (uint32_t i : {0u, 1u, 63u, 1000u}) {
    for (int depth : {1, 2, 3, 40}) {
      for (bool roulette : {false, true}) {
        PathSampler lazy = s.start(17, 11, i), ready = s.start(17, 11, i);
        ready.prepareVertex(depth, roulette);
        for (uint32_t d : integratorDims2D()) ASSERT_EQ(ready.get2D(d), lazy.get2D(d)) << d;
        for (uint32_t d : integratorDims1D()) ASSERT_EQ(ready.get1D(d), lazy.get1D(d)) << d;
        // Another vertex prepared afterwards: the first one's dimensions are drawn on demand.
        ready.prepareVertex(depth + 1, roulette);
        ASSERT_EQ(ready.get2D(dims::bsdf(depth)), lazy.get2D(dims::bsdf(depth)));
        ASSERT_EQ(ready.get2D(dims::bsdf(depth + 1)), lazy.get2D(dims::bsdf(depth + 1)));
      }
    }
  }
  const Sampler ind(SamplerType::Independent, 9, 40, 30, 64);
  PathSampler a = ind.start(3, 4, 5), b = ind.start(3, 4, 5);
  b.prepareVertex(1, true);
  for (int k = 0; k < 8; ++k) ASSERT_EQ(a.get2D(dims::lightSample(1)), b.get2D(dims::lightSample(1)));
}

TEST(Samplers, ZSobolLayoutFitsTheIndex) {
  EXPECT_EQ(Sampler(SamplerType::ZSobol, 0, 128, 128, 1000).log2SamplesPerPixel(), 10);
  EXPECT_EQ(Sampler(SamplerType::ZSobol, 0, 128, 96, 1024).log2SamplesPerPixel(), 10);
  EXPECT_EQ(Sampler(SamplerType::ZSobol, 0, 512, 512, 1).log2SamplesPerPixel(), 0);
  const Sampler big(SamplerType::ZSobol, 0, 4096, 4096, 1024);
  EXPECT_EQ(big.log2SamplesPerPixel(), 8);  // 24 Morton bits + 8
  for (uint32_t i : {0u, 255u, 256u, 5000u}) {
    PathSampler p = big.start(4095, 4095, i);
    const vec2 u = p.get2D(dims::bsdf(3));
    EXPECT_TRUE(u.x >= 0.f && u.x < 1.f && u.y >= 0.f && u.y < 1.f) << i;
  }
}

// Points are in [0, 1) and differ between dimensions and (for sobol) between pixels and seeds.
TEST_P(LowDiscrepancy, DimensionsPixelsAndSeedsGetDifferentPoints) {
  const Sampler s(GetParam(), 3, 64, 64, 64), t(GetParam(), 4, 64, 64, 64);
  int sameDim = 0, samePixel = 0, sameSeed = 0;
  for (uint32_t i = 0; i < 64; ++i) {
    PathSampler a = s.start(5, 9, i), b = s.start(6, 9, i), c = t.start(5, 9, i);
    const vec2 pa = a.get2D(dims::bsdf(1));
    for (float v : {pa.x, pa.y}) ASSERT_TRUE(v >= 0.f && v < 1.f);
    sameDim += pa == a.get2D(dims::bsdf(2));
    samePixel += pa == b.get2D(dims::bsdf(1));
    sameSeed += pa == c.get2D(dims::bsdf(1));
  }
  EXPECT_EQ(sameDim, 0);
  EXPECT_EQ(samePixel, 0);
  EXPECT_EQ(sameSeed, 0);
}

// 2^m points in N dimensions form a (t, m, N)-net: every elementary box of volume 2^(t - m),
// of every shape, holds exactly 2^t of them.
template <size_t N>
::testing::AssertionResult isNet(const std::vector<std::array<float, N>>& pts, int m, int t) {
  const int k = m - t;
  std::array<int, N> shape{};  // every split of k into N parts, the last one taking the rest
  for (;;) {
    int used = 0;
    for (size_t j = 0; j + 1 < N; ++j) used += shape[j];
    if (used <= k) {
      shape[N - 1] = k - used;
      std::vector<int> count(size_t(1) << k, 0);
      for (const auto& p : pts) {
        size_t box = 0;
        for (size_t j = 0; j < N; ++j)
          box = (box << shape[j]) | uint32_t(std::ldexp(double(p[j]), shape[j]));
        ++count[box];
      }
      for (size_t i = 0; i < count.size(); ++i)
        if (count[i] != 1 << t) {
          auto f = ::testing::AssertionFailure();
          f << "box " << i << " of shape 2^-" << shape[0];
          for (size_t j = 1; j < N; ++j) f << " x 2^-" << shape[j];
          return f << " holds " << count[i] << " of " << pts.size();
        }
    }
    size_t j = 0;  // the next split: count in base k + 1 over the first N - 1 parts
    while (j + 1 < N && ++shape[j] > k) shape[j++] = 0;
    if (j + 1 == N) break;
  }
  return ::testing::AssertionSuccess();
}

// The direction that leaves a vertex and the light sample at the next one are drawn as one 4D
// point (dims::pairOf): every prefix of 2^m samples is a (t, m, 4)-net with the t of
// qmc::kPairNetT, while two dimensions that are not a pair are only stratified one by one.
TEST_P(LowDiscrepancy, PairsAreStratifiedJointly) {
  constexpr int kMaxLog = 10;
  const Sampler s(GetParam(), 11, 640, 480, 1 << kMaxLog);
  const auto points = [&](glm::uvec2 px, uint32_t d1, uint32_t d2) {
    std::vector<std::array<float, 4>> pts;
    for (uint32_t i = 0; i < (1u << kMaxLog); ++i) {
      PathSampler p = s.start(px.x, px.y, i);
      const vec2 a = p.get2D(d1), b = p.get2D(d2);
      pts.push_back({a.x, a.y, b.x, b.y});
    }
    return pts;
  };
  for (const glm::uvec2 px : {glm::uvec2(0, 0), glm::uvec2(333, 250)}) {
    const std::pair<uint32_t, uint32_t> pairs[] = {{dims::kCamera, dims::lightSample(1)},
                                                   {dims::bsdf(1), dims::lightSample(2)},
                                                   {dims::bsdf(7), dims::lightSample(8)}};
    for (const auto& [d1, d2] : pairs) {
      EXPECT_EQ(dims::pairOf(d2).group, d1);
      const auto pts = points(px, d1, d2);
      for (int m = 0; m <= kMaxLog; ++m)
        ASSERT_TRUE(isNet<4>({pts.begin(), pts.begin() + (size_t(1) << m)}, m, qmc::kPairNetT[m]))
            << "dims " << d1 << ", " << d2 << ", m " << m;
    }
    // Not a pair: at 2^6 samples far from a (t, 6, 4)-net with the pair's t.
    const auto unpaired = points(px, dims::bsdf(1), dims::bsdf(2));
    EXPECT_FALSE(isNet<4>({unpaired.begin(), unpaired.begin() + 64}, 6, qmc::kPairNetT[6]));
  }
}

// A vertex's roulette number is the third coordinate of its BSDF sample's point (dims::
// isRoulette): every prefix of 2^m samples of the triple is a (1, m, 3)-net (Sobol' dimensions
// 0-2), so the paths that survive a roulette keep well-spread directions. A padded 1D number
// (the light pick, another vertex's roulette) is stratified only on its own: far from a net.
TEST_P(LowDiscrepancy, RouletteCompletesTheBsdfSamplesPoint) {
  constexpr int kMaxLog = 10;
  const Sampler s(GetParam(), 13, 640, 480, 1 << kMaxLog);
  for (const glm::uvec2 px : {glm::uvec2(0, 0), glm::uvec2(333, 250)}) {
    for (int depth : {1, 2, 3, 40}) {
      struct Triple {
        uint32_t d2, d1;
        bool joint;  // drawn as one 3D point
      };
      const Triple triples[] = {{dims::bsdf(depth), dims::roulette(depth), true},
                                {dims::lightSample(depth), dims::lightPick(depth), false},
                                {dims::bsdf(depth), dims::roulette(depth + 1), false}};
      for (const auto& [d2, d1, joint] : triples) {
        std::vector<std::array<float, 3>> pts;
        for (uint32_t i = 0; i < (1u << kMaxLog); ++i) {
          PathSampler p = s.start(px.x, px.y, i);
          const vec2 u = p.get2D(d2);
          pts.push_back({u.x, u.y, p.get1D(d1)});
        }
        if (!joint) {
          EXPECT_FALSE(isNet<3>({pts.begin(), pts.begin() + 64}, 6, 1)) << d2 << ", " << d1;
          continue;
        }
        for (int m = 0; m <= kMaxLog; ++m)
          ASSERT_TRUE(isNet<3>({pts.begin(), pts.begin() + (size_t(1) << m)}, m, m >= 2 ? 1 : 0))
              << "dims " << d2 << ", " << d1 << ", m " << m;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Samplers, LowDiscrepancy,
                         ::testing::Values(SamplerType::Sobol, SamplerType::ZSobol),
                         [](const auto& info) { return std::string(name(info.param)); });

// Per-pixel estimates of f = [u1.x < u1.y] + u2.x u2.y (exact 3/4), a discontinuous and a
// smooth integrand in two dimension pairs, on a 64 x 64 image with n samples per pixel.
// Returns the pixel errors. (Padding stratifies each pair, not the pairs jointly: a term that
// couples two pairs would converge as with independent samples.)
std::vector<double> pixelErrors(SamplerType type, int n, uint64_t seed) {
  const int w = 64, h = 64;
  const Sampler s(type, seed, w, h, n);
  std::vector<double> e(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double sum = 0;
      for (int i = 0; i < n; ++i) {
        PathSampler p = s.start(uint32_t(x), uint32_t(y), uint32_t(i));
        const vec2 u1 = p.get2D(dims::lightSample(1)), u2 = p.get2D(dims::bsdf(1));
        sum += (u1.x < u1.y ? 1.0 : 0.0) + double(u2.x) * u2.y;
      }
      e[size_t(y) * w + x] = sum / n - 0.75;
    }
  return e;
}
double meanSquare(const std::vector<double>& e) {
  double s = 0;
  for (double v : e) s += v * v;
  return s / double(e.size());
}
// Correlation of the errors of horizontally adjacent pixel pairs (x even, x + 1): the pairs
// are disjoint, so under independence it is the mean of 2048 independent products.
double neighbourCorrelation(const std::vector<double>& e) {
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t y = 0; y < 64; ++y)
    for (size_t x = 0; x < 64; x += 2) {
      const double a = e[y * 64 + x], b = e[y * 64 + x + 1];
      sxy += a * b, sxx += a * a, syy += b * b;
    }
  return sxy / std::sqrt(sxx * syy);
}

// zsobol's scrambles are shared by all pixels, so one image is one draw of its error pattern:
// its neighbour correlation scatters from seed to seed (-0.03 to -0.5 for this integrand in
// one image). The mean over 8 seeds is decisive either way.
TEST(Samplers, SobolPixelsAreIndependentCorrelatedAreNotZSobolIsBlueNoise) {
  constexpr int kSeeds = 8;
  const double chance = 4.5 / std::sqrt(2048.0 * kSeeds);  // |mean r| of independent pairs
  const auto meanR = [](SamplerType t) {
    double r = 0;
    for (uint64_t seed = 1; seed <= kSeeds; ++seed)
      r += neighbourCorrelation(pixelErrors(t, 16, seed)) / kSeeds;
    return r;
  };
  const double rSobol = meanR(SamplerType::Sobol), rIndependent = meanR(SamplerType::Independent);
  const double rZ = meanR(SamplerType::ZSobol);
  const double rCorrelated = neighbourCorrelation(pixelErrors(SamplerType::Correlated, 16, 1));
  EXPECT_LT(std::abs(rSobol), chance);
  EXPECT_LT(std::abs(rIndependent), chance);
  EXPECT_GT(rCorrelated, 0.99);  // the same numbers in every pixel
  EXPECT_LT(rZ, -chance);        // neighbours cancel each other's error
  std::printf("neighbour error correlation, mean of %d seeds: sobol %.4f, zsobol %.4f (chance %.4f)\n",
              kSeeds, rSobol, rZ, chance);
  RecordProperty("r_sobol", std::to_string(rSobol));
  RecordProperty("r_zsobol", std::to_string(rZ));
}

// The lecture's claim (section 1): correlated pixels have the same error as independent ones,
// in expectation. One correlated image is a single draw of one error shared by all pixels, so
// its relMSE scatters widely from image to image; over 20000 seeds the mean squared error of
// its (every) pixel equals the independent sampler's per-pixel mean squared error within 5 %
// (5 standard errors of that mean: 5 sqrt(2 / 20000)).
TEST(Samplers, CorrelatedPixelsHaveTheSameMeanSquaredErrorAsIndependentOnes) {
  const int n = 16, seeds = 20000;
  double mse = 0;
  for (int k = 0; k < seeds; ++k) {
    const Sampler s(SamplerType::Correlated, uint64_t(k), 64, 64, n);
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      PathSampler p = s.start(17, 5, uint32_t(i));  // any pixel: all draw pixel 0's stream
      const vec2 u1 = p.get2D(dims::lightSample(1)), u2 = p.get2D(dims::bsdf(1));
      sum += (u1.x < u1.y ? 1.0 : 0.0) + double(u2.x) * u2.y;
    }
    const double e = sum / n - 0.75;
    mse += e * e / seeds;
  }
  const double independent = meanSquare(pixelErrors(SamplerType::Independent, n, 3));
  // The exact variance of one sample of f is 1/4 + 1/9 - 1/16 = 0.2986; of a 16-sample mean
  // 0.01866. Both estimates must agree with it and with each other.
  EXPECT_NEAR(mse / 0.01866, 1.0, 0.05);
  EXPECT_NEAR(independent / 0.01866, 1.0, 5 * std::sqrt(2.0 / 4096));
}

// The estimates are unbiased (the mean error over 4096 pixels, each an independent
// randomisation for sobol, is zero within 5 standard errors), and the low-discrepancy ones
// are decisively more accurate than independent samples on this integrand.
TEST(Samplers, LowDiscrepancyEstimatesAreUnbiasedAndMoreAccurate) {
  const double mseIndependent = meanSquare(pixelErrors(SamplerType::Independent, 64, 2));
  for (const SamplerType t : {SamplerType::Sobol, SamplerType::ZSobol}) {
    const std::vector<double> e = pixelErrors(t, 64, 2);
    double mean = 0;
    for (double v : e) mean += v;
    mean /= double(e.size());
    const double se = std::sqrt(meanSquare(e) / double(e.size()));
    EXPECT_LT(std::abs(mean), 5 * se) << name(t);
    EXPECT_LT(meanSquare(e), 0.2 * mseIndependent) << name(t);
    std::printf("%s: mean square error %.3g, independent %.3g\n", name(t), meanSquare(e),
                mseIndependent);
  }
  // zsobol past its layout (64 laid out, 256 drawn) stays unbiased: new blocks, new scrambles.
  const Sampler z(SamplerType::ZSobol, 9, 64, 64, 64);
  double sum = 0, sum2 = 0;
  const int pixels = 256, n = 256;
  for (int p = 0; p < pixels; ++p) {
    double s = 0;
    for (int i = 0; i < n; ++i) {
      PathSampler ps = z.start(uint32_t(p % 64), uint32_t(p / 64), uint32_t(i));
      const vec2 u1 = ps.get2D(dims::lightSample(1)), u2 = ps.get2D(dims::bsdf(1));
      s += (u1.x < u1.y ? 1.0 : 0.0) + double(u2.x) * u2.y;
    }
    const double err = s / n - 0.75;
    sum += err, sum2 += err * err;
  }
  EXPECT_LT(std::abs(sum / pixels), 5 * std::sqrt(sum2 / pixels / pixels));
}

std::shared_ptr<const Scene> cornell() {
  return Scene::build(parseScene(embeddedDefaultScene(), "cornell", ""));
}

class EverySampler : public ::testing::TestWithParam<SamplerType> {};

TEST_P(EverySampler, OneAndTwoThreadsGiveBitIdenticalImages) {
  const auto scene = cornell();
  RenderSettings s;
  s.sampler = GetParam();
  s.width = 40;
  s.height = 24;
  s.spp = 9;
  s.threads = 1;
  const FilmSnapshot a = test::render(scene, s);
  s.threads = 2;
  const FilmSnapshot b = test::render(scene, s);
  ASSERT_EQ(a.mean.size(), b.mean.size());
  for (size_t i = 0; i < a.mean.size(); ++i) {
    ASSERT_EQ(a.mean[i], b.mean[i]) << "pixel " << i;
    ASSERT_EQ(a.variance[i], b.variance[i]) << "pixel " << i;
  }
}

TEST_P(EverySampler, DisjointSampleRangesMergeIntoTheRenderOfTheirUnion) {
  const auto scene = cornell();
  RenderSettings s;
  s.sampler = GetParam();
  s.samplerSpp = 8;  // zsobol: the jobs of one render share its layout
  s.width = 48;
  s.height = 40;
  s.spp = 3;
  const FilmSnapshot a = test::render(scene, s);
  s.firstSample = 3;
  s.spp = 5;
  const FilmSnapshot b = test::render(scene, s);
  s.firstSample = 0;
  s.spp = 8;
  const FilmSnapshot whole = test::render(scene, s);
  const FilmSnapshot m = mergeSnapshots({&a, &b});
  ASSERT_EQ(m.mean.size(), whole.mean.size());
  for (size_t i = 0; i < m.mean.size(); ++i)
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(m.mean[i][c], whole.mean[i][c], 1e-5 * std::max(1e-3f, whole.mean[i][c]))
          << "pixel " << i;
}

INSTANTIATE_TEST_SUITE_P(Samplers, EverySampler,
                         ::testing::Values(SamplerType::Independent, SamplerType::Sobol,
                                           SamplerType::ZSobol, SamplerType::Correlated),
                         [](const auto& info) { return std::string(name(info.param)); });

// The closed furnace (every bounce matters) under the low-discrepancy samplers: the mean over
// independently scrambled renders (seeds) equals Le / (1 - albedo) within 5 standard errors
// of that mean, the standard error taken from the spread of the renders.
TEST(Samplers, FurnaceIsUnbiasedUnderLowDiscrepancySamplers) {
  SceneDesc d = test::emptyScene({0.1, -0.2, 0.05}, {1, 0.3, 0.2}, 8, 8, 60.f);
  d.materials.push_back(test::lambert(vec3(0.6f), vec3(0.8f), /*twoSided=*/true));
  SphereDesc sphere;
  sphere.radius = 1.0;
  d.spheres.push_back(sphere);
  const auto scene = Scene::build(d);
  const double expected = 0.8 / (1 - 0.6);
  for (const SamplerType t : {SamplerType::Sobol, SamplerType::ZSobol}) {
    const int K = 16;
    double sum = 0, sum2 = 0;
    for (int k = 0; k < K; ++k) {
      RenderSettings s;
      s.sampler = t;
      s.maxDepth = 1000;
      s.spp = 32;
      s.seed = uint64_t(100 + k);
      const FilmSnapshot f = test::render(scene, s);
      const double m = test::regionMean(f, 0, 0, f.width, f.height, 0).mean;
      sum += m, sum2 += m * m;
    }
    const double mean = sum / K, var = (sum2 - K * mean * mean) / (K - 1);
    const double se = std::sqrt(var / K);
    EXPECT_NEAR(mean, expected, 5 * se) << name(t) << " se " << se;
    EXPECT_LT(se, 0.01 * expected) << name(t) << ": not decisive";
  }
}

// Under sobol the film's per-sample variance is an independent-samples estimate and overstates
// the error; a merge of independently scrambled replicates estimates it directly. Checked
// against held-out pairs of renders: E[(A - B)^2] / 2 is the variance of one render's mean.
// Pixel variances span orders of magnitude, so both sides are weighted per pixel by the
// inverse of a third render's variance estimate (independent of both): the weighted sums then
// have a spread of a few per cent instead of following the noisiest pixels.
TEST(Samplers, ReplicatesEstimateTheErrorOfALowDiscrepancyMean) {
  const auto scene = cornell();
  const auto renderAs = [&](SamplerType t, uint64_t seed, int spp = 16) {
    RenderSettings s;
    s.sampler = t;
    s.maxDepth = 1;
    s.survival = Survival::MaxDepth;
    s.width = 48;
    s.height = 40;
    s.spp = spp;
    s.seed = seed;
    RenderSession session(scene, s, scene->camera());
    session.start();
    session.wait();
    session.stop();
    return RenderFile{"seed " + std::to_string(seed),
                      snapshotToExr(session.snapshot(),
                                    renderMetadata(*scene, s, session.camera(), session.stats()))};
  };
  for (const SamplerType t : {SamplerType::Sobol, SamplerType::Independent}) {
    const int K = 8, pairs = 6;
    std::vector<RenderFile> reps;
    for (int k = 0; k < K; ++k) reps.push_back(renderAs(t, uint64_t(1 + k)));
    const MergedRender merged = mergeRenders(reps);
    ASSERT_NE(merged.image.attribute("paprsek.replicates"), nullptr) << name(t);
    const FilmSnapshot m = exrToSnapshot(merged.image);
    ASSERT_EQ(m.meanVariance.size(), m.mean.size());
    // Weights: the inverse per-sample variance of a longer independent render (any positive
    // weights keep both sides unbiased), floored at a hundredth of its image mean.
    const FilmSnapshot w = exrToSnapshot(renderAs(SamplerType::Independent, 999, 256).image);
    double floor = 0;
    for (const vec3& v : w.variance) floor += double(v.x) + v.y + v.z;
    floor = 1e-2 * floor / (3.0 * double(w.variance.size()));
    std::vector<FilmSnapshot> held;
    for (int k = 0; k < 2 * pairs; ++k) held.push_back(exrToSnapshot(renderAs(t, 100 + k).image));
    double heldOut = 0, replicate = 0, pooled = 0;
    for (size_t i = 0; i < m.mean.size(); ++i)
      for (int c = 0; c < 3; ++c) {
        const double weight = 1.0 / (double(w.variance[i][c]) + floor);
        for (int p = 0; p < pairs; ++p) {
          const double d = double(held[2 * p].mean[i][c]) - held[2 * p + 1].mean[i][c];
          heldOut += weight * 0.5 * d * d / pairs;  // Var(one render's mean)
        }
        replicate += weight * K * double(m.meanVariance[i][c]);  // the same, from the replicates
        for (const FilmSnapshot& h : held)  // the per-sample estimate, averaged over the renders
          pooled += weight * double(h.variance[i][c]) / h.spp[i] / double(held.size());
      }
    const double ratio = replicate / heldOut;
    std::printf("%s: replicate / held-out %.3f, per-sample estimate / held-out %.3f\n", name(t),
                ratio, pooled / heldOut);
    EXPECT_GT(ratio, 0.8) << name(t);
    EXPECT_LT(ratio, 1.25) << name(t);
    if (t == SamplerType::Sobol)
      EXPECT_GT(pooled, 2 * heldOut) << "the per-sample estimate should overstate sobol's error";
    else
      EXPECT_NEAR(pooled / heldOut, 1.0, 0.2) << "independent samples: both estimates agree";
    // compare's reference-noise floor uses the replicates when the reference has them.
    ASSERT_TRUE(referenceNoiseMse(m));
    double direct = 0;
    for (const vec3& v : m.meanVariance) direct += double(v.x) + v.y + v.z;
    EXPECT_NEAR(*referenceNoiseMse(m), direct / (3.0 * double(m.meanVariance.size())), 1e-12);
  }
  // Renders of one seed split into ranges are parts of one render, not replicates.
  std::vector<RenderFile> parts = {renderAs(SamplerType::Sobol, 5)};
  RenderFile second = renderAs(SamplerType::Sobol, 5);
  parts.push_back(second);
  EXPECT_THROW(mergeRenders(parts), MergeError);  // the same samples twice
}

}  // namespace
}  // namespace paprsek
