// `paprsek render` end to end at the limits: missing, read-only or full output folders, an
// output path that is a folder, absurd resolutions, allocation failure and an enormous mesh.
// Each must end with a clear message and exit code, no crash, no partial file, and a finished
// render is never lost. The binary runs in a child process; where a test needs a full or
// read-only file system it mounts a small tmpfs in a private mount namespace (root only; the
// test is skipped elsewhere).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "io/exr.h"
#include "metrics/error_metrics.h"
#include "metrics/reference_noise.h"
#include "snapshot/snapshot.h"
#include "temp_dir.h"

namespace paprsek {
namespace {

struct RunResult {
  int exitCode = -1;  ///< -1: killed by a signal (a crash)
  std::string err;    ///< stderr
};

constexpr int kSkip = 77;  // from `before`: the set-up is not possible here

/// Runs `paprsek args...` in a child. `before` runs in the child first (rlimits, mounts...) and
/// may return kSkip; `after` runs in the same child once paprsek has exited (so it sees the
/// child's mounts) and returns 0 if its checks pass.
RunResult runPaprsek(const test::TempDir& dir, const std::vector<std::string>& args,
                     const std::function<int()>& before = {},
                     const std::function<int()>& after = {}) {
  const std::string errFile = dir.file("stderr.txt"), codeFile = dir.file("code.txt");
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (before) {
      const int r = before();
      if (r != 0) ::_exit(r);
    }
    const pid_t inner = ::fork();
    if (inner == 0) {
      const int fd = ::open(errFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, STDERR_FILENO);
      std::vector<char*> argv = {const_cast<char*>(PAPRSEK_BINARY)};
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(PAPRSEK_BINARY, argv.data());
      ::_exit(126);
    }
    int status = 0;
    ::waitpid(inner, &status, 0);
    std::ofstream(codeFile) << (WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    ::_exit(after ? after() : 0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  RunResult run;
  const int childCode = WIFEXITED(status) ? WEXITSTATUS(status) : 99;
  if (childCode == kSkip) {
    run.exitCode = kSkip;
    return run;
  }
  EXPECT_EQ(childCode, 0) << "the checks after the run failed";
  std::ifstream(codeFile) >> run.exitCode;
  run.err = test::readAll(errFile);
  return run;
}

/// A small, quick render of the embedded Cornell box.
std::vector<std::string> quickRender(const std::string& out, int size = 8) {
  return {"render",
          "--spp",
          "2",
          "--width",
          std::to_string(size),
          "--height",
          std::to_string(size),
          "--threads",
          "2",
          "--quiet",
          "-o",
          out};
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// In a private mount namespace (undone when the child exits), mounts a tmpfs of `bytes` at
/// `path`, optionally read-only after writing `existing` into it.
int mountTmpfs(const std::string& path, size_t bytes, const std::string& existing = "",
               bool readOnly = false) {
  if (::unshare(CLONE_NEWNS) != 0) return kSkip;
  if (::mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) return kSkip;
  const std::string opts = "size=" + std::to_string(bytes);
  if (::mount("tmpfs", path.c_str(), "tmpfs", 0, opts.c_str()) != 0) return kSkip;
  if (!existing.empty()) std::ofstream(path + "/" + existing) << "an earlier render";
  if (readOnly && ::mount("tmpfs", path.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, opts.c_str()))
    return kSkip;
  return 0;
}

/// Files in `path` whose name marks an unfinished atomic write.
bool hasTemporaryFiles(const std::string& path) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(path, ec))
    if (contains(e.path().filename().string(), ".tmp.")) return true;
  return false;
}

TEST(CliLimits, TheBinaryRuns) {
  test::TempDir dir;
  const RunResult r = runPaprsek(dir, quickRender(dir.file("ok.exr")));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readExr(dir.file("ok.exr")).width, 8);
  EXPECT_TRUE(std::filesystem::exists(dir.file("ok.png")));
  EXPECT_FALSE(hasTemporaryFiles(dir.path().string()));
}

TEST(CliLimits, MissingOutputFolderIsRefusedBeforeRendering) {
  test::TempDir dir;
  const RunResult r = runPaprsek(dir, quickRender(dir.file("missing/sub/out.exr")));
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "does not exist")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("missing")));
  EXPECT_FALSE(contains(r.err, "spp")) << "it rendered: " << r.err;
}

