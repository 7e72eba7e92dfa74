// The reference and the error-versus-time log: a reference loads from EXR and is checked for
// size; the log restarts with each epoch, keeps time increasing, measures the convergence
// slope and the efficiency, and stays bounded in length.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "io/exr.h"
#include "io/io_error.h"
#include "viewer/reference.h"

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
  const ReferenceImage r = loadReference(path);
  ASSERT_EQ(r.mean.size(), 6u);
  EXPECT_EQ(r.mean[4], vec3(4.f, 0.5f, 2.f));
  EXPECT_EQ(referenceMismatch(r, 3, 2), "");
  EXPECT_EQ(referenceMismatch(r, 4, 2), path + " is 3x2, the render is 4x2");
  EXPECT_THROW(loadReference(dir + "/missing.exr"), IoError);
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
