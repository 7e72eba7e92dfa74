#include "film/film.h"

#include <algorithm>
#include <type_traits>

namespace paprsek {

bool PixelAccum::add(const PathSample& s) {
  bool ok = isFinite(s.L);
  for (const vec3& p : s.parts) ok = ok && isFinite(p);
  if (!ok) {
    ++invalid;
    return false;
  }
  const dvec3 l(s.L);
  sum += l;
  sumSq += l * l;
  for (int i = 0; i < kPartCount; ++i) parts[i] += dvec3(s.parts[i]);
  albedo += s.albedo;
  normal += s.normal;
  ++count;
  return true;
}

void PixelAccum::merge(const PixelAccum& o) {
  sum += o.sum;
  sumSq += o.sumSq;
  for (int i = 0; i < kPartCount; ++i) parts[i] += o.parts[i];
  albedo += o.albedo;
  normal += o.normal;
  count += o.count;
  invalid += o.invalid;
}

size_t filmBytesPerPixel(unsigned layers) {
  return sizeof(FilmPixel) + (layers & kLayerParts ? sizeof(FilmParts) : 0) +
         (layers & kLayerAovs ? sizeof(FilmAovs) : 0);
}

// All-zero bytes are each layer's empty value (zero sums and counts), and the structs are
// aggregates, so calloc's memory holds them (implicit object creation).
static_assert(std::is_aggregate_v<FilmPixel> && std::is_aggregate_v<FilmParts> &&
              std::is_aggregate_v<FilmAovs>);
static_assert(std::is_trivially_copyable_v<FilmPixel> && std::is_trivially_copyable_v<FilmParts> &&
              std::is_trivially_copyable_v<FilmAovs>);

template <typename T>
void Film::ZeroedArray<T>::allocate(size_t count) {
  T* q = static_cast<T*>(std::calloc(std::max<size_t>(count, 1), sizeof(T)));
  if (!q) throw std::bad_alloc();
  p.reset(q);
  n = count;
}

Film::Film(int width, int height, int tileSize, unsigned layers)
    : width_(width), height_(height), tileSize_(tileSize) {
  px_.allocate(size_t(width) * size_t(height));
  for (int y = 0; y < height; y += tileSize)
    for (int x = 0; x < width; x += tileSize)
      tiles_.push_back({x, y, std::min(x + tileSize, width), std::min(y + tileSize, height)});
  locks_ = std::make_unique<std::mutex[]>(tiles_.size());
  tileGeneration_ = std::make_unique<uint64_t[]>(tiles_.size());
  tileLayers_ = std::make_unique<unsigned[]>(tiles_.size());
  for (size_t t = 0; t < tiles_.size(); ++t) tileGeneration_[t] = 0, tileLayers_[t] = 0;
  enableLayers(layers);
}

void Film::enableLayers(unsigned layers) {
  layers &= kOptionalLayers;
  const unsigned add = layers & ~layers_.load();
  if (!add) return;
  const size_t n = px_.size();
  // Zeroed: every pixel of the new layer starts empty.
  if (add & kLayerParts) parts_.allocate(n);
  if (add & kLayerAovs) aovs_.allocate(n);
  layers_.fetch_or(add);
  for (size_t t = 0; t < tiles_.size(); ++t) {
    std::lock_guard lock(locks_[t]);
    tileLayers_[t] |= add;
  }
}

void Film::clearTileLocked(int t) {
  const TileRect& r = tiles_[t];
  const unsigned layers = tileLayers_[t];
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const size_t i = size_t(y) * width_ + x;
      px_[i] = FilmPixel{};
      if (layers & kLayerParts) parts_[i] = FilmParts{};
      if (layers & kLayerAovs) aovs_[i] = FilmAovs{};
    }
}

void Film::clear() {
  for (size_t t = 0; t < tiles_.size(); ++t) {
    std::lock_guard lock(locks_[t]);
    clearTileLocked(int(t));
    tileGeneration_[t] = generation_.load();
  }
}

void Film::mergeLocked(int tileIndex, const TileBuffer& buf, uint64_t generation) {
  const TileRect& r = buf.rect;
  const TileRect& t = tiles_[tileIndex];
  // The first merge of a new accumulation replaces what the tile held (one pass over it, not a
  // clear and then a merge), unless the buffer covers only part of the tile.
  const bool fresh = tileGeneration_[tileIndex] != generation;
  const bool whole = r.x0 == t.x0 && r.y0 == t.y0 && r.x1 == t.x1 && r.y1 == t.y1;
  if (fresh) {
    if (!whole) clearTileLocked(tileIndex);
    tileGeneration_[tileIndex] = generation;
  }
  const bool replace = fresh && whole;
  const unsigned layers = tileLayers_[tileIndex];
  for (int y = r.y0; y < r.y1; ++y) {
    const PixelAccum* src = &buf.px[size_t(y - r.y0) * r.width()];
    const size_t row = size_t(y) * width_ + r.x0;
    FilmPixel* dst = &px_[row];
    if (replace)
      for (int x = 0; x < r.width(); ++x) dst[x] = {src[x].sum, src[x].sumSq, src[x].count, src[x].invalid};
    else
      for (int x = 0; x < r.width(); ++x) {
        dst[x].sum += src[x].sum;
        dst[x].sumSq += src[x].sumSq;
        dst[x].count += src[x].count;
        dst[x].invalid += src[x].invalid;
      }
    if (layers & kLayerParts) {
      FilmParts* p = &parts_[row];
      for (int x = 0; x < r.width(); ++x)
        if (replace) {
          for (int k = 0; k < kPartCount; ++k) p[x].parts[k] = src[x].parts[k];
          p[x].count = src[x].count;
        } else {
          for (int k = 0; k < kPartCount; ++k) p[x].parts[k] += src[x].parts[k];
          p[x].count += src[x].count;
        }
    }
    if (layers & kLayerAovs) {
      FilmAovs* a = &aovs_[row];
      for (int x = 0; x < r.width(); ++x)
        if (replace) {
          a[x] = {src[x].albedo, src[x].normal, src[x].count};
        } else {
          a[x].albedo += src[x].albedo;
          a[x].normal += src[x].normal;
          a[x].count += src[x].count;
        }
    }
  }
}

