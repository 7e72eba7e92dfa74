// Spherical triangles (sampling/spherical_triangle.h): the solid angle against known values
// and an independent long-double reference, uniform sampling by chi-square over cells of
// known solid angle, the map's constant Jacobian, continuity and monotonicity, and the
// fallback criterion for tiny, distant, thin and grazing triangles.
#include "sampling/spherical_triangle.h"

#include <gtest/gtest.h>

#include "core/rng.h"
#include "stats.h"

#include <string>

namespace paprsek {
namespace {

constexpr double kAlpha = 1e-3;
using ld = long double;

struct LVec {
  ld x, y, z;
};
LVec sub(const vec3& a, const vec3& b) { return {ld(a.x) - b.x, ld(a.y) - b.y, ld(a.z) - b.z}; }
LVec sub(const dvec3& a, const dvec3& b) { return {ld(a.x) - b.x, ld(a.y) - b.y, ld(a.z) - b.z}; }
ld dot(const LVec& a, const LVec& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
LVec cross(const LVec& a, const LVec& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
ld len(const LVec& a) { return std::sqrt(dot(a, a)); }

// Reference solid angle by L'Huilier's theorem (independent of the Van Oosterom form under
// test): tan(E/4)^2 = tan(s/2) tan((s-a)/2) tan((s-b)/2) tan((s-c)/2), sides from atan2 of
// cross and dot products, all in long double.
ld lhuilier(const LVec& a, const LVec& b, const LVec& c) {
  const auto arc = [](const LVec& u, const LVec& v) { return std::atan2(len(cross(u, v)), dot(u, v)); };
  const ld A = arc(b, c), B = arc(c, a), C = arc(a, b), s = (A + B + C) / 2;
  const ld t = std::tan(s / 2) * std::tan((s - A) / 2) * std::tan((s - B) / 2) *
               std::tan((s - C) / 2);
  return 4 * std::atan(std::sqrt(std::max<ld>(0, t)));
}

// Reference Van Oosterom-Strackee in long double from positions in double (for the cells of
// the chi-square test, whose corners are not float).
double refSolidAngle(const dvec3& x, const dvec3& p0, const dvec3& p1, const dvec3& p2) {
  const LVec a = sub(p0, x), b = sub(p1, x), c = sub(p2, x);
  const LVec n = cross(sub(p1, p0), sub(p2, p0));
  const ld la = len(a), lb = len(b), lc = len(c);
  const ld den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
  return double(2 * std::atan2(std::abs(dot(a, n)), den));
}

TEST(SphericalTriangle, SolidAngleOfKnownTriangles) {
  // The octant triangle seen from the origin: an eighth of the sphere, pi / 2.
  EXPECT_NEAR(triangleSolidAngle(vec3(0.f), {1, 0, 0}, {0, 1, 0}, {0, 0, 1}), M_PI / 2, 1e-15);
  // Winding and scale do not matter; translation of everything does not either.
  EXPECT_NEAR(triangleSolidAngle(vec3(0.f), {0, 0, 4}, {0, 4, 0}, {4, 0, 0}), M_PI / 2, 1e-15);
  EXPECT_NEAR(triangleSolidAngle({10, 20, 30}, {11, 20, 30}, {10, 21, 30}, {10, 20, 31}),
              M_PI / 2, 1e-12);
  // A square [-a, a]^2 at height h: Omega = 4 asin(a^2 / (a^2 + h^2)); each half is half.
  for (const float hf : {0.01f, 0.5f, 1.f, 7.f, 1000.f}) {
    const double h = hf;  // exactly the float the point has
    const float a = 1.f;
    const double omega = 4 * std::asin(1.0 / (1.0 + h * h));
    const vec3 x(0.f, 0.f, float(h));
    const double t1 = triangleSolidAngle(x, {-a, -a, 0}, {a, -a, 0}, {a, a, 0});
    const double t2 = triangleSolidAngle(x, {-a, -a, 0}, {a, a, 0}, {-a, a, 0});
    EXPECT_NEAR(t1 + t2, omega, 1e-12 * omega) << "h " << h;
    EXPECT_NEAR(t1, t2, 1e-12 * omega) << "h " << h;
  }
  // A closed cube around the point: the twelve triangles of its faces cover 4 pi, also when
  // the point is close to a face (that face's two triangles then cover nearly 2 pi).
  for (const vec3 x : {vec3(0.f), vec3(0.3f, -0.2f, 0.1f), vec3(0.999f, 0.2f, -0.4f)}) {
    double sum = 0;
    for (int axis = 0; axis < 3; ++axis)
      for (const float side : {-1.f, 1.f}) {
        vec3 c[4];
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const float q[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
        for (int k = 0; k < 4; ++k) {
          c[k][axis] = side;
          c[k][u] = q[k][0];
          c[k][v] = q[k][1];
        }
        sum += triangleSolidAngle(x, c[0], c[1], c[2]) + triangleSolidAngle(x, c[0], c[2], c[3]);
      }
    EXPECT_NEAR(sum, 4 * M_PI, 1e-12) << x.x;
  }
}

TEST(SphericalTriangle, SolidAngleMatchesALongDoubleReference) {
  Pcg32 rng(3, 3);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    // Triangles of size 10^-4 .. 1 at distances 10^-2 .. 10^3, anywhere in direction.
    const float size = std::pow(10.f, -4.f * rng.next1D());
    const float dist = std::pow(10.f, -2.f + 5.f * rng.next1D());
    const vec3 c = dist * glm::normalize(vec3(rng.next1D(), rng.next1D(), rng.next1D()) - 0.5f);
    vec3 p[3];
    for (vec3& q : p)
      q = c + size * (vec3(rng.next1D(), rng.next1D(), rng.next1D()) - 0.5f);
    const vec3 x(0.25f, -0.5f, 0.125f);
    const double omega = triangleSolidAngle(x, p[0], p[1], p[2]);
    const ld ref = lhuilier(sub(p[0], x), sub(p[1], x), sub(p[2], x));
    ASSERT_TRUE(std::isfinite(omega));
    // L'Huilier itself loses precision for slivers (s - a cancels): compare where the
    // reference is well conditioned, i.e. every (s - side) is not tiny against s.
    const auto arc = [&](int a, int b) {
      const LVec u = sub(p[a], x), v = sub(p[b], x);
      return std::atan2(len(cross(u, v)), dot(u, v));
    };
    const ld A = arc(1, 2), B = arc(2, 0), C = arc(0, 1), s = (A + B + C) / 2;
    if (std::min({s - A, s - B, s - C}) < 1e-3 * s) continue;
    ++checked;
    EXPECT_NEAR(omega, double(ref), 1e-9 * double(ref)) << "size " << size << " dist " << dist;
  }
  EXPECT_GT(checked, 15000);
}

struct Tri {
  const char* name;
  vec3 x, p0, p1, p2;
};
// Large and near, nearly a hemisphere (the point 1e-3 above the interior), small and far,
// grazing (the point 0.01 above the plane, 2 away), obtuse (a 150 degree angle), and a sliver
// just wide enough to pass the fallback criterion.
const Tri kTriangles[] = {
    {"large-near", {0.1f, 0.2f, 0.f}, {-1, -1, 1}, {1.5f, -0.5f, 0.8f}, {0, 1.5f, 1.2f}},
    {"near-hemisphere", {0.1f, 0.1f, 1e-3f}, {-1, -1, 0}, {2, -1, 0}, {0, 2, 0}},
    {"small-far", {0.f, 0.f, 0.f}, {100, 0.f, 0}, {100, 0.2f, 0.f}, {100.1f, 0.1f, 0.15f}},
    {"grazing", {-2.f, 0.f, 0.01f}, {0, -1, 0}, {1, 0, 0}, {0, 1, 0}},
    {"obtuse", {0.f, 0.f, -1.f}, {-1, 0, 0}, {1, 0, 0}, {0.f, 0.2679492f, 0}},
    {"sliver", {0.f, 0.f, -1.f}, {-1, 0, 0}, {1, 0, 0}, {0.f, 1e-3f, 0}},
};

// The planar point a direction from x finds, as barycentrics (long double, independent of the
// sampler's own computation).
void barycentrics(const Tri& t, const dvec3& dir, double* b1, double* b2) {
  const LVec d0 = sub(t.p0, t.x), e1 = sub(t.p1, t.p0), e2 = sub(t.p2, t.p0);
  const LVec n = cross(e1, e2);
  const LVec w{ld(dir.x), ld(dir.y), ld(dir.z)};
  const ld s = dot(d0, n) / dot(w, n);
  const LVec q{s * w.x - d0.x, s * w.y - d0.y, s * w.z - d0.z};
  const ld nn = dot(n, n);
  *b1 = double(dot(cross(q, e2), n) / nn);
  *b2 = double(dot(cross(e1, q), n) / nn);
}

TEST(SphericalTriangle, SamplesAreUniformInSolidAngle) {
  constexpr int kLevels = 8, kN = 200000;  // 64 cells of the planar triangle
  const int tests = int(std::size(kTriangles));
  for (const Tri& t : kTriangles) {
    const SphericalTriangleInfo info = sphericalTriangleInfo(t.x, t.p0, t.p1, t.p2);
    ASSERT_TRUE(info.sampleable) << t.name;
    // Cells: the planar triangle cut by the lines b1 = i/n, b2 = j/n, b0 = k/n; "up" cells
    // (i, j) with i + j < n, "down" cells with i + j < n - 1. Expected counts from their
    // reference solid angles.
    const dvec3 P0(t.p0), P1(t.p1), P2(t.p2), X(t.x);
    const auto at = [&](double b1, double b2) { return (1 - b1 - b2) * P0 + b1 * P1 + b2 * P2; };
    const int n = kLevels;
    std::vector<double> exp(size_t(2 * n * n), 0.0), obs(exp.size(), 0.0);
    double total = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        const double a = double(i) / n, b = double(j) / n, h = 1.0 / n;
        exp[size_t(2 * (i * n + j))] = refSolidAngle(X, at(a, b), at(a + h, b), at(a, b + h));
        if (i + j < n - 1)
          exp[size_t(2 * (i * n + j) + 1)] =
              refSolidAngle(X, at(a + h, b), at(a + h, b + h), at(a, b + h));
      }
    for (const double e : exp) total += e;
    EXPECT_NEAR(total, info.solidAngle, 1e-9 * info.solidAngle) << t.name;
    for (double& e : exp) e *= kN / total;
    Pcg32 rng(21, uint64_t(&t - kTriangles));
    for (int k = 0; k < kN; ++k) {
      const SphericalTriangleSample s = sampleSphericalTriangle(t.x, t.p0, t.p1, t.p2, rng.next2D());
      ASSERT_GT(s.pdf, 0.0) << t.name;
      ASSERT_EQ(s.pdf, 1.0 / info.solidAngle);
      ASSERT_NEAR(glm::length(s.direction), 1.0, 1e-12);
      double b1, b2;
      barycentrics(t, s.direction, &b1, &b2);
      ASSERT_GE(b1, -1e-7) << t.name;
      ASSERT_GE(b2, -1e-7) << t.name;
      ASSERT_LE(b1 + b2, 1 + 1e-7) << t.name;
      // The sampler's own barycentrics describe the same point.
      ASSERT_NEAR(s.b1, std::max(0.0, b1), 1e-6) << t.name;
      ASSERT_NEAR(s.b2, std::max(0.0, b2), 1e-6) << t.name;
      const double fi = std::clamp(b1 * n, 0.0, n - 1e-9), fj = std::clamp(b2 * n, 0.0, n - 1e-9);
      int i = int(fi), j = int(fj);
      bool down = (fi - i) + (fj - j) > 1.0;
      if (i + j > n - 1) {  // rounding past the hypotenuse
        j = n - 1 - i;
        down = false;
      }
      if (down && i + j >= n - 1) down = false;
      obs[size_t(2 * (i * n + j) + (down ? 1 : 0))] += 1;
    }
    const auto r = test::chiSquareTest(obs, exp);
    EXPECT_GT(r.pValue, test::sidak(kAlpha, tests)) << t.name << "\n" << r.report;
  }
}

dvec3 dirAt(const Tri& t, double ux, double uy) {
  return sampleSphericalTriangle(t.x, t.p0, t.p1, t.p2, vec2(float(ux), float(uy))).direction;
}

// The map is area preserving: its solid-angle Jacobian |(dP/du x dP/dv) . P| is Omega
// everywhere (so each stratum of the square maps to exactly Omega / strata); it is continuous
// (no jump between neighbouring grid points) and monotone in each coordinate.
TEST(SphericalTriangle, MapIsContinuousMonotoneAndAreaPreserving) {
  for (const Tri& t : kTriangles) {
    const double omega = sphericalTriangleInfo(t.x, t.p0, t.p1, t.p2).solidAngle;
    // Jacobian by central differences at float-exact points with a float-exact step.
    Pcg32 rng(5, uint64_t(&t - kTriangles));
    const double h = 1.0 / 4096;
    for (int k = 0; k < 300; ++k) {
      const double ux = (16 + std::floor(rng.next1D() * 4064)) / 4096,
                   uy = (16 + std::floor(rng.next1D() * 4064)) / 4096;
      const dvec3 P = dirAt(t, ux, uy);
      const dvec3 du = (dirAt(t, ux + h, uy) - dirAt(t, ux - h, uy)) / (2 * h);
      const dvec3 dv = (dirAt(t, ux, uy + h) - dirAt(t, ux, uy - h)) / (2 * h);
      const double J = std::abs(glm::dot(glm::cross(du, dv), P));
      EXPECT_NEAR(J, omega, 2e-3 * omega) << t.name << " at " << ux << ", " << uy;
    }
    // Continuity: the longest step between neighbouring grid points halves when the grid is
    // refined (a jump or fold would keep its length), and monotonicity on the grid.
    const dvec3 A = glm::normalize(dvec3(t.p0) - dvec3(t.x));
    const auto u01 = [](int i, int g) { return std::min(double(i) / g, 1 - 1e-7); };
    double maxStep[2] = {0, 0};
    for (int level = 0; level < 2; ++level) {
      const int g = 64 << level;
      for (int i = 0; i <= g; ++i) {
        double prevArcB = -1;
        const dvec3 B = dirAt(t, u01(i, g), 0.0);
        for (int j = 0; j <= g; ++j) {
          const dvec3 P = dirAt(t, u01(i, g), u01(j, g));
          if (j > 0)
            maxStep[level] =
                std::max(maxStep[level], glm::length(P - dirAt(t, u01(i, g), u01(j - 1, g))));
          if (i > 0)
            maxStep[level] =
                std::max(maxStep[level], glm::length(P - dirAt(t, u01(i - 1, g), u01(j, g))));
          // Monotone in u.y: the distance from the sub-triangle's vertex B (the direction at
          // u.y = 0) grows along the arc.
          const double arcB = glm::length(P - B);
          EXPECT_GE(arcB, prevArcB) << t.name;
          prevArcB = arcB;
        }
        // Monotone in u.x: at u.y = 1 the point runs along the arc from A to C.
        if (i > 0) {
          EXPECT_GE(glm::length(dirAt(t, u01(i, g), u01(g, g)) - A),
                    glm::length(dirAt(t, u01(i - 1, g), u01(g, g)) - A))
              << t.name;
        }
      }
    }
    // The map is Hoelder-1/2 at the edge u.y = 0 (the edge collapses to the vertex B, as in
    // any square-to-triangle map: the distance from B grows as sqrt(u.y)), so the longest step
    // shrinks by 1/sqrt(2) per halving; a jump would not shrink. The near-hemisphere triangle
    // is left out: at its corner u = (1, 1) the map's derivative is ~1 / (its height 1e-3),
    // and its steps only shrink on grids finer than these.
    EXPECT_GT(maxStep[0], 0.0) << t.name;
    if (std::string(t.name) != "near-hemisphere") {
      EXPECT_LT(maxStep[1], 0.75 * maxStep[0]) << t.name << ": a jump in the map";
    }
  }
}

// The criterion of the header: 2 Omega / maxChord >= 1e-4 rad, else area sampling.
TEST(SphericalTriangle, FallbackCriterionForTinyDistantThinAndGrazingTriangles) {
  struct Case {
    const char* name;
    vec3 x, p0, p1, p2;
  };
  const Case fail[] = {
      {"tiny", {0, 0, 0}, {1, 0, 0}, {1, 2e-5f, 0}, {1, 0, 2e-5f}},
      {"distant", {0, 0, 0}, {1e5f, 0, 0}, {1e5f, 1, 0}, {1e5f, 0, 1}},
      {"sliver", {0, 0, -1}, {-1, 0, 0}, {1, 0, 0}, {0, 5e-5f, 0}},
      {"grazing", {-2, 0, 1e-4f}, {0, -1, 0}, {1, 0, 0}, {0, 1, 0}},
      {"in-plane", {-2, 0, 0}, {0, -1, 0}, {1, 0, 0}, {0, 1, 0}},
      {"at-a-vertex", {0, -1, 0}, {0, -1, 0}, {1, 0, 0}, {0, 1, 0}},
  };
  for (const Case& c : fail) {
    const SphericalTriangleInfo info = sphericalTriangleInfo(c.x, c.p0, c.p1, c.p2);
    EXPECT_FALSE(info.sampleable) << c.name;
    EXPECT_TRUE(std::isfinite(info.solidAngle)) << c.name;
    EXPECT_GE(info.solidAngle, 0.0) << c.name;
    EXPECT_LT(2 * info.solidAngle, kSphericalTriangleMinHeight * info.maxChord + 1e-300) << c.name;
    const SphericalTriangleSample s = sampleSphericalTriangle(c.x, c.p0, c.p1, c.p2, vec2(0.3f, 0.6f));
    EXPECT_EQ(s.pdf, 0.0) << c.name << ": no sample, the caller samples by area";
  }
  // Both sides of the threshold, for a triangle whose height over its longest side is known:
  // the isosceles triangle with base 2 (longest side) and apex height k at distance 1.
  for (const double k : {5e-5, 8e-5, 1.3e-4, 2e-4, 1e-3}) {
    const vec3 x(0, 0, -1), p0(-1, 0, 0), p1(1, 0, 0), p2(0, float(k), 0);
    const SphericalTriangleInfo info = sphericalTriangleInfo(x, p0, p1, p2);
    const double height = 2 * info.solidAngle / info.maxChord;
    EXPECT_EQ(info.sampleable, height >= kSphericalTriangleMinHeight) << k;
    // The height in radians is roughly the apex height over the distance (within a factor 2).
    EXPECT_GT(height, 0.5 * k);
    EXPECT_LT(height, 2 * k);
    EXPECT_EQ(info.sampleable, k >= 1.3e-4) << "height " << height;
  }
  // The point on the back side: the same solid angle, inFront false.
  const SphericalTriangleInfo front = sphericalTriangleInfo({0, 0, 1}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  const SphericalTriangleInfo back = sphericalTriangleInfo({0, 0, -1}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  EXPECT_TRUE(front.inFront);
  EXPECT_FALSE(back.inFront);
  EXPECT_DOUBLE_EQ(front.solidAngle, back.solidAngle);
}

}  // namespace
}  // namespace paprsek
