// Named image regions: loading, pixel bounds at any resolution, metrics inside a region.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "io/io_error.h"
#include "metrics/image_regions.h"

namespace paprsek {
namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(ImageRegions, LoadsAndMapsToPixels) {
  const std::string f = writeTemp("paprsek_regions_ok.json",
                                  R"({"regions": [{"name": "a", "box": [0.25, 0.5, 0.75, 1.0]}]})");
  const auto r = loadImageRegions(f);
  ASSERT_EQ(r.size(), 1u);
  int x0, y0, x1, y1;
  regionPixels(r[0], 8, 4, x0, y0, x1, y1);
  EXPECT_EQ(x0, 2);
  EXPECT_EQ(x1, 6);
  EXPECT_EQ(y0, 2);
  EXPECT_EQ(y1, 4);
  // A region thinner than a pixel still covers one.
  regionPixels(ImageRegion{"t", 0.5f, 0.5f, 0.5001f, 0.5001f}, 8, 4, x0, y0, x1, y1);
  EXPECT_EQ(x1 - x0, 1);
  EXPECT_EQ(y1 - y0, 1);
  std::filesystem::remove(f);
}

TEST(ImageRegions, MetricsCountOnlyTheRegion) {
  std::vector<vec3> img(16, vec3(1.f)), ref(16, vec3(1.f));
  img[5] = vec3(2.f);  // (1, 1): inside the left half
  const ImageRegion left{"left", 0.f, 0.f, 0.5f, 1.f}, right{"right", 0.5f, 0.f, 1.f, 1.f};
  const ErrorMetrics l = regionErrorMetrics(img, ref, 4, 4, left);
  const ErrorMetrics r = regionErrorMetrics(img, ref, 4, 4, right);
  EXPECT_EQ(l.pixels, 8u);
  EXPECT_NEAR(l.mse, 1.0 / 8, 1e-12);
  EXPECT_NEAR(l.relMse, 1.0 / 1.01 / 8, 1e-9);
  EXPECT_EQ(r.mse, 0.0);
}

TEST(ImageRegions, BadFilesNameTheProblem) {
  const auto expectError = [](const std::string& text, const std::string& what) {
    const std::string f = writeTemp("paprsek_regions_bad.json", text);
    try {
      loadImageRegions(f);
      ADD_FAILURE() << "no error for " << text;
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
    std::filesystem::remove(f);
  };
  expectError("{", "malformed JSON");
  expectError(R"({"zones": []})", "expected {\"regions\"");
  expectError(R"({"regions": [{"name": "a", "box": [0.5, 0, 0.25, 1]}]})", "regions[0].box");
  expectError(R"({"regions": [{"name": "a", "box": [0, 0, 1]}]})", "regions[0]");
}

TEST(ImageRegions, TheVeachRegionsFileIsValid) {
  const auto r =
      loadImageRegions(std::string(PAPRSEK_SOURCE_DIR) + "/assets/regions/veach-mis.json");
  EXPECT_EQ(r.size(), 16u);
}

}  // namespace
}  // namespace paprsek
