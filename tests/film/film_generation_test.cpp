// Film generations: a new generation reads as empty at once, tiles are cleared lazily on their
// first merge, merges into a generation the film has left are dropped, and a snapshot of the
// old generation keeps the tiles the new one has not touched.
#include <gtest/gtest.h>

#include "film/film.h"

namespace paprsek {
namespace {

TileBuffer filledTile(const Film& film, int tile, float value, int samples) {
  TileBuffer buf;
  buf.reset(film.tile(tile));
  PathSample s;
  s.L = vec3(value);
  for (PixelAccum& p : buf.px)
    for (int i = 0; i < samples; ++i) p.add(s);
  return buf;
}

TEST(FilmGeneration, ANewGenerationStartsEmptyAndClearsTilesLazily) {
  Film film(64, 40, 32);  // 2 x 2 tiles, ragged
  ASSERT_EQ(film.tileCount(), 4);
  for (int t = 0; t < 4; ++t)
    ASSERT_TRUE(film.merge(t, filledTile(film, t, 1.f, 3), 0, [] { return true; }));
  EXPECT_EQ(film.snapshot().spp[0], 3u);

  film.beginGeneration(1);
  const FilmSnapshot fresh = film.snapshot();
  for (uint32_t n : fresh.spp) ASSERT_EQ(n, 0u);
  for (const vec3& m : fresh.mean) ASSERT_EQ(m, vec3(0.f));
  EXPECT_EQ(fresh.totalSamples, 0u);

  ASSERT_TRUE(film.merge(1, filledTile(film, 1, 5.f, 2), 1, [] { return true; }));
  const FilmSnapshot s = film.snapshot();
  const TileRect r = film.tile(1);
  EXPECT_EQ(s.spp[size_t(r.y0) * 64 + r.x0], 2u) << "the old 3 samples were cleared first";
  EXPECT_EQ(s.mean[size_t(r.y0) * 64 + r.x0], vec3(5.f));
  EXPECT_EQ(s.spp[0], 0u) << "tile 0 is still empty in generation 1";

  const FilmSnapshot old = film.snapshot(kLayerAll, 0);
  EXPECT_EQ(old.spp[0], 3u) << "generation 0 still owns tile 0";
  EXPECT_EQ(old.spp[size_t(r.y0) * 64 + r.x0], 0u) << "tile 1 now belongs to generation 1";
}

// A fresh tile takes a whole tile's buffer by copy; a buffer covering part of the tile (tools
// and tests merge such) still clears the rest of it first.
TEST(FilmGeneration, APartialFirstMergeClearsTheRestOfTheTile) {
  Film film(32, 32);
  ASSERT_TRUE(film.merge(0, filledTile(film, 0, 1.f, 3), 0, [] { return true; }));
  film.beginGeneration(1);
  TileBuffer part;
  part.reset({4, 4, 8, 8});
  PathSample s;
  s.L = vec3(2.f);
  for (PixelAccum& p : part.px) p.add(s);
  ASSERT_TRUE(film.merge(0, part, 1, [] { return true; }));
  const FilmSnapshot snap = film.snapshot();
  EXPECT_EQ(snap.totalSamples, 16u) << "only the 4 x 4 pixels of the partial buffer";
  EXPECT_EQ(snap.spp[5 * 32 + 5], 1u);
  EXPECT_EQ(snap.mean[5 * 32 + 5], vec3(2.f));
  EXPECT_EQ(snap.spp[0], 0u);
  // A second merge into the same generation adds.
  ASSERT_TRUE(film.merge(0, filledTile(film, 0, 4.f, 1), 1, [] { return true; }));
  const FilmSnapshot again = film.snapshot();
  EXPECT_EQ(again.spp[5 * 32 + 5], 2u);
  EXPECT_EQ(again.mean[5 * 32 + 5], vec3(3.f));
  EXPECT_EQ(again.spp[0], 1u);
}

TEST(FilmGeneration, MergesIntoAnOldGenerationAreDropped) {
  Film film(32, 32);
  film.beginGeneration(7);
  EXPECT_FALSE(film.merge(0, filledTile(film, 0, 1.f, 1), 6, [] { return true; }));
  EXPECT_EQ(film.snapshot().totalSamples, 0u);
  EXPECT_FALSE(film.merge(0, filledTile(film, 0, 1.f, 1), 7, [] { return false; }))
      << "accept() still decides";
  EXPECT_TRUE(film.merge(0, filledTile(film, 0, 1.f, 1), 7, [] { return true; }));
  EXPECT_EQ(film.snapshot().totalSamples, 32u * 32u);
}

}  // namespace
}  // namespace paprsek
