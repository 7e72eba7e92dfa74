#include "lights/light_tree.h"

#include <algorithm>
#include <cassert>

#include <cstring>

#include <tbb/parallel_invoke.h>

#if !defined(PAPRSEK_NO_SIMD) && (defined(__SSE2__) || defined(_M_X64))
#include <emmintrin.h>
#define PAPRSEK_LIGHT_TREE_SSE 1
#endif

namespace paprsek {
namespace {

// Four floats computed side by side: SSE where there is SSE, a loop of four otherwise (the same
// IEEE operations lane by lane either way: add, sub, mul, div, sqrt, min, max are exact-rounded).
#ifdef PAPRSEK_LIGHT_TREE_SSE
struct F4 {
  __m128 v;
  static F4 load(const float* p) { return {_mm_load_ps(p)}; }
  static F4 loadMask(const uint32_t* p) {
    return {_mm_castsi128_ps(_mm_load_si128(reinterpret_cast<const __m128i*>(p)))};
  }
  static F4 all(float x) { return {_mm_set1_ps(x)}; }
  void store(float* p) const { _mm_storeu_ps(p, v); }
};
inline F4 operator+(F4 a, F4 b) { return {_mm_add_ps(a.v, b.v)}; }
inline F4 operator-(F4 a, F4 b) { return {_mm_sub_ps(a.v, b.v)}; }
inline F4 operator*(F4 a, F4 b) { return {_mm_mul_ps(a.v, b.v)}; }
inline F4 operator/(F4 a, F4 b) { return {_mm_div_ps(a.v, b.v)}; }
inline F4 operator&(F4 a, F4 b) { return {_mm_and_ps(a.v, b.v)}; }
inline F4 sqrt4(F4 a) { return {_mm_sqrt_ps(a.v)}; }
inline F4 min4(F4 a, F4 b) { return {_mm_min_ps(a.v, b.v)}; }
inline F4 max4(F4 a, F4 b) { return {_mm_max_ps(a.v, b.v)}; }
inline F4 lt(F4 a, F4 b) { return {_mm_cmplt_ps(a.v, b.v)}; }
inline F4 le(F4 a, F4 b) { return {_mm_cmple_ps(a.v, b.v)}; }
/// m ? a : b, lane by lane (m: all ones or all zeros).
inline F4 select(F4 m, F4 a, F4 b) {
  return {_mm_or_ps(_mm_and_ps(m.v, a.v), _mm_andnot_ps(m.v, b.v))};
}
#else
struct F4 {
  float v[4];
  static F4 load(const float* p) { return {{p[0], p[1], p[2], p[3]}}; }
  static F4 loadMask(const uint32_t* p) {
    F4 r;
    std::memcpy(r.v, p, sizeof r.v);
    return r;
  }
  static F4 all(float x) { return {{x, x, x, x}}; }
  void store(float* p) const { std::memcpy(p, v, sizeof v); }
};
template <typename Op>
inline F4 lanes(F4 a, F4 b, Op op) {
  F4 r;
  for (int k = 0; k < 4; ++k) r.v[k] = op(a.v[k], b.v[k]);
  return r;
}
inline uint32_t bitsOf(float x) {
  uint32_t u;
  std::memcpy(&u, &x, 4);
  return u;
}
inline float floatOf(uint32_t u) {
  float x;
  std::memcpy(&x, &u, 4);
  return x;
}
inline F4 operator+(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x + y; });
}
inline F4 operator-(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x - y; });
}
inline F4 operator*(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x * y; });
}
inline F4 operator/(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x / y; });
}
inline F4 operator&(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return floatOf(bitsOf(x) & bitsOf(y)); });
}
inline F4 sqrt4(F4 a) {
  return lanes(a, a, [](float x, float) { return std::sqrt(x); });
}
inline F4 min4(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x < y ? x : y; });
}
inline F4 max4(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x > y ? x : y; });
}
inline F4 lt(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return floatOf(x < y ? ~0u : 0u); });
}
inline F4 le(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return floatOf(x <= y ? ~0u : 0u); });
}
inline F4 select(F4 m, F4 a, F4 b) {
  F4 r;
  for (int k = 0; k < 4; ++k) r.v[k] = bitsOf(m.v[k]) ? a.v[k] : b.v[k];
  return r;
}
#endif

