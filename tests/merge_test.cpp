// Merging independent renders: the pooled mean/variance formula, the sample-offset renders it
// is built for (disjoint sample ranges merge into exactly the render of their union), and the
// refusals (different scene, settings or camera; shared samples) with their messages.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "film/snapshot_merge.h"
#include "io/exr.h"
#include "io/io_error.h"
#include "snapshot/render_merge.h"
#include "snapshot/sample_ranges.h"
#include "snapshot/snapshot.h"
#include "stats.h"
#include "test_util.h"

namespace paprsek {
namespace {

using test::render;

std::shared_ptr<const Scene> cornell() { return test::loadAsset("assets/scenes/cornell-box.json"); }

RenderSettings small(int first, int spp, uint64_t seed = 0) {
  RenderSettings s;
  s.width = 48;
  s.height = 40;
  s.firstSample = first;
  s.spp = spp;
  s.seed = seed;
  return s;
}

/// A render and its EXR (in memory, with metadata), as `paprsek render` would write it.
RenderFile renderFile(const std::shared_ptr<const Scene>& scene, const RenderSettings& s,
                      const std::string& name, unsigned layers = kOptionalLayers) {
  RenderSession session(scene, s, scene->camera());
  session.enableLayers(layers);
  session.start();
  session.wait();
  session.stop();
  return {name, snapshotToExr(session.snapshot(),
                              renderMetadata(*scene, s, session.camera(), session.stats()))};
}

TEST(SnapshotMerge, PooledVarianceEqualsVarianceOfAllSamples) {
  // Per-pixel samples split 3 + 5 (and 1 + 7, where one part has no variance of its own).
  const std::vector<double> xs = {0.3, 1.7, 2.2, -0.4, 5.0, 0.9, 3.3, 1.1};
  for (int split : {1, 3, 7}) {
    FilmSnapshot a, b;
    for (FilmSnapshot* f : {&a, &b}) {
      f->width = f->height = 1;
      f->mean.assign(1, vec3(0.f));
      f->variance.assign(1, vec3(0.f));
      f->spp.assign(1, 0);
    }
    const auto fill = [&](FilmSnapshot& f, int lo, int hi) {
      double m = 0, q = 0;
      for (int i = lo; i < hi; ++i) m += xs[i];
      m /= hi - lo;
      for (int i = lo; i < hi; ++i) q += (xs[i] - m) * (xs[i] - m);
      f.mean[0] = vec3(float(m));
      f.variance[0] = vec3(hi - lo > 1 ? float(q / (hi - lo - 1)) : 0.f);
      f.spp[0] = uint32_t(hi - lo);
    };
    fill(a, 0, split);
    fill(b, split, int(xs.size()));
    FilmSnapshot all;
    all.width = all.height = 1;
    all.mean.assign(1, vec3(0.f));
    all.variance.assign(1, vec3(0.f));
    all.spp.assign(1, 0);
    fill(all, 0, int(xs.size()));
    const FilmSnapshot m = mergeSnapshots({&a, &b});
    EXPECT_EQ(m.spp[0], 8u);
    EXPECT_NEAR(m.mean[0].x, all.mean[0].x, 1e-6);
    EXPECT_NEAR(m.variance[0].x, all.variance[0].x, 1e-5) << "split " << split;
  }
}

TEST(SnapshotMerge, DisjointSampleRangesMergeIntoTheRenderOfTheirUnion) {
  const auto scene = cornell();
  const FilmSnapshot a = render(scene, small(0, 3)), b = render(scene, small(3, 5));
  const FilmSnapshot whole = render(scene, small(0, 8));
  const FilmSnapshot m = mergeSnapshots({&a, &b});
  ASSERT_EQ(m.mean.size(), whole.mean.size());
  double maxRel = 0, maxVarRel = 0;
  for (size_t i = 0; i < m.mean.size(); ++i) {
    ASSERT_EQ(m.spp[i], whole.spp[i]);
    ASSERT_EQ(m.spp[i], 8u);
    for (int c = 0; c < 3; ++c) {
      const double scale = std::max(1e-3, double(whole.mean[i][c]));
      maxRel = std::max(maxRel, std::abs(m.mean[i][c] - whole.mean[i][c]) / scale);
      const double vs = std::max(1e-3, double(whole.variance[i][c]));
      maxVarRel = std::max(maxVarRel, std::abs(m.variance[i][c] - whole.variance[i][c]) / vs);
      for (int p = 0; p < kPartCount; ++p)
        ASSERT_NEAR(m.parts[p][i][c], whole.parts[p][i][c],
                    1e-5 * std::max(1.f, whole.parts[p][i][c]));
    }
  }
  // Float rounding only: the samples are the very same.
  EXPECT_LT(maxRel, 1e-5);
  EXPECT_LT(maxVarRel, 1e-4);
}

TEST(SnapshotMerge, IndependentSeedsAgreeWithinTheirStandardErrors) {
  // Different seeds give independent renders: the merge of two 64 spp renders and a separate
  // 128 spp render estimate the same pixel means and the same per-pixel variances.
  const auto scene = cornell();
  const FilmSnapshot a = render(scene, small(0, 64, 1)), b = render(scene, small(0, 64, 2));
  const FilmSnapshot m = mergeSnapshots({&a, &b});
  const FilmSnapshot other = render(scene, small(0, 128, 3));
  const test::RegionEstimate em = test::regionMean(m, 8, 8, 40, 32, 0);
  const test::RegionEstimate eo = test::regionMean(other, 8, 8, 40, 32, 0);
  const double se = std::hypot(em.standardError, eo.standardError);
  EXPECT_LT(std::abs(em.mean - eo.mean), 5 * se);
  // The pooled variance: per pixel, the merged variance (the sample variance of 128 samples
  // drawn in two parts) and the other render's (of 128 samples in one) are unbiased estimates
  // of the same variance, so their differences average to zero within 5 standard errors of
  // that average (pixels are independent). A merged variance off by a quarter or more (the
  // parts' variances added, or divided by their count, or left out) fails; the pooling
  // formula itself is checked exactly by the two tests above.
  for (int c = 0; c < 3; ++c) {
    test::RunningStats diff, level;
    for (size_t i = 0; i < m.variance.size(); ++i) {
      diff.add(double(m.variance[i][c]) - double(other.variance[i][c]));
      level.add(double(other.variance[i][c]));
    }
    EXPECT_LT(std::abs(diff.mean), 5 * diff.standardError())
        << "channel " << c << ": merged variance off by " << diff.mean << " against a mean "
        << level.mean;
    // Decisive: a quarter of the variance would show.
    EXPECT_LT(5 * diff.standardError(), 0.25 * level.mean) << "channel " << c;
  }
}

TEST(RenderMerge, MergesFilesAndAddsUpTheirStatistics) {
  const auto scene = cornell();
  const RenderFile a = renderFile(scene, small(0, 2), "a.exr");
  const RenderFile b = renderFile(scene, small(2, 6), "b.exr");
  const MergedRender m = mergeRenders({a, b});
  EXPECT_TRUE(m.warnings.empty());
  EXPECT_EQ(*m.image.attribute("paprsek.spp"), "8");
  EXPECT_EQ(*m.image.attribute("paprsek.sample_ranges"), "0:0+8");
  EXPECT_EQ(*m.image.attribute("paprsek.merged_from"), "2");
  const uint64_t rays = std::stoull(*a.image.attribute("paprsek.rays")) +
                        std::stoull(*b.image.attribute("paprsek.rays"));
  EXPECT_EQ(std::stoull(*m.image.attribute("paprsek.rays")), rays);
  const double secs = std::stod(*a.image.attribute("paprsek.seconds")) +
                      std::stod(*b.image.attribute("paprsek.seconds"));
  EXPECT_NEAR(std::stod(*m.image.attribute("paprsek.seconds")), secs, 1e-9);
  // The estimator settings survive; a merge of merges works and keeps the ranges apart.
  EXPECT_EQ(*m.image.attribute("paprsek.setting.direct"), "mis");
  const RenderFile c = renderFile(scene, small(0, 4, 9), "c.exr");
  const MergedRender mm = mergeRenders({{"m.exr", m.image}, c});
  EXPECT_EQ(*mm.image.attribute("paprsek.sample_ranges"), "0:0+8,9:0+4");
  EXPECT_EQ(*mm.image.attribute("paprsek.spp"), "12");
  EXPECT_EQ(*mm.image.attribute("paprsek.merged_from"), "3");
}

TEST(RenderMerge, DifferentLayerSetsMergeIntoTheLayersAllHaveWithAWarning) {
  const auto scene = cornell();
  const RenderFile a = renderFile(scene, small(0, 2), "a.exr", kOptionalLayers);
  const RenderFile b = renderFile(scene, small(2, 2), "b.exr", kLayerAovs);
  const RenderFile c = renderFile(scene, small(4, 2), "c.exr", 0);
  const MergedRender ab = mergeRenders({a, b});
  EXPECT_EQ(ab.image.layer("emitted"), nullptr);
  EXPECT_NE(ab.image.layer("albedo"), nullptr);
  ASSERT_EQ(ab.warnings.size(), 4u);  // the four parts
  EXPECT_NE(ab.warnings[0].find("not in every input"), std::string::npos) << ab.warnings[0];
  const MergedRender all = mergeRenders({a, b, c});
  EXPECT_EQ(all.image.layers.size(), 3u);  // mean, variance, spp
  EXPECT_EQ(all.warnings.size(), 6u);
  // The image is the same merge whatever the optional layers.
  const MergedRender plain = mergeRenders({renderFile(scene, small(0, 2), "a0.exr", 0),
                                           renderFile(scene, small(2, 2), "b0.exr", 0), c});
  EXPECT_TRUE(plain.warnings.empty());
  EXPECT_EQ(plain.image.layer("")->data, all.image.layer("")->data);
  EXPECT_EQ(plain.image.layer("variance")->data, all.image.layer("variance")->data);
}

TEST(RenderMerge, LayersEnabledPartWayAreLeftOutWithAWarning) {
  const auto scene = cornell();
  RenderFile a = renderFile(scene, small(0, 2), "a.exr", kOptionalLayers);
  const RenderFile b = renderFile(scene, small(2, 2), "b.exr", kOptionalLayers);
  a.image.attributes.emplace_back("paprsek.partial_layers", partialLayerNames(kLayerAovs));
  const MergedRender m = mergeRenders({a, b});
  EXPECT_EQ(m.image.layer("albedo"), nullptr);
  EXPECT_EQ(m.image.layer("normal"), nullptr);
  EXPECT_NE(m.image.layer("indirect"), nullptr);
  EXPECT_EQ(m.image.attribute("paprsek.partial_layers"), nullptr);
  ASSERT_EQ(m.warnings.size(), 2u);
  EXPECT_NE(m.warnings[0].find("fewer samples"), std::string::npos) << m.warnings[0];
}

std::string mergeError(const std::vector<RenderFile>& in) {
  try {
    mergeRenders(in);
  } catch (const MergeError& e) {
    return e.what();
  }
  return "";
}

TEST(RenderMerge, RefusesRendersThatShareSamples) {
  const auto scene = cornell();
  const RenderFile a = renderFile(scene, small(0, 4), "a.exr");
  const RenderFile b = renderFile(scene, small(2, 4), "b.exr");
  const std::string e = mergeError({a, b});
  EXPECT_NE(e.find("not independent"), std::string::npos) << e;
  EXPECT_NE(e.find("a.exr"), std::string::npos) << e;
  EXPECT_NE(e.find("b.exr"), std::string::npos) << e;
  EXPECT_NE(e.find("samples 2..5"), std::string::npos) << e;
}

TEST(RenderMerge, RefusesDifferentSettingsCamerasAndScenes) {
  const auto scene = cornell();
  const RenderFile a = renderFile(scene, small(0, 2), "a.exr");
  RenderSettings s = small(2, 2);
  s.direct = DirectTechnique::Bsdf;
  std::string e = mergeError({a, renderFile(scene, s, "bsdf.exr")});
  EXPECT_NE(e.find("different settings"), std::string::npos) << e;
  EXPECT_NE(e.find("paprsek.setting.direct"), std::string::npos) << e;
  EXPECT_NE(e.find("bsdf.exr"), std::string::npos) << e;

  s = small(2, 2);
  s.width = 40;
  e = mergeError({a, renderFile(scene, s, "narrow.exr")});
  EXPECT_NE(e.find("narrow.exr is 40 x 40"), std::string::npos) << e;

  SceneDesc d = loadSceneFile(std::string(PAPRSEK_SOURCE_DIR) + "/assets/scenes/cornell-box.json");
  d.materials[0].albedo *= 0.5f;
  e = mergeError({a, renderFile(Scene::build(d), small(2, 2), "grey.exr")});
  EXPECT_NE(e.find("different scenes"), std::string::npos) << e;
  EXPECT_NE(e.find("paprsek.scene_fingerprint"), std::string::npos) << e;

  RenderFile moved = renderFile(scene, small(2, 2), "moved.exr");
  for (auto& [k, v] : moved.image.attributes)
    if (k == "paprsek.camera.eye") v = "0 0 0";
  e = mergeError({a, moved});
  EXPECT_NE(e.find("different cameras"), std::string::npos) << e;

  RenderFile plain = a;
  plain.image.layers.erase(plain.image.layers.begin() + 1, plain.image.layers.end());
  e = mergeError({a, plain});
  EXPECT_NE(e.find("no spp layer"), std::string::npos) << e;
}

TEST(RenderMerge, SameContentFromAnotherPathMergesWithAWarning) {
  const auto scene = cornell();
  const RenderFile a = renderFile(scene, small(0, 2), "a.exr");
  RenderFile b = renderFile(scene, small(2, 2), "b.exr");
  for (auto& [k, v] : b.image.attributes)
    if (k == "paprsek.scene") v = "elsewhere/cornell-box.json";
  const MergedRender m = mergeRenders({a, b});
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("different scene paths"), std::string::npos);
}

TEST(SampleRanges, FormatParseNormalizeOverlap) {
  const std::vector<SampleRange> r = {{0, 4, 4}, {0, 0, 4}, {7, 0, 2}, {0, 9, 0}};
  const auto n = normalizeSampleRanges(r);
  ASSERT_EQ(n.size(), 2u);
  EXPECT_EQ(n[0], (SampleRange{0, 0, 8}));
  EXPECT_EQ(n[1], (SampleRange{7, 0, 2}));
  EXPECT_EQ(formatSampleRanges(n), "0:0+8,7:0+2");
  EXPECT_EQ(parseSampleRanges("0:0+8,7:0+2"), n);
  EXPECT_EQ(parseSampleRanges(""), std::vector<SampleRange>{});
  for (const char* bad : {"0:0", "0+1:2", "a:0+1", "0:0+1,", "0:-1+2", "0:0+1 "})
    EXPECT_FALSE(parseSampleRanges(bad)) << bad;
  EXPECT_FALSE(findOverlap({{0, 0, 4}}, {{0, 4, 4}}));
  EXPECT_FALSE(findOverlap({{0, 0, 4}}, {{1, 0, 4}}));
  EXPECT_TRUE(findOverlap({{0, 0, 4}}, {{0, 3, 1}}));
}

TEST(SampleRanges, MissingRangesNameTheGapsOfAnIncompleteSet) {
  const std::vector<SampleRange> all = {{0, 0, 64}};
  EXPECT_TRUE(missingSampleRanges(all, {{0, 0, 16}, {0, 16, 48}}).empty());
  // Job 1 of 4 missing, job 3 stopped half-way, another seed does not count.
  const auto gaps = missingSampleRanges(all, {{0, 0, 16}, {0, 32, 16}, {0, 48, 8}, {1, 16, 16}});
  EXPECT_EQ(formatSampleRanges(gaps), "0:16+16,0:56+8");
  EXPECT_EQ(formatSampleRanges(missingSampleRanges(all, {})), "0:0+64");
  // Samples beyond the expected ones are not "missing".
  EXPECT_TRUE(missingSampleRanges({{0, 8, 8}}, {{0, 0, 32}}).empty());
  EXPECT_EQ(formatSampleRanges(missingSampleRanges({{0, 8, 8}, {2, 0, 4}}, {{0, 4, 8}})),
            "0:12+4,2:0+4");
}

TEST(RenderMerge, AFailedWriteLeavesNoPartialFile) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("paprsek-merge-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto scene = cornell();
  const MergedRender m =
      mergeRenders({renderFile(scene, small(0, 1), "a"), renderFile(scene, small(1, 1), "b")});
  // The destination is a folder: the rename fails after the bytes were written.
  const fs::path target = dir / "out.exr";
  fs::create_directories(target);
  EXPECT_THROW(writeExr(target.string(), m.image), IoError);
  // A missing folder: nothing can be created.
  EXPECT_THROW(writeExr((dir / "missing" / "out.exr").string(), m.image), IoError);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "out.exr") << "left behind: " << e.path();
  }
  EXPECT_EQ(entries, 1);
  EXPECT_TRUE(fs::is_directory(target));
  // And a good write round-trips.
  const fs::path good = dir / "good.exr";
  writeExr(good.string(), m.image);
  EXPECT_EQ(*readExr(good.string()).attribute("paprsek.spp"), "2");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace paprsek
