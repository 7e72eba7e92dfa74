// Learned Russian roulette and splitting (`--survival adrrs|ears`): what the path tracer asks at
// a vertex ("how many continuations is this path worth here?") and what it learns from.
//
// The spatial cache (SpatialTree, 16 bins of the direction the path arrives from, as in
// Rath et al. 2022) holds per cell the statistics of Lr, the radiance that one continuation of
// a path from that cell brings back (its light sample, its BSDF ray and everything after,
// before the path's throughput), and of its cost, the rays it traced:
//   E[Lr]        ADRRS (Vorba and Krivanek 2016): the expected contribution of the path,
//                beta_rel E[Lr], is held near 1 by a weight window (roulette below 1/3,
//                splitting above 5/3, both towards the window);
//   E[Lr^2]/C    EARS (Rath, Grittmann, Herholz, Weier and Slusallek 2022, eq. 11-13): the
//   Var[Lr]/C    factor that maximises the pixel's efficiency 1 / (variance x cost) is
//                n = beta_rel sqrt(M / C) sqrt(C_px / V_px), with M the second moment (where
//                it says roulette) or the variance (where both say splitting) of Lr, C its
//                cost, and C_px, V_px the mean cost and the relative second moment of one
//                camera sample over the image.
// beta_rel is the path's throughput relative to its pixel's estimate (+ 0.01, as the paper):
// a path that can still change its pixel's value by a large fraction is worth more. The pixel
// estimate is the film's own mean after the last iteration, box-filtered (5 x 5 below 16 spp,
// 3 x 3 after): one pass over the image per iteration; there is no denoiser here.
//
// Factors are clamped to [kMinFactor, kMaxFactor] (a cell that wrongly learned "nothing comes
// back" must not end every path: the paper's 0.05), and a camera sample spawns at most
// kMaxPaths paths (each split divides the remaining budget among the continuations), so one
// camera sample traces at most kMaxPaths x maxDepth x (1 + shadow rays per vertex) rays.
//
// Learning runs in iterations of doubling sample counts (1, 2, 4, ... spp; rrsIterationEnd):
// the statistics of an iteration are collected per tile, in the tile's sample order, and
// reduced over the tiles in tile order when it ends, so the cache -- and the render -- is the
// same for a seed whatever the thread count. Iteration 0 has no cache: it uses `rr-albedo`.
// The statistics are reset after each iteration (the paper's hard reset): a cell's factor is
// learned from the samples of the iteration before, with the factors of that iteration.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "core/math.h"
#include "core/settings.h"
#include "learning/spatial_tree.h"

namespace paprsek::learning {

inline constexpr float kMinFactor = 0.05f;
inline constexpr float kMaxFactor = 20.f;
inline constexpr int kMaxPaths = 256;
inline constexpr int kDirectionBins = 16;  ///< 4 x 4 over (cos theta, phi) of the arrival
/// A leaf is split when one of its bins saw this many continuations in an iteration; a node's
/// statistics are used once a bin holds kMinSamples (else its parent's are).
inline constexpr double kSplitSamples = 16000;
inline constexpr double kMinSamples = 2000;
inline constexpr size_t kMaxNodes = 1u << 16;  ///< 40 MiB of cells at most
inline constexpr int kMaxTreeDepth = 20;

/// The bin of the direction `d` a path arrives along (unit, world space).
int directionBin(const vec3& d);

/// What a cell has learned for one direction bin.
struct RrsCell {
  vec3 lr{0.f};          ///< E[Lr]
  vec3 factorR{0.f};     ///< E[Lr^2] / C
  vec3 factorS{0.f};     ///< Var[Lr] / C
  float samples = 0.f;   ///< continuations it learned from (0: nothing known)
};

/// The splitting factor of a path with throughput `betaRel` (relative to its pixel estimate)
/// at a cell, before the clamp: EARS's or ADRRS's rule; 1 where the cell knows nothing.
float rrsFactor(Survival strategy, const RrsCell& cell, const vec3& betaRel, float imageFactor);
/// The clamp to [kMinFactor, min(kMaxFactor, budget)]; NaN and Inf give 1.
float clampFactor(float factor, int budget);

/// One continuation's training sample: cell key (leaf x kDirectionBins + bin), Lr and cost.
struct RrsRecord {
  uint32_t key;
  float cost;
  vec3 lr;
};
/// The camera samples': their cost, and (where there was a pixel estimate) their squared
/// error relative to it (mean over the channels), with the kOutliers largest errors apart:
/// V_px leaves them out (as the EARS code does), or a few fireflies would set the factor of
/// the whole image and end every path, which makes more of them.
inline constexpr int kOutliers = 10;
struct RrsPixelSums {
  double cost = 0, samples = 0;
  double squareError = 0, errorSamples = 0;  ///< outliers included
  std::array<double, kOutliers> largest{};   ///< descending; 0 where unfilled
  void addError(double e) {
    squareError += e;
    errorSamples += 1;
    if (!(e > largest.back())) return;
    int i = kOutliers - 1;
    for (; i > 0 && largest[i - 1] < e; --i) largest[i] = largest[i - 1];
    largest[i] = e;
  }
  void operator+=(const RrsPixelSums& o) {
    cost += o.cost;
    samples += o.samples;
    squareError += o.squareError;
    errorSamples += o.errorSamples;
    // The largest of both lists (a set: the same whatever order the tiles come in).
    std::array<double, kOutliers> merged{};
    for (int i = 0, a = 0, b = 0; i < kOutliers; ++i)
      merged[i] = largest[a] >= o.largest[b] ? largest[a++] : o.largest[b++];
    largest = merged;
  }
};

/// What one tile's render collects for the learner.
struct RrsTraining {
  std::vector<RrsRecord> records;
  RrsPixelSums pixels;
  void clear() {
    records.clear();
    pixels = {};
  }
};

/// The cache as one iteration reads it: immutable, shared by the workers.
struct RrsState {
  Survival strategy = Survival::Ears;
  int iteration = 0;      ///< 0: nothing learned yet (the fallback survival)
  SpatialTree tree;
  std::vector<RrsCell> cells;  ///< nodeCount() x kDirectionBins, internal nodes included
  /// Per node and bin, the cell lookup() returns there: the deepest node on the way down whose
  /// bin holds kMinSamples (the root's otherwise). Resolved once per iteration, so a lookup
  /// walks the tree without reading the cells on the way.
  std::vector<uint32_t> resolved;
  float imageFactor = 1.f;     ///< sqrt(C_px / V_px)
  int width = 0, height = 0;
  std::vector<vec3> pixelEstimate;  ///< width x height (empty in iteration 0)
  /// If the session was asked for it (RenderSession::setLearnedFactorImage): the factor a path
  /// gets at its first vertex through each pixel's centre, width x height (NaN: no vertex
  /// there, or a delta one); else empty.
  std::vector<float> firstHitFactor;
  /// What the iteration before this state measured (for logs, the viewer and the reports).
  struct Stats {
    double cameraSamples = 0, continuations = 0;  ///< the iteration's
    double raysPerSample = 0;                     ///< C_px
    double relativeSecondMoment = 0;              ///< V_px
  } stats;

