// The snapshot writer: files appear with every layer and the metadata given, names never
// collide, a failure is reported naming the file, and queued snapshots survive the destructor.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/exr.h"
#include "viewer/snapshot_writer.h"

namespace paprsek::viewer {
namespace {

namespace fs = std::filesystem;

SnapshotJob makeJob(const std::string& stem) {
  SnapshotJob j;
  j.exrPath = stem + ".exr";
  j.pngPath = stem + ".png";
  j.film.width = 2;
  j.film.height = 2;
  j.film.mean = {vec3(1.f), vec3(2.f), vec3(3.f), vec3(4.f)};
  j.film.variance = j.film.mean;
  j.film.spp = {5, 5, 5, 5};
  for (auto& p : j.film.parts) p = j.film.mean;
  j.metadata = {{"paprsek.setting.direct", "bsdf"}, {"paprsek.spp", "5"}};
  j.pngWidth = 2;
  j.pngHeight = 2;
  j.pngRgb.assign(12, 128);
  return j;
}

std::string freshFolder(const char* name) {
  const fs::path dir = fs::path(PAPRSEK_TEST_OUTPUT) / name;
  fs::remove_all(dir);
  return dir.string();
}

TEST(SnapshotWriter, WritesEveryLayerAndTheMetadata) {
  const std::string dir = freshFolder("snapshots-a");
  SnapshotWriter w;
  const std::string stem = w.reserveStem(dir, "shot", {".exr", ".png"});
  w.enqueue(makeJob(stem));
  w.waitIdle();
  EXPECT_EQ(w.pending(), 0);
  const auto results = w.takeResults();
  ASSERT_EQ(results.size(), 1u);
  EXPECT_TRUE(results[0].ok) << results[0].error;
  ASSERT_TRUE(fs::exists(stem + ".png"));
  const ExrImage img = readExr(stem + ".exr");
  ASSERT_NE(img.attribute("paprsek.setting.direct"), nullptr);
  EXPECT_EQ(*img.attribute("paprsek.setting.direct"), "bsdf");
  for (const char* layer : {"", "variance", "spp", "direct_light", "direct_bsdf", "indirect"})
    EXPECT_NE(img.layer(layer), nullptr) << layer;
  EXPECT_TRUE(w.takeResults().empty()) << "results are handed out once";
}

TEST(SnapshotWriter, ReservedNamesNeverCollide) {
  const std::string dir = freshFolder("snapshots-b");
  fs::create_directories(dir);
  { std::ofstream(dir + "/shot.png") << "taken"; }
  SnapshotWriter w;
  const std::string a = w.reserveStem(dir, "shot", {".exr", ".png"});
  const std::string b = w.reserveStem(dir, "shot", {".exr", ".png"});
  EXPECT_EQ(a, (fs::path(dir) / "shot-2").string()) << "shot.png exists";
  EXPECT_EQ(b, (fs::path(dir) / "shot-3").string()) << "shot-2 is reserved";
}

TEST(SnapshotWriter, ReportsAFailureNamingTheFile) {
  const std::string dir = freshFolder("snapshots-c");
  fs::create_directories(dir);
  { std::ofstream(dir + "/not-a-folder") << "x"; }
  SnapshotWriter w;
  w.enqueue(makeJob(dir + "/not-a-folder/shot"));
  w.waitIdle();
  const auto results = w.takeResults();
  ASSERT_EQ(results.size(), 1u);
  EXPECT_FALSE(results[0].ok);
  EXPECT_NE(results[0].error.find("not-a-folder"), std::string::npos) << results[0].error;
}

TEST(SnapshotWriter, TheDestructorWritesWhatIsQueued) {
  const std::string dir = freshFolder("snapshots-d");
  {
    SnapshotWriter w;
    for (int i = 0; i < 3; ++i) w.enqueue(makeJob(dir + "/shot" + std::to_string(i)));
  }
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(fs::exists(dir + "/shot" + std::to_string(i) + ".exr"));
}

TEST(SnapshotWriter, StemNamesSceneTimeSettingsAndSpp) {
  RenderSettings s;
  s.direct = DirectTechnique::Light;
  std::tm tm{};
  tm.tm_year = 126;
  tm.tm_mon = 11;
  tm.tm_mday = 13;
  tm.tm_hour = 10;
  tm.tm_min = 15;
  tm.tm_sec = 2;
  tm.tm_isdst = -1;
  EXPECT_EQ(snapshotStem("cornell-box", s, 64, std::mktime(&tm)),
            "cornell-box_20261213-101502_light-balance-power-rr-albedo_independent_64spp");
  s.sampler = SamplerType::ZSobol;
  EXPECT_EQ(snapshotStem("cornell-box", s, 64, std::mktime(&tm)),
            "cornell-box_20261213-101502_light-balance-power-rr-albedo_zsobol_64spp");
  s.guiding = Guiding::SdTree;
  EXPECT_EQ(snapshotStem("cornell-box", s, 64, std::mktime(&tm)),
            "cornell-box_20261213-101502_light-balance-power-rr-albedo-sd-tree_zsobol_64spp");
  s.guideMix = GuideMix::Fixed;
  s.guideProbability = 0.25f;
  EXPECT_EQ(snapshotStem("cornell-box", s, 64, std::mktime(&tm)),
            "cornell-box_20261213-101502_light-balance-power-rr-albedo-sd-tree-fixed0.25_zsobol_64spp");
}

TEST(SnapshotWriter, AnAbJobWritesBothSidesAndTheSplitPng) {
  const std::string dir = freshFolder("snapshots-ab");
  SnapshotJob j = makeJob(dir + "/a");
  j.pngPath = dir + "/ab.png";
  j.exrPathB = dir + "/b.exr";
  j.filmB = j.film;
  j.filmB.mean[0] = vec3(9.f);
  j.metadataB = {{"paprsek.setting.direct", "light"}, {"paprsek.spp", "5"}};
  SnapshotWriter w;
  w.enqueue(std::move(j));
  w.waitIdle();
  const auto results = w.takeResults();
  ASSERT_EQ(results.size(), 1u);
  EXPECT_TRUE(results[0].ok) << results[0].error;
  EXPECT_EQ(results[0].exrPathB, dir + "/b.exr");
  EXPECT_TRUE(fs::exists(dir + "/ab.png"));
  const ExrImage a = readExr(dir + "/a.exr"), b = readExr(dir + "/b.exr");
  ASSERT_NE(b.attribute("paprsek.setting.direct"), nullptr);
  EXPECT_EQ(*b.attribute("paprsek.setting.direct"), "light");
  EXPECT_EQ(*a.attribute("paprsek.setting.direct"), "bsdf");
  ASSERT_NE(b.layer(""), nullptr);
  EXPECT_EQ(b.layer("")->data[0], 9.f);
}

TEST(SnapshotWriter, AbStemsNameTheSideAndItsSettings) {
  RenderSettings a, b;
  a.direct = DirectTechnique::Bsdf;
  b.direct = DirectTechnique::Light;
  std::tm tm{};
  tm.tm_year = 126;
  tm.tm_mon = 11;
  tm.tm_mday = 13;
  tm.tm_hour = 10;
  tm.tm_min = 15;
  tm.tm_sec = 2;
  tm.tm_isdst = -1;
  const AbStems st = abSnapshotStems("cornell-box", a, 16, b, 20, std::mktime(&tm));
  EXPECT_EQ(st.a, "cornell-box_20261213-101502_A_bsdf-balance-power-rr-albedo_independent_16spp");
  EXPECT_EQ(st.b, "cornell-box_20261213-101502_B_light-balance-power-rr-albedo_independent_20spp");
  EXPECT_EQ(st.split,
            "cornell-box_20261213-101502_AB_bsdf-balance-power-rr-albedo_independent_vs_"
            "light-balance-power-rr-albedo_independent");
}

}  // namespace
}  // namespace paprsek::viewer
