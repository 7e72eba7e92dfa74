// Replays every fuzz seed and every input that once crashed or hung a fuzz target (tests/fuzz/
// regressions/<target>/) through the same entry points, in every build: a regression shows as
// a crash, a sanitizer report, an abort of the scene target's finiteness check or a failed
// expectation here even where libFuzzer is not available. Each kept regression input is
// replayed by name by a test of its own (deleting or emptying it fails that test), the hang
// under a time limit of its own; the seeds must be read without error, and their folders must
// hold at least the seeds kept today.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "fuzz_targets.h"

namespace paprsek {
namespace {

namespace fs = std::filesystem;
using fuzz::Outcome;
using Entry = Outcome (*)(const uint8_t*, size_t);

const std::string kSource = PAPRSEK_SOURCE_DIR;
const std::string kFuzz = kSource + "/tests/fuzz";

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

Outcome run(Entry entry, const std::string& bytes) {
  return entry(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

/// Runs every regular file of the folders whose name ends in `extension` through `entry`,
/// expecting `expected` of each (if given; the entry's own checks apply either way); returns
/// how many there were.
int replay(Entry entry, const std::vector<std::string>& folders, const std::string& extension,
           std::optional<Outcome> expected) {
  int count = 0;
  for (const std::string& folder : folders) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(folder, ec)) {
      if (!e.is_regular_file() || e.path().extension() != extension) continue;
      SCOPED_TRACE(e.path().string());
      const Outcome o = run(entry, readBytes(e.path()));
      if (expected) {
        EXPECT_EQ(o, *expected) << (*expected == Outcome::Accepted
                                        ? "a seed must be read without error"
                                        : "this input must be refused");
      }
      ++count;
    }
    EXPECT_FALSE(ec) << folder << ": " << ec.message();
  }
  return count;
}

/// The kept regression input `target/name`: present, not empty, and refused by `entry` with
/// the loader's own error.
void expectRefused(Entry entry, const std::string& relative) {
  const fs::path path = kFuzz + "/regressions/" + relative;
  ASSERT_TRUE(fs::is_regular_file(path)) << path << " is missing";
  const std::string bytes = readBytes(path);
  ASSERT_FALSE(bytes.empty()) << path << " is empty";
  EXPECT_EQ(run(entry, bytes), Outcome::Rejected) << path;
}

// Every file in the regressions folders has its test below (a new one must get one).
TEST(FuzzRegression, EveryKeptInputHasANamedTest) {
  const std::set<std::string> named = {
      "exr/chlist-shorter-than-its-size.exr",
      "exr/string-attribute-claims-1.7GB.exr",
      "hdr/rle-run-of-length-zero-hangs-stb.hdr",
  };
  std::set<std::string> kept;
  for (const auto& e : fs::recursive_directory_iterator(kFuzz + "/regressions")) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name != ".keep" && name != "README.md")
      kept.insert(fs::relative(e.path(), kFuzz + "/regressions").generic_string());
  }
  EXPECT_EQ(kept, named);
}

// OpenEXR 3.1 read a channel list by its structure rather than its declared size.
TEST(FuzzRegression, ExrChannelListShorterThanItsSize) {
  expectRefused(fuzz::exrFile, "exr/chlist-shorter-than-its-size.exr");
}

// OpenEXR 3.1 allocated a header attribute of whatever size the file claimed (1.7 GB here).
TEST(FuzzRegression, ExrStringAttributeClaims1_7GB) {
  expectRefused(fuzz::exrFile, "exr/string-attribute-claims-1.7GB.exr");
}

// Debian's stb_image looped forever on a zero run length; paprsek's own decoder must refuse
// the file, and promptly: the input runs in a child process that is killed if it has not
// finished in 60 s (a tiny file decodes in milliseconds, even under the sanitizers), so a hang
// fails this test instead of stalling the suite until CTest's timeout.
TEST(FuzzRegression, HdrZeroRunLengthHangedStbUnderATimeLimit) {
  const fs::path path = kFuzz + "/regressions/hdr/rle-run-of-length-zero-hangs-stb.hdr";
  ASSERT_TRUE(fs::is_regular_file(path)) << path << " is missing";
  const std::string bytes = readBytes(path);
  ASSERT_FALSE(bytes.empty());
  const pid_t child = ::fork();
  ASSERT_GE(child, 0) << "fork failed";
  if (child == 0) {
    const Outcome o = run(fuzz::hdrFile, bytes);
    ::_exit(o == Outcome::Rejected ? 0 : 3);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int status = 0;
  pid_t done = 0;
  while ((done = ::waitpid(child, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  if (done == 0) {
    ::kill(child, SIGKILL);
    ::waitpid(child, &status, 0);
    FAIL() << path << " did not finish within 60 s: the decoder hangs";
  }
  ASSERT_EQ(done, child);
  ASSERT_TRUE(WIFEXITED(status)) << "the decoder crashed (signal "
                                 << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << ")";
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the file was not refused";
}

// The seeds: valid inputs of each target, read without error. The counts are the files kept
// today: deleting one fails.
TEST(FuzzRegression, SceneSeeds) {
  EXPECT_GE(replay(fuzz::sceneJson, {kFuzz + "/seeds/scene"}, ".json", Outcome::Accepted), 4);
  // The scenes of assets/ and tests/data/ are seeds too, but some name meshes and images
  // beside them, which the target looks for in its own folder: those are refused there, so
  // only the target's own checks (no crash, finite radiance) apply to them.
  EXPECT_GE(replay(fuzz::sceneJson, {kSource + "/assets/scenes", kSource + "/tests/data/scenes"},
                   ".json", std::nullopt),
            7);
}

TEST(FuzzRegression, ObjSeeds) {
  EXPECT_GE(replay(fuzz::objFile, {kSource + "/tests/data/meshes", kFuzz + "/seeds/obj"}, ".obj",
                   Outcome::Accepted),
            3);
}

TEST(FuzzRegression, ExrSeeds) {
  EXPECT_GE(replay(fuzz::exrFile, {kFuzz + "/seeds/exr", kSource + "/assets/envmaps"}, ".exr",
                   Outcome::Accepted),
            9);
}

TEST(FuzzRegression, HdrSeeds) {
  EXPECT_GE(replay(fuzz::hdrFile, {kFuzz + "/seeds/hdr"}, ".hdr", Outcome::Accepted), 2);
}

TEST(FuzzRegression, GltfSeeds) {
  EXPECT_GE(replay(fuzz::gltfFile, {kFuzz + "/seeds/gltf"}, ".gltf", Outcome::Accepted) +
                replay(fuzz::gltfFile, {kFuzz + "/seeds/gltf"}, ".glb", Outcome::Accepted),
            5);
}

// Empty and truncated inputs are refused with the loaders' own errors, by every target.
TEST(FuzzRegression, EmptyAndTinyInputsAreRefused) {
  const uint8_t bytes[] = {'{', '}', 0, 0xff, 'v', ' ', '1', '\n'};
  for (size_t n = 0; n <= sizeof bytes; ++n) {
    SCOPED_TRACE(n);
    EXPECT_EQ(fuzz::sceneJson(bytes, n), Outcome::Rejected);
    EXPECT_EQ(fuzz::objFile(bytes, n), Outcome::Rejected);
    EXPECT_EQ(fuzz::exrFile(bytes, n), Outcome::Rejected);
    EXPECT_EQ(fuzz::hdrFile(bytes, n), Outcome::Rejected);
    EXPECT_EQ(fuzz::gltfFile(bytes, n), Outcome::Rejected);
  }
}

}  // namespace
}  // namespace paprsek