TEST(CliLimits, ReadOnlyOutputFolderIsRefusedAndTheOldFileKept) {
  test::TempDir dir;
  const std::string ro = dir.file("ro");
  std::filesystem::create_directory(ro);
  // Root ignores permission bits: a read-only file system refuses root too.
  const bool root = ::geteuid() == 0;
  if (!root) {
    std::ofstream(ro + "/out.exr") << "an earlier render";
    ::chmod(ro.c_str(), 0555);
  }
  const RunResult r = runPaprsek(
      dir, quickRender(ro + "/out.exr"),
      [&] { return root ? mountTmpfs(ro, 1 << 20, "out.exr", /*readOnly=*/true) : 0; },
      [&] {
        const bool kept = test::readAll(ro + "/out.exr") == "an earlier render";
        return kept && !hasTemporaryFiles(ro) && !std::filesystem::exists(ro + "/out.png") ? 0 : 1;
      });
  if (r.exitCode == kSkip) GTEST_SKIP() << "cannot mount a read-only tmpfs here";
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "not writable")) << r.err;
}

TEST(CliLimits, OutputPathThatIsAFolderIsRefused) {
  test::TempDir dir;
  std::filesystem::create_directory(dir.file("taken.exr"));
  RunResult r = runPaprsek(dir, quickRender(dir.file("taken.exr")));
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "is a folder")) << r.err;
  std::filesystem::create_directory(dir.file("pic.png"));
  r = runPaprsek(dir, quickRender(dir.file("pic.exr")));
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("pic.exr")));
}

TEST(CliLimits, FullDiskAtTheEndSavesTheRenderInTheTemporaryFolder) {
  // The output folder passes the checks before rendering but has room for 32 KB only; the
  // 64 x 64 EXR (noise compresses badly) does not fit. The finished render must land in
  // $TMPDIR instead, and the full folder must hold no partial file.
  test::TempDir dir;
  const std::string full = dir.file("full"), fallback = dir.file("fallback");
  std::filesystem::create_directory(full);
  std::filesystem::create_directory(fallback);
  const RunResult r = runPaprsek(
      dir, quickRender(full + "/out.exr", 64),
      [&] {
        ::setenv("TMPDIR", fallback.c_str(), 1);
        return ::geteuid() == 0 ? mountTmpfs(full, 32 << 10) : kSkip;
      },
      [&] {
        return !std::filesystem::exists(full + "/out.exr") && !hasTemporaryFiles(full) ? 0 : 1;
      });
  if (r.exitCode == kSkip) GTEST_SKIP() << "needs root to mount a small tmpfs";
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "No space left on device")) << r.err;
  EXPECT_TRUE(contains(r.err, "the render was saved to " + fallback + "/cornell-box-")) << r.err;
  int saved = 0;
  for (const auto& e : std::filesystem::directory_iterator(fallback)) {
    const ExrImage img = readExr(e.path().string());
    EXPECT_EQ(img.width, 64);
    ASSERT_NE(img.attribute("paprsek.spp"), nullptr);
    EXPECT_EQ(*img.attribute("paprsek.spp"), "2");
    ++saved;
  }
  EXPECT_EQ(saved, 1);
}

