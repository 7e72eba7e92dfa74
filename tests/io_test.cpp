// Image input and output: multi-layer EXR round trips with metadata, snapshot <-> EXR, PNG
// encoding, atomic writes that never leave a partial file or damage an existing one, and reads
// of bad files that fail with an IoError naming the file.
#include <gtest/gtest.h>
#include <signal.h>
#include <stb_image.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>
#include <string>

#include "core/rng.h"
#include "film/film.h"
#include "io/atomic_file.h"
#include "io/exr.h"
#include "io/io_error.h"
#include "io/png.h"
#include "io/rgb_image.h"
#include "snapshot/snapshot.h"
#include "temp_dir.h"
#include "test_util.h"

namespace paprsek {
namespace {

/// An image whose every value differs, with the snapshot's layer kinds and a few attributes.
ExrImage testImage(int w, int h, uint64_t seed = 1) {
  Pcg32 rng(seed, 1);
  ExrImage img;
  img.width = w;
  img.height = h;
  const auto layer = [&](const std::string& name, int channels) {
    ExrLayer l;
    l.name = name;
    l.channels = channels;
    l.data.resize(size_t(w) * h * channels);
    for (float& v : l.data) v = 100.f * rng.next1D() - 10.f;
    return l;
  };
  img.layers = {layer("", 3), layer("variance", 3), layer("spp", 1), layer("direct_light", 3)};
  img.attributes = {{"paprsek.version", "test"},
                    {"paprsek.scene", "a scene with spaces and ünïcode"},
                    {"paprsek.empty", ""}};
  return img;
}

void expectSameImage(const ExrImage& a, const ExrImage& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.layers.size(), b.layers.size());
  for (const ExrLayer& la : a.layers) {
    const ExrLayer* lb = b.layer(la.name);
    ASSERT_NE(lb, nullptr) << "layer '" << la.name << "' missing";
    EXPECT_EQ(lb->channels, la.channels);
    EXPECT_EQ(lb->data, la.data) << "layer '" << la.name << "' differs";  // 32-bit float: exact
  }
  for (const auto& [k, v] : a.attributes) {
    const std::string* got = b.attribute(k);
    ASSERT_NE(got, nullptr) << k;
    EXPECT_EQ(*got, v) << k;
  }
}

/// Leftover temporary files of writeFileAtomic in `dir`.
std::vector<std::string> tempFiles(const test::TempDir& dir, const std::string& sub = "") {
  std::vector<std::string> out;
  for (const std::string& n : dir.list(sub))
    if (n.find(".tmp.") != std::string::npos) out.push_back(n);
  return out;
}

/// Runs `fn` in a child process and returns its exit code (for lowered privileges that must
/// not leak into the test process). Not for writing pixels: OpenEXR's thread pool, started by
/// an earlier test, has no threads in a forked child, which would wait for them forever.
int inChild(const std::function<int()>& fn) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    int code = 100;
    try {
      code = fn();
    } catch (...) {
      code = 101;
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 200 + WTERMSIG(status);
}

/// Runs `fn` with writes beyond `bytes` failing (EFBIG, as a full disk fails them): the soft
/// file-size limit is lowered in this process and restored after.
int withFileSizeLimit(rlim_t bytes, const std::function<int()>& fn) {
  rlimit old{};
  if (::getrlimit(RLIMIT_FSIZE, &old) != 0) return 50;
  const auto oldSignal = ::signal(SIGXFSZ, SIG_IGN);
  const rlimit lim{bytes, old.rlim_max};
  if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) return 51;
  int code = 100;
  try {
    code = fn();
  } catch (...) {
    code = 101;
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::signal(SIGXFSZ, oldSignal);
  return code;
}

/// Exit codes of the write attempts.
constexpr int kThrewIoError = 7, kWrote = 8;
int tryWriteExr(const std::string& path, const ExrImage& img) {
  try {
    writeExr(path, img);
    return kWrote;
  } catch (const IoError& e) {
    return e.path() == path ? kThrewIoError : 9;
  }
}

// ---- round trips -------------------------------------------------------------------------

TEST(Exr, MultiLayerRoundTripKeepsEveryValueAndAttribute) {
  test::TempDir dir;
  const ExrImage img = testImage(37, 21);  // not a multiple of any tile or block size
  const std::string path = dir.file("multi.exr");
  writeExr(path, img);
  const ExrImage back = readExr(path);
  expectSameImage(img, back);
  EXPECT_TRUE(tempFiles(dir).empty());
}

TEST(Exr, OverwritingReplacesTheFile) {
  test::TempDir dir;
  const std::string path = dir.file("x.exr");
  writeExr(path, testImage(8, 8, 1));
  const ExrImage second = testImage(5, 3, 2);
  writeExr(path, second);
  expectSameImage(second, readExr(path));
  EXPECT_EQ(dir.list().size(), 1u);
}

TEST(Exr, EveryCompressionRoundTripsExactly) {
  test::TempDir dir;
  const ExrImage img = testImage(83, 45);
  for (ExrCompression c : {ExrCompression::Zip, ExrCompression::Zips, ExrCompression::Piz,
                           ExrCompression::Rle, ExrCompression::None}) {
    const std::string path = dir.file(std::string(name(c)) + ".exr");
    writeExr(path, img, c);
    expectSameImage(img, readExr(path));
    ExrCompression parsed;
    ASSERT_TRUE(parseExrCompression(name(c), parsed));
    EXPECT_EQ(parsed, c);
  }
  ExrCompression parsed;
  EXPECT_FALSE(parseExrCompression("b44", parsed));
}

TEST(Exr, AFilmStreamedBandByBandEqualsItsWholeSnapshot) {
  // 150 rows: bands of 128 and 22, not a multiple of the film's 32-row tiles.
  for (unsigned layers : {0u, kOptionalLayers}) {
    Film film(70, 150, 32, layers);
    Pcg32 rng(1, 2);
    for (int t = 0; t < film.tileCount(); ++t) {
      TileBuffer buf;
      buf.reset(film.tile(t));
      for (PixelAccum& p : buf.px)
        for (int k = 0; k < 3; ++k) {
          PathSample s;
          s.L = vec3(rng.next1D(), rng.next1D(), 5.f * rng.next1D());
          s.parts[1] = s.L;
          s.albedo = vec3(rng.next1D());
          p.add(s);
        }
      ASSERT_TRUE(film.merge(t, buf, [] { return true; }));
    }
    const Metadata meta = {{"paprsek.spp", "3"}, {"paprsek.version", "test"}};
    test::TempDir dir;
    writeExr(dir.file("whole.exr"), snapshotToExr(film.snapshot(kLayerAll), meta));
    int bands = 0;
    const uint64_t bytes = writeFilmExr(
        dir.file("bands.exr"), film.width(), film.height(), meta,
        [&](int y0, int y1) { return film.snapshot(kLayerAll, film.generation(), y0, y1); },
        [&](const FilmSnapshot& band) { bands += band.height > 0; }, ExrCompression::Rle);
    EXPECT_EQ(bands, 2);
    EXPECT_EQ(bytes, std::filesystem::file_size(dir.file("bands.exr")));
    const ExrImage whole = readExr(dir.file("whole.exr")), streamed = readExr(dir.file("bands.exr"));
    expectSameImage(whole, streamed);
    EXPECT_EQ(streamed.layers.size(), layers ? 9u : 3u);  // + 4 parts, albedo, normal
  }
}

FilmSnapshot testSnapshot(int w, int h) {
  Pcg32 rng(7, 1);
  FilmSnapshot s;
  s.width = w;
  s.height = h;
  const size_t n = size_t(w) * h;
  const auto image = [&] {
    std::vector<vec3> px(n);
    for (vec3& p : px) p = vec3(rng.next1D(), 2.f * rng.next1D(), 3.f * rng.next1D());
    return px;
  };
  s.mean = image();
  s.variance = image();
  for (auto& p : s.parts) p = image();
  s.albedo = image();
  s.normal = image();
  s.spp.resize(n);
  for (size_t i = 0; i < n; ++i) s.spp[i] = uint32_t(i * 37 % 1000);
  return s;
}

TEST(Exr, SnapshotRoundTripWithSettingsMetadata) {
  // A tiny real scene for renderMetadata.
  SceneDesc d = test::emptyScene({0, 0, 5}, {0, 0, 0}, 6, 4);
  const uint32_t m = test::addMaterial(d, test::lambert(vec3(0.5f)));
  MeshDesc mesh;
  mesh.material = m;
  mesh.positions = {{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  d.meshes.push_back(mesh);
  const auto scene = Scene::build(d);

  RenderSettings rs;
  rs.direct = DirectTechnique::Light;
  rs.heuristic = MisHeuristic::Power;
  rs.lights = LightSelection::Uniform;
  rs.treeImportance = TreeImportance::Bsdf;  // not RenderSettings{}'s: read back, not defaulted
  rs.survival = Survival::Threshold;
  rs.threshold = 0.125f;
  rs.maxDepth = 7;
  rs.seed = 123456789012345ull;
  rs.spp = 33;
  rs.timeLimit = 2.5;
  SessionStats st;
  st.spp = 33;
  st.samples = 792;
  st.seconds = 1.25;

  const FilmSnapshot snap = testSnapshot(6, 4);
  const Metadata meta = renderMetadata(*scene, rs, scene->camera(), st);
  test::TempDir dir;
  const std::string path = dir.file("snap.exr");
  writeExr(path, snapshotToExr(snap, meta));
  const ExrImage img = readExr(path);

  const FilmSnapshot back = exrToSnapshot(img);
  EXPECT_EQ(back.width, 6);
  EXPECT_EQ(back.height, 4);
  EXPECT_EQ(back.mean, snap.mean);
  EXPECT_EQ(back.variance, snap.variance);
  EXPECT_EQ(back.spp, snap.spp);
  for (int p = 0; p < kPartCount; ++p) EXPECT_EQ(back.parts[p], snap.parts[p]) << kPartNames[p];
  EXPECT_EQ(back.albedo, snap.albedo);
  EXPECT_EQ(back.normal, snap.normal);

  std::string problem;
  const RenderSettings rsBack = settingsFromMetadata(img.attributes, &problem);
  EXPECT_EQ(problem, "");
  EXPECT_EQ(rsBack, rs);
  ASSERT_NE(img.attribute("paprsek.spp"), nullptr);
  EXPECT_EQ(*img.attribute("paprsek.spp"), "33");
  ASSERT_NE(img.attribute("paprsek.camera.resolution"), nullptr);
  EXPECT_EQ(*img.attribute("paprsek.camera.resolution"), "6 4");
  ASSERT_NE(img.attribute("paprsek.camera.eye"), nullptr);
  EXPECT_EQ(*img.attribute("paprsek.camera.eye"), "0 0 5");  // world coordinates
}

// A snapshot written before `tree-importance` existed has no such attribute: it reads back as
// `cosine`, the importance it was rendered with, not as the commands' newer default.
TEST(Exr, SettingsOfSnapshotsBeforeTreeImportanceReadAsCosine) {
  std::string problem;
  const RenderSettings s = settingsFromMetadata(
      {{"paprsek.setting.lights", "tree"}, {"paprsek.setting.direct", "mis"}}, &problem);
  EXPECT_EQ(problem, "");
  EXPECT_EQ(s.lights, LightSelection::Tree);
  EXPECT_EQ(s.treeImportance, TreeImportance::Cosine);
}

TEST(Exr, SettingsFromBadMetadataReportTheProblem) {
  std::string problem;
  const RenderSettings s =
      settingsFromMetadata({{"paprsek.setting.direct", "sideways"}, {"other", "x"}}, &problem);
  EXPECT_NE(problem.find("paprsek.setting.direct"), std::string::npos) << problem;
  EXPECT_EQ(s.direct, RenderSettings().direct);
}

TEST(Exr, SnapshotFromForeignExrToleratesOddValues) {
  // Sample counts come from a file and may be negative, fractional, huge or NaN.
  ExrImage img;
  img.width = 5;
  img.height = 1;
  img.layers.push_back({"", 3, std::vector<float>(15, 1.f)});
  img.layers.push_back({"spp", 1, {-3.f, 2.5f, 1e20f, std::nanf(""), INFINITY}});
  const FilmSnapshot s = exrToSnapshot(img);
  ASSERT_EQ(s.spp.size(), 5u);
  EXPECT_EQ(s.spp[0], 0u);
  EXPECT_EQ(s.spp[1], 2u);
  EXPECT_EQ(s.spp[2], UINT32_MAX);
  EXPECT_EQ(s.spp[3], 0u);
  EXPECT_EQ(s.spp[4], UINT32_MAX);
  // A layer of the wrong size is ignored rather than read out of bounds.
  img.layers[1].data.resize(2);
  EXPECT_NO_THROW(exrToSnapshot(img));
}

// ---- PNG ---------------------------------------------------------------------------------

TEST(Png, SrgbEncodingAndDecodedPixels) {
  EXPECT_EQ(linearToSrgb(0.f), 0.f);
  EXPECT_EQ(linearToSrgb(1.f), 1.f);
  EXPECT_EQ(linearToSrgb(-1.f), 0.f);
  EXPECT_EQ(linearToSrgb(std::nanf("")), 0.f);
  EXPECT_NEAR(linearToSrgb(0.5f), 0.7353569f, 1e-6f);
  EXPECT_NEAR(linearToSrgb(0.002f), 0.02584f, 1e-6f);  // the linear segment

  test::TempDir dir;
  const std::vector<vec3> px = {
      vec3(0.f),    vec3(1.f),  vec3(0.5f, 0.25f, 2.f), vec3(NAN, INFINITY, -1.f),
      vec3(0.125f), vec3(0.25f)};
  const std::string path = dir.file("img.png");
  writePng(path, 3, 2, px, 1.f);  // exposure +1: everything doubles
  int w = 0, h = 0, c = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &c, 3);
  ASSERT_NE(data, nullptr);
  EXPECT_EQ(w, 3);
  EXPECT_EQ(h, 2);
  const std::vector<unsigned char> got(data, data + 18);
  stbi_image_free(data);
  const auto enc = [](float v) { return (unsigned char)std::lround(255.f * linearToSrgb(v)); };
  const std::vector<unsigned char> want = {
      0, 0, 0, 255,       255,       255,       255,      enc(.5f), 255,
      0, 0, 0, enc(.25f), enc(.25f), enc(.25f), enc(.5f), enc(.5f), enc(.5f)};
  EXPECT_EQ(got, want);
  EXPECT_TRUE(tempFiles(dir).empty());
}

TEST(Png, WrongSizeIsAnErrorAndWritesNothing) {
  test::TempDir dir;
  const std::string path = dir.file("img.png");
  EXPECT_THROW(writePng(path, 3, 3, std::vector<vec3>(8), 0.f), IoError);
  EXPECT_THROW(writePng(path, 0, 0, {}, 0.f), IoError);
  EXPECT_TRUE(dir.list().empty());
}

// ---- Radiance HDR --------------------------------------------------------------------------

TEST(RadianceHdr, DecodesFlatAndRunLengthFilesAsStbImageDoes) {
  const std::string dir = std::string(PAPRSEK_SOURCE_DIR) + "/tests/fuzz/seeds/hdr/";
  for (const char* name : {"flat.hdr", "rle.hdr"}) {  // 5 x 3 flat, 40 x 6 run-length coded
    SCOPED_TRACE(name);
    const RgbImage img = loadRgbImage(dir + name);
    int w = 0, h = 0, c = 0;
    float* ref = stbi_loadf((dir + name).c_str(), &w, &h, &c, 3);
    ASSERT_NE(ref, nullptr);
    ASSERT_EQ(img.width, w);
    ASSERT_EQ(img.height, h);
    for (size_t i = 0; i < img.pixels.size(); ++i)
      for (int k = 0; k < 3; ++k) ASSERT_EQ(img.pixels[i][k], ref[3 * i + k]) << "pixel " << i;
    stbi_image_free(ref);
  }
}

TEST(RadianceHdr, CorruptFilesFailCleanly) {
  test::TempDir dir;
  const std::string rle =
      test::readAll(std::string(PAPRSEK_SOURCE_DIR) + "/tests/fuzz/seeds/hdr/rle.hdr");
  // The fuzzer's input: a run of length zero (stb_image's Debian build loops forever on it).
  const std::string hang = std::string(PAPRSEK_SOURCE_DIR) +
                           "/tests/fuzz/regressions/hdr/rle-run-of-length-zero-hangs-stb.hdr";
  EXPECT_THROW(loadRgbImage(hang), IoError);
  // Every truncation of a valid file.
  for (size_t len = 0; len < rle.size(); ++len) {
    const std::string path = dir.write("cut.hdr", rle.substr(0, len));
    EXPECT_THROW(loadRgbImage(path), IoError) << "truncated to " << len;
  }
  // A header claiming 100000 x 100000 pixels over a few bytes; other orientations; XYZE.
  const std::string header = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n";
  for (const std::string& bad :
       {header + "-Y 100000 +X 100000\n" + std::string(64, '\x01'), header + "+Y 2 +X 2\n",
        std::string("#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\n\x01\x01\x01\x01"),
        std::string("P6\n2 2\n255\n")}) {
    const std::string path = dir.write("bad.hdr", bad);
    try {
      loadRgbImage(path);
      ADD_FAILURE() << "no error for " << bad.substr(0, 40);
    } catch (const IoError& e) {
      EXPECT_EQ(e.path(), path);
    }
  }
}

// ---- failed writes -----------------------------------------------------------------------

TEST(AtomicWrite, MissingFolder) {
  test::TempDir dir;
  const std::string path = dir.file("missing/sub/out.exr");
  try {
    writeExr(path, testImage(4, 4));
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  EXPECT_THROW(writePng(dir.file("missing/out.png"), 1, 1, {vec3(1.f)}), IoError);
  EXPECT_TRUE(dir.list().empty());
}

TEST(AtomicWrite, ReadOnlyFolderLeavesTheExistingFileUntouched) {
  test::TempDir dir;
  const std::string ro = dir.file("ro");
  std::filesystem::create_directory(ro);
  const std::string path = ro + "/out.exr";
  const std::string before = "an earlier render";
  dir.write("ro/out.exr", before);
  ASSERT_EQ(::chmod(ro.c_str(), 0555), 0);
  const ExrImage img = testImage(4, 4);
  // Root ignores permission bits: then the attempt runs in a child as an unprivileged user.
  const int code = inChild([&] {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) return 50;
    return tryWriteExr(path, img);
  });
  EXPECT_EQ(code, kThrewIoError);
  ::chmod(ro.c_str(), 0755);
  EXPECT_EQ(test::readAll(path), before);
  EXPECT_TRUE(tempFiles(dir, "ro").empty());
  EXPECT_EQ(dir.list("ro").size(), 1u);
}

TEST(AtomicWrite, DestinationIsAFolder) {
  test::TempDir dir;
  const std::string path = dir.file("taken.exr");
  std::filesystem::create_directory(path);
  dir.write("taken.exr/inside", "keep");
  EXPECT_THROW(writeExr(path, testImage(4, 4)), IoError);
  EXPECT_TRUE(std::filesystem::is_directory(path));
  EXPECT_EQ(test::readAll(path + "/inside"), "keep");
  EXPECT_TRUE(tempFiles(dir).empty()) << tempFiles(dir).front();
}

TEST(AtomicWrite, FullDiskLeavesNoPartialFile) {
  // A file-size limit makes write() fail part-way, as a full disk would.
  test::TempDir dir;
  const std::string path = dir.file("big.exr");
  const std::string before = "an earlier render";
  dir.write("big.exr", before);
  const ExrImage img = testImage(256, 256);  // noise: megabytes even compressed
  const int code = withFileSizeLimit(4096, [&] { return tryWriteExr(path, img); });
  EXPECT_EQ(code, kThrewIoError);
  EXPECT_EQ(test::readAll(path), before);
  EXPECT_TRUE(tempFiles(dir).empty());
}

TEST(AtomicWrite, FullDiskDuringAPngLeavesNoPartialFile) {
  test::TempDir dir;
  const std::string path = dir.file("big.png");
  dir.write("big.png", "an earlier image");
  std::vector<vec3> noise(512 * 512);
  Pcg32 rng(3, 3);
  for (vec3& v : noise) v = vec3(rng.next1D(), rng.next1D(), rng.next1D());
  const int code = withFileSizeLimit(4096, [&] {
    try {
      writePng(path, 512, 512, noise);
      return kWrote;
    } catch (const IoError& e) {
      return e.path() == path ? kThrewIoError : 9;
    }
  });
  EXPECT_EQ(code, kThrewIoError);
  EXPECT_EQ(test::readAll(path), "an earlier image");
  EXPECT_TRUE(tempFiles(dir).empty());
}

TEST(AtomicWrite, AStreamThatFailsPartWayLeavesTheOldFile) {
  // A band that cannot be produced (e.g. a film that changed) aborts the EXR after some bands
  // were written; an unfinished PNG stream is dropped.
  test::TempDir dir;
  const std::string path = dir.file("x.exr");
  const ExrImage old = testImage(6, 5);
  writeExr(path, old);
  EXPECT_THROW(writeExrBands(path, 64, 64, {{"", 3}}, {},
                             [&](int y0, int, std::vector<ExrLayer>& band) {
                               if (y0 >= 32) throw IoError(path, "no such band");
                               std::fill(band[0].data.begin(), band[0].data.end(), 1.f);
                             },
                             16),
               IoError);
  expectSameImage(old, readExr(path));
  {
    PngStream png(dir.file("y.png"), 4, 4);
    const std::vector<unsigned char> row(4 * 3, 200);
    png.writeRows(row.data(), 1);
    EXPECT_THROW(png.commit(), IoError) << "3 rows are missing";
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("y.png")));
  EXPECT_TRUE(tempFiles(dir).empty());
}

TEST(AtomicWrite, InvalidImageWritesNothing) {
  test::TempDir dir;
  const std::string path = dir.file("x.exr");
  ExrImage img = testImage(4, 4);
  img.layers[1].data.pop_back();
  EXPECT_THROW(writeExr(path, img), IoError);
  ExrImage empty;
  EXPECT_THROW(writeExr(path, empty), IoError);
  EXPECT_TRUE(dir.list().empty());
}

TEST(AtomicWrite, LongestFileNameTheFileSystemAccepts) {
  // The temporary name must not be longer than the destination's (255 bytes on Linux).
  test::TempDir dir;
  const std::string path = dir.file(std::string(251, 'n') + ".exr");
  writeExr(path, testImage(2, 2));
  EXPECT_EQ(readExr(path).width, 2);
  EXPECT_EQ(dir.list().size(), 1u);
}

TEST(AtomicWrite, BytesRoundTrip) {
  test::TempDir dir;
  const std::string path = dir.file("f.bin");
  std::string bytes(100000, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = char(i * 131);
  writeFileAtomic(path, bytes);
  EXPECT_EQ(readFile(path), bytes);
  writeFileAtomic(path, "");
  EXPECT_EQ(readFile(path), "");
  EXPECT_THROW(readFile(dir.file("absent")), IoError);
  EXPECT_EQ(dir.list().size(), 1u);
}

// ---- bad files to read -------------------------------------------------------------------

void expectReadError(const std::string& path) {
  try {
    readExr(path);
    ADD_FAILURE() << "no error reading " << path;
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(ExrRead, MissingAndNonExrFiles) {
  test::TempDir dir;
  expectReadError(dir.file("absent.exr"));
  expectReadError(dir.write("text.exr", "this is not an OpenEXR file\n"));
  expectReadError(dir.write("empty.exr", ""));
  expectReadError(dir.write("magic-only.exr", std::string("\x76\x2f\x31\x01", 4)));
  writePng(dir.file("png.exr"), 2, 2, std::vector<vec3>(4, vec3(0.5f)));
  expectReadError(dir.file("png.exr"));
  expectReadError(dir.path().string());  // a folder
}

TEST(ExrRead, TruncatedFilesFailCleanly) {
  test::TempDir dir;
  const std::string good = dir.file("good.exr");
  writeExr(good, testImage(16, 16));
  const std::string bytes = test::readAll(good);
  ASSERT_GT(bytes.size(), 1000u);
  // Every cut in the header and a spread of cuts in the pixel data.
  int cuts = 0;
  for (size_t len = 0; len < bytes.size(); len += len < 600 ? 1 : 97) {
    const std::string path = dir.write("cut.exr", bytes.substr(0, len));
    SCOPED_TRACE("truncated to " + std::to_string(len) + " of " + std::to_string(bytes.size()));
    expectReadError(path);
    ++cuts;
  }
  EXPECT_GT(cuts, 600);
}

/// Replaces the 4-byte little-endian integers at `offset` of `bytes`.
void patchInts(std::string& bytes, size_t offset, std::initializer_list<int32_t> values) {
  for (int32_t v : values) {
    for (int i = 0; i < 4; ++i) bytes[offset++] = char((uint32_t(v) >> (8 * i)) & 0xff);
  }
}

TEST(ExrRead, HeadersThatClaimMoreThanTheFileHolds) {
  test::TempDir dir;
  writeExr(dir.file("good.exr"), testImage(4, 4));
  const std::string good = test::readAll(dir.file("good.exr"));

  // A string attribute whose size field claims 1.7 GB (found by the fuzzer: OpenEXR 3.1
  // allocated and cleared it before noticing the file was 1.4 KB).
  std::string bad = good;
  const std::string attr = std::string("paprsek.version") + '\0' + "string" + '\0';
  const size_t at = bad.find(attr);
  ASSERT_NE(at, std::string::npos);
  patchInts(bad, at + attr.size(), {1744830469});
  const std::string p1 = dir.write("huge-attribute.exr", bad);
  try {
    readExr(p1);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), p1);
    EXPECT_NE(std::string(e.what()).find("claims 1744830469 bytes"), std::string::npos) << e.what();
  }

  // A data window of 65536 x 16 pixels (still one block of scanlines) in a file of a few
  // hundred bytes: 42 MB of floats to allocate before reading would find out.
  bad = good;
  const std::string dw = std::string("dataWindow") + '\0' + "box2i" + '\0';
  const size_t w = bad.find(dw);
  ASSERT_NE(w, std::string::npos);
  patchInts(bad, w + dw.size() + 4, {0, 0, 65535, 15});
  const std::string p2 = dir.write("huge-window.exr", bad);
  try {
    readExr(p2);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), p2);
    EXPECT_NE(std::string(e.what()).find("65536 x 16 pixels"), std::string::npos) << e.what();
  }

