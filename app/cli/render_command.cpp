// `paprsek render [SCENE] [--spp N | --time S] [-o out.exr] [settings flags]`: a headless
// progressive render with a progress bar, written as EXR (the mean, variance and sample counts,
// plus the layers --layers asks for; full metadata) and PNG, streamed from the film band by
// band (no copy of a large film). `--target-relmse X` stops once the relMSE estimated from the
// film's own variance (metrics/estimated_error.h) is at most X; --spp and --time then cap it.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <thread>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/output.h"
#include "film/film.h"
#include "io/io_error.h"
#include "metrics/estimated_error.h"
#include "session/render_session.h"
#include "snapshot/snapshot.h"

namespace paprsek::cli {
namespace {

namespace fs = std::filesystem;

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

// --target-relmse: the estimate of the whole film, read band by band (no copy of the film).
RelMseEstimate estimateOf(const RenderSession& session, int height) {
  RelMseEstimate e;
  for (int y0 = 0; y0 < height; y0 += 64)
    e.add(session.snapshotRows(kLayerVariance, y0, std::min(height, y0 + 64)));
  return e;
}

// The next spp target on the way to `target`: where relMSE ~ 1/spp predicts it is reached
// (at least one more sample, at most twice as many), never beyond the cap (0: none).
int nextTarget(int spp, double estimate, double target, int cap) {
  const double predicted = std::ceil(double(spp) * estimate / target);
  int next = int(std::clamp(predicted, double(spp + 1), 2.0 * double(spp)));
  if (cap > 0) next = std::min(next, cap);
  return next;
}

}  // namespace

int renderCommand(Args& args) {
  const std::string out = args.take("--output", "-o").value_or("");
  const float exposure = parseFloat(args.take("--exposure").value_or("0"), "--exposure");
  const bool quiet = args.takeFlag("--quiet");
  const unsigned layers = parseLayers(args.take("--layers").value_or("none"));
  const std::optional<std::string> compressionFlag = args.take("--exr-compression");
  const ExrCompression compression =
      compressionFlag ? parseCompression(*compressionFlag) : kDefaultCompression;
  const std::optional<std::string> targetFlag = args.take("--target-relmse");
  const std::vector<SettingField> flags = args.takeSettingFlags();
  const SceneOptions sceneOptions = takeSceneOptions(args);
  const std::vector<std::string> pos = args.positionals();
  if (pos.size() > 1)
    throw UsageError("render takes one scene file, got " + std::to_string(pos.size()));
  const double target = targetFlag ? parseTargetRelMse(*targetFlag) : 0.0;
  const LoadedScene loaded = loadScene(pos.empty() ? "" : pos[0], sceneOptions);
  RenderSettings settings = settingsFor(*loaded.scene, flags);
  int cap = settings.spp;  // --target-relmse: the spp cap (0: none)
  if (targetFlag) {
    // Only --spp on the command line caps a render towards a target (not the scene file's spp).
    const bool sppGiven = std::any_of(flags.begin(), flags.end(),
                                      [](const SettingField& f) { return f.key == "spp"; });
    cap = sppGiven ? settings.spp : 0;
    // zsobol lays its pattern out for the spp target: fix it before the target moves.
    if (settings.sampler == SamplerType::ZSobol && settings.samplerSpp == 0)
      settings.samplerSpp = cap > 0 ? cap : 1024;
    const int first = int(RelMseEstimate::kMinSpp);
    settings.spp = cap > 0 ? std::min(cap, first) : first;
  }
  if (settings.spp == 0 && settings.timeLimit == 0)
    throw UsageError(
        "give --spp N, --time S or --target-relmse X (an unbounded render needs the viewer)");
  const std::string exrPath = out.empty() ? loaded.name + ".exr" : out;
  const std::string pngPath = fs::path(exrPath).replace_extension(".png").string();
  checkWritableFolder(exrPath);
  if (fs::is_directory(pngPath)) throw UsageError(pngPath + " (the PNG beside -o) is a folder");
  {
    const CameraDesc cam = loaded.scene->camera();
    checkFilmMemory(settings.width > 0 ? settings.width : cam.width,
                    settings.height > 0 ? settings.height : cam.height, layers);
  }

  RenderSession session(loaded.scene, settings, loaded.scene->camera());
  session.enableLayers(layers);
  const bool tty = ::isatty(STDERR_FILENO);
  session.start();
  auto lastPrint = std::chrono::steady_clock::now();
  RelMseEstimate estimate;
  bool reached = false;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const SessionStats st = session.stats();
    if (st.finished) {
      if (!targetFlag || st.spp < st.targetSpp) break;  // done, or stopped by --time
      // Towards the target: check at each spp target reached, go on to the next. continueTo
      // adds exactly the samples a render with the higher target draws, so where it stops
      // depends only on the seed and settings, not on the machine.
      estimate = estimateOf(session, session.camera().height);
      if (estimate.valid() && estimate.relMse() <= target) {
        reached = true;
        break;
      }
      if (cap > 0 && st.spp >= cap) break;
      const int next = estimate.valid()
                           ? nextTarget(st.spp, estimate.relMse(), target, cap)
                           : (cap > 0 ? std::min(cap, 2 * st.spp) : 2 * st.spp);
      if (!session.continueTo(next)) break;
      continue;
    }
    const auto now = std::chrono::steady_clock::now();
    if (!quiet && now - lastPrint > std::chrono::milliseconds(tty ? 250 : 5000)) {
      printProgress(st, tty, false);
      lastPrint = now;
    }
  }
  session.stop();
  const SessionStats st = session.stats();
  if (!quiet) printProgress(st, tty, true);