// A cone of directions by its half-angle (radians, [0, pi]).
struct Cone {
  vec3 axis{0.f, 0.f, 1.f};
  float theta = kPi;
};

Cone coneOf(const LightBounds& b) {
  return {b.axis, b.cosTheta0 <= -1.f ? kPi : std::acos(std::clamp(b.cosTheta0, -1.f, 1.f))};
}

// The smallest cone around both (Conty Estevez and Kulla 2018, algorithm 1), widened by a
// little for the rounding of the rotation.
Cone unite(Cone a, Cone b) {
  if (b.theta > a.theta) std::swap(a, b);
  if (a.theta >= kPi) return a;
  const float thetaD = std::acos(std::clamp(glm::dot(a.axis, b.axis), -1.f, 1.f));
  if (std::min(thetaD + b.theta, kPi) <= a.theta) return a;
  const float theta = 0.5f * (a.theta + thetaD + b.theta);
  if (theta >= kPi) return {a.axis, kPi};
  const vec3 k = glm::cross(a.axis, b.axis);
  const float kLen = glm::length(k);
  if (!(kLen > 1e-7f)) return {a.axis, kPi};  // opposite axes: no plane to rotate in
  const float rot = theta - a.theta;
  const vec3 axis = a.axis * std::cos(rot) + glm::cross(k / kLen, a.axis) * std::sin(rot);
  return {glm::normalize(axis), std::min(kPi, theta + 1e-5f)};
}

// The union of two nodes' bounds, given their cones' half-angles; returns the union's.
float unite(const LightBounds& a, float thetaA, const LightBounds& b, float thetaB,
            LightBounds& r) {
  r.lo = glm::min(a.lo, b.lo);
  r.hi = glm::max(a.hi, b.hi);
  r.power = a.power + b.power;
  r.twoSided = a.twoSided || b.twoSided;
  const Cone c = unite(Cone{a.axis, thetaA}, Cone{b.axis, thetaB});
  r.axis = c.axis;
  r.cosTheta0 = c.theta >= kPi ? -1.f : std::cos(c.theta);
  return c.theta;
}

// The orientation measure M_Omega of a cone with theta_e = pi/2 (Conty Estevez and Kulla
// 2018, section 4.4): the solid angle of emission directions, weighted by their cosine.
float orientationMeasure(float thetaO) {
  const float thetaW = std::min(thetaO + 0.5f * kPi, kPi);
  const float so = std::sin(thetaO), co = std::cos(thetaO);
  return 2.f * kPi * (1.f - co) +
         0.5f * kPi *
             (2.f * thetaW * so - std::cos(thetaO - 2.f * thetaW) - 2.f * thetaO * so + co);
}

float surfaceArea(const vec3& lo, const vec3& hi) {
  const vec3 d = glm::max(hi - lo, vec3(0.f));
  return 2.f * (d.x * d.y + d.y * d.z + d.z * d.x);
}

}  // namespace

struct LightTree::Item {
  LightBounds b;
  vec3 centroid;
  uint32_t id;
};

LightTree::Node LightTree::compact(const LightBounds& b) {
  Node nd;
  nd.center = 0.5f * (b.lo + b.hi);
  const vec3 diag = b.hi - b.lo;
  nd.radius2 = 0.25f * glm::dot(diag, diag);
  nd.axis = b.axis;
  nd.cosTheta0 = b.cosTheta0;
  nd.power = b.power;
  nd.twoSided = b.twoSided;
  return nd;
}

float LightTree::importance(const LightBounds& b, const vec3& p, const vec3& n, bool oriented) {
  return bound(compact(b), p, n, oriented);
}

