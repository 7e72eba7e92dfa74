#include "learning/spatial_tree.h"

#include <algorithm>

namespace paprsek::learning {

SpatialTree::SpatialTree(const vec3& lo, const vec3& hi) : nodes_(1) {
  // A flat scene (a single quad) has a zero extent on one axis: give it a tenth of the largest
  // one (or 1), centred, so that the cells stay finite and every axis still splits.
  vec3 extent = glm::max(hi - lo, vec3(0.f));
  const float largest = std::max({extent.x, extent.y, extent.z});
  const float least = largest > 0.f ? 0.1f * largest : 1.f;
  vec3 from = lo;
  for (int a = 0; a < 3; ++a)
    if (!(extent[a] >= least)) {
      from[a] -= 0.5f * (least - std::max(extent[a], 0.f));
      extent[a] = least;
    }
  // 0.1 % margin: points on the bounds' faces (a wall of the Cornell box) fall inside.
  lo_ = from - 1e-3f * extent;
  invExtent_ = 1.f / (extent * 1.002f);
}

bool SpatialTree::split(uint32_t n, double weight, double threshold, size_t maxNodes,
                        int maxDepth) {
  if (weight < threshold || nodes_.size() + 8 > maxNodes || nodes_[n].depth >= maxDepth)
    return false;
  const uint32_t first = uint32_t(nodes_.size());
  const int depth = nodes_[n].depth + 1;
  for (int c = 0; c < 8; ++c) nodes_.push_back(Node{0, n, depth});
  nodes_[n].firstChild = first;
  for (int c = 0; c < 8; ++c) split(first + c, weight / 8, threshold, maxNodes, maxDepth);
  return true;
}

int SpatialTree::refine(const std::vector<double>& weight, double threshold, size_t maxNodes,
                        int maxDepth) {
  int count = 0;
  const size_t before = nodes_.size();  // the nodes `weight` describes
  for (size_t n = 0; n < before && n < weight.size(); ++n)
    if (isLeaf(uint32_t(n)) && split(uint32_t(n), weight[n], threshold, maxNodes, maxDepth))
      ++count;
  return count;
}

}  // namespace paprsek::learning
