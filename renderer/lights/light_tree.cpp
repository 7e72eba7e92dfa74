#include "lights/light_tree.h"

#include <algorithm>
#include <cassert>

#include <tbb/parallel_invoke.h>

#include "lights/light_tree_simd.h"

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

// The best vector instructions that this processor runs and this build has a path for.
LightTree::Simd cpuSimd() {
#if defined(PAPRSEK_LIGHT_TREE_AVX2) && (defined(__GNUC__) || defined(__clang__))
  if (!__builtin_cpu_supports("avx2")) return LightTree::Simd::Sse;
#if defined(PAPRSEK_LIGHT_TREE_AVX512)
  // (__builtin_cpu_supports also asks the OS whether it keeps the 512-bit registers.)
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq"))
    return LightTree::Simd::Avx512;
#endif
  return LightTree::Simd::Avx2;
#else
  return LightTree::Simd::Sse;
#endif
}

// The sum of the importances in a fixed order (pairwise), the same in sample() and pmf().
template <int W>
inline float sumOf(const float* imp) {
  if constexpr (W == 1) {
    return imp[0];
  } else {
    return sumOf<W / 2>(imp) + sumOf<W / 2>(imp + W / 2);
  }
}

}  // namespace

std::atomic<LightTree::Simd> LightTree::simd_{cpuSimd()};

LightTree::Simd LightTree::useSimd(Simd max) {
  simd_.store(std::min(max, cpuSimd()), std::memory_order_relaxed);
  return simd();
}

LightTree::Simd LightTree::simd() { return simd_.load(std::memory_order_relaxed); }

const char* LightTree::simdName(Simd s) {
  switch (s) {
    case Simd::Sse:
      return "sse";
    case Simd::Avx2:
      return "avx2";
    case Simd::Avx512:
      return "avx512";
  }
  return "?";
}

LightTree::WideNode::WideNode() {
  for (int k = 0; k < kWidth; ++k) {
    cx[k] = cy[k] = cz[k] = radius[k] = ax[k] = ay[k] = az[k] = power[k] = 0.f;
    cosO[k] = -1.f;
    child[k] = 0;
  }
}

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

float LightTree::importance(const LightBounds& b, const vec3& p, const vec3& n, bool oriented,
                            const ReceiverLobe& lobe) {
  return bound(compact(b), p, n, oriented, lobe);
}

float LightTree::bound(const Node& b, const vec3& p, const vec3& n, bool oriented,
                       const ReceiverLobe& lobe) {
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
      // cos theta'_i; at most 0: the node lies under p's horizon.
      const float fi = ci <= cosB ? ci * cosB + safeSqrt(1.f - ci * ci) * sinB : 1.f;
      if (fi <= 0.f) return 0.f;
      if (lobe.glossy()) {
        // cos gamma: wi against the mirror direction; gamma' = max(0, gamma - theta_b). At most
        // the lobe's share of the node's solid angle, lobe.cap / (1 - cos theta_b).
        const float cg = -glm::dot(lobe.mirror, d) * invD;
        const float cgB = cg <= cosB ? cg * cosB + safeSqrt(1.f - cg * cg) * sinB : 1.f;
        const float cap = std::min(1.f, lobe.cap * (1.f + cosB) / (sinB * sinB));
        cosI *= std::min(ggxLobe(cgB, lobe.alpha2), cap);
        cosC *= ci > 0.f ? std::min(ggxLobe(cg, lobe.alpha2), cap) : 0.f;
      } else {
        cosI *= fi;
        cosC *= std::max(ci, 0.f);
      }
    }
  } else if (lobe.glossy() && n != vec3(0.f)) {
    cosI = cosC = std::min(1.f, lobe.cap);  // the node fills the hemisphere: the lobe's share
  }
  const float f = kBoundWeight * cosI + (1.f - kBoundWeight) * std::min(cosC, cosI);
  return std::min(b.power / clamped, 1e30f) * f;
}