float LightTree::bound(const Node& b, const vec3& p, const vec3& n, bool oriented) {
  if (!(b.power > 0.f)) return 0.f;
  const vec3& c = b.center;
  const float r2 = b.radius2;
  const vec3 d = p - c;  // from the node towards p
  const float d2 = glm::dot(d, d);
  const float clamped = std::max({d2, 0.25f * r2, 1e-12f});
  if (!oriented) return std::min(b.power / clamped, 1e30f);
  // theta_b: the half-angle the bounding sphere subtends from p (pi from inside it).
  float cosB = -1.f, sinB = 0.f;
  float invD = 0.f;
  if (d2 > r2) {
    invD = 1.f / std::sqrt(d2);
    sinB = std::sqrt(r2) * invD;
    cosB = safeSqrt(1.f - sinB * sinB);
  }
  // cosI: the cosines' upper bound; cosC: the cosines towards the centre (see kBoundWeight).
  float cosI = 1.f, cosC = 1.f;
  if (cosB > -1.f) {  // outside the bounding sphere: the orientation bounds can cut
    // theta_x = max(0, theta_w - theta_o), then theta' = max(0, theta_x - theta_b).
    const float cosO = b.cosTheta0;
    if (cosO > -1.f) {
      float cosW = glm::dot(b.axis, d) * invD;
      if (b.twoSided) cosW = std::abs(cosW);
      float cosX = 1.f, sinX = 0.f;
      if (cosW < cosO) {
        const float sinW = safeSqrt(1.f - cosW * cosW);
        if (cosO >= 1.f) {
          cosX = cosW, sinX = sinW;
        } else {
          const float sinO = safeSqrt(1.f - cosO * cosO);
          cosX = cosW * cosO + sinW * sinO;
          sinX = sinW * cosO - cosW * sinO;
        }
      }
      // theta' >= theta_e = pi/2: nothing below emits towards p.
      if (cosX <= cosB && cosX * cosB + sinX * sinB <= 0.f) return 0.f;
      if (cosX <= cosB) cosI = cosX * cosB + sinX * sinB;
      cosC = std::max(cosX, 0.f);
    }
    if (n != vec3(0.f)) {
      const float ci = -glm::dot(n, d) * invD;  // cos theta_i: n against the direction to the node
      if (ci <= cosB) {
        const float f = ci * cosB + safeSqrt(1.f - ci * ci) * sinB;
        if (f <= 0.f) return 0.f;  // the node lies under p's horizon
        cosI *= f;
      }
      cosC *= std::max(ci, 0.f);
    }
  }
  const float f = kBoundWeight * cosI + (1.f - kBoundWeight) * std::min(cosC, cosI);
  return std::min(b.power / clamped, 1e30f) * f;
}

LightTree::LightTree(const std::vector<LightBounds>& emitters) {
  if (emitters.empty()) return;
  std::vector<Item> items(emitters.size());
  for (size_t i = 0; i < emitters.size(); ++i)
    items[i] = {emitters[i], 0.5f * (emitters[i].lo + emitters[i].hi), uint32_t(i)};
  // A subtree of m emitters takes 2m - 1 consecutive nodes, so every node's index is known
  // before its subtree is built and large subtrees build in parallel, the same tree whatever
  // the schedule.
  binChild_.resize(2 * items.size() - 1);
  theta_.resize(2 * items.size() - 1);
  bounds_.resize(2 * items.size() - 1);
  leaf_.assign(items.size(), 0);
  build(items.data(), items.data() + items.size(), 0, 0);
  std::vector<float>().swap(theta_);
  std::vector<Item>().swap(items);
  // The binary tree collapsed into 4-wide nodes (about n / 3 of them: a wide node holds up to
  // three inner binary nodes).
  wide_.reserve(emitters.size() / 2 + 1);
  wide_.emplace_back();
  wideParent_.push_back(~0u);
  if (binChild_[0] & kEmitter) {  // one emitter
    setSlot(0, 0, 0);
    depth_ = 1;
  } else {
    depth_ = collapse(0, 0);
  }
  std::vector<uint32_t>().swap(binChild_);
  std::vector<LightBounds>().swap(bounds_);
}

