#include "lights/light_tree.h"

#include <algorithm>
#include <cassert>

#include <tbb/parallel_invoke.h>

namespace paprsek {
namespace {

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
  float cosI = 1.f;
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
    }
    if (n != vec3(0.f)) {
      const float ci = -glm::dot(n, d) * invD;  // cos theta_i: n against the direction to the node
      if (ci <= cosB) {
        const float f = ci * cosB + safeSqrt(1.f - ci * ci) * sinB;
        if (f <= 0.f) return 0.f;  // the node lies under p's horizon
        cosI *= f;
      }
    }
  }
  return std::min(b.power * cosI / clamped, 1e30f);
}

LightTree::LightTree(const std::vector<LightBounds>& emitters) {
  if (emitters.empty()) return;
  std::vector<Item> items(emitters.size());
  for (size_t i = 0; i < emitters.size(); ++i)
    items[i] = {emitters[i], 0.5f * (emitters[i].lo + emitters[i].hi), uint32_t(i)};
  // A subtree of m emitters takes 2m - 1 consecutive nodes, so every node's index is known
  // before its subtree is built and large subtrees build in parallel, the same tree whatever
  // the schedule.
  nodes_.resize(2 * items.size() - 1);
  parent_.assign(2 * items.size() - 1, 0);
  theta_.resize(2 * items.size() - 1);
  bounds_.resize(2 * items.size() - 1);
  leaf_.assign(items.size(), 0);
  depth_ = build(items.data(), items.data() + items.size(), 0, 0);
  std::vector<LightBounds>().swap(bounds_);
  std::vector<float>().swap(theta_);
}

int LightTree::build(Item* begin, Item* end, int depth, uint32_t index) {
  assert(depth < kMaxDepth);
  const size_t count = size_t(end - begin);
  if (count == 1) {
    bounds_[index] = begin->b;
    theta_[index] = coneOf(begin->b).theta;
    nodes_[index] = compact(begin->b);
    nodes_[index].child = begin->id;
    nodes_[index].leaf = true;
    leaf_[begin->id] = index;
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
  parent_[first] = parent_[second] = index;
  theta_[index] =
      unite(bounds_[first], theta_[first], bounds_[second], theta_[second], bounds_[index]);
  nodes_[index] = compact(bounds_[index]);
  nodes_[index].child = second;
  return 1 + std::max(h1, h2);
}

size_t LightTree::memoryBytes() const {
  return nodes_.capacity() * sizeof(Node) + parent_.capacity() * sizeof(uint32_t) +
         leaf_.capacity() * sizeof(uint32_t);
}

bool LightTree::split(uint32_t i, const vec3& p, const vec3& n, float& pFirst) const {
  const Node &first = nodes_[i + 1], &second = nodes_[nodes_[i].child];
  float a = bound(first, p, n, true), b = bound(second, p, n, true);
  if (!(a + b > 0.f)) {
    // A node's bound can be positive where both children's are zero: then by power and
    // distance alone, so that no pick ends without an emitter and the pmf sums to one.
    a = bound(first, p, vec3(0.f), false);
    b = bound(second, p, vec3(0.f), false);
    if (!(a + b > 0.f)) return false;
  }
  pFirst = a / (a + b);
  return true;
}

LightTree::Pick LightTree::sample(float u, const vec3& p, const vec3& n) const {
  if (nodes_.empty()) return {};
  uint32_t i = 0;
  float pmf = 1.f;
  while (!nodes_[i].leaf) {
    float pa;
    if (!split(i, p, n, pa)) return {};
    if (u < pa) {
      pmf *= pa;
      u = std::min(u / pa, 0x1.fffffep-1f);
      i = i + 1;
    } else {
      const float pb = 1.f - pa;
      pmf *= pb;
      u = std::min((u - pa) / pb, 0x1.fffffep-1f);
      i = nodes_[i].child;
    }
  }
  if (!(nodes_[i].power > 0.f)) return {};  // a lone leaf of no power
  return {nodes_[i].child, pmf};
}

float LightTree::pmf(uint32_t id, const vec3& p, const vec3& n) const {
  if (id >= leaf_.size()) return 0.f;
  // The root path, then the product from the top, in sample()'s order (bit for bit).
  uint32_t path[kMaxDepth];
  int len = 0;
  const uint32_t leaf = leaf_[id];
  if (!(nodes_[leaf].power > 0.f)) return 0.f;
  for (uint32_t i = leaf; i != 0; i = parent_[i]) path[len++] = i;
  float pmf = 1.f;
  for (int k = len - 1; k >= 0; --k) {
    const uint32_t node = path[k], parent = parent_[node];
    float pa;
    if (!split(parent, p, n, pa)) return 0.f;
    pmf *= node == parent + 1 ? pa : 1.f - pa;
  }
  return pmf;
}

}  // namespace paprsek
