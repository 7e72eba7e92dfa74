// `paprsek render [SCENE] [--spp N | --time S] [-o out.exr] [settings flags]`: a headless
// progressive render with a progress bar, written as EXR (all layers, full metadata) + PNG.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "cli/args.h"
#include "cli/commands.h"
#include "film/film.h"
#include "cli/output.h"
#include "io/io_error.h"
#include "io/png.h"
#include "io/snapshot.h"
#include "session/render_session.h"

namespace paprsek::cli {
namespace {

namespace fs = std::filesystem;

/// Refuses a render whose film and outputs would not fit in this machine's memory (rather than
/// letting the allocation succeed lazily and the system kill the process part-way).
void checkMemory(int width, int height) {
  // Film sums, the snapshot's float images, their copy in the EXR layers, and the PNG bytes.
  const double perPixel = double(sizeof(PixelAccum)) + 2.0 * (9 * sizeof(vec3) + 4) + 3;
  const double need = perPixel * double(width) * double(height);
  const double have = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGE_SIZE));
  if (have > 0 && need > 0.8 * have) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "a %d x %d render needs about %.1f GiB of memory; this machine has %.1f GiB "
                  "(lower --width/--height)",
                  width, height, need / double(1ull << 30), have / double(1ull << 30));
    throw UsageError(buf);
  }
}

void printProgress(const SessionStats& st, bool tty, bool final) {
  const double sps = st.seconds > 0 ? double(st.samples) / st.seconds : 0.0;
  const double rps = st.seconds > 0 ? double(st.rays) / st.seconds : 0.0;
  char eta[64] = "";
  if (st.targetSpp > 0 && st.spp > 0 && !final)
    std::snprintf(eta, sizeof eta, " | ETA %s",
                  formatSeconds(st.seconds * (double(st.targetSpp) / st.spp - 1.0)).c_str());
  char target[32] = "";
  if (st.targetSpp > 0) std::snprintf(target, sizeof target, "/%d", st.targetSpp);
  std::fprintf(stderr, "%sspp %d%s | %.2f Msamples/s | %.2f Mrays/s | %s%s%s%s", tty ? "\r" : "",
               st.spp, target, sps * 1e-6, rps * 1e-6, formatSeconds(st.seconds).c_str(), eta,
               st.invalidSamples ? (" | NaN/Inf " + std::to_string(st.invalidSamples)).c_str() : "",
               tty ? "   " : "\n");
  if (final && tty) std::fputc('\n', stderr);
}

}  // namespace

int renderCommand(Args& args) {
  const std::string out = args.take("--output", "-o").value_or("");
  const float exposure = parseFloat(args.take("--exposure").value_or("0"), "--exposure");
  const bool quiet = args.takeFlag("--quiet");
  const std::vector<SettingField> flags = args.takeSettingFlags();
  const std::vector<std::string> pos = args.positionals();
  if (pos.size() > 1)
    throw UsageError("render takes one scene file, got " + std::to_string(pos.size()));
  const LoadedScene loaded = loadScene(pos.empty() ? "" : pos[0]);
  const RenderSettings settings = settingsFor(*loaded.scene, flags);
  if (settings.spp == 0 && settings.timeLimit == 0)
    throw UsageError("give --spp N or --time S (an unbounded render needs the viewer)");
  const std::string exrPath = out.empty() ? loaded.name + ".exr" : out;
  const std::string pngPath = fs::path(exrPath).replace_extension(".png").string();
  checkWritableFolder(exrPath);
  if (fs::is_directory(pngPath)) throw UsageError(pngPath + " (the PNG beside -o) is a folder");
  {
    const CameraDesc cam = loaded.scene->camera();
    checkMemory(settings.width > 0 ? settings.width : cam.width,
                settings.height > 0 ? settings.height : cam.height);
  }

  RenderSession session(loaded.scene, settings, loaded.scene->camera());
  const bool tty = ::isatty(STDERR_FILENO);
  session.start();
  auto lastPrint = std::chrono::steady_clock::now();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const SessionStats st = session.stats();
    if (st.finished) break;
    const auto now = std::chrono::steady_clock::now();
    if (!quiet && now - lastPrint > std::chrono::milliseconds(tty ? 250 : 5000)) {
      printProgress(st, tty, false);
      lastPrint = now;
    }
  }
  session.stop();
  const SessionStats st = session.stats();
  if (!quiet) printProgress(st, tty, true);

  const FilmSnapshot snap = session.snapshot();
  const ExrImage exr =
      snapshotToExr(snap, renderMetadata(*loaded.scene, settings, session.camera(), st));
  try {
    writeExr(exrPath, exr);
  } catch (const IoError& e) {
    // Never lose a finished render: fall back to the temporary folder, then the working one.
    std::fprintf(stderr, "paprsek: %s\n", e.what());
    const std::string name = loaded.name + "-" + std::to_string(::getpid()) + ".exr";
    std::error_code ec;
    const fs::path tmp = fs::temp_directory_path(ec);
    for (const fs::path& fallback : {tmp.empty() ? fs::path(name) : tmp / name, fs::path(name)}) {
      try {
        writeExr(fallback.string(), exr);
        std::fprintf(stderr, "paprsek: the render was saved to %s instead\n", fallback.c_str());
        return 1;
      } catch (const IoError& e2) {
        std::fprintf(stderr, "paprsek: %s\n", e2.what());
      }
    }
    throw IoError(exrPath, "the render could not be saved anywhere");
  }
  try {
    writePng(pngPath, snap.width, snap.height, snap.mean, exposure);
  } catch (const IoError& e) {
    std::fprintf(stderr, "paprsek: %s (the EXR %s was written)\n", e.what(), exrPath.c_str());
    return 1;
  }
  if (!quiet) std::fprintf(stderr, "wrote %s and %s\n", exrPath.c_str(), pngPath.c_str());
  return 0;
}

}  // namespace paprsek::cli
