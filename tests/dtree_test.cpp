// The directional quadtree of path guiding (learning/dtree.h): the equal-area map, a learned
// tree's density integrating to one over the sphere, its sampling against its density
// (chi-square), and trees that learned nothing or were fed bad weights staying uniform.
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "core/rng.h"
#include "learning/dtree.h"
#include "stats.h"

namespace paprsek {
namespace {

using learning::DTree;

vec3 uniformSphere(Pcg32& rng) {
  return learning::squareToDirection(rng.next2D());  // the map is equal-area
}

// A tree learned from a lobe around `axis` (exp(k (cos - 1))) and a weaker second one, twice
// (the second pass records into the refined structure, as a render's iterations do).
DTree lobeTree(const vec3& axis, int maxDepth) {
  DTree t;
  Pcg32 rng(3, 5);
  const vec3 second = glm::normalize(vec3(-1.f, 0.3f, -0.4f));
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < 200000; ++i) {
      const vec3 d = uniformSphere(rng);
      t.record(d, std::exp(40.f * (glm::dot(d, axis) - 1.f)) +
                      0.2f * std::exp(8.f * (glm::dot(d, second) - 1.f)));
    }
    t = t.refined(0.01f, maxDepth);
  }
  return t;
}

TEST(DTree, EqualAreaMapRoundTrips) {
  Pcg32 rng(1, 2);
  for (int i = 0; i < 1000; ++i) {
    const vec3 d = uniformSphere(rng);
    EXPECT_NEAR(glm::length(d), 1.f, 1e-5f);
    const vec3 back = learning::squareToDirection(learning::directionToSquare(d));
    EXPECT_NEAR(glm::dot(back, d), 1.f, 1e-5f);
  }
  const vec2 p = learning::directionToSquare(vec3(NAN));
  EXPECT_TRUE(p.x >= 0.f && p.x < 1.f && p.y >= 0.f && p.y < 1.f);
}

TEST(DTree, NothingLearnedOrBadWeightsIsUniform) {
  DTree t;
  for (const float w : {0.f, -1.f, NAN, INFINITY}) t.record(vec3(0.f, 0.f, 1.f), w);
  EXPECT_EQ(t.energy(), 0.0);
  const DTree r = t.refined();
  EXPECT_EQ(r.nodeCount(), 1u);
  Pcg32 rng(4, 4);
  for (int i = 0; i < 100; ++i) {
    const vec3 d = r.sample(rng.next2D());
    EXPECT_NEAR(glm::length(d), 1.f, 1e-5f);
    EXPECT_FLOAT_EQ(r.pdf(d), float(1.0 / (4.0 * M_PI)));
  }
}

TEST(DTree, LearnedDensityIntegratesToOneAndConcentrates) {
  const vec3 axis = glm::normalize(vec3(0.3f, -0.5f, 0.8f));
  const DTree t = lobeTree(axis, 20);
  EXPECT_GT(t.depth(), 4);
  EXPECT_GT(t.pdf(axis), 10.f / (4.f * float(M_PI)));  // 17.7x uniform as built here
  // E[pdf(d) 4 pi] over uniform directions is the integral of pdf over the sphere.
  Pcg32 rng(9, 9);
  test::RunningStats s;
  for (int i = 0; i < 400000; ++i) s.add(t.pdf(uniformSphere(rng)) * 4.0 * M_PI);
  EXPECT_NEAR(s.mean, 1.0, 5 * s.standardError() + 1e-6) << "se " << s.standardError();
  EXPECT_LT(s.standardError(), 0.05);
}

