// A bounding volume hierarchy over emitters for picking one of many lights (`--lights tree`),
// after Conty Estevez and Kulla 2018, "Importance Sampling of Many Lights with Adaptive Tree
// Splitting", and pbrt-v4's BVHLightSampler (Pharr, Jakob and Humphreys, "Physically Based
// Rendering", 4th ed., section 12.6.3). Each node bounds the power, the extent (a box) and the
// emission directions (a cone of normals) of the emitters below it. From a shading point p with
// normal n, a pick walks down from the root and takes each child with probability proportional
// to its importance
//     I = power / max(d^2, r^2 / 4) x (w cos theta' cos theta'_i + (1 - w) cos theta_x cos theta_i)
// d: distance from p to the box centre, r: half the box diagonal (the bounding sphere, which
// subtends theta_b from p; d is clamped at r / 2, not r: a node around p then weighs more than
// its size alone says, and relMSE per sample on many-lights-rooms.json fell by 1.37x); theta' =
// max(0, theta_x - theta_b), theta_x = max(0, theta_w - theta_o), theta_w the angle between the
// cone axis and the direction from the node to p, theta_o the cone's half-angle; theta'_i =
// max(0, theta_i - theta_b), theta_i the angle between n and the direction to the node; every
// cosine at least 0. The first product is the paper's bound (section 4) on what the node can give
// p: I = 0 where no emitter below can shine on p's upper hemisphere (every emitter emits within
// pi/2 of its normal, theta_e = pi/2 in the paper's terms: the only emission profile a scene
// has), so a light sample there would have been rejected anyway. The second is the same towards
// the node's centre, without the bounding sphere's widening theta_b (inside the sphere, where
// there is no direction, 1 as the bound; never above the bound, so that exactly the bound's
// zeros rule out). At a GGX receiver (ReceiverLobe, `--tree-importance bsdf`, the default) the
// cosines theta'_i and theta_i are replaced by D's share ggxLobe() at the angle gamma' = max(0,
// gamma - theta_b), gamma between the direction to the node and the mirror direction of wo
// (and at gamma itself for the centre), kept 0 under the horizon: GGX's f |cos theta_i| is
// C D G / (4 cos theta_o), and within one shading point only D tells directions apart (G <= 1).
// D's share is capped by the lobe's solid angle, 4 pi alpha^2 cos theta_o, over the node's,
// 2 pi (1 - cos theta_b) (inside the node, the hemisphere's 2 pi): the lobe sees no more of a
// node than that. Veach's MIS scene has 3.5x less error per sample by it, many-lights.json
// 1.57x (docs/measurements/many-lights/ggx-lobe.md). w = kBoundWeight = 1/2: the bound alone is loose
// for large nodes near p, which it widens most and then weighs alike; the central cosines tell
// them apart, and half of the bound keeps every node that can light p at least at half its
// bound's share. (Cycles' light tree averages the probabilities by an upper and by a lower
// bound instead, the lower at theta_w + theta_o + theta_b and theta_i + theta_b: here that had
// 1.2-4.5x the error per sample, docs/measurements/many-lights/pick-quality.md, as the lower bound is 0 for
// every node around or near p, the ones that matter most.) Where all children of a node
// reached have I = 0 (a node's bound is looser than its children's), the walk goes on by
// power / max(d^2, r^2 / 4) alone: every pick ends at an emitter of positive power, and the
// pmf over the emitters sums to one.
// A walk that reaches a node of at most kFlatCount emitters stops there and picks among them by
// each one's own importance (the same bound, of the emitter alone): the last levels are picked
// flat. Those emitters are stored again in blocks of eight of one kind where they fill a
// block (unoriented ones; ones whose cone has angle 0, a triangle's), whose bound skips what
// the kind makes constant (LeafKind). The pick pmf of an emitter is the product of the child
// probabilities on its root path down to that node, times its share there, and pmf()
// recomputes it bit for bit from the leaf's parents: a light that a BSDF ray hits gets exactly
// the probability with which it is picked. Built once per scene: binned split choice by the
// paper's surface-area-orientation heuristic, O(n log n), as a binary tree, which is then
// collapsed into 8-wide nodes (each binary node's two children, the inner child of the largest
// box opened into its two until there are eight, as wide BVHs for rays are built): a walk
// reads a third as many levels as the binary tree's, and the eight bounds of a node are one
// pass of vector arithmetic over the children stored side by side: AVX where the processor has
// AVX2 (light_tree_avx2.cpp, chosen at run time), two passes of SSE otherwise, the same bounds
// bit for bit; where it has AVX-512, the flat picks' leaf blocks two to a pass
// (light_tree_avx512.cpp: 6 % less time per sample on both many-lights scenes, the same
// bits). (A pick and a pmf at 10,000 emitters: 469 ns with 4-wide nodes and SSE, 482 ns with
// 8-wide nodes and SSE, 362 ns with 8-wide nodes and AVX; docs/measurements/many-lights/8-wide-avx.md.)
#pragma once

