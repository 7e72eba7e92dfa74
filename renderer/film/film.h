// The film: per pixel, double-precision sums of the samples, of their squares and of each
// contribution part, plus first-hit AOVs and the sample count. Non-finite samples are counted
// per pixel and dropped, never averaged in. Workers accumulate a tile into a TileBuffer and
// merge it under the tile's lock; readers copy a consistent snapshot tile by tile.
//
// Generations make a restart O(1): beginGeneration() only bumps a counter; a tile still
// holding an older generation reads as empty and is cleared when it is next merged into. So a
// session reuses one film across restarts instead of allocating (and page-faulting) tens of
// megabytes for each.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "core/math.h"
#include "core/path_sample.h"

namespace paprsek {

struct PixelAccum {
  dvec3 sum{0.0};
  dvec3 sumSq{0.0};
  dvec3 parts[kPartCount] = {dvec3(0.0), dvec3(0.0), dvec3(0.0), dvec3(0.0)};
  vec3 albedo{0.f};
  vec3 normal{0.f};
  uint32_t count = 0;
  uint32_t invalid = 0;

  /// Adds one sample; returns false (and counts it) if it is NaN or infinite.
  bool add(const PathSample& s);
  void merge(const PixelAccum& o);
};

struct TileRect {
  int x0, y0, x1, y1;  // half-open
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
};

/// A tile's private accumulation, filled by one worker without locks.
struct TileBuffer {
  TileRect rect{};
  std::vector<PixelAccum> px;
  void reset(const TileRect& r) {
    rect = r;
    px.assign(size_t(r.width()) * r.height(), PixelAccum{});
  }
  PixelAccum& at(int x, int y) { return px[size_t(y - rect.y0) * rect.width() + (x - rect.x0)]; }
};

/// Layers a snapshot copies (the mean and sample count always).
enum SnapshotLayer : unsigned {
  kLayerVariance = 1u << 0,
  kLayerParts = 1u << 1,
  kLayerAovs = 1u << 2,
  kLayerAll = 0xffu,
};

/// A consistent copy of the film as float images. `variance` is the per-pixel sample variance
/// (unbiased, 1/(n-1)); for independent samples the variance of a pixel's mean is
/// variance / spp. Under a low-discrepancy sampler that is an independent-samples estimate:
/// the real error of the mean is usually far lower. `meanVariance`, when present (a merge of
/// independently scrambled replicates, io/render_merge.h), estimates the variance of the
/// pixel's mean directly, whatever the sampler.
struct FilmSnapshot {
  int width = 0, height = 0;
  std::vector<vec3> mean;
  std::vector<vec3> variance;
  std::vector<vec3> meanVariance;
  std::vector<vec3> parts[kPartCount];
  std::vector<vec3> albedo, normal;
  std::vector<uint32_t> spp;
  uint64_t invalidSamples = 0;
  uint64_t totalSamples = 0;
  bool empty() const { return mean.empty(); }
};

class Film {
 public:
  Film(int width, int height, int tileSize = 32);

  int width() const { return width_; }
  int height() const { return height_; }
  int tileCount() const { return int(tiles_.size()); }
  const TileRect& tile(int i) const { return tiles_[i]; }

  void clear();
  /// Starts a new accumulation: from now on every tile reads as empty until merged into.
  void beginGeneration(uint64_t generation) { generation_.store(generation); }
  uint64_t generation() const { return generation_.load(); }

  /// Adds a tile's samples (under the tile lock). `accept` is evaluated under that lock: when
  /// it returns false the buffer is dropped (a stale render epoch).
  template <typename Accept>
  bool merge(int tileIndex, const TileBuffer& buf, Accept&& accept) {
    std::lock_guard lock(locks_[tileIndex]);
    if (!accept()) return false;
    mergeLocked(tileIndex, buf, generation_.load());
    return true;
  }
  /// As above, but only into `generation`: the buffer is dropped when the film has moved on.
  template <typename Accept>
  bool merge(int tileIndex, const TileBuffer& buf, uint64_t generation, Accept&& accept) {
    std::lock_guard lock(locks_[tileIndex]);
    if (generation_.load() != generation || !accept()) return false;
    mergeLocked(tileIndex, buf, generation);
    return true;
  }
  /// The current generation's pixels.
  FilmSnapshot snapshot(unsigned layers = kLayerAll) const;
  /// The pixels of `generation`; tiles already in a later generation read as empty.
  FilmSnapshot snapshot(unsigned layers, uint64_t generation) const;
  /// Direct access for tests and tools that fill a film synchronously (generation 0).
  PixelAccum& pixel(int x, int y) { return px_[size_t(y) * width_ + x]; }
  const PixelAccum& pixel(int x, int y) const { return px_[size_t(y) * width_ + x]; }

 private:
  void mergeLocked(int tileIndex, const TileBuffer& buf, uint64_t generation);
  void clearTileLocked(int tileIndex);

  int width_, height_;
  std::vector<TileRect> tiles_;
  std::vector<PixelAccum> px_;
  mutable std::unique_ptr<std::mutex[]> locks_;
  std::atomic<uint64_t> generation_{0};
  std::unique_ptr<uint64_t[]> tileGeneration_;  ///< per tile, under its lock
};

/// Fills a snapshot's float images from accumulated pixels (used by Film and by tools that
/// build films directly).
void resolvePixel(const PixelAccum& a, size_t i, unsigned layers, FilmSnapshot& out);

}  // namespace paprsek
