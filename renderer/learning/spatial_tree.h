// SpatialTree: an adaptive octree over the scene's bounds, the spatial half of the learned
// caches (the survival factors of learning/rrs_cache.h; the path-guiding distributions will hang
// off the same leaves). A node is split into 8 equal children where enough training samples
// landed in it, so the cells are small where paths go and large where they do not (Vorba and
// Krivanek 2016, and EARS, Rath et al. 2022, refine the same way).
//
// Nodes are numbered in creation order: a parent's index is below its children's, so a pass
// over the nodes from the last to the first visits every child before its parent (how
// learning/rrs_cache.cpp sums the statistics of the leaves into their ancestors).
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"

namespace paprsek::learning {

class SpatialTree {
 public:
  /// A single root over [lo, hi]; a degenerate extent (a flat scene) is widened so that every
  /// axis still subdivides.
  SpatialTree(const vec3& lo = vec3(0.f), const vec3& hi = vec3(1.f));

  /// Calls visit(node) for every node from the root down to the leaf that holds `p` (a point
  /// outside the bounds goes to the nearest cell); returns that leaf.
  template <typename Visit>
  uint32_t descend(const vec3& p, Visit&& visit) const {
    vec3 u = glm::clamp((p - lo_) * invExtent_, vec3(0.f), vec3(kBelowOne));
    uint32_t n = 0;
    for (;;) {
      visit(n);
      const uint32_t first = nodes_[n].firstChild;
      if (!first) return n;
      uint32_t child = 0;
      for (int a = 0; a < 3; ++a) {
        const bool upper = u[a] >= 0.5f;
        child |= uint32_t(upper) << a;
        u[a] = u[a] * 2.f - float(upper);
      }
      n = first + child;
    }
  }
  uint32_t leafOf(const vec3& p) const {
    return descend(p, [](uint32_t) {});
  }

  size_t nodeCount() const { return nodes_.size(); }
  bool isLeaf(uint32_t n) const { return nodes_[n].firstChild == 0; }
  uint32_t parent(uint32_t n) const { return nodes_[n].parent; }
  int depth(uint32_t n) const { return nodes_[n].depth; }

  /// Splits the leaves whose `weight` (indexed by node, nodeCount() entries) is at least
  /// `threshold`, and their new children again while weight / 8^k stays above it (the samples
  /// are assumed spread evenly), in node order, until the tree would exceed `maxNodes` or
  /// `maxDepth` levels. Returns the number of leaves split.
  int refine(const std::vector<double>& weight, double threshold, size_t maxNodes, int maxDepth);

 private:
  // Just below 1 in float: the clamp keeps u * 2 - 1 < 1 at every level.
  static constexpr float kBelowOne = 0x1.fffffep-1f;
  struct Node {
    uint32_t firstChild = 0;  // 0: a leaf (the root is never anyone's child)
    uint32_t parent = 0;
    int depth = 0;
  };
  bool split(uint32_t n, double weight, double threshold, size_t maxNodes, int maxDepth);

  vec3 lo_, invExtent_;
  std::vector<Node> nodes_;
};

}  // namespace paprsek::learning