#include <algorithm>
#include <atomic>
#include <bit>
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

/// How the BSDF at a shading point weighs light by its direction, as far as the tree's
/// importance tells: a cosine (Lambertian, the default), or a GGX lobe of roughness alpha
/// around the mirror direction of wo. For GGX, f |cos theta_i| = C D(h) G / (4 cos theta_o):
/// within one shading point the importance of a node is then its power, distance and emission
/// cone times a bound of D over the node's directions instead of the cosine (see LightTree).
struct ReceiverLobe {
  vec3 mirror{0.f};     ///< glossy: the unit mirror direction of wo about the shading normal
  float alpha2 = -1.f;  ///< glossy: GGX alpha^2 (> 0); negative: a cosine receiver
  /// glossy: 2 alpha^2 cos theta_o: the lobe's solid angle in wi, 4 pi alpha^2 cos theta_o
  /// (D's, pi alpha^2, times dwi / dh = 4 wo.h), over the hemisphere's 2 pi
  float cap = 1.f;
  bool glossy() const { return alpha2 > 0.f; }
  /// GGX of roughness alpha, seen from wo (unit, away from the surface) with shading normal ns.
  static ReceiverLobe ggx(const vec3& wo, const vec3& ns, float alpha) {
    const float a2 = std::max(alpha * alpha, 1e-7f), c = glm::dot(wo, ns);
    // cap > 0: no node above the horizon weighs 0 (so the bound's zeros stay those that rule out).
    return {2.f * c * ns - wo, a2, std::max(2.f * a2 * c, 1e-12f)};
  }
};

class LightTree {
 public:
  LightTree() = default;
  /// A tree whose leaf i is `emitters[i]` (the ids the picks return). A walk that reaches a
  /// node of at most `flatCount` emitters picks among them by their own importances (see
  /// kFlatCount); 0: the walk goes down to an emitter.
  explicit LightTree(const std::vector<LightBounds>& emitters, uint32_t flatCount = kFlatCount);

  bool empty() const { return wide_.empty(); }
  size_t leafCount() const { return leaf_.size(); }
  /// Children per wide node.
  static constexpr int kWidth = 8;
  /// Wide (kWidth-child) nodes.
  size_t nodeCount() const { return wide_.size(); }
  /// Levels of wide nodes.
  int depth() const { return depth_; }
  /// The importance of emitter `id` alone, seen from (p, n), as the traversal computes it
  /// (wide).
  float leafImportance(uint32_t id, const vec3& p, const vec3& n,
                       const ReceiverLobe& lobe = {}) const;
  /// Bytes held by the tree (wide nodes, parent links, leaf index).
  size_t memoryBytes() const;

  struct Pick {
    uint32_t id = 0;
    float pmf = 0.f;  ///< 0: no emitter has power (no pick)
  };
  /// Picks an emitter for the shading point p with unit normal n (n = 0: no hemisphere bound).
  /// u in [0, 1).
  /// `lobe`: the BSDF's (the default: a cosine around n).
  Pick sample(float u, const vec3& p, const vec3& n, const ReceiverLobe& lobe = {}) const;
  /// Probability that sample() from (p, n, lobe) returns `id`.
  float pmf(uint32_t id, const vec3& p, const vec3& n, const ReceiverLobe& lobe = {}) const;