int LightTree::build(Item* begin, Item* end, int depth, uint32_t index) {
  assert(depth < kMaxDepth);
  const size_t count = size_t(end - begin);
  if (count == 1) {
    bounds_[index] = begin->b;
    theta_[index] = coneOf(begin->b).theta;
    binChild_[index] = kEmitter | begin->id;
    return 1;
  }

  vec3 clo(INFINITY), chi(-INFINITY), lo(INFINITY), hi(-INFINITY);
  for (const Item* it = begin; it != end; ++it) {
    clo = glm::min(clo, it->centroid), chi = glm::max(chi, it->centroid);
    lo = glm::min(lo, it->b.lo), hi = glm::max(hi, it->b.hi);
  }
  const vec3 cext = chi - clo, ext = hi - lo;

  Item* mid = nullptr;
  if (depth < kMaxSahDepth && count >= kMinSahCount) {
    // Binned surface-area-orientation heuristic: per axis, 12 buckets of centroids; a split's
    // cost is sum over both sides of power x M_Omega(cone) x surface area, times the
    // regulariser max extent / extent along the axis (Conty Estevez and Kulla 2018, eq. 4).
    constexpr int kBuckets = 12;
    struct Bucket {
      vec3 lo{INFINITY}, hi{-INFINITY}, axisSum{0.f};
      float power = 0.f, minCos = 1.f;
      uint32_t count = 0;
      bool full = false;
    };
    Bucket buckets[3][kBuckets];
    vec3 scale;
    for (int a = 0; a < 3; ++a) scale[a] = cext[a] > 0.f ? kBuckets / cext[a] : 0.f;
    const auto bucketOf = [&](const Item& it, int a) {
      const int k = int((it.centroid[a] - clo[a]) * scale[a]);
      return std::clamp(k, 0, kBuckets - 1);
    };
    for (const Item* it = begin; it != end; ++it) {
      const bool full = it->b.twoSided || it->b.cosTheta0 <= -1.f;
      for (int a = 0; a < 3; ++a) {
        if (!(cext[a] > 0.f)) continue;
        Bucket& bk = buckets[a][bucketOf(*it, a)];
        bk.lo = glm::min(bk.lo, it->b.lo), bk.hi = glm::max(bk.hi, it->b.hi);
        bk.power += it->b.power;
        bk.axisSum += it->b.axis;
        bk.full = bk.full || full;
        ++bk.count;
      }
    }
    // A bucket's cone, for the cost only (the nodes' cones are exact unions, below): around the
    // mean axis, with the half-angle of a cone of uniformly spread axes of the same mean
    // resultant length R, cos theta = 2R - 1 (one pass, no inverse cosine per emitter).
    vec3 meanAxis[3][kBuckets];
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < kBuckets; ++k) {
        Bucket& bk = buckets[a][k];
        const float len = glm::length(bk.axisSum);
        bk.full = bk.full || !(len > 1e-6f);
        meanAxis[a][k] = bk.full ? vec3(0, 0, 1) : bk.axisSum / len;
        if (!bk.full) bk.minCos = std::clamp(2.f * len / float(bk.count) - 1.f, -1.f, 1.f);
      }
    float bestCost = INFINITY;
    int bestAxis = -1, bestSplit = 0;
    const float maxExt = std::max({ext.x, ext.y, ext.z});
    for (int a = 0; a < 3; ++a) {
      if (!(cext[a] > 0.f)) continue;
      struct Side {
        vec3 lo{INFINITY}, hi{-INFINITY};
        float power = 0.f;
        Cone cone;
        uint32_t count = 0;
      };
      const auto add = [&](Side& s, int k) {
        const Bucket& bk = buckets[a][k];
        if (bk.count == 0) return;
        const Cone c{meanAxis[a][k], bk.full ? kPi : std::acos(std::clamp(bk.minCos, -1.f, 1.f))};
        s.cone = s.count ? unite(s.cone, c) : c;
        s.lo = glm::min(s.lo, bk.lo), s.hi = glm::max(s.hi, bk.hi);
        s.power += bk.power;
        s.count += bk.count;
      };
      const auto cost = [&](const Side& s) {
        return s.power * orientationMeasure(s.cone.theta) * surfaceArea(s.lo, s.hi);
      };
      Side below[kBuckets];
      Side acc;
      for (int k = 0; k < kBuckets; ++k) add(acc, k), below[k] = acc;
      acc = Side{};
      const float kr = ext[a] > 0.f ? maxExt / ext[a] : 1.f;
      for (int k = kBuckets - 1; k > 0; --k) {
        add(acc, k);
        if (acc.count == 0 || below[k - 1].count == 0) continue;
        const float c = kr * (cost(below[k - 1]) + cost(acc));
        if (c < bestCost) bestCost = c, bestAxis = a, bestSplit = k;
      }
    }
    if (bestAxis >= 0)
      mid = std::partition(begin, end,
                           [&](const Item& it) { return bucketOf(it, bestAxis) < bestSplit; });
  }
  if (!mid || mid == begin || mid == end) {
    // The median along the widest centroid extent (or by order, when all centroids coincide).
    int a = 0;
    if (cext.y > cext[a]) a = 1;
    if (cext.z > cext[a]) a = 2;
    mid = begin + count / 2;
    std::nth_element(begin, mid, end,
                     [a](const Item& x, const Item& y) { return x.centroid[a] < y.centroid[a]; });
  }
  const uint32_t first = index + 1, second = index + 2 * uint32_t(mid - begin);
  int h1 = 0, h2 = 0;
  const auto left = [&] { h1 = build(begin, mid, depth + 1, first); };
  const auto right = [&] { h2 = build(mid, end, depth + 1, second); };
  if (count >= kParallelCount) {
    tbb::parallel_invoke(left, right);
  } else {
    left();
    right();
  }

  theta_[index] =
      unite(bounds_[first], theta_[first], bounds_[second], theta_[second], bounds_[index]);
  binChild_[index] = second;
  return 1 + std::max(h1, h2);
}