namespace {

void resolveMain(const dvec3& sum, const dvec3& sumSq, uint32_t count, uint32_t invalid, size_t i,
                 unsigned layers, FilmSnapshot& out) {
  const double n = count;
  const double inv = n > 0 ? 1.0 / n : 0.0;
  out.mean[i] = vec3(sum * inv);
  out.spp[i] = count;
  if (layers & kLayerVariance) {
    dvec3 var(0.0);
    if (count > 1) var = glm::max(dvec3(0.0), (sumSq - sum * sum * inv) / (n - 1.0));
    out.variance[i] = vec3(var);
  }
  out.invalidSamples += invalid;
  out.totalSamples += count + invalid;
}

void resolveParts(const dvec3* parts, uint32_t count, size_t i, FilmSnapshot& out) {
  const double inv = count > 0 ? 1.0 / double(count) : 0.0;
  for (int p = 0; p < kPartCount; ++p) out.parts[p][i] = vec3(parts[p] * inv);
}

void resolveAovs(const vec3& albedo, const vec3& normal, uint32_t count, size_t i,
                 FilmSnapshot& out) {
  const float inv = count > 0 ? float(1.0 / double(count)) : 0.f;
  out.albedo[i] = albedo * inv;
  out.normal[i] = normal * inv;
}

}  // namespace

void resolvePixel(const PixelAccum& a, size_t i, unsigned layers, FilmSnapshot& out) {
  resolveMain(a.sum, a.sumSq, a.count, a.invalid, i, layers, out);
  if (layers & kLayerParts) resolveParts(a.parts, a.count, i, out);
  if (layers & kLayerAovs) resolveAovs(a.albedo, a.normal, a.count, i, out);
}

FilmSnapshot Film::snapshot(unsigned layers) const { return snapshot(layers, generation_.load()); }

FilmSnapshot Film::snapshot(unsigned layers, uint64_t generation, int y0, int y1) const {
  FilmSnapshot s;
  snapshotInto(s, layers, generation, y0, y1);
  return s;
}

void Film::snapshotInto(FilmSnapshot& s, unsigned layers, uint64_t generation, int y0,
                        int y1) const {
  if (y1 <= y0) y0 = 0, y1 = height_;
  y0 = std::clamp(y0, 0, height_);
  y1 = std::clamp(y1, y0, height_);
  layers &= kLayerVariance | layers_.load();
  s.width = width_;
  s.height = y1 - y0;
  s.y0 = y0;
  s.invalidSamples = s.totalSamples = 0;
  s.partialLayers = 0;
  s.meanVariance.clear();
  const size_t n = size_t(width_) * size_t(y1 - y0);
  const auto size = [&](auto& v, bool wanted) {
    if (wanted)
      v.resize(n);
    else
      v.clear();
  };
  size(s.mean, true);
  size(s.spp, true);
  size(s.variance, layers & kLayerVariance);
  for (auto& p : s.parts) size(p, layers & kLayerParts);
  size(s.albedo, layers & kLayerAovs);
  size(s.normal, layers & kLayerAovs);
  const size_t tilesX = size_t(width_ + tileSize_ - 1) / size_t(tileSize_);
  const size_t firstTile = size_t(y0 / tileSize_) * tilesX;
  for (size_t t = firstTile; t < tiles_.size() && tiles_[t].y0 < y1; ++t) {
    std::lock_guard lock(locks_[t]);
    const TileRect& r = tiles_[t];
    const bool current = tileGeneration_[t] == generation;  // else: not yet (or no longer) ours
    const unsigned tileLayers = tileLayers_[t];
    const PixelAccum emptyPixel;
    const FilmParts emptyParts;  // a tile whose layer is being enabled right now reads as empty
    const FilmAovs emptyAovs;
    for (int y = std::max(r.y0, y0); y < std::min(r.y1, y1); ++y)
      for (int x = r.x0; x < r.x1; ++x) {
        const size_t src = size_t(y) * width_ + x;
        const size_t i = size_t(y - y0) * width_ + x;
        if (!current) {
          resolvePixel(emptyPixel, i, layers, s);
          continue;
        }
        const FilmPixel& p = px_[src];
        resolveMain(p.sum, p.sumSq, p.count, p.invalid, i, layers, s);
        if (layers & kLayerParts) {
          const FilmParts& q = tileLayers & kLayerParts ? parts_[src] : emptyParts;
          resolveParts(q.parts, q.count, i, s);
          if (q.count != p.count) s.partialLayers |= kLayerParts;
        }
        if (layers & kLayerAovs) {
          const FilmAovs& q = tileLayers & kLayerAovs ? aovs_[src] : emptyAovs;
          resolveAovs(q.albedo, q.normal, q.count, i, s);
          if (q.count != p.count) s.partialLayers |= kLayerAovs;
        }
      }
  }
}

}  // namespace paprsek