  /// The vector instructions the bounds are computed with: SSE (four lanes: every x86-64
  /// processor, and scalar code elsewhere), AVX2 (eight: a wide node's children in one pass),
  /// or AVX-512 (F and DQ: the flat picks' leaf blocks two at a time, sixteen lanes; the walk
  /// as AVX2). By default the best that the processor and the build have; the same picks and
  /// pmfs bit for bit whichever.
  enum class Simd : uint8_t { Sse, Avx2, Avx512 };
  /// Uses at most `max` (for tests and benchmarks: as on a processor without the rest);
  /// returns what is used from now on.
  static Simd useSimd(Simd max);
  static Simd simd();
  static const char* simdName(Simd s);

  /// The importance above of a box, power and cone, seen from (p, n); `oriented` false:
  /// power / max(d^2, r^2 / 4) alone. Scalar: the reference the wide traversal is tested
  /// against.
  static float importance(const LightBounds& b, const vec3& p, const vec3& n, bool oriented = true,
                          const ReceiverLobe& lobe = {});
  /// A GGX receiver's factor for light from a direction at angle gamma from its mirror
  /// direction: D(theta_h) / D(0) at theta_h = gamma / 2, an upper bound, since the half
  /// vector's angle from the normal is at least gamma / 2 (wi is wo reflected about h, the
  /// mirror direction wo reflected about n, and the two reflections differ by a rotation of
  /// 2 angle(h, n)). With sin^2(gamma / 2) = (1 - cos gamma) / 2:
  ///     (alpha^2 / (alpha^2 + sin^2(gamma / 2) (1 - alpha^2)))^2, in (0, 1].
  static float ggxLobe(float cosGamma, float alpha2) {
    const float t = alpha2 / (alpha2 + std::max(0.f, (1.f - cosGamma) * 0.5f) * (1.f - alpha2));
    return t * t;
  }

  /// w above: the share of the bound's cosines in the importance (the rest: the cosines towards
  /// the node's centre). 1: the bound alone (Conty Estevez and Kulla, pbrt-v4). 0.3-0.5 gave the
  /// least error per sample on both many-lights scenes, 0.1 and 0.7 more (see
  /// docs/measurements/many-lights/pick-quality.md).
  static constexpr float kBoundWeight = 0.5f;
  /// A node of at most this many emitters is not walked: each of its emitters gets its own
  /// importance (the bound above of the emitter alone, eight per pass of vector arithmetic),
  /// and one of them is picked with probability its importance over their sum. A walk's pick
  /// is a product of the inner nodes' shares, each node weighed by a bound of its own that is
  /// looser the larger the node and the nearer p; the emitters' own importances are what those
  /// shares approximate. 256: on many-lights.json (80 emitters, all picked flat) 1.7x less
  /// error per sample than the walk at 1.1x its time, on the rooms (11,200; flat below the
  /// second level) 1.2x less at 1.2x the time (docs/measurements/many-lights/flat-picks.md, "Flat picks
  /// below 256 emitters").
  static constexpr uint32_t kFlatCount = 256;
  /// Deeper than this, the build splits at the median (so the depth stays bounded).
  static constexpr int kMaxSahDepth = 40;
  /// Nodes of fewer emitters split at the median too: the heuristic's cone unions cost more
  /// than they gain there (and would dominate the build of a million emitters).
  static constexpr size_t kMinSahCount = 32;
  static constexpr int kMaxDepth = 128;