void LightTree::setSlot(uint32_t w, int k, uint32_t bin) {
  const Node nd = compact(bounds_[bin]);
  WideNode& wn = wide_[w];
  wn.cx[k] = nd.center.x, wn.cy[k] = nd.center.y, wn.cz[k] = nd.center.z;
  wn.radius[k] = std::sqrt(nd.radius2);
  wn.ax[k] = nd.axis.x, wn.ay[k] = nd.axis.y, wn.az[k] = nd.axis.z;
  wn.cosO[k] = nd.cosTheta0 <= -1.f ? -1.f : std::min(nd.cosTheta0, 1.f);
  wn.sinO[k] = safeSqrt(1.f - wn.cosO[k] * wn.cosO[k]);
  wn.power[k] = nd.power;
  wn.absMask[k] = nd.twoSided ? 0x7fffffffu : ~0u;
  if (binChild_[bin] & kEmitter) {
    wn.child[k] = binChild_[bin];
    leaf_[binChild_[bin] & ~kEmitter] = w << 2 | uint32_t(k);
  }
}

int LightTree::collapse(uint32_t bin, uint32_t w) {
  // The wide node's children: the binary node's two, then, while fewer than four, the inner one
  // of the largest box opened into its two (in place, keeping their order).
  const auto inner = [this](uint32_t i) { return !(binChild_[i] & kEmitter); };
  const auto size2 = [this](uint32_t i) {
    const vec3 d = bounds_[i].hi - bounds_[i].lo;
    return glm::dot(d, d);
  };
  uint32_t kids[4] = {bin + 1, binChild_[bin], 0, 0};
  int count = 2;
  while (count < 4) {
    int open = -1;
    float openSize = 0.f;
    for (int k = 0; k < count; ++k) {
      if (!inner(kids[k])) continue;
      const float s2 = size2(kids[k]);
      if (open < 0 || s2 > openSize) open = k, openSize = s2;
    }
    if (open < 0) break;
    const uint32_t i = kids[open];
    for (int k = count; k > open + 1; --k) kids[k] = kids[k - 1];
    kids[open] = i + 1;
    kids[open + 1] = binChild_[i];
    ++count;
  }
  int height = 0;
  for (int k = 0; k < count; ++k) {
    setSlot(w, k, kids[k]);
    if (inner(kids[k])) {
      const uint32_t c = uint32_t(wide_.size());
      wide_.emplace_back();
      wideParent_.push_back(w << 2 | uint32_t(k));
      wide_[w].child[k] = c;
      height = std::max(height, collapse(kids[k], c));
    }
  }
  return 1 + height;
}