  if (targetFlag) {
    if (estimate.pixels() == 0) estimate = estimateOf(session, session.camera().height);
    const bool unbiased = relMseEstimateIsUnbiased(settings.sampler);
    char what[256];
    std::snprintf(what, sizeof what, "estimated relMSE %.4g %s the target %.4g at %d spp%s",
                  estimate.relMse(), reached ? "reached" : "has not reached", target, st.spp,
                  estimate.valid() ? "" : " (too few samples to trust the estimate)");
    std::fprintf(stderr, "%s%s\n", reached ? "" : "warning: ", what);
    if (!unbiased)
      std::fprintf(stderr,
                   "note: --sampler %s: the estimate (the film's variance / spp) treats the "
                   "samples as independent and overstates a low-discrepancy render's error, so "
                   "the render likely ran past the target\n",
                   name(settings.sampler));
  }

  // The EXR and the PNG in one pass over the film, band by band (no copy of the whole film):
  // the PNG's bands are tone mapped and compressed on a thread of their own meanwhile.
  Metadata meta = renderMetadata(*loaded.scene, targetFlag ? session.settings() : settings,
                                 session.camera(), st);
  if (targetFlag) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", target);
    meta.emplace_back("paprsek.target_relmse", buf);
    std::snprintf(buf, sizeof buf, "%.9g", estimate.relMse());
    meta.emplace_back("paprsek.estimated_relmse", buf);
  }
  const CameraDesc cam = session.camera();
  const FilmRows rows = [&](int y0, int y1) { return session.snapshotRows(kLayerAll, y0, y1); };
  const auto t0 = std::chrono::steady_clock::now();
  uint64_t exrBytes = 0;
  double pngSeconds = 0;
  std::string pngError;
  std::unique_ptr<PngBands> png;
  try {
    png = std::make_unique<PngBands>(pngPath, cam.width, cam.height, exposure);
  } catch (const IoError& e) {
    pngError = e.what();
  }
  try {
    exrBytes = writeFilmExr(
        exrPath, cam.width, cam.height, meta, rows,
        [&](const FilmSnapshot& band) {
          if (png) png->push(band);
        },
        compression);
  } catch (const IoError& e) {
    png.reset();
    // Never lose a finished render: fall back to the temporary folder, then the working one.
    std::fprintf(stderr, "paprsek: %s\n", e.what());
    const std::string name = loaded.name + "-" + std::to_string(::getpid()) + ".exr";
    std::error_code ec;
    const fs::path tmp = fs::temp_directory_path(ec);
    for (const fs::path& fallback : {tmp.empty() ? fs::path(name) : tmp / name, fs::path(name)}) {
      try {
        writeFilmExr(fallback.string(), cam.width, cam.height, meta, rows, {}, compression);
        std::fprintf(stderr, "paprsek: the render was saved to %s instead\n", fallback.c_str());
        return 1;
      } catch (const IoError& e2) {
        std::fprintf(stderr, "paprsek: %s\n", e2.what());
      }
    }
    throw IoError(exrPath, "the render could not be saved anywhere");
  }
  try {
    if (png) pngSeconds = png->finish();
  } catch (const IoError& e) {
    pngError = e.what();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!pngError.empty()) {
    std::fprintf(stderr, "paprsek: %s (the EXR %s was written)\n", pngError.c_str(),
                 exrPath.c_str());
    return 1;
  }
  if (!quiet)
    std::fprintf(stderr,
                 "wrote %s and %s (EXR %.1f MB %s; both written in %.2f s, the PNG %.2f s "
                 "after the EXR)\n",
                 exrPath.c_str(), pngPath.c_str(), double(exrBytes) * 1e-6, name(compression),
                 seconds, pngSeconds);
  return 0;
}

}  // namespace paprsek::cli