TEST(CliOutput, LayersAreWrittenExactlyAsAskedFor) {
  test::TempDir dir;
  const std::vector<std::string> base = {"", "variance", "spp"};
  const std::vector<std::string> parts = {"emitted", "direct_light", "direct_bsdf", "indirect"};
  const std::vector<std::string> aovs = {"albedo", "normal"};
  const auto concat = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"", base},
      {"none", base},
      {"parts", concat(base, parts)},
      {"aovs", concat(base, aovs)},
      {"aovs,parts", concat(concat(base, parts), aovs)},
      {"all", concat(concat(base, parts), aovs)}};
  for (const auto& [flag, want] : cases) {
    std::vector<std::string> args = quickRender(dir.file("l.exr"));
    if (!flag.empty()) args.insert(args.end(), {"--layers", flag});
    const RunResult r = runPaprsek(dir, args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const ExrImage img = readExr(dir.file("l.exr"));
    std::vector<std::string> got;
    for (const ExrLayer& l : img.layers) got.push_back(l.name);
    std::sort(got.begin(), got.end());
    std::vector<std::string> sorted = want;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(got, sorted) << "--layers " << flag;
  }
  std::vector<std::string> bad = quickRender(dir.file("b.exr"));
  bad.insert(bad.end(), {"--layers", "parts,beauty"});
  RunResult r = runPaprsek(dir, bad);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(contains(r.err, "--layers: 'beauty' is not a layer set")) << r.err;
  bad = quickRender(dir.file("b.exr"));
  bad.insert(bad.end(), {"--exr-compression", "b44"});
  r = runPaprsek(dir, bad);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(contains(r.err, "--exr-compression: 'b44'")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("b.exr")));
}

// The commands weigh the light tree's nodes by the BSDF's lobe unless told otherwise (the
// library's RenderSettings{} keeps the cosine), and the EXR says which.
TEST(CliOutput, TreeImportanceDefaultsToTheBsdfAndIsRecorded) {
  test::TempDir dir;
  for (const std::string flag : {"", "cosine", "bsdf"}) {
    std::vector<std::string> args = quickRender(dir.file("t.exr"));
    if (!flag.empty()) args.insert(args.end(), {"--tree-importance", flag});
    const RunResult r = runPaprsek(dir, args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const ExrImage img = readExr(dir.file("t.exr"));
    const std::string* v = img.attribute("paprsek.setting.tree-importance");
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(*v, flag.empty() ? "bsdf" : flag);
  }
}

TEST(CliLimits, AbsurdResolutionsAreRefusedBeforeAllocating) {
  test::TempDir dir;
  std::vector<std::string> args = quickRender(dir.file("big.exr"));
  args[4] = "100000";  // --width beyond the 16384 limit
  RunResult r = runPaprsek(dir, args);
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "--width")) << r.err;
  EXPECT_TRUE(contains(r.err, "out of range")) << r.err;
  // Within the limit per side, but 16384^2 pixels with every layer need about 50 GiB: more
  // than a 24 GiB machine has (more than any machine the tests run on with --layers all).
  const double ram = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGE_SIZE));
  if (ram < 48e9) {
    args[4] = args[6] = "16384";
    args.push_back("--layers");
    args.push_back("all");
    r = runPaprsek(dir, args);
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "16384 x 16384 render needs about")) << r.err;
    EXPECT_TRUE(contains(r.err, "GiB of memory (188 bytes per pixel")) << r.err;
    EXPECT_TRUE(contains(r.err, "drop --layers")) << r.err;
  } else {
    GTEST_SKIP() << "this machine has the memory for a 16384 x 16384 film with every layer";
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("big.exr")));
}

#ifndef PAPRSEK_SANITIZED  // sanitizers reserve terabytes of address space: no RLIMIT_AS there
/// Limits the child's address space (and glibc's per-thread arenas, which reserve 64 MB each).
int limitMemory(size_t bytes) {
  ::setenv("MALLOC_ARENA_MAX", "2", 1);
  const rlimit lim{bytes, bytes};
  return ::setrlimit(RLIMIT_AS, &lim) == 0 ? 0 : kSkip;
}

TEST(CliLimits, AllocationFailureIsReportedNotACrash) {
  // An 8192 x 8192 film needs about 3.8 GB; the process may have 2 GB.
  test::TempDir dir;
  std::vector<std::string> args = quickRender(dir.file("oom.exr"));
  args[4] = args[6] = "8192";
  const RunResult r = runPaprsek(dir, args, [] { return limitMemory(size_t(2) << 30); });
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "out of memory")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("oom.exr")));
}

