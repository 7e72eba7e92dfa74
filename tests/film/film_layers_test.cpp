// The film's optional layers: held exactly when asked for, bit-identical where present to
// what the per-pixel accumulation gives (PixelAccum and resolvePixel: the film's arithmetic
// before the layers became optional), never touching the image when enabled part-way, and
// bands of rows that equal the rows of a whole snapshot.
#include <gtest/gtest.h>

#include "core/rng.h"
#include "film/film.h"

namespace paprsek {
namespace {

/// A pass of random samples (every layer different) over one tile, also merged into
/// `reference` (one PixelAccum per film pixel) the way the film merged before its layers were
/// optional: the pass's per-pixel sums, then PixelAccum::merge.
TileBuffer randomPass(const Film& film, int tile, Pcg32& rng, int spp,
                      std::vector<PixelAccum>& reference) {
  TileBuffer buf;
  buf.reset(film.tile(tile));
  const TileRect& r = buf.rect;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x)
      for (int s = 0; s < spp; ++s) {
        PathSample p;
        const auto u = [&] { return rng.next1D() * 3.f; };
        for (vec3& part : p.parts) part = vec3(u(), u(), u());
        p.L = p.parts[0] + p.parts[1] + p.parts[2] + p.parts[3];
        p.albedo = vec3(u(), u(), u());
        p.normal = vec3(u(), u(), u());
        buf.at(x, y).add(p);
      }
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) reference[size_t(y) * film.width() + x].merge(buf.at(x, y));
  return buf;
}

/// The snapshot the per-pixel accumulation gives.
FilmSnapshot expected(const std::vector<PixelAccum>& px, int width, int height) {
  FilmSnapshot s;
  s.width = width;
  s.height = height;
  const size_t n = px.size();
  s.mean.resize(n), s.variance.resize(n), s.spp.resize(n), s.albedo.resize(n), s.normal.resize(n);
  for (auto& p : s.parts) p.resize(n);
  for (size_t i = 0; i < n; ++i) resolvePixel(px[i], i, kLayerAll, s);
  return s;
}

void fill(Film& film, std::vector<PixelAccum>& ref, uint64_t seed, int passes) {
  Pcg32 rng(seed, 1);
  for (int pass = 0; pass < passes; ++pass)
    for (int t = 0; t < film.tileCount(); ++t)
      ASSERT_TRUE(film.merge(t, randomPass(film, t, rng, 1 + pass % 3, ref), [] { return true; }));
}

TEST(FilmLayers, BytesPerPixelFollowTheLayers) {
  EXPECT_EQ(filmBytesPerPixel(0), 56u);
  EXPECT_EQ(filmBytesPerPixel(kLayerParts), 56u + 104u);
  EXPECT_EQ(filmBytesPerPixel(kLayerAovs), 56u + 28u);
  EXPECT_EQ(filmBytesPerPixel(kOptionalLayers), 188u);
  EXPECT_EQ(Film(100, 10, 32, kLayerAovs).bytes(), 1000u * 84u);
}

TEST(FilmLayers, PresentExactlyAsAskedAndBitIdenticalWherePresent) {
  const int w = 45, h = 37;  // ragged tiles
  for (unsigned layers : {0u, unsigned(kLayerParts), unsigned(kLayerAovs), kOptionalLayers}) {
    Film film(w, h, 16, layers);
    EXPECT_EQ(film.layers(), layers);
    std::vector<PixelAccum> ref(size_t(w) * h);
    fill(film, ref, 11, 4);
    const FilmSnapshot want = expected(ref, w, h);
    const FilmSnapshot got = film.snapshot(kLayerAll);
    EXPECT_TRUE(got.mean == want.mean) << "layers " << layers;
    EXPECT_TRUE(got.variance == want.variance) << "layers " << layers;
    EXPECT_TRUE(got.spp == want.spp) << "layers " << layers;
    for (int p = 0; p < kPartCount; ++p)
      if (layers & kLayerParts)
        EXPECT_TRUE(got.parts[p] == want.parts[p]) << kPartNames[p];
      else
        EXPECT_TRUE(got.parts[p].empty()) << kPartNames[p] << " was not asked for";
    if (layers & kLayerAovs) {
      EXPECT_TRUE(got.albedo == want.albedo);
      EXPECT_TRUE(got.normal == want.normal);
    } else {
      EXPECT_TRUE(got.albedo.empty() && got.normal.empty());
    }
    EXPECT_EQ(got.partialLayers, 0u);
    // A snapshot that asks for less gets less.
    const FilmSnapshot meanOnly = film.snapshot(0);
    EXPECT_TRUE(meanOnly.variance.empty() && meanOnly.parts[0].empty() && meanOnly.albedo.empty());
    EXPECT_TRUE(meanOnly.mean == want.mean);
  }
}