// Sampling against the density on a 32 x 32 grid of the square (bands of cos theta x sectors
// of phi): each cell's probability is the density integrated over it exactly (the tree is at
// most 8 levels deep here, so 8 x 8 midpoints per cell hit each of its leaves' squares).
TEST(DTree, SamplingMatchesItsDensity) {
  const vec3 axis = glm::normalize(vec3(0.f, 0.9f, 0.3f));
  const DTree t = lobeTree(axis, 8);
  constexpr int kGrid = 32, kSub = 8;
  std::vector<double> expected(kGrid * kGrid, 0.0), observed(kGrid * kGrid, 0.0);
  const int n = 500000;
  for (int gy = 0; gy < kGrid; ++gy)
    for (int gx = 0; gx < kGrid; ++gx) {
      double p = 0;
      for (int sy = 0; sy < kSub; ++sy)
        for (int sx = 0; sx < kSub; ++sx) {
          const vec2 q((gx * kSub + sx + 0.5f) / (kGrid * kSub), (gy * kSub + sy + 0.5f) / (kGrid * kSub));
          p += t.pdf(learning::squareToDirection(q)) * 4.0 * M_PI;
        }
      expected[gy * kGrid + gx] = n * p / (kGrid * kGrid * kSub * kSub);
    }
  Pcg32 rng(21, 7);
  for (int i = 0; i < n; ++i) {
    const vec2 q = learning::directionToSquare(t.sample(rng.next2D()));
    observed[std::min(int(q.y * kGrid), kGrid - 1) * kGrid + std::min(int(q.x * kGrid), kGrid - 1)] += 1;
  }
  const auto r = test::chiSquareTest(observed, expected);
  EXPECT_GT(r.pValue, 1e-4) << r.report;
  // Each sample's density and cell, from its own walk, are the ones pdf() finds for its
  // direction (but at a cell's very edge, where rounding may cross it).
  int differ = 0;
  for (int i = 0; i < 20000; ++i) {
    float pdf;
    uint32_t cell, found;
    const vec3 d = t.sample(rng.next2D(), pdf, cell);
    EXPECT_GT(pdf, 0.f);
    const float again = t.pdf(d, found);
    differ += found != cell;
    if (found == cell) {
      EXPECT_FLOAT_EQ(pdf, again);
    }
  }
  EXPECT_LE(differ, 2);
}

// The box filter: one leaf's energy over the square of twice its side around it, clipped at
// u = 1, wrapping in v, the total kept. A sample in the root's quadrant u >= 1/2, v < 1/2
// spreads over u in [1/4, 1), v in [-1/4, 3/4): of that area (3/4), each quadrant holds
// 1/8, 1/4, 1/8 and 1/4 (the part below v = 0 lands at the top).
TEST(DTree, BoxFilterSpreadsALeafOverItsNeighboursAndKeepsTheEnergy) {
  DTree t;
  t.record(learning::squareToDirection(vec2(0.75f, 0.25f)), 3.f);
  const DTree f = t.filtered();
  EXPECT_NEAR(f.energy(), 3.0, 1e-6);
  const DTree r = f.refined(0.5f, 20);  // no quadrant holds half: the root alone
  ASSERT_EQ(r.nodeCount(), 1u);
  const double share[4] = {1.0 / 6, 1.0 / 3, 1.0 / 6, 1.0 / 3};
  for (int q = 0; q < 4; ++q) {
    const vec2 centre(0.25f + 0.5f * float(q & 1), 0.25f + 0.5f * float(q >> 1));
    EXPECT_NEAR(r.pdf(learning::squareToDirection(centre)) * 4.0 * M_PI, 4.0 * share[q], 1e-5)
        << q;
  }
  // A tree with nothing recorded stays empty.
  EXPECT_EQ(DTree().filtered().energy(), 0.0);
}

// The map's phi from the polynomial atan2: within 6e-7 rad (about a float's spacing at 2 pi)
// of the library's in double over the circle,
// every octant and both axes, in [0, 2 pi).
TEST(DTree, PolynomialAtan2MatchesTheLibrary) {
  Pcg32 rng(5, 1);
  double worst = 0;
  for (int i = 0; i < 1000000; ++i) {
    const float a = float(2.0 * M_PI) * rng.next1D(), r = 0.001f + 10.f * rng.next1D();
    const float y = r * std::sin(a), x = r * std::cos(a);
    double ref = std::atan2(double(y), double(x));
    if (ref < 0) ref += 2.0 * M_PI;
    const float got = learning::atan2Positive(y, x);
    ASSERT_GE(got, 0.f);
    ASSERT_LE(got, float(2.0 * M_PI));
    double err = std::abs(double(got) - ref);
    worst = std::max(worst, std::min(err, 2.0 * M_PI - err));
  }
  EXPECT_LT(worst, 6e-7) << worst;
  for (const auto& [y, x, want] : {std::tuple{0.f, 1.f, 0.0}, {1.f, 0.f, M_PI / 2}, {0.f, -1.f, M_PI},
                                   {-1.f, 0.f, 1.5 * M_PI}, {1.f, 1.f, M_PI / 4}, {-1.f, -1.f, 1.25 * M_PI}})
    EXPECT_NEAR(learning::atan2Positive(y, x), want, 1e-6) << y << " " << x;
  EXPECT_EQ(learning::atan2Positive(0.f, 0.f), 0.f);
  EXPECT_EQ(learning::atan2Positive(NAN, 1.f), 0.f);
}

}  // namespace
}  // namespace paprsek
