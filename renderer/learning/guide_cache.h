// The path guide (`--guiding sd-tree`): an SD-tree (Mueller, Gross and Novak 2017), i.e. the
// spatial octree of learning/spatial_tree.h with a directional quadtree (learning/dtree.h) in
// each leaf, learned from the radiance the render's own paths bring back.
//
// Each continuation a path takes from a non-delta vertex is a training sample: the leaf of the
// vertex, the direction and the luminance of the radiance that came back along it divided by
// the density it was drawn with (so a leaf's tree learns the incident radiance integrated over
// each of its cells). Learning runs in the iterations of learning/rrs_cache.h (1, 2, 4, ... spp,
// the same barrier in the session): the samples of an iteration are summed per tile by cell in
// the tile's order, the tiles in tile order when it ends, so a render is the same for a seed
// whatever the thread count. Then each leaf's tree is refined by the energy shares of its cells
// (the paper's rho = 0.01, at most 20 levels) and a leaf that saw c sqrt(2^k) samples in
// iteration k (the paper's c = 12,000) is split in 8, its children starting from its trees.
// The guide of iteration k is learned from iteration k - 1 alone; iteration 0 has none.
#pragma once

#include <array>
#include <memory>
#include <mutex>
#include <vector>

#include "core/math.h"
#include "learning/dtree.h"
#include "learning/spatial_tree.h"

namespace paprsek::learning {

inline constexpr double kGuideSplitSamples = 12000;  ///< c, times sqrt(2^k) after iteration k
inline constexpr size_t kGuideMaxNodes = 1u << 14;

/// One continuation's training sample: the bin (GuideState::binOf), the cell of that leaf's tree the
/// direction falls in, and luminance(Li) / pdf; for the learned share of the BSDF, the
/// sample's squared contribution `e2` (beta f |cos| Li / mix, luminance, squared) and the
/// densities of its direction under the BSDF, the guide and the mixture it was drawn from.
struct GuideRecord {
  uint32_t leaf;
  uint32_t cell;
  float weight;
  float e2 = 0.f;
  float pdfBsdf = 0.f, pdfGuide = -1.f, pdfMix = 0.f;  ///< pdfGuide < 0: not read
};

/// The shares of the BSDF among which `--guide-mix learned` picks, per leaf (the smallest is
/// 1 - the largest guide probability the setting allows).
inline constexpr std::array<float, 11> kShareGrid = {0.05f, 0.1f, 0.2f, 0.3f, 0.4f, 0.5f,
                                                     0.6f,  0.7f, 0.8f, 0.9f, 1.f};
/// Samples a leaf needs in an iteration before its share is learned from them.
inline constexpr double kShareMinSamples = 256;

/// The estimated second moment, per candidate share a, of a vertex's one-sample MIS estimate
/// at a leaf: sum over samples of e2 x mix / (a p_bsdf + (1 - a) p_guide), i.e. E[F^2 / q_a]
/// from samples drawn from the mixture it rendered with (importance-weighted).
struct ShareSums {
  std::array<double, kShareGrid.size()> moment{};
  double samples = 0;
  void add(const GuideRecord& r);
  ShareSums& operator+=(const ShareSums& o) {
    for (size_t j = 0; j < moment.size(); ++j) moment[j] += o.moment[j];
    samples += o.samples;
    return *this;
  }
  /// The share of the smallest moment (ties: the larger share, which costs less).
  float best() const;
};

/// Each spatial node keeps one distribution per face of the cube its surfaces face (the major
/// axis of the normal, and its sign): a cell that holds a floor and a wall, or both sides of
/// a thin object, learns each side's light apart, and never sends one side's directions into
/// the other's surface.
inline constexpr uint32_t kGuideFaces = 6;
inline uint32_t guideFace(const vec3& n) {
  const vec3 a = glm::abs(n);
  const int axis = a.x >= a.y && a.x >= a.z ? 0 : a.y >= a.z ? 1 : 2;
  return uint32_t(axis * 2) + (n[axis] < 0.f ? 1u : 0u);
}

/// The guide as one iteration reads it: immutable, shared by the workers.
struct GuideState {
  int iteration = 0;  ///< 0: nothing learned (BSDF sampling alone)
  SpatialTree tree;
  /// Per bin (node x kGuideFaces + face) of `tree` (the leaves' are used).
  std::vector<DTree> trees;
  /// Per bin: the share of the directions the BSDF draws there (1 - the guide probability;
  /// learned per bin under `--guide-mix learned`).
  std::vector<float> bsdfShare;
  bool trained() const { return iteration > 0; }
  /// The bin of a surface point `p` whose normal, towards the side the path is on, is `n`.
  uint32_t binOf(const vec3& p, const vec3& n) const {
    return tree.leafOf(p) * kGuideFaces + guideFace(n);
  }
  const DTree& at(uint32_t bin) const { return trees[bin]; }
  float share(uint32_t bin) const { return bsdfShare[bin]; }
  size_t bytes() const;
};

class GuideLearner {
 public:
  /// `bsdfShare`: 1 - the guide probability, every leaf's until it learns its own (`learnShare`).
  GuideLearner(const vec3& lo, const vec3& hi, int tileCount, float bsdfShare = 0.5f,
               bool learnShare = false);
  std::shared_ptr<const GuideState> state() const;
  /// Adds one pass of a tile's training, in pass order per tile (concurrently for different
  /// tiles); `records` is left empty.
  void absorb(int tile, std::vector<GuideRecord>& records);
  /// Ends an iteration (not concurrently with absorb()).
  void rebuild();

 private:
  struct Acc {
    double sum = 0, samples = 0;
    Acc& operator+=(const Acc& o) {
      sum += o.sum;
      samples += o.samples;
      return *this;
    }
  };
  // The sums of a run of a tile's passes, sorted by key.
  struct Run {
    std::vector<std::pair<uint64_t, Acc>> sums;          // (bin << 32 | cell) -> sums
    std::vector<std::pair<uint32_t, ShareSums>> shares;  // bin -> moments
    uint32_t passes = 1;
  };
  // A tile's runs hold 2^k passes each, k falling, as the bits of a binary counter of its
  // passes: merging a pass into everything before it would cost the tile's whole sums every
  // pass; this way each sum is merged about log2(passes) times.
  struct Tile {
    std::mutex mutex;
    std::vector<Run> runs;
  };
  std::vector<Tile> tiles_;
  float initialShare_;
  bool learnShare_;
  std::shared_ptr<const GuideState> state_;
  mutable std::mutex stateMutex_;
};

}  // namespace paprsek::learning