  // The regression inputs of the fuzzer: the first claims 1.7 GB outright; the second has a
  // channel list shorter than its size field, so OpenEXR (which reads a channel list by its
  // structure) read the next attribute from another offset and found a 1.8 GB string there.
  for (const char* name : {"string-attribute-claims-1.7GB.exr", "chlist-shorter-than-its-size.exr"})
    expectReadError(std::string(PAPRSEK_SOURCE_DIR) + "/tests/fuzz/regressions/exr/" + name);
}

TEST(ExrRead, ForeignFilesOfEveryKindRead) {
  // The fuzz seeds: written by OpenEXR's own API as half RGBA with an offset data window (PIZ),
  // tiled (ZIP), and float/half/uint channels in layers (PXR24, RLE, B44).
  const std::string dir = std::string(PAPRSEK_SOURCE_DIR) + "/tests/fuzz/seeds/exr/";
  const ExrImage window = readExr(dir + "half-rgba-window.exr");
  EXPECT_EQ(window.width, 5);
  EXPECT_EQ(window.height, 3);
  ASSERT_NE(window.layer(""), nullptr);
  EXPECT_EQ(window.layer("")->data[0], 0.5f);
  EXPECT_EQ(window.layer("")->data[2], 2.f);
  const ExrImage tiled = readExr(dir + "tiled.exr");
  EXPECT_EQ(tiled.width, 9);
  EXPECT_EQ(tiled.height, 7);
  EXPECT_EQ(tiled.layer("")->data.back(), 0.5f);
  for (const char* name : {"channels-pxr24.exr", "channels-rle.exr", "channels-b44.exr"}) {
    SCOPED_TRACE(name);
    const ExrImage img = readExr(dir + name);
    EXPECT_EQ(img.width, 4);
    EXPECT_EQ(img.height, 3);
    ASSERT_NE(img.layer(""), nullptr);
    EXPECT_EQ(img.layer("")->channels, 1);  // Y
    ASSERT_NE(img.layer("layer"), nullptr);
    EXPECT_EQ(img.layer("layer")->channels, 3);  // R, G and a missing B read as 0
    EXPECT_EQ(img.layer("layer")->data[2], 0.f);
    ASSERT_NE(img.attribute("note"), nullptr);
    EXPECT_EQ(*img.attribute("note"), "seed");
  }
  EXPECT_EQ(readExr(dir + "snapshot.exr").layers.size(), 9u);
}

TEST(ExrRead, CorruptedBytesNeverCrash) {
  // Flipped bytes may still decode (then the image has the right shape) or fail with IoError.
  test::TempDir dir;
  const std::string good = dir.file("good.exr");
  writeExr(good, testImage(16, 16));
  const std::string bytes = test::readAll(good);
  Pcg32 rng(99, 1);
  int failed = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string bad = bytes;
    const int flips = 1 + int(rng.next1D() * 4);
    for (int f = 0; f < flips; ++f)
      bad[rng.nextUint() % bad.size()] ^= char(1 + rng.nextUint() % 255);
    const std::string path = dir.write("bad.exr", bad);
    try {
      const ExrImage img = readExr(path);
      for (const ExrLayer& l : img.layers)
        EXPECT_EQ(l.data.size(), size_t(img.width) * img.height * l.channels);
    } catch (const IoError& e) {
      EXPECT_EQ(e.path(), path);
      ++failed;
    }
  }
  EXPECT_GT(failed, 0);
}

}  // namespace
}  // namespace paprsek
