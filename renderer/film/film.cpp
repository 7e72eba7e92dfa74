#include "film/film.h"

#include <algorithm>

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

Film::Film(int width, int height, int tileSize)
    : width_(width), height_(height), px_(size_t(width) * size_t(height)) {
  for (int y = 0; y < height; y += tileSize)
    for (int x = 0; x < width; x += tileSize)
      tiles_.push_back({x, y, std::min(x + tileSize, width), std::min(y + tileSize, height)});
  locks_ = std::make_unique<std::mutex[]>(tiles_.size());
  tileGeneration_ = std::make_unique<uint64_t[]>(tiles_.size());
  for (size_t t = 0; t < tiles_.size(); ++t) tileGeneration_[t] = 0;
}

void Film::clearTileLocked(int t) {
  const TileRect& r = tiles_[t];
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) pixel(x, y) = PixelAccum{};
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
  for (int y = r.y0; y < r.y1; ++y) {
    const PixelAccum* src = &buf.px[size_t(y - r.y0) * r.width()];
    PixelAccum* dst = &px_[size_t(y) * width_ + r.x0];
    if (fresh && whole)
      std::copy(src, src + r.width(), dst);
    else
      for (int x = 0; x < r.width(); ++x) dst[x].merge(src[x]);
  }
}

void resolvePixel(const PixelAccum& a, size_t i, unsigned layers, FilmSnapshot& out) {
  const double n = a.count;
  const double inv = n > 0 ? 1.0 / n : 0.0;
  out.mean[i] = vec3(a.sum * inv);
  out.spp[i] = a.count;
  if (layers & kLayerVariance) {
    dvec3 var(0.0);
    if (a.count > 1) var = glm::max(dvec3(0.0), (a.sumSq - a.sum * a.sum * inv) / (n - 1.0));
    out.variance[i] = vec3(var);
  }
  if (layers & kLayerParts)
    for (int p = 0; p < kPartCount; ++p) out.parts[p][i] = vec3(a.parts[p] * inv);
  if (layers & kLayerAovs) {
    out.albedo[i] = a.albedo * float(inv);
    out.normal[i] = a.normal * float(inv);
  }
  out.invalidSamples += a.invalid;
  out.totalSamples += a.count + a.invalid;
}

FilmSnapshot Film::snapshot(unsigned layers) const { return snapshot(layers, generation_.load()); }

FilmSnapshot Film::snapshot(unsigned layers, uint64_t generation) const {
  FilmSnapshot s;
  s.width = width_;
  s.height = height_;
  const size_t n = px_.size();
  s.mean.resize(n);
  s.spp.resize(n);
  if (layers & kLayerVariance) s.variance.resize(n);
  if (layers & kLayerParts)
    for (auto& p : s.parts) p.resize(n);
  if (layers & kLayerAovs) s.albedo.resize(n), s.normal.resize(n);
  for (size_t t = 0; t < tiles_.size(); ++t) {
    std::lock_guard lock(locks_[t]);
    const TileRect& r = tiles_[t];
    const bool current = tileGeneration_[t] == generation;  // else: not yet (or no longer) ours
    const PixelAccum empty;
    for (int y = r.y0; y < r.y1; ++y)
      for (int x = r.x0; x < r.x1; ++x) {
        const size_t i = size_t(y) * width_ + x;
        resolvePixel(current ? px_[i] : empty, i, layers, s);
      }
  }
  return s;
}

}  // namespace paprsek
