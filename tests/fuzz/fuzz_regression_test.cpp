// Replays every fuzz seed and every input that once crashed a fuzz target (tests/fuzz/
// regressions/<target>/) through the same entry points, in every build: a regression shows as
// a crash or a sanitizer report here even where libFuzzer is not available.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_targets.h"

namespace paprsek {
namespace {

namespace fs = std::filesystem;
using Entry = void (*)(const uint8_t*, size_t);

/// Runs every regular file of the folders through `entry`; returns how many there were.
int replay(Entry entry, const std::vector<std::string>& folders) {
  int count = 0;
  for (const std::string& folder : folders) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(folder, ec)) {
      if (!e.is_regular_file()) continue;
      SCOPED_TRACE(e.path().string());
      std::ifstream in(e.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
      entry(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
      ++count;
    }
  }
  return count;
}

const std::string kSource = PAPRSEK_SOURCE_DIR;
const std::string kFuzz = kSource + "/tests/fuzz";

TEST(FuzzRegression, SceneJson) {
  EXPECT_GE(replay(fuzz::sceneJson, {kSource + "/assets/scenes", kSource + "/tests/data/scenes",
                                     kFuzz + "/seeds/scene", kFuzz + "/regressions/scene"}),
            3);
}

TEST(FuzzRegression, ObjFile) {
  EXPECT_GE(replay(fuzz::objFile, {kSource + "/tests/data/meshes", kFuzz + "/seeds/obj",
                                   kFuzz + "/regressions/obj"}),
            2);
}

TEST(FuzzRegression, ExrFile) {
  EXPECT_GE(replay(fuzz::exrFile, {kFuzz + "/seeds/exr", kFuzz + "/regressions/exr"}), 2);
}

TEST(FuzzRegression, HdrFile) {
  EXPECT_GE(replay(fuzz::hdrFile, {kFuzz + "/seeds/hdr", kFuzz + "/regressions/hdr"}), 2);
}

TEST(FuzzRegression, EmptyAndTinyInputs) {
  const uint8_t bytes[] = {'{', '}', 0, 0xff, 'v', ' ', '1', '\n'};
  for (size_t n = 0; n <= sizeof bytes; ++n) {
    fuzz::sceneJson(bytes, n);
    fuzz::objFile(bytes, n);
    fuzz::exrFile(bytes, n);
    fuzz::hdrFile(bytes, n);
  }
  SUCCEED();
}

}  // namespace
}  // namespace paprsek
