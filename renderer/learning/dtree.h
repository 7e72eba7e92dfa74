// DTree: a distribution over the sphere of directions as a quadtree over the square of the
// cylindrical equal-area map (u = (cos theta + 1) / 2, v = phi / 2 pi; dw = 4 pi du dv), the
// directional half of path guiding's SD-tree (Mueller, Gross and Novak 2017, "Practical Path
// Guiding for Efficient Light-Transport Simulation", section 3). Each node splits its square
// into four quadrants and keeps their energies; sampling walks from the root choosing a
// quadrant by its share of the energy, and is uniform within a leaf, so the density is
// piecewise constant: 4^depth x (the product of the chosen shares) / (4 pi) per steradian.
//
// A tree learns in two steps: record() adds a sample's weight to the leaf that holds its
// direction (the energies of the tree being built), then refined() returns the next tree: every
// node whose share of the total energy is above `splitShare` (the paper's rho = 0.01) split into
// four, every node below it merged back, down to `maxDepth`; its energies are the recorded ones
// spread over the new cells by area. A tree with no energy samples uniformly over the sphere.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/math.h"

namespace paprsek::learning {

/// Unit direction <-> the square [0, 1)^2 of the cylindrical equal-area map (its phi from
/// atan2Positive: within 6e-7 rad of atan2's, a float's spacing near 2 pi, at a fraction of
/// its cost).
vec2 directionToSquare(const vec3& d);
/// atan2(y, x) in [0, 2 pi) (0 for x = y = 0 or NaN): an octant reduction and the minimax
/// polynomial of Cephes' atanf (Moshier 1989) on |t| <= tan(pi / 8).
float atan2Positive(float y, float x);
vec3 squareToDirection(const vec2& p);

class DTree {
 public:
  DTree();  ///< one leaf: uniform

  /// A direction drawn from the distribution with `u` in [0, 1)^2 (a sample of the unit
  /// square: stratification carries over, as the map is continuous within each cell). The
  /// distribution is the tree's as refined() made it (record() changes only what the next
  /// refined() learns).
  vec3 sample(vec2 u) const {
    float pdf;
    uint32_t cell;
    return sample(u, pdf, cell);
  }
  /// The same, with its density (as pdf() gives it, up to rounding at a cell's edge) and its
  /// leaf cell from the same walk.
  vec3 sample(vec2 u, float& pdf, uint32_t& cell) const;
  /// Solid-angle density of `d` (1 / 4 pi with no energy).
  float pdf(const vec3& d) const { return pdfSquare(directionToSquare(d)); }
  /// The same for a direction given by its point of the square (directionToSquare).
  float pdfSquare(vec2 p) const;
  /// pdf(d), and the leaf cell that holds d (leafCell(d)) from the same walk.
  float pdf(const vec3& d, uint32_t& cell) const;

  /// Adds `weight` (>= 0; anything else is ignored) at direction `d`.
  void record(const vec3& d, float weight);
  /// The tree for the next iteration, from what record() gathered (see above).
  DTree refined(float splitShare = 0.01f, int maxDepth = 20) const;
  /// The same cells with no energy: what an iteration records into.
  DTree emptied() const;
  /// The same cells, each leaf's energy spread evenly over a square of twice its side around
  /// its centre (wrapping around in v, clipped at u = 0 and 1, the total kept): the box filter
  /// of Mueller, Gross and Novak 2017 (section 5.3), which spreads each sample over a box of
  /// its leaf's size around its direction, applied to the leaves' sums (the samples in a leaf
  /// spread that way cover the square of twice its side). Needs the energies summed up.
  DTree filtered() const;
  /// The leaf cell that holds `d` (node x 4 + quadrant), and adding to one without its
  /// ancestors (sumUp() then makes every node's quadrants the sums of their children): how a
  /// learner adds the sums of many samples in a fixed order.
  uint32_t leafCell(const vec3& d) const;
  void addToCell(uint32_t cell, double weight);
  void sumUp();

  double energy() const { return sum(0); }
  size_t nodeCount() const { return nodes_.size(); }
  int depth() const;
  size_t bytes() const {
    return nodes_.capacity() * sizeof(Node) + energy_.capacity() * sizeof(Energy);
  }

 private:
  // What sampling and pdf() walk (32 bytes: two nodes a cache line); the energies, which only
  // learning reads, are apart (energy_, by node).
  struct alignas(32) Node {
    std::array<uint32_t, 4> child{};  ///< 0: the quadrant is a leaf
    /// 4 x each quadrant's share of the energy as refined() left it (1: no energy), the
    /// factor by which the density of the square grows in that quadrant.
    std::array<float, 4> scale{1.f, 1.f, 1.f, 1.f};
  };
  /// Per node, per quadrant (x-major: bit 0 = upper u, bit 1 = upper v).
  using Energy = std::array<float, 4>;
  double sum(uint32_t n) const {
    const Energy& e = energy_[n];
    return double(e[0]) + e[1] + e[2] + e[3];
  }
  static int quadrant(vec2& p);  // of p in the unit square, rescaling p into it
  // The density at point p of the square and the leaf cell that holds it: the walk pdf(),
  // pdfSquare() and leafCell() share.
  float walk(vec2 p, uint32_t& cell) const;
  void build(const DTree& from, uint32_t src, double srcScale, uint32_t dst, int depth,
             double total, float splitShare, int maxDepth);
  void rescale();  // scale from energy, every node
  // Adds `density` x the area of [lo, hi] within each leaf under node n (square [o, o + size)).
  void deposit(uint32_t n, vec2 o, float size, vec2 lo, vec2 hi, double density);

  std::vector<Node> nodes_;
  std::vector<Energy> energy_;
};

}  // namespace paprsek::learning