TEST(CliLimits, EnormousMeshIsReportedNotACrash) {
  // 800k triangles in an OBJ under a 320 MB address-space limit.
  test::TempDir dir;
  {
    std::ofstream obj(dir.file("big.obj"));
    const int n = 633;  // (n+1)^2 vertices, 2 n^2 triangles
    for (int y = 0; y <= n; ++y)
      for (int x = 0; x <= n; ++x) obj << "v " << x << ' ' << y << " 0\n";
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const int a = y * (n + 1) + x + 1, b = a + 1, c = a + n + 1, d = c + 1;
        obj << "f " << a << ' ' << b << ' ' << d << "\nf " << a << ' ' << d << ' ' << c << '\n';
      }
  }
  std::ofstream(dir.file("big.json")) << R"({
    "camera": {"eye": [300, 300, 900], "look_at": [300, 300, 0], "vfov": 40, "width": 8,
               "height": 8},
    "background": [1, 1, 1],
    "materials": [{"name": "m", "type": "lambert", "albedo": [0.5, 0.5, 0.5]}],
    "shapes": [{"type": "obj", "material": "m", "file": "big.obj"}]})";
  std::vector<std::string> args = quickRender(dir.file("mesh.exr"));
  args.insert(args.begin() + 1, dir.file("big.json"));
  const RunResult r = runPaprsek(dir, args, [] { return limitMemory(size_t(320) << 20); });
  EXPECT_TRUE(r.exitCode == 1) << r.err;
  EXPECT_TRUE(contains(r.err, "out of memory")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("mesh.exr")));
  // Without the limit the same scene renders.
  const RunResult ok = runPaprsek(dir, args);
  EXPECT_EQ(ok.exitCode, 0) << ok.err;
}
#endif

// --target-relmse: a render stops once the relMSE estimated from its own variance reaches the
// target, and its relMSE against an independent reference is then near the target too. The
// stopping point depends only on the seed (spp targets raised with continueTo, bit-identical
// whatever the thread count), so the check cannot flake; the bound leaves room for the
// estimate's own noise and the reference's.
TEST(CliTarget, RenderStopsAtTheTargetErrorAgainstAReference) {
  const test::TempDir dir;
  const std::string ref = dir.file("ref.exr"), img = dir.file("img.exr");
  const std::vector<std::string> common = {
      "--width", "32", "--height", "32", "--sampler", "independent", "--threads", "2", "--quiet"};
  std::vector<std::string> refArgs = {"reference", "--spp", "2048", "--seed", "1", "-o", ref};
  refArgs.insert(refArgs.end(), common.begin(), common.end());
  ASSERT_EQ(runPaprsek(dir, refArgs).exitCode, 0);
  const double target = 0.02;
  std::vector<std::string> args = {"render", "--target-relmse", "0.02", "--seed", "2", "-o", img};
  args.insert(args.end(), common.begin(), common.end());
  const RunResult run = runPaprsek(dir, args);
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_TRUE(contains(run.err, "reached the target 0.02")) << run.err;
  ASSERT_TRUE(std::filesystem::exists(dir.file("img.png")));
  const ExrImage exr = readExr(img);
  ASSERT_NE(exr.attribute("paprsek.estimated_relmse"), nullptr);
  const double estimated = std::stod(*exr.attribute("paprsek.estimated_relmse"));
  const int spp = std::stoi(*exr.attribute("paprsek.spp"));
  EXPECT_LE(estimated, target);
  EXPECT_GE(spp, 16);
  EXPECT_LT(spp, 2048) << "a target this loose is reached long before the reference's spp";
  const FilmSnapshot a = exrToSnapshot(exr), r = exrToSnapshot(readExr(ref));
  const double measured = computeErrorMetrics(a.mean, r.mean).relMse;
  const double refNoise = referenceNoiseRelMse(r).value_or(0.0);
  EXPECT_LT(measured, 1.5 * target + refNoise) << "estimated " << estimated << " at " << spp;
  // It stopped near the target, not far past it: half the spp would have missed it.
  EXPECT_GT(measured, 0.25 * target) << "estimated " << estimated << " at " << spp;
}