LightTree::LightTree(const std::vector<LightBounds>& emitters, uint32_t flatCount)
    : flatCount_(std::min(flatCount, kMaxFlatCount)) {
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
  // The binary tree collapsed into 8-wide nodes (at least n / 7 of them: a wide node holds up
  // to seven inner binary nodes; more where leaves end a branch early), counted first so that
  // the nodes are allocated once and exactly.
  const size_t wideNodes = binChild_[0] & kEmitter ? 1 : wideCount(0);
  wide_.reserve(wideNodes);
  wideParent_.reserve(wideNodes);
  wide_.emplace_back();
  wideParent_.push_back(~0u);
  if (binChild_[0] & kEmitter) {  // one emitter
    setSlot(0, 0, 0);
    depth_ = 1;
  } else {
    depth_ = collapse(0, 0);
  }
  // The flat roots' emitters as blocks of slots, each root's consecutive, by kind.
  flat_.resize(wide_.size());
  countLeaves(0);
  leafPos_.assign(leaf_.size(), ~0u);
  std::vector<uint32_t> roots;
  flatRoots(0, roots);
  // A root of m emitters takes at most m / kWidth + 1 blocks.
  size_t blocks = 0;
  for (const uint32_t w : roots) blocks += flat_[w].count / kWidth + 1;
  leafBlocks_.reserve(blocks);
  blockKind_.reserve(leafBlocks_.capacity());
  for (const uint32_t w : roots) placeLeaves(w);
  std::vector<uint32_t>().swap(binChild_);
  std::vector<LightBounds>().swap(bounds_);
}

uint32_t LightTree::countLeaves(uint32_t w) {
  uint32_t count = 0;
  for (int k = 0; k < kWidth; ++k) {
    const uint32_t c = wide_[w].child[k];
    if (c & kEmitter)
      ++count;
    else if (c != 0)  // 0: an empty slot (the root is no one's child)
      count += countLeaves(c);
  }
  return flat_[w].count = count;
}

void LightTree::collectLeaves(uint32_t w, std::vector<uint32_t>& slots) const {
  for (int k = 0; k < kWidth; ++k) {
    const uint32_t c = wide_[w].child[k];
    if (c & kEmitter)
      slots.push_back(w << kSlotBits | uint32_t(k));
    else if (c != 0)
      collectLeaves(c, slots);
  }
}

void LightTree::flatRoots(uint32_t w, std::vector<uint32_t>& roots) const {
  if (flat_[w].count <= flatCount_) {
    roots.push_back(w);
    return;
  }
  for (int k = 0; k < kWidth; ++k) {
    const uint32_t c = wide_[w].child[k];
    if (!(c & kEmitter) && c != 0) flatRoots(c, roots);
  }
}

void LightTree::placeLeaves(uint32_t w) {
  std::vector<uint32_t> slots;
  collectLeaves(w, slots);
  // Whole blocks of unoriented emitters, then of Cone0 ones; the rest (the general cones, and
  // each kind's last part block) in General blocks, so that a root wastes at most one block's
  // slots, as an unsorted root would.
  std::vector<uint32_t> byKind[kLeafKinds];
  for (const uint32_t loc : slots)
    byKind[leafKind(wide_[loc >> kSlotBits].cosO[loc & kSlotMask])].push_back(loc);
  for (int kind = 0; kind < General; ++kind) {
    const size_t whole = byKind[kind].size() / kWidth * kWidth;
    byKind[General].insert(byKind[General].end(), byKind[kind].begin() + whole,
                           byKind[kind].end());
    byKind[kind].resize(whole);
  }
  Flat& f = flat_[w];
  f.block = uint32_t(leafBlocks_.size());
  for (int kind = 0; kind < kLeafKinds; ++kind) {
    uint32_t j = 0;
    for (const uint32_t loc : byKind[kind]) {
      const WideNode& from = wide_[loc >> kSlotBits];
      const int k = int(loc & kSlotMask);
      if (j % kWidth == 0) {
        leafBlocks_.emplace_back();
        blockKind_.push_back(LeafKind(kind));
      }
      WideNode& to = leafBlocks_.back();
      const int s = int(j++ % kWidth);
      to.cx[s] = from.cx[k], to.cy[s] = from.cy[k], to.cz[s] = from.cz[k];
      to.radius[s] = from.radius[k];
      to.ax[s] = from.ax[k], to.ay[s] = from.ay[k], to.az[s] = from.az[k];
      const float r = std::abs(from.radius[k]);
      to.cosO[s] = kind == General ? from.cosO[k] : 1.f / (r * r);  // inf for a point
      to.power[s] = from.power[k];
      to.child[s] = from.child[k];
      leafPos_[from.child[k] & ~kEmitter] = uint32_t(leafBlocks_.size() - 1) * kWidth + uint32_t(s);
    }
    f.blocks[kind] = uint16_t((j + kWidth - 1) / kWidth);
  }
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
  const float radius = std::sqrt(nd.radius2);
  wn.radius[k] = nd.twoSided ? -radius : radius;  // -0 for a two-sided point: the sign bit
  wn.ax[k] = nd.axis.x, wn.ay[k] = nd.axis.y, wn.az[k] = nd.axis.z;
  wn.cosO[k] = nd.cosTheta0 <= -1.f ? -1.f : std::min(nd.cosTheta0, 1.f);
  wn.power[k] = nd.power;
  if (binChild_[bin] & kEmitter) {
    wn.child[k] = binChild_[bin];
    leaf_[binChild_[bin] & ~kEmitter] = w << kSlotBits | uint32_t(k);
  }
}

