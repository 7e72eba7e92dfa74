// Helpers of the viewer tests that run the paprsek binary under Xvfb (Mesa's software OpenGL):
// the run with its log, fresh output folders, and PNG reading.
#pragma once

#include <gtest/gtest.h>
#include <stb_image.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace paprsek::test {

namespace fs = std::filesystem;

inline bool onPath(const std::string& program) {
  return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0;
}

inline std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct ViewerRun {
  int exitCode = -1;
  std::string log, errors;
};

/// Runs `inner` (a shell command line) under xvfb-run, with the log and stderr captured in
/// `dir`. -a picks a free display, searching from -n: tests that ctest runs in parallel start
/// their search at different numbers. The presets' reference cache is `dir`/cache (never the
/// user's) unless `inner` sets PAPRSEK_CACHE itself.
inline ViewerRun underXvfb(const fs::path& dir, const std::string& inner) {
  const std::string env =
      "PAPRSEK_CACHE=" + (dir / "cache").string() + "; export PAPRSEK_CACHE; ";
  const std::string cmd = "xvfb-run -a -n " + std::to_string(100 + ::getpid() % 800) +
                          " -s '-screen 0 1024x700x24' sh -c '" + env + inner + "' > " +
                          (dir / "log.txt").string() + " 2> " + (dir / "stderr.txt").string();
  ViewerRun r;
  const int status = std::system(cmd.c_str());
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.log = readText(dir / "log.txt");
  r.errors = readText(dir / "stderr.txt");
  return r;
}

inline fs::path freshDir(const fs::path& root, const char* name) {
  const fs::path dir = root / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct Png {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
};
inline Png readPng(const fs::path& p) {
  Png out;
  int n = 0;
  unsigned char* data = stbi_load(p.c_str(), &out.w, &out.h, &n, 3);
  if (data) out.rgb.assign(data, data + size_t(out.w) * out.h * 3);
  stbi_image_free(data);
  return out;
}

/// scripts/install-deps.sh installs Xvfb, so in CI (CI=true) a missing one is a failure of the
/// set-up, not a reason to skip.
inline bool inCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

}  // namespace paprsek::test

#define PAPRSEK_REQUIRE_XVFB()                                                               \
  if (!(paprsek::test::onPath("xvfb-run") && paprsek::test::onPath("Xvfb"))) {                \
    if (paprsek::test::inCi())                                                                \
      FAIL() << "Xvfb is not installed (CI=true: scripts/install-deps.sh installs it)";       \
    GTEST_SKIP() << "Xvfb is not installed (apt-get install xvfb xauth libgl1-mesa-dri, or "  \
                    "scripts/install-deps.sh): the viewer test needs a virtual display";       \
  }