TEST(CliTarget, BadTargetsAreRefused) {
  const test::TempDir dir;
  for (const char* bad : {"0", "-1", "abc", "inf"}) {
    const RunResult run =
        runPaprsek(dir, {"render", "--target-relmse", bad, "-o", dir.file("x.exr")});
    EXPECT_NE(run.exitCode, 0) << bad;
    EXPECT_TRUE(contains(run.err, "--target-relmse")) << bad << ": " << run.err;
  }
  const RunResult jobs = runPaprsek(dir, {"reference", "--spp", "8", "--jobs", "2",
                                          "--target-relmse", "0.1", "-o", dir.file("r.exr")});
  EXPECT_NE(jobs.exitCode, 0);
  EXPECT_TRUE(contains(jobs.err, "--target-relmse needs one job")) << jobs.err;
}

// The viewer's options are checked before a window opens (so without a display too).
TEST(CliView, BadWorkerNiceIsRefused) {
  const test::TempDir dir;
  for (const char* bad : {"-1", "20", "2.5", "x"}) {
    const RunResult run = runPaprsek(dir, {"view", "--worker-nice", bad});
    EXPECT_EQ(run.exitCode, 2) << bad;
    EXPECT_TRUE(contains(run.err, "--worker-nice")) << bad << ": " << run.err;
  }
}

TEST(CliTarget, ReferenceStopsAtTheFirstCheckpointAtTheTarget) {
  const test::TempDir dir;
  const std::string ref = dir.file("ref.exr");
  const RunResult run = runPaprsek(
      dir, {"reference", "--spp", "4096", "--checkpoint", "16", "--target-relmse", "0.05",
            "--width", "16", "--height", "16", "--sampler", "independent", "--quiet", "-o", ref});
  ASSERT_EQ(run.exitCode, 0) << run.err;
  const ExrImage exr = readExr(ref);
  const int spp = std::stoi(*exr.attribute("paprsek.spp"));
  EXPECT_LT(spp, 4096);
  EXPECT_EQ(spp % 16, 0) << "at a checkpoint";
  EXPECT_LE(std::stod(*exr.attribute("paprsek.estimated_relmse")), 0.05);
  EXPECT_TRUE(std::filesystem::exists(dir.file("ref.png")));
}

// compare warns when the image and the reference show different views.
TEST(CliCompare, WarnsNamingTheDifferingCameraField) {
  const test::TempDir dir;
  const std::string a = dir.file("a.exr"), b = dir.file("b.exr");
  ASSERT_EQ(runPaprsek(dir, quickRender(a)).exitCode, 0);
  ExrImage moved = readExr(a);
  for (auto& [k, v] : moved.attributes)
    if (k == "paprsek.camera.vfov") v = "20";
  writeExr(b, moved);
  const RunResult same = runPaprsek(dir, {"compare", a, a});
  ASSERT_EQ(same.exitCode, 0) << same.err;
  EXPECT_FALSE(contains(same.err, "not comparable")) << same.err;
  const RunResult run = runPaprsek(dir, {"compare", b, a});
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_TRUE(contains(run.err, "warning: " + b + " is not comparable with the reference " + a +
                                    ": a different camera.vfov (20 against the reference's"))
      << run.err;
  for (auto& [k, v] : moved.attributes)
    if (k == "paprsek.scene_fingerprint") v = "0123456789abcdef";
  writeExr(b, moved);
  EXPECT_TRUE(contains(runPaprsek(dir, {"compare", b, a}).err, "a different scene"));
}

// `view --preset`: the options are checked before any window opens (no display is needed), an
// unknown name exits 2 naming the flag and the valid names, and --help lists every preset that
// `--preset list` prints.
std::string stdoutOf(const std::string& args) {
  std::string out;
  if (FILE* f = ::popen((std::string(PAPRSEK_BINARY) + " " + args + " 2>/dev/null").c_str(), "r")) {
    char buf[4096];
    while (size_t n = std::fread(buf, 1, sizeof buf, f)) out.append(buf, n);
    ::pclose(f);
  }
  return out;
}