int LightTree::wideChildren(uint32_t bin, uint32_t kids[kWidth]) const {
  // The binary node's two, then, while fewer than eight, the inner one of the largest box
  // opened into its two (in place, keeping their order).
  const auto size2 = [this](uint32_t i) {
    const vec3 d = bounds_[i].hi - bounds_[i].lo;
    return glm::dot(d, d);
  };
  kids[0] = bin + 1, kids[1] = binChild_[bin];
  int count = 2;
  while (count < kWidth) {
    int open = -1;
    float openSize = 0.f;
    for (int k = 0; k < count; ++k) {
      if (binChild_[kids[k]] & kEmitter) continue;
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
  return count;
}

size_t LightTree::wideCount(uint32_t bin) const {
  uint32_t kids[kWidth];
  const int count = wideChildren(bin, kids);
  size_t n = 1;
  for (int k = 0; k < count; ++k)
    if (!(binChild_[kids[k]] & kEmitter)) n += wideCount(kids[k]);
  return n;
}

int LightTree::collapse(uint32_t bin, uint32_t w) {
  const auto inner = [this](uint32_t i) { return !(binChild_[i] & kEmitter); };
  uint32_t kids[kWidth];
  const int count = wideChildren(bin, kids);
  int height = 0;
  for (int k = 0; k < count; ++k) {
    setSlot(w, k, kids[k]);
    if (inner(kids[k])) {
      const uint32_t c = uint32_t(wide_.size());
      wide_.emplace_back();
      wideParent_.push_back(w << kSlotBits | uint32_t(k));
      wide_[w].child[k] = c;
      height = std::max(height, collapse(kids[k], c));
    }
  }
  return 1 + height;
}

size_t LightTree::memoryBytes() const {
  return (wide_.capacity() + leafBlocks_.capacity()) * sizeof(WideNode) +
         (wideParent_.capacity() + leaf_.capacity() + leafPos_.capacity()) * sizeof(uint32_t) +
         flat_.capacity() * sizeof(Flat) + blockKind_.capacity() * sizeof(LeafKind);
}

void LightTree::boundW(const WideNode* w, uint32_t count, const vec3& p, const vec3& n,
                       bool oriented, const ReceiverLobe& lobe, float* out) {
  const bool hasNormal = n != vec3(0.f);
#ifdef PAPRSEK_LIGHT_TREE_AVX2
  if (simd() >= Simd::Avx2) {
    boundW8Avx2(w, count, p, n, hasNormal, oriented, lobe, out);
    return;
  }
#endif
  for (uint32_t i = 0; i < count; ++i)
    for (int g = 0; g < kWidth; g += 4)
      boundV<F4>(w[i], g, p, n, hasNormal, oriented, lobe, out + i * kWidth + g);
}

void LightTree::boundLeafW(LeafKind kind, const WideNode* w, uint32_t count, const vec3& p,
                           const vec3& n, const ReceiverLobe& lobe, float* out, float* sums) {
  if (kind == General) {
    boundW(w, count, p, n, true, lobe, out);
    for (uint32_t i = 0; i < count; ++i) sums[i] = sumOf<kWidth>(out + i * kWidth);
    return;
  }
  const bool hasNormal = n != vec3(0.f);
#ifdef PAPRSEK_LIGHT_TREE_AVX2
  const Simd simd = LightTree::simd();
#ifdef PAPRSEK_LIGHT_TREE_AVX512
  if (simd == Simd::Avx512) {
    boundLeaf16Avx512(kind, w, count, p, n, hasNormal, lobe, out, sums);
    return;
  }
#endif
  if (simd == Simd::Avx2) {
    boundLeaf8Avx2(kind, w, count, p, n, hasNormal, lobe, out, sums);
    return;
  }
#endif
  static_assert(kWidth == 8);  // two halves of four, summed as sumOf<8>() sums them
  for (uint32_t i = 0; i < count; ++i) {
    float* o = out + i * kWidth;
    if (kind == Unoriented)
      sums[i] = boundLeafV<F4, Unoriented>(w[i], 0, p, n, hasNormal, lobe, o) +
                boundLeafV<F4, Unoriented>(w[i], 4, p, n, hasNormal, lobe, o + 4);
    else
      sums[i] = boundLeafV<F4, Cone0>(w[i], 0, p, n, hasNormal, lobe, o) +
                boundLeafV<F4, Cone0>(w[i], 4, p, n, hasNormal, lobe, o + 4);
  }
}

bool LightTree::importances(const WideNode& w, const vec3& p, const vec3& n,
                            const ReceiverLobe& lobe, float imp[kWidth], float& total) const {
  boundW(w, p, n, true, lobe, imp);
  total = sumOf<kWidth>(imp);
  if (!(total > 0.f)) {
    // A node's bound can be positive where all its children's are zero: then by power and
    // distance alone, so that no pick ends without an emitter and the pmf sums to one.
    boundW(w, p, n, false, lobe, imp);
    total = sumOf<kWidth>(imp);
    if (!(total > 0.f)) return false;
  }
  return true;
}

bool LightTree::flatImportances(uint32_t w, const vec3& p, const vec3& n,
                                const ReceiverLobe& lobe, float* imp, float* blocks,
                                float& total) const {
  const Flat& f = flat_[w];
  const uint32_t nb = uint32_t(f.blocks[0]) + f.blocks[1] + f.blocks[2];
  const WideNode* first = leafBlocks_.data() + f.block;
  uint32_t b = 0;
  for (int kind = 0; kind < kLeafKinds; ++kind) {
    if (f.blocks[kind] == 0) continue;
    boundLeafW(LeafKind(kind), first + b, f.blocks[kind], p, n, lobe, imp + b * kWidth,
               blocks + b);
    b += f.blocks[kind];
  }
  total = 0.f;
  for (b = 0; b < nb; ++b) total += blocks[b];
  if (total > 0.f) return true;
  // As in importances(): by power and distance alone where none has an oriented bound.
  boundW(first, nb, p, n, false, lobe, imp);
  total = 0.f;
  for (b = 0; b < nb; ++b) total += blocks[b] = sumOf<kWidth>(imp + b * kWidth);
  return total > 0.f;
}

float LightTree::leafImportance(uint32_t id, const vec3& p, const vec3& n,
                                const ReceiverLobe& lobe) const {
  alignas(16) float imp[kWidth];
  if (leafPos_[id] != ~0u) {  // picked flat: the leaf block's bound
    const uint32_t b = leafPos_[id] / kWidth;
    float sum;
    boundLeafW(blockKind_[b], &leafBlocks_[b], 1, p, n, lobe, imp, &sum);
    return imp[leafPos_[id] % kWidth];
  }
  const uint32_t loc = leaf_[id];
  boundW(wide_[loc >> kSlotBits], p, n, true, lobe, imp);
  return imp[loc & kSlotMask];
}

LightTree::Pick LightTree::flatPick(uint32_t w, float u, const vec3& p, const vec3& n,
                                    const ReceiverLobe& lobe) const {
  alignas(32) float imp[kMaxFlatBlocks * kWidth];
  float blocks[kMaxFlatBlocks];
  float total;
  if (!flatImportances(w, p, n, lobe, imp, blocks, total)) return {};
  // The block whose share of [0, total) holds x = u total, then the emitter within it: a block
  // or an emitter of importance 0 is never the first whose running sum exceeds x >= 0. Past
  // the rounded sums, the last of positive importance.
  const Flat& f = flat_[w];
  const uint32_t nb = uint32_t(f.blocks[0]) + f.blocks[1] + f.blocks[2];
  const float x = u * total;
  float below = 0.f;
  uint32_t b = 0;
  while (b < nb && !(x < below + blocks[b])) below += blocks[b++];
  int pick = -1;
  if (b < nb) {
    // Within block b, the first lane of positive importance whose running sum from `below`
    // exceeds x; past the rounded sums, the block's last of positive importance.
    float c = below;
    for (int k = 0; k < kWidth; ++k) {
      c += imp[b * kWidth + k];
      if (imp[b * kWidth + k] > 0.f) pick = int(b * kWidth) + k;
      if (x < c && pick >= 0) break;
    }
  } else {
    for (int i = int(nb * kWidth) - 1; i >= 0 && pick < 0; --i)
      if (imp[i] > 0.f) pick = i;
  }
  const uint32_t pos = f.block * kWidth + uint32_t(pick);
  return {leafBlocks_[pos / kWidth].child[pos % kWidth] & ~kEmitter, imp[pick] / total};
}

LightTree::Pick LightTree::sample(float u, const vec3& p, const vec3& n,
                                  const ReceiverLobe& lobe) const {
  if (wide_.empty()) return {};
  uint32_t w = 0;
  float pmf = 1.f;
  for (;;) {
    if (flat_[w].count <= flatCount_) {
      Pick pk = flatPick(w, u, p, n, lobe);
      pk.pmf *= pmf;
      return pk;
    }
    alignas(16) float imp[kWidth];
    float total;
    if (!importances(wide_[w], p, n, lobe, imp, total)) return {};
    // The child k whose share of [0, total) holds x = u total: the first with x < c_k, c_k =
    // imp[0] + ... + imp[k] summed in order. Counted without branches, since no predictor can
    // guess where x falls; a child of importance 0 repeats the sum before it, so it is never
    // the first (x >= 0). Its probability imp[k] / total, and x's place in its share, are
    // divisions the next node's bounds do not wait for (dividing the importances by total
    // first, as before, put a division between each node's bounds and the next).
    const float x = u * total;
    float cum[kWidth];
    cum[0] = imp[0];
    for (int j = 1; j < kWidth; ++j) cum[j] = cum[j - 1] + imp[j];
    int k = 0;
    for (int j = 0; j < kWidth; ++j) k += int(cum[j] <= x);
    float below;
    if (k == kWidth) {  // x past the rounded sum: the last child of positive importance
      k = kWidth - 1;
      while (!(imp[k] > 0.f)) --k;
      below = cum[kWidth - 1] - imp[k];
    } else {
      below = k > 0 ? cum[k - 1] : 0.f;  // the importances of the children before k
    }
    pmf *= imp[k] / total;
    u = std::clamp((x - below) / imp[k], 0.f, 0x1.fffffep-1f);
    const uint32_t c = wide_[w].child[k];
    if (c & kEmitter) return {c & ~kEmitter, pmf};
    w = c;
  }
}

float LightTree::pmf(uint32_t id, const vec3& p, const vec3& n, const ReceiverLobe& lobe) const {
  if (id >= leaf_.size()) return 0.f;
  // The root path, then the product from the top, in sample()'s order (bit for bit).
  uint32_t path[kMaxDepth];
  int len = 0;
  for (uint32_t loc = leaf_[id]; loc != ~0u; loc = wideParent_[loc >> kSlotBits])
    path[len++] = loc;
  float pmf = 1.f;
  for (int k = len - 1; k >= 0; --k) {
    const uint32_t w = path[k] >> kSlotBits;
    if (flat_[w].count <= flatCount_) {
      alignas(32) float imp[kMaxFlatBlocks * kWidth];
      float blocks[kMaxFlatBlocks];
      float total;
      if (!flatImportances(w, p, n, lobe, imp, blocks, total)) return 0.f;
      return pmf * (imp[leafPos_[id] - flat_[w].block * kWidth] / total);
    }
    alignas(16) float imp[kWidth];
    float total;
    if (!importances(wide_[w], p, n, lobe, imp, total)) return 0.f;
    pmf *= imp[path[k] & kSlotMask] / total;
  }
  return pmf;
}

}  // namespace paprsek