 private:
  /// A node's bounding sphere, cone and power, for the scalar reference bound (and for a wide
  /// node's slot).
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
  /// What the traversal reads: the children's bounds side by side (structure of arrays), so
  /// that a pass of vector arithmetic gives all their importance bounds. An empty slot has no
  /// power (its bound is 0).
  struct alignas(64) WideNode {
    WideNode();
    float cx[kWidth], cy[kWidth], cz[kWidth];
    float radius[kWidth];  ///< of the bounding sphere; negative (the sign bit): two-sided
    float ax[kWidth], ay[kWidth], az[kWidth];  ///< cone axis
    float cosO[kWidth];  ///< cos of the cone's half-angle theta_o (-1: every direction)
    float power[kWidth];
    uint32_t child[kWidth];  ///< kEmitter | id, or a wide node's index
  };
  static_assert(std::has_single_bit(unsigned(kWidth)));
  static constexpr int kSlotBits = std::countr_zero(unsigned(kWidth));
  static constexpr uint32_t kSlotMask = (1u << kSlotBits) - 1;
  /// Slot k of wide node w: binary node `bin` (its emitter, if a leaf).
  void setSlot(uint32_t w, int k, uint32_t bin);
  static constexpr uint32_t kEmitter = 0x80000000u;
  static Node compact(const LightBounds& b);
  static float bound(const Node& b, const vec3& p, const vec3& n, bool oriented,
                     const ReceiverLobe& lobe);
  /// The children's importance bounds at wide nodes w[0], ..., w[count - 1] (the scalar
  /// bound() lane by lane): node i's into out[i kWidth ...].
  static void boundW(const WideNode* w, uint32_t count, const vec3& p, const vec3& n,
                     bool oriented, const ReceiverLobe& lobe, float* out);
  static void boundW(const WideNode& w, const vec3& p, const vec3& n, bool oriented,
                     const ReceiverLobe& lobe, float out[kWidth]) {
    boundW(&w, 1, p, n, oriented, lobe, out);
  }
  /// Children g.. of boundW(), as many as the vector type V has lanes (light_tree_simd.h).
  template <class V>
  static void boundV(const WideNode& w, int g, const vec3& p, const vec3& n, bool hasNormal,
                     bool oriented, const ReceiverLobe& lobe, float* out);
  /// boundW() by 8-lane AVX (light_tree_avx2.cpp): the same bounds bit for bit.
  static void boundW8Avx2(const WideNode* w, uint32_t count, const vec3& p, const vec3& n,
                          bool hasNormal, bool oriented, const ReceiverLobe& lobe, float* out);
  /// What the emitters of a block of leaves (leafBlocks_) have in common, which spares the
  /// flat picks the general bound's work:
  ///  Unoriented  every one emits in every direction (cos theta_o = -1: spheres, points): the
  ///              cone's factor is 1, no cone is read;
  ///  Cone0       every one emits around its axis alone (cos theta_o = 1: a triangle, one- or
  ///              two-sided): theta_x = theta_w, no sin theta_o;
  ///  General     any mix, any cones: boundV().
  /// Unoriented and Cone0 blocks keep 1 / r^2 (the GGX lobe's cap divides by r^2) where the
  /// others keep cos theta_o. The same bound as boundV() up to rounding (f = 1 exactly for an
  /// unoriented emitter outside its sphere, where boundV() rounds d^2 / d^2; the reciprocals
  /// multiplied in, not divided by).
  enum LeafKind : uint8_t { Unoriented, Cone0, General };
  static constexpr int kLeafKinds = 3;
  static LeafKind leafKind(float cosO) {
    return cosO <= -1.f ? Unoriented : cosO == 1.f ? Cone0 : General;
  }
  /// The oriented bounds of `count` leaf blocks of one kind (as boundW()), and each block's
  /// sum (sumOf<kWidth>() of its lanes, bit for bit) into sums[0 ... count - 1].
  static void boundLeafW(LeafKind kind, const WideNode* w, uint32_t count, const vec3& p,
                         const vec3& n, const ReceiverLobe& lobe, float* out, float* sums);
  template <class V, LeafKind K, class L>
  static V boundLeafLanes(const L& ld, const vec3& p, const vec3& n, bool hasNormal,
                          const ReceiverLobe& lobe);
  template <class V, LeafKind K>
  static float boundLeafV(const WideNode& w, int g, const vec3& p, const vec3& n, bool hasNormal,
                          const ReceiverLobe& lobe, float* out);
  /// boundLeafW() by 8-lane AVX (light_tree_avx2.cpp): the same bounds bit for bit.
  static void boundLeaf8Avx2(LeafKind kind, const WideNode* w, uint32_t count, const vec3& p,
                             const vec3& n, bool hasNormal, const ReceiverLobe& lobe, float* out,
                             float* sums);
  /// boundLeafW() by 16-lane AVX-512, two blocks at a time (light_tree_avx512.cpp; an odd last
  /// block by AVX): the same bounds bit for bit.
  static void boundLeaf16Avx512(LeafKind kind, const WideNode* w, uint32_t count,
                                const vec3& p, const vec3& n, bool hasNormal,
                                const ReceiverLobe& lobe, float* out, float* sums);
  static std::atomic<Simd> simd_;
  /// The children's importances at wide node w from (p, n) and their sum `total` (child k's
  /// probability: imp[k] / total); false when none can light p.
  bool importances(const WideNode& w, const vec3& p, const vec3& n, const ReceiverLobe& lobe,
                   float imp[kWidth], float& total) const;
  /// The importances of the emitters of flat root w (at most flatCount_), each alone: imp[i]
  /// for the emitter at lane i of the root's blocks (flat_[w].block on; empty lanes 0);
  /// `blocks`: the sums of each kWidth of them, `total` theirs. False when none can light p.
  bool flatImportances(uint32_t w, const vec3& p, const vec3& n, const ReceiverLobe& lobe,
                       float* imp, float* blocks, float& total) const;
  /// Picks among the emitters of wide node w's subtree by flatImportances() (the pmf: the
  /// share within the node).
  Pick flatPick(uint32_t w, float u, const vec3& p, const vec3& n, const ReceiverLobe& lobe) const;
  /// Largest flatCount_ (the buffers of a flat pick live on the stack).
  static constexpr uint32_t kMaxFlatCount = 1024;
  /// Blocks a flat root can take: its emitters, the last block part empty.
  static constexpr uint32_t kMaxFlatBlocks = kMaxFlatCount / kWidth + 1;
  /// Counts the emitters below wide node w (flat_[].count) and returns them.
  uint32_t countLeaves(uint32_t w);
  /// The flat roots at and below wide node w, depth-first.
  void flatRoots(uint32_t w, std::vector<uint32_t>& roots) const;
  /// Appends the emitters of flat root w to leafBlocks_.
  void placeLeaves(uint32_t w);
  /// Appends wide node w's subtree's emitters (their slots: wide node << kSlotBits | slot).
  void collectLeaves(uint32_t w, std::vector<uint32_t>& slots) const;
  struct Item;
  /// Builds the binary subtree of [begin, end) at node `index`; returns its height.
  int build(Item* begin, Item* end, int depth, uint32_t index);
  /// Collapses the binary subtree at `bin` into the wide node `w` and those below it; returns
  /// the height in wide nodes.
  int collapse(uint32_t bin, uint32_t w);
  /// The children of the wide node that binary node `bin` becomes (binary node indices);
  /// returns how many (2 to kWidth).
  int wideChildren(uint32_t bin, uint32_t kids[kWidth]) const;
  /// The wide nodes the binary subtree at `bin` collapses into.
  size_t wideCount(uint32_t bin) const;
  /// Subtrees of at least this many emitters build their two children in parallel.
  static constexpr size_t kParallelCount = 16384;