TEST(CliPreset, AnUnknownPresetExitsTwoNamingTheFlagAndTheValidNames) {
  test::TempDir dir;
  const auto noDisplay = [] {
    ::unsetenv("DISPLAY");
    ::unsetenv("WAYLAND_DISPLAY");
    return 0;
  };
  const RunResult run = runPaprsek(dir, {"view", "--preset", "fig99", "--width", "8"}, noDisplay);
  if (contains(run.err, "has no viewer")) GTEST_SKIP() << "built without the viewer";
  EXPECT_EQ(run.exitCode, 2) << run.err;
  EXPECT_TRUE(contains(run.err, "--preset: unknown preset 'fig99' (valid: fig2-bsdf-light, "))
      << run.err;
  EXPECT_TRUE(contains(run.err, "samplers-sobol")) << run.err;
  const RunResult scene =
      runPaprsek(dir, {"view", "x.json", "--preset", "fig4-layers"}, noDisplay);
  EXPECT_EQ(scene.exitCode, 2) << scene.err;
  EXPECT_TRUE(contains(scene.err, "--preset fig4-layers opens its own scene: drop 'x.json'"))
      << scene.err;
}

TEST(CliPreset, HelpListsEveryPreset) {
  const std::string list = stdoutOf("view --preset list"), help = stdoutOf("--help");
  if (list.empty()) GTEST_SKIP() << "built without the viewer";
  ASSERT_TRUE(contains(help, "--preset NAME")) << help;
  int n = 0;
  for (size_t at = 0; at < list.size();) {
    const size_t end = list.find('\n', at);
    const std::string line = list.substr(at, end - at);
    const std::string name = line.substr(0, line.find(' '));
    EXPECT_TRUE(contains(help, name)) << name << " is not in --help";
    ++n;
    at = end == std::string::npos ? list.size() : end + 1;
  }
  EXPECT_GE(n, 10) << list;
}

// glTF files open in every command: a model without light renders under the embedded studio
// map (said once), --env replaces it, --camera and --gltf-scene are checked, and a broken file
// is a scene error naming it, exit 1, no output left.
TEST(CliGltf, RendersAModelUnderTheDefaultEnvironmentOrTheGivenOne) {
  test::TempDir dir;
  const std::string glb = std::string(PAPRSEK_SOURCE_DIR) + "/assets/scenes/cornell-box.glb";
  RunResult r = runPaprsek(dir, {"render", glb, "--spp", "2", "--width", "8", "--height", "8",
                                 "--quiet", "-o", dir.file("c.exr")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readExr(dir.file("c.exr")).width, 8);
  EXPECT_FALSE(contains(r.err, "default studio")) << "the Cornell box has its own light";
  // A triangle without any light: the studio map, said once.
  const std::string tri =
      R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",)"
      R"("min":[0,0,0],"max":[1,1,0]}],"bufferViews":[{"buffer":0,"byteLength":36}],)"
      R"("buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,)"
      R"(AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]})";
  std::ofstream(dir.file("tri.gltf")) << tri;
  r = runPaprsek(dir, {"render", dir.file("tri.gltf"), "--spp", "2", "--quiet", "--width", "8",
                       "--height", "8", "-o", dir.file("t.exr")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "has no light: lit by the default studio environment")) << r.err;
  const ExrImage lit = readExr(dir.file("t.exr"));
  double sum = 0;
  for (const float v : lit.layer("")->data) sum += v;
  EXPECT_GT(sum, 0.0) << "the studio map lights the model";
  // --env replaces it (the courtyard), and the note is gone.
  const std::string env = std::string(PAPRSEK_SOURCE_DIR) + "/assets/envmaps/courtyard.exr";
  r = runPaprsek(dir, {"render", dir.file("tri.gltf"), "--env", env, "--spp", "2", "--quiet",
                       "--width", "8", "--height", "8", "-o", dir.file("e.exr")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_FALSE(contains(r.err, "default studio")) << r.err;
  // Options that do not apply, or name what the file lacks.
  r = runPaprsek(dir, {"render", "--camera", "x", "--spp", "1", "-o", dir.file("x.exr")});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "--camera applies to a glTF file")) << r.err;
  r = runPaprsek(dir, {"render", glb, "--camera", "nosuch", "--spp", "1", "-o", dir.file("y.exr")});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "nosuch")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("y.exr")));
  r = runPaprsek(dir, {"render", glb, "--gltf-scene", "3", "--spp", "1", "-o", dir.file("z.exr")});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("z.exr")));
  r = runPaprsek(dir, {"render", dir.file("tri.gltf"), "--env", dir.file("none.exr"), "--spp",
                       "1", "-o", dir.file("w.exr")});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "none.exr")) << r.err;
}