size_t LightTree::memoryBytes() const {
  return wide_.capacity() * sizeof(WideNode) + wideParent_.capacity() * sizeof(uint32_t) +
         leaf_.capacity() * sizeof(uint32_t);
}

// bound() for four children at once, written without branches: outside the bounding sphere
// theta_b is its half-angle (cos, sin), inside it cos theta_b = -1 and sin theta_b = 0, for
// which both orientation factors below are 1, as are they for a cone of every direction
// (cos theta_o = -1, sin theta_o = 0); an empty slot has no power.
void LightTree::bound4(const WideNode& w, const vec3& p, const vec3& n, bool oriented,
                       float out[4]) {
  const F4 dx = F4::all(p.x) - F4::load(w.cx), dy = F4::all(p.y) - F4::load(w.cy),
           dz = F4::all(p.z) - F4::load(w.cz);
  const F4 d2 = dx * dx + dy * dy + dz * dz;
  const F4 r = F4::load(w.radius), r2 = r * r;
  // power / clamped d^2 first: the division then runs beside the cosines' dependent chain,
  // which the walk's next step waits for, instead of at its end.
  const F4 clamped = max4(max4(d2, F4::all(0.25f) * r2), F4::all(1e-12f));
  // At most 1e30, as below, and so never infinite (infinity x a cosine of 0 would be NaN).
  const F4 scale = min4(F4::load(w.power) / clamped, F4::all(1e30f));
  if (!oriented) {
    scale.store(out);
    return;
  }
  const F4 zero = F4::all(0.f), one = F4::all(1.f);
  const F4 outside = lt(r2, d2);
  const F4 invD = select(outside, one / sqrt4(d2), zero);
  const F4 sinB = r * invD;  // 0 inside
  const F4 cosB = select(outside, sqrt4(max4(zero, one - sinB * sinB)), F4::all(-1.f));
  // theta_x = max(0, theta_w - theta_o), then cos theta' = cos max(0, theta_x - theta_b).
  const F4 cosW = ((F4::load(w.ax) * dx + F4::load(w.ay) * dy + F4::load(w.az) * dz) * invD) &
                  F4::loadMask(w.absMask);
  const F4 sinW = sqrt4(max4(zero, one - cosW * cosW));
  const F4 cosO = F4::load(w.cosO), sinO = F4::load(w.sinO);
  const F4 cut = lt(cosW, cosO);
  const F4 cosX = select(cut, cosW * cosO + sinW * sinO, one);
  const F4 sinX = select(cut, sinW * cosO - cosW * sinO, zero);
  F4 f = select(le(cosX, cosB), cosX * cosB + sinX * sinB, one);
  f = max4(f, zero);  // theta' >= pi/2: nothing below emits towards p
  F4 fc = max4(cosX, zero);  // the same cosines towards the centre (no theta_b)
  if (n != vec3(0.f)) {
    const F4 ci = (F4::all(-n.x) * dx + F4::all(-n.y) * dy + F4::all(-n.z) * dz) * invD;
    const F4 fi = select(le(ci, cosB), ci * cosB + sqrt4(max4(zero, one - ci * ci)) * sinB, one);
    f = f * max4(fi, zero);  // 0: the node lies under p's horizon
    fc = fc * max4(ci, zero);
  }
  // Inside the bounding sphere no direction: the bound's 1. Never above the bound (rounding),
  // so that exactly the bound's zeros rule out.
  fc = min4(select(outside, fc, one), f);
  f = F4::all(kBoundWeight) * f + F4::all(1.f - kBoundWeight) * fc;
  (scale * f).store(out);
}