  bool trained() const { return iteration > 0; }
  /// The cell used at `p` for arrival direction `d`: the deepest node on the way to the leaf
  /// whose bin holds kMinSamples (the root's otherwise). `key`: the leaf's training key.
  const RrsCell& lookup(const vec3& p, const vec3& d, uint32_t& key) const;
  vec3 pixel(int x, int y) const {
    return pixelEstimate.empty() ? vec3(0.5f) : pixelEstimate[size_t(y) * width + x];
  }
  size_t bytes() const;
  /// Fills `resolved` from `cells` and `tree`.
  void resolve();
};

/// First sample index (relative to the render's first) of the iteration after the one that
/// holds sample `done`: 1, 3, 7, 15, ... (iteration k renders 2^k samples per pixel).
int rrsIterationEnd(int done);

/// The session's side: collects the tiles' training in order and builds each iteration's state.
class RrsLearner {
 public:
  RrsLearner(Survival strategy, const vec3& lo, const vec3& hi, int width, int height,
             int tileCount);
  std::shared_ptr<const RrsState> state() const;
  /// Adds a tile's training (from one pass of it). Called in pass order for each tile;
  /// different tiles concurrently. `t` is left empty.
  void absorb(int tile, RrsTraining& t);
  /// Ends an iteration: reduces the tiles' statistics in tile order, refines the tree, learns
  /// the cells and takes the pixel estimate from `mean` (the film's, width x height; its
  /// samples per pixel `spp`). The image's relative second moment V_px comes from the camera
  /// samples' errors against the last estimate; after the first iteration (one sample per
  /// pixel, no estimate yet) from the film's deviation from the new, filtered one.
  /// Not concurrently with absorb().
  /// `finish` (if set) completes the new state before it is published (the factor image).
  void rebuild(const std::vector<vec3>& mean, int spp,
               const std::function<void(RrsState&)>& finish = {});

 private:
  struct Sums {
    double samples = 0, cost = 0;
    dvec3 sum{0.0}, sumSq{0.0};
    void operator+=(const Sums& o) {
      samples += o.samples;
      cost += o.cost;
      sum += o.sum;
      sumSq += o.sumSq;
    }
  };
  using KeyedSums = std::vector<std::pair<uint32_t, Sums>>;  // sorted by key
  struct Tile {
    std::mutex mutex;  // absorb() of the tile's passes: ordered by the caller, locked for TSan
    KeyedSums sums;
    RrsPixelSums pixels;
  };

  Survival strategy_;
  int width_, height_;
  std::vector<Tile> tiles_;
  std::shared_ptr<const RrsState> state_;
  mutable std::mutex stateMutex_;
};

}  // namespace paprsek::learning