TEST(FilmLayers, EnabledPartWayTheyStartEmptyAndTheImageKeepsItsSamples) {
  const int w = 40, h = 24;
  Film film(w, h, 16);
  std::vector<PixelAccum> ref(size_t(w) * h), later(size_t(w) * h);
  fill(film, ref, 5, 2);
  film.enableLayers(kLayerParts);
  // From here on the same samples go to `ref` (the image's) and `later` (the parts').
  Pcg32 rng(6, 1);
  for (int t = 0; t < film.tileCount(); ++t) {
    std::vector<PixelAccum> scratch(size_t(w) * h);
    const TileBuffer buf = randomPass(film, t, rng, 2, scratch);
    ASSERT_TRUE(film.merge(t, buf, [] { return true; }));
    for (size_t i = 0; i < scratch.size(); ++i) ref[i].merge(scratch[i]), later[i].merge(scratch[i]);
  }
  const FilmSnapshot got = film.snapshot(kLayerAll);
  const FilmSnapshot image = expected(ref, w, h), parts = expected(later, w, h);
  EXPECT_TRUE(got.mean == image.mean);
  EXPECT_TRUE(got.variance == image.variance);
  EXPECT_TRUE(got.spp == image.spp);
  for (int p = 0; p < kPartCount; ++p) EXPECT_TRUE(got.parts[p] == parts.parts[p]) << kPartNames[p];
  EXPECT_EQ(got.partialLayers, unsigned(kLayerParts));
  EXPECT_TRUE(got.albedo.empty());

  // The next accumulation has the layer from its start: complete again.
  film.beginGeneration(1);
  std::vector<PixelAccum> fresh(size_t(w) * h);
  Pcg32 rng2(7, 1);
  for (int t = 0; t < film.tileCount(); ++t)
    ASSERT_TRUE(film.merge(t, randomPass(film, t, rng2, 1, fresh), 1, [] { return true; }));
  const FilmSnapshot next = film.snapshot(kLayerAll);
  EXPECT_EQ(next.partialLayers, 0u);
  EXPECT_TRUE(next.parts[3] == expected(fresh, w, h).parts[3]);
}

TEST(FilmLayers, BandsOfRowsEqualTheRowsOfTheWholeSnapshot) {
  const int w = 37, h = 70;
  Film film(w, h, 16, kOptionalLayers);
  std::vector<PixelAccum> ref(size_t(w) * h);
  fill(film, ref, 9, 3);
  const FilmSnapshot whole = film.snapshot(kLayerAll);
  for (const auto& range : {std::pair{0, 16}, {16, 48}, {5, 7}, {48, 70}, {64, 200}}) {
    const int y0 = range.first, y1 = range.second;  // (clang 14 cannot capture a binding)
    const FilmSnapshot band = film.snapshot(kLayerAll, film.generation(), y0, y1);
    const int end = std::min(y1, h);
    ASSERT_EQ(band.width, w);
    ASSERT_EQ(band.height, end - y0);
    ASSERT_EQ(band.y0, y0);
    const auto rows = [&](const std::vector<vec3>& v) {
      return std::vector<vec3>(v.begin() + ptrdiff_t(y0) * w, v.begin() + ptrdiff_t(end) * w);
    };
    EXPECT_TRUE(band.mean == rows(whole.mean)) << y0 << ".." << y1;
    EXPECT_TRUE(band.variance == rows(whole.variance)) << y0 << ".." << y1;
    EXPECT_TRUE(band.parts[2] == rows(whole.parts[2])) << y0 << ".." << y1;
    EXPECT_TRUE(band.normal == rows(whole.normal)) << y0 << ".." << y1;
    EXPECT_TRUE(std::equal(band.spp.begin(), band.spp.end(), whole.spp.begin() + ptrdiff_t(y0) * w));
  }
}

}  // namespace
}  // namespace paprsek
