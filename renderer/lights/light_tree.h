// A bounding volume hierarchy over emitters for picking one of many lights (`--lights tree`),
// after Conty Estevez and Kulla 2018, "Importance Sampling of Many Lights with Adaptive Tree
// Splitting", and pbrt-v4's BVHLightSampler (Pharr, Jakob and Humphreys, "Physically Based
// Rendering", 4th ed., section 12.6.3). Each node bounds the power, the extent (a box) and the
// emission directions (a cone of normals) of the emitters below it. From a shading point p with
// normal n, a pick walks down from the root and takes each child with probability proportional
// to its importance bound
//     I = power x cos(theta') / max(d^2, r^2 / 4) x cos(theta'_i)
// d: distance from p to the box centre, r: half the box diagonal (the bounding sphere, which
// subtends theta_b from p; d is clamped at r / 2, not r: a node around p then weighs more than
// its size alone says, and relMSE per sample on many-lights-rooms.json fell by 1.37x); theta' =
// max(0, theta_w - theta_o - theta_b), theta_w the angle between the cone axis and the direction
// from the node to p, theta_o the cone's half-angle; theta'_i = max(0, theta_i - theta_b), theta_i
// the angle between n and the direction to the node. I = 0 where no emitter below can shine on p's
// upper hemisphere (every emitter emits within pi/2 of its normal, theta_e = pi/2 in the paper's
// terms: the only emission profile a scene has), so a light sample there would have been rejected
// anyway. Where both children of a node reached have I = 0 (a node's bound is looser than its
// children's), the walk goes on by power / max(d^2, r^2 / 4) alone: every pick ends at an emitter
// of positive power, and the pmf over the emitters sums to one.
// The pick pmf of an emitter is the product of the child probabilities on its root path, and
// pmf() recomputes it bit for bit from the leaf's parents: a light that a BSDF ray hits gets
// exactly the probability with which it is picked. Built once per scene: binned split choice
// by the paper's surface-area-orientation heuristic, O(n log n).
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"

namespace paprsek {

/// What the tree knows of one emitter: a box around it, its power (flux, luminance), and the
/// cone of its normals (unit axis, cos of the half-angle theta_o; -1: every direction).
/// `twoSided`: it emits on both sides, around the axis and its opposite.
struct LightBounds {
  vec3 lo{0.f}, hi{0.f};
  vec3 axis{0.f, 0.f, 1.f};
  float cosTheta0 = -1.f;
  float power = 0.f;
  bool twoSided = false;
};

class LightTree {
 public:
  LightTree() = default;
  /// A tree whose leaf i is `emitters[i]` (the ids the picks return).
  explicit LightTree(const std::vector<LightBounds>& emitters);

  bool empty() const { return nodes_.empty(); }
  size_t leafCount() const { return leaf_.size(); }
  size_t nodeCount() const { return nodes_.size(); }
  int depth() const { return depth_; }
  /// The importance bound of emitter `id`'s leaf alone, seen from (p, n).
  float leafImportance(uint32_t id, const vec3& p, const vec3& n) const {
    return bound(nodes_[leaf_[id]], p, n, true);
  }
  /// Bytes held by the tree (nodes, parent links, leaf index).
  size_t memoryBytes() const;

  struct Pick {
    uint32_t id = 0;
    float pmf = 0.f;  ///< 0: no emitter has power (no pick)
  };
  /// Picks an emitter for the shading point p with unit normal n (n = 0: no hemisphere bound).
  /// u in [0, 1).
  Pick sample(float u, const vec3& p, const vec3& n) const;
  /// Probability that sample() from (p, n) returns `id`.
  float pmf(uint32_t id, const vec3& p, const vec3& n) const;

  /// The importance bound above of a box, power and cone, seen from (p, n); `oriented` false:
  /// power / max(d^2, r^2 / 4) alone.
  static float importance(const LightBounds& b, const vec3& p, const vec3& n, bool oriented = true);

  /// Deeper than this, the build splits at the median (so the depth stays bounded).
  static constexpr int kMaxSahDepth = 40;
  /// Nodes of fewer emitters split at the median too: the heuristic's cone unions cost more
  /// than they gain there (and would dominate the build of a million emitters).
  static constexpr size_t kMinSahCount = 32;
  static constexpr int kMaxDepth = 128;

 private:
  /// What the traversal reads of a node: its bounding sphere, cone and power (44 bytes).
  struct Node {
    vec3 center{0.f};
    float radius2 = 0.f;
    vec3 axis{0.f, 0.f, 1.f};
    float cosTheta0 = -1.f;
    float power = 0.f;
    uint32_t child = 0;  ///< inner node: the second child (the first follows it); leaf: the id
    bool leaf = false;
    bool twoSided = false;
  };
  static Node compact(const LightBounds& b);
  static float bound(const Node& b, const vec3& p, const vec3& n, bool oriented);
  struct Item;
  /// Builds the subtree of [begin, end) at node `index`; returns its height.
  int build(Item* begin, Item* end, int depth, uint32_t index);
  /// Subtrees of at least this many emitters build their two children in parallel.
  static constexpr size_t kParallelCount = 16384;
  /// The probability `pFirst` of taking the first child of inner node `i` from (p, n); false
  /// when neither child can light p.
  bool split(uint32_t i, const vec3& p, const vec3& n, float& pFirst) const;

  std::vector<Node> nodes_;
  std::vector<uint32_t> parent_;     ///< per node; the root's is itself
  std::vector<uint32_t> leaf_;       ///< per id: its leaf node
  std::vector<float> theta_;         ///< during the build: each node's cone half-angle
  std::vector<LightBounds> bounds_;  ///< during the build: each node's box
  int depth_ = 0;
};

}  // namespace paprsek
