// The film: per pixel, double-precision sums of the samples and of their squares and the
// sample count (56 bytes), always; the contribution parts (104 bytes) and the first-hit AOVs
// (28 bytes) only when enabled, each with a sample count of its own, so that a layer enabled
// part-way (the viewer opening a contribution view) starts from nothing without touching the
// image. Non-finite samples are counted per pixel and dropped, never averaged in. Workers
// accumulate a tile into a TileBuffer (every layer, small) and merge it under the tile's lock;
// readers copy a consistent snapshot tile by tile, of the whole film or of a band of rows (for
// writing a large film out without a copy of it).
//
// Why doubles: ten million samples in one pixel must average without drift
// (accumulation_test). Float sums stall long before; float sums with compensation take as
// many bytes as doubles and more work per merge.
//
// Generations make a restart O(1): beginGeneration() only bumps a counter; a tile still
// holding an older generation reads as empty and is cleared when it is next merged into. So a
// session reuses one film across restarts instead of allocating (and page-faulting) tens of
// megabytes for each.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <memory>
#include <mutex>
#include <vector>

#include "core/math.h"
#include "core/path_sample.h"

namespace paprsek {

/// Every layer of a pixel's samples: what a TileBuffer accumulates.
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

/// Layers a snapshot copies (the mean and sample count always), and the optional layers a
/// film holds (parts and AOVs; the variance's sums are always there).
enum SnapshotLayer : unsigned {
  kLayerVariance = 1u << 0,
  kLayerParts = 1u << 1,
  kLayerAovs = 1u << 2,
  kLayerAll = 0xffu,
};
inline constexpr unsigned kOptionalLayers = kLayerParts | kLayerAovs;

/// What the film keeps of a pixel always.
struct FilmPixel {
  dvec3 sum{0.0};
  dvec3 sumSq{0.0};
  uint32_t count = 0;
  uint32_t invalid = 0;
};
/// The optional layers, each with the count of samples it holds.
struct FilmParts {
  dvec3 parts[kPartCount] = {dvec3(0.0), dvec3(0.0), dvec3(0.0), dvec3(0.0)};
  uint32_t count = 0;
};
struct FilmAovs {
  vec3 albedo{0.f};
  vec3 normal{0.f};
  uint32_t count = 0;
};
/// Bytes per pixel of a film holding `layers` (kOptionalLayers bits).
size_t filmBytesPerPixel(unsigned layers);

/// A consistent copy of the film as float images. `variance` is the per-pixel sample variance
/// (unbiased, 1/(n-1)); for independent samples the variance of a pixel's mean is
/// variance / spp. Under a low-discrepancy sampler that is an independent-samples estimate:
/// the real error of the mean is usually far lower. `meanVariance`, when present (a merge of
/// independently scrambled replicates, snapshot/render_merge.h), estimates the variance of the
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
  /// Optional layers (kLayerParts, kLayerAovs) present here that hold fewer samples than the
  /// image in some pixel: enabled after the accumulation began.
  unsigned partialLayers = 0;
  /// Rows [y0, y0 + height) of the film (a band; 0 for the whole film).
  int y0 = 0;
  bool empty() const { return mean.empty(); }
};

class Film {
 public:
  /// `layers`: the optional layers to hold from the start (kOptionalLayers bits).
  Film(int width, int height, int tileSize = 32, unsigned layers = 0);

  int width() const { return width_; }
  int tileSize() const { return tileSize_; }
  /// The optional layers held (kOptionalLayers bits).
  unsigned layers() const { return layers_.load(); }
  /// Adds optional layers (they are never removed). Every tile's new layers start empty, in
  /// every generation: the mean and the other layers keep their samples. Not concurrently with
  /// itself; merges and snapshots may run meanwhile. Throws std::bad_alloc.
  void enableLayers(unsigned layers);
  size_t bytes() const { return size_t(width_) * size_t(height_) * filmBytesPerPixel(layers()); }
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
  /// The current generation's pixels. Layers the film does not hold stay empty.
  FilmSnapshot snapshot(unsigned layers = kLayerAll) const;
  /// The pixels of `generation`; tiles already in a later generation read as empty. With
  /// y1 > y0, only the rows [y0, y1) (bands aligned to tileSize() lock each tile once).
  FilmSnapshot snapshot(unsigned layers, uint64_t generation, int y0 = 0, int y1 = -1) const;
  /// The same into `out`, reusing its vectors' memory (a viewer refetching a large film
  /// every tenth of a second then faults in no fresh pages).
  void snapshotInto(FilmSnapshot& out, unsigned layers, uint64_t generation, int y0 = 0,
                    int y1 = -1) const;
  /// Direct access for tests (generation 0).
  const FilmPixel& pixel(int x, int y) const { return px_[size_t(y) * width_ + x]; }

 private:
  void mergeLocked(int tileIndex, const TileBuffer& buf, uint64_t generation);
  void clearTileLocked(int tileIndex);

  /// Zeroed memory from calloc: a large block comes straight from the kernel's zero pages, so
  /// a new film costs nothing until the workers first write to it (in parallel, as they
  /// render), instead of a memset of the whole film on one thread.
  template <typename T>
  struct ZeroedArray {
    struct Free {
      void operator()(T* p) const { std::free(p); }
    };
    std::unique_ptr<T[], Free> p;
    size_t n = 0;
    void allocate(size_t count);  // throws std::bad_alloc
    T& operator[](size_t i) const { return p[i]; }
    size_t size() const { return n; }
    explicit operator bool() const { return bool(p); }
  };

  int width_, height_, tileSize_;
  std::vector<TileRect> tiles_;
  ZeroedArray<FilmPixel> px_;
  // The optional layers: allocated by enableLayers() before any tile's bit in tileLayers_ is
  // set (under its lock), and read only for tiles whose bit is set.
  ZeroedArray<FilmParts> parts_;
  ZeroedArray<FilmAovs> aovs_;
  std::atomic<unsigned> layers_{0};
  mutable std::unique_ptr<std::mutex[]> locks_;
  std::atomic<uint64_t> generation_{0};
  std::unique_ptr<uint64_t[]> tileGeneration_;  ///< per tile, under its lock
  std::unique_ptr<unsigned[]> tileLayers_;      ///< per tile, under its lock
};

/// Fills a snapshot's float images from a pixel's accumulated samples (every layer present);
/// the tests' view of what the film does per pixel.
void resolvePixel(const PixelAccum& a, size_t i, unsigned layers, FilmSnapshot& out);

}  // namespace paprsek