  std::vector<WideNode> wide_;
  std::vector<uint32_t> wideParent_;  ///< per wide node: parent << kSlotBits | slot; the
                                      ///< root's: ~0
  std::vector<uint32_t> leaf_;        ///< per id: wide node << kSlotBits | slot
  /// The emitters of each flat root (a wide node of at most flatCount_ emitters whose parent
  /// has more), kWidth per block, consecutive: whole blocks of Unoriented emitters, of Cone0
  /// ones, then General blocks of the rest (the last one's empty slots have no power).
  std::vector<WideNode> leafBlocks_;
  std::vector<LeafKind> blockKind_;  ///< per leaf block
  std::vector<uint32_t> leafPos_;  ///< per id: block kWidth + slot there; ~0: in no flat root
  struct Flat {
    uint32_t count = 0;  ///< emitters below the node
    uint32_t block = 0;  ///< flat root: its first leaf block
    uint16_t blocks[kLeafKinds] = {};  ///< flat root: its blocks of each kind, in kind order
  };
  std::vector<Flat> flat_;  ///< per wide node
  uint32_t flatCount_ = kFlatCount;
  std::vector<uint32_t> binChild_;    ///< during the build, per binary node: kEmitter | id, or
                                      ///< the second child (the first follows the node)
  std::vector<float> theta_;          ///< during the build: each node's cone half-angle
  std::vector<LightBounds> bounds_;   ///< during the build: each node's box
  int depth_ = 0;
};

}  // namespace paprsek
