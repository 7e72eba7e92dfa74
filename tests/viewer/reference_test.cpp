// The reference and the error-versus-time log: a reference loads from EXR and is checked for
// size; the log restarts with each epoch, keeps time increasing, measures the convergence
// slope and the efficiency, and stays bounded in length.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "io/exr.h"
#include "io/io_error.h"
#include "viewer/presets/reference.h"

namespace paprsek::viewer {
namespace {

ErrorMetrics relMse(double v) {
  ErrorMetrics m;
  m.relMse = v;
  m.mse = v;
  return m;
}

TEST(Reference, LoadsTheMainLayerAndChecksSize) {
  const std::string dir = PAPRSEK_TEST_OUTPUT;
  std::filesystem::create_directories(dir);
  ExrImage img;
  img.width = 3;
  img.height = 2;
  ExrLayer l;
  for (int i = 0; i < 6; ++i) l.data.insert(l.data.end(), {float(i), 0.5f, 2.f});
  img.layers.push_back(l);
  const std::string path = dir + "/reference_test.exr";
  writeExr(path, img);
  RenderView current;
  current.width = 3;
  current.height = 2;
  current.sceneFingerprint = "0a";
  const ReferenceImage r = loadReference(path, current);
  ASSERT_EQ(r.mean.size(), 6u);
  EXPECT_EQ(r.mean[4], vec3(4.f, 0.5f, 2.f));
  EXPECT_EQ(referenceMismatch(r, 3, 2), "");
  EXPECT_EQ(referenceMismatch(r, 4, 2), path + " is 3x2, the render is 4x2");
  EXPECT_THROW(loadReference(dir + "/missing.exr", current), IoError);
  // No paprsek metadata: it shows the view it was loaded in.
  EXPECT_FALSE(r.viewFromHeader);
  EXPECT_EQ(referenceDifference(r, current), "");
  RenderView moved = current;
  moved.eye.z += 0.5;
  EXPECT_EQ(referenceDifference(r, moved).rfind("the render has a different camera.eye (", 0), 0u)
      << referenceDifference(r, moved);
}

TEST(Reference, TakesItsViewFromThePaprsekHeader) {
  const std::string dir = PAPRSEK_TEST_OUTPUT;
  std::filesystem::create_directories(dir);
  ExrImage img;
  img.width = 2;
  img.height = 1;
  img.layers.push_back(ExrLayer{});
  img.layers[0].data.assign(6, 1.f);
  img.attributes = {{"paprsek.camera.eye", "0 0 5"},      {"paprsek.camera.look_at", "0 0 0"},
                    {"paprsek.camera.up", "0 1 0"},       {"paprsek.camera.vfov", "40"},
                    {"paprsek.camera.resolution", "2 1"}, {"paprsek.scene_fingerprint", "0b"}};
  const std::string path = dir + "/reference_header_test.exr";
  writeExr(path, img);
  RenderView current;  // the viewer's view: ignored, the header says what the reference shows
  current.width = 2;
  current.height = 1;
  const ReferenceImage r = loadReference(path, current);
  EXPECT_TRUE(r.viewFromHeader);
  EXPECT_EQ(r.view.eye, dvec3(0, 0, 5));
  RenderView same = r.view;
  EXPECT_EQ(referenceDifference(r, same), "");
  same.sceneFingerprint = "0c";
  EXPECT_EQ(referenceDifference(r, same),
            "the render has a different scene (fingerprint 0c against the reference's 0b)");
  // Camera metadata that does not parse: an error naming the file and the attribute.
  img.attributes[3].second = "wide";
  writeExr(path, img);
  try {
    loadReference(path, current);
    ADD_FAILURE() << "a bad paprsek.camera.vfov loaded";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": paprsek.camera.vfov = 'wide' is not a field of view in (0, 180) degrees");
  }
}

TEST(ConvergenceLog, RestartsWithEachEpochAndKeepsTimeIncreasing) {
  ConvergenceLog log;
  log.add(1, 1.0, 1, relMse(0.5));
  log.add(1, 1.0, 1, relMse(0.5));  // the same film again
  log.add(1, 0.5, 1, relMse(0.4));  // time went backwards
  log.add(1, 2.0, 2, relMse(NAN));  // no metric
  log.add(1, 3.0, 2, relMse(0.0));  // log scale: must be positive
  EXPECT_EQ(log.points().size(), 1u);
  log.add(2, 0.1, 1, relMse(0.9));
  ASSERT_EQ(log.points().size(), 1u);
  EXPECT_EQ(log.epoch(), 2u);
  EXPECT_EQ(log.points()[0].seconds, 0.1);
}

TEST(ConvergenceLog, SlopeAndEfficiency) {
  ConvergenceLog log;
  for (int i = 1; i <= 20; ++i) log.add(1, 0.5 * i, i, relMse(0.3 / (0.5 * i)));
  EXPECT_NEAR(log.slope(), -1.0, 1e-9);
  EXPECT_NEAR(log.efficiency(), 1.0 / 0.3, 1e-9);
  ConvergenceLog few;
  few.add(1, 1.0, 1, relMse(1.0));
  EXPECT_TRUE(std::isnan(few.slope()));
  EXPECT_EQ(ConvergenceLog().efficiency(), 0.0);
}

TEST(ConvergenceLog, ThinsOutButKeepsTheLatest) {
  ConvergenceLog log;
  const int n = int(ConvergenceLog::kMaxPoints) * 3;
  for (int i = 1; i <= n; ++i) log.add(1, double(i), i, relMse(1.0 / i));
  EXPECT_LE(log.points().size(), ConvergenceLog::kMaxPoints);
  EXPECT_GT(log.points().size(), ConvergenceLog::kMaxPoints / 4);
  EXPECT_EQ(log.points().back().seconds, double(n));
  EXPECT_EQ(log.points().front().seconds, 1.0);
}

}  // namespace
}  // namespace paprsek::viewer