TEST(CliGltf, ABrokenFileIsASceneErrorNamingItAndLeavesNoOutput) {
  test::TempDir dir;
  // A buffer shorter than its view, and a .glb cut short.
  std::ofstream(dir.file("short.gltf"))
      << R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],)"
         R"("bufferViews":[{"buffer":0,"byteLength":36}],)"
         R"("buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAA="}]})";
  std::ofstream(dir.file("cut.glb"), std::ios::binary) << std::string("glTF\x02\0\0\0\xff\0\0\0", 12);
  for (const char* f : {"short.gltf", "cut.glb", "missing.glb"}) {
    const RunResult r =
        runPaprsek(dir, {"render", dir.file(f), "--spp", "1", "-o", dir.file("o.exr")});
    EXPECT_EQ(r.exitCode, 1) << f << ": " << r.err;
    EXPECT_TRUE(contains(r.err, f)) << r.err;
    EXPECT_TRUE(contains(r.err, "scene error")) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("o.exr"))) << f;
  }
}

// --estimator lecture is the lecture's estimator: the same image, bit for bit, as the best
// bundle with each of its settings spelled out (independent samples, roulette from the first
// hit, balance heuristic, power pick), and the metadata says which bundle it was.
TEST(CliEstimator, LectureIsTheLecturesSettingsBitForBit) {
  test::TempDir dir;
  const std::vector<std::string> common = {"render", "--spp", "4", "--width", "16", "--height",
                                           "16", "--quiet", "--seed", "3"};
  std::vector<std::string> a = common, b = common, c = common;
  a.insert(a.end(), {"--estimator", "lecture", "-o", dir.file("a.exr")});
  b.insert(b.end(), {"--sampler", "independent", "--rr-start", "1", "--heuristic", "balance",
                     "--lights", "power", "--light-sampling", "area", "-o", dir.file("b.exr")});
  c.insert(c.end(), {"-o", dir.file("c.exr")});
  for (const auto* args : {&a, &b, &c}) {
    const RunResult r = runPaprsek(dir, *args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
  }
  const ExrImage ia = readExr(dir.file("a.exr")), ib = readExr(dir.file("b.exr")),
                 ic = readExr(dir.file("c.exr"));
  EXPECT_EQ(ia.layer("")->data, ib.layer("")->data);
  EXPECT_NE(ia.layer("")->data, ic.layer("")->data) << "the default is not the lecture's";
  EXPECT_EQ(*ia.attribute("paprsek.setting.estimator"), "lecture");
  EXPECT_EQ(*ib.attribute("paprsek.setting.estimator"), "best");
  EXPECT_EQ(*ic.attribute("paprsek.setting.sampler"), "sobol");
  EXPECT_EQ(*ic.attribute("paprsek.setting.heuristic"), "power");
  EXPECT_EQ(*ic.attribute("paprsek.setting.lights"), "auto");
  EXPECT_EQ(*ic.attribute("paprsek.lights_resolved"), "power") << "the Cornell box: one light";
  // A flag refines the bundle wherever it stands.
  std::vector<std::string> d = common;
  d.insert(d.end(), {"--heuristic", "power", "--estimator", "lecture", "-o", dir.file("d.exr")});
  ASSERT_EQ(runPaprsek(dir, d).exitCode, 0);
  const ExrImage id = readExr(dir.file("d.exr"));
  EXPECT_EQ(*id.attribute("paprsek.setting.heuristic"), "power");
  EXPECT_EQ(*id.attribute("paprsek.setting.sampler"), "independent");
}

}  // namespace
}  // namespace paprsek