bool LightTree::importances(const WideNode& w, const vec3& p, const vec3& n, float imp[4],
                            float& total) const {
  bound4(w, p, n, true, imp);
  total = (imp[0] + imp[1]) + (imp[2] + imp[3]);
  if (!(total > 0.f)) {
    // A node's bound can be positive where all its children's are zero: then by power and
    // distance alone, so that no pick ends without an emitter and the pmf sums to one.
    bound4(w, p, n, false, imp);
    total = (imp[0] + imp[1]) + (imp[2] + imp[3]);
    if (!(total > 0.f)) return false;
  }
  return true;
}

float LightTree::leafImportance(uint32_t id, const vec3& p, const vec3& n) const {
  const uint32_t loc = leaf_[id];
  alignas(16) float imp[4];
  bound4(wide_[loc >> 2], p, n, true, imp);
  return imp[loc & 3];
}

LightTree::Pick LightTree::sample(float u, const vec3& p, const vec3& n) const {
  if (wide_.empty()) return {};
  uint32_t w = 0;
  float pmf = 1.f;
  for (;;) {
    alignas(16) float imp[4];
    float total;
    if (!importances(wide_[w], p, n, imp, total)) return {};
    // The child k whose share of [0, total) holds x = u total: the first with x < c_k, c_k =
    // imp[0] + ... + imp[k] summed in order. Counted without branches, since no predictor can
    // guess where x falls; a child of importance 0 repeats the sum before it, so it is never
    // the first (x >= 0). Its probability imp[k] / total, and x's place in its share, are
    // divisions the next node's bounds do not wait for (dividing the importances by total
    // first, as before, put a division between each node's bounds and the next).
    const float x = u * total;
    const float c0 = imp[0], c1 = c0 + imp[1], c2 = c1 + imp[2], c3 = c2 + imp[3];
    int k = int(c0 <= x) + int(c1 <= x) + int(c2 <= x) + int(c3 <= x);
    const float cum[4] = {c0, c1, c2, c3};
    float below = k > 0 ? cum[k - 1] : 0.f;  // the importances of the children before k
    if (k == 4) {  // x past the rounded sum: the last child of positive importance
      k = 3;
      while (!(imp[k] > 0.f)) --k;
      below = c3 - imp[k];
    }
    pmf *= imp[k] / total;
    u = std::clamp((x - below) / imp[k], 0.f, 0x1.fffffep-1f);
    const uint32_t c = wide_[w].child[k];
    if (c & kEmitter) return {c & ~kEmitter, pmf};
    w = c;
  }
}

float LightTree::pmf(uint32_t id, const vec3& p, const vec3& n) const {
  if (id >= leaf_.size()) return 0.f;
  // The root path, then the product from the top, in sample()'s order (bit for bit).
  uint32_t path[kMaxDepth];
  int len = 0;
  for (uint32_t loc = leaf_[id]; loc != ~0u; loc = wideParent_[loc >> 2]) path[len++] = loc;
  float pmf = 1.f;
  for (int k = len - 1; k >= 0; --k) {
    alignas(16) float imp[4];
    float total;
    if (!importances(wide_[path[k] >> 2], p, n, imp, total)) return 0.f;
    pmf *= imp[path[k] & 3] / total;
  }
  return pmf;
}

}  // namespace paprsek
