// `paprsek reference [SCENE] --spp N -o ref.exr [--checkpoint C] [--job J --jobs K] [--resume]`:
// a long render for error measurements, written as a checkpoint every C spp so that a crash
// loses at most one checkpoint's work. The samples [first-sample, first-sample + N) can be
// split into K jobs (a job array on many machines): job J renders its share of the range and
// `paprsek merge` combines the parts exactly. --resume continues an interrupted reference from
// its last checkpoint (same scene and settings, checked like merge does). --print-range prints
// the samples of the whole reference (all K jobs), e.g. "0:0+256", and renders nothing: what
// `paprsek merge --expect` checks a job array's parts against. --target-relmse X ends it early
// at the first checkpoint whose relMSE estimated from its own variance
// (metrics/estimated_error.h) is at most X (one job only: a part's error is not the merge's).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/output.h"
#include "io/io_error.h"
#include "io/png.h"
#include "metrics/estimated_error.h"
#include "session/render_session.h"
#include "snapshot/render_merge.h"
#include "snapshot/snapshot.h"

namespace paprsek::cli {
namespace {

int parseCount(const std::optional<std::string>& v, const std::string& flag, int fallback, int lo) {
  if (!v) return fallback;
  char* end = nullptr;
  const long n = std::strtol(v->c_str(), &end, 10);
  if (v->empty() || *end || n < lo || n > (1 << 30))
    throw UsageError(flag + ": '" + *v + "' is not a whole number >= " + std::to_string(lo));
  return int(n);
}

}  // namespace

int referenceCommand(Args& args) {
  const std::optional<std::string> out = args.take("--output", "-o");
  const int checkpoint = parseCount(args.take("--checkpoint"), "--checkpoint", 0, 1);
  const int jobs = parseCount(args.take("--jobs"), "--jobs", 1, 1);
  const int job = parseCount(args.take("--job"), "--job", 0, 0);
  const bool resume = args.takeFlag("--resume");
  const bool printRange = args.takeFlag("--print-range");
  const bool quiet = args.takeFlag("--quiet");
  const std::optional<std::string> targetFlag = args.take("--target-relmse");
  const unsigned layers = parseLayers(args.take("--layers").value_or("none"));
  const std::vector<SettingField> flags = args.takeSettingFlags();
  const SceneOptions sceneOptions = takeSceneOptions(args);
  const std::vector<std::string> pos = args.positionals();
  if (pos.size() > 1)
    throw UsageError("reference takes one scene file, got " + std::to_string(pos.size()));
  if (!out && !printRange) throw UsageError("reference needs -o FILE.exr");
  if (job >= jobs)
    throw UsageError("--job " + std::to_string(job) + " must be below --jobs " +
                     std::to_string(jobs));
  bool sppGiven = false;
  for (const SettingField& f : flags) {
    if (f.key == "time")
      throw UsageError("reference renders a sample count: use --spp, not --time");
    sppGiven = sppGiven || f.key == "spp";
  }
  if (!sppGiven) throw UsageError("reference needs --spp N (the total of all jobs)");
  const double target = targetFlag ? parseTargetRelMse(*targetFlag) : 0.0;
  if (targetFlag) {
    if (jobs > 1)
      throw UsageError(
          "--target-relmse needs one job: the error of a part is not that of the "
          "merged reference (give --jobs 1)");
  }
  if (!printRange) checkWritableFolder(*out);

  const LoadedScene loaded = loadScene(pos.empty() ? "" : pos[0], sceneOptions);
  RenderSettings settings = settingsFor(*loaded.scene, flags);
  if (printRange) {
    const SampleRange all{settings.seed, uint64_t(settings.firstSample), uint64_t(settings.spp)};
    std::printf("%s\n", formatSampleRanges({all}).c_str());
    return 0;
  }
  if (isBiased(settings.survival))
    std::fprintf(stderr, "warning: --survival %s is biased: the reference will be too\n",
                 name(settings.survival));
  // This job's share of the samples [first, first + spp).
  const int total = settings.spp;
  // zsobol lays its pattern out for the whole count, in every job alike (sampling/sampler.h);
  // a resume towards a larger total is then refused as a different layout, as it must be.
  if (settings.sampler == SamplerType::ZSobol && settings.samplerSpp == 0)
    settings.samplerSpp = total;
  const int jobFirst = settings.firstSample + int(int64_t(total) * job / jobs);
  const int jobEnd = settings.firstSample + int(int64_t(total) * (job + 1) / jobs);

  // Resume: the existing file must hold the beginning of this job's range.
  std::optional<RenderFile> done;
  int start = jobFirst;
  if (resume && std::filesystem::exists(*out)) {
    done = RenderFile{*out, readExr(*out)};
    const auto ranges = sampleRangesOf(*done);
    if (ranges.size() != 1 || ranges[0].seed != settings.seed ||
        ranges[0].first != uint64_t(jobFirst) || ranges[0].end() > uint64_t(jobEnd))
      throw UsageError("--resume: " + *out + " holds samples " + formatSampleRanges(ranges) +
                       ", not the start of this job's range " + std::to_string(settings.seed) +
                       ":" + std::to_string(jobFirst) + "+" + std::to_string(jobEnd - jobFirst));
    start = int(ranges[0].end());
    if (!quiet)
      std::fprintf(stderr, "resuming %s at sample %d of %d..%d\n", out->c_str(), start, jobFirst,
                   jobEnd);
  }
  if (start >= jobEnd) {
    if (!quiet) std::fprintf(stderr, "%s is complete\n", out->c_str());
    return 0;
  }

  settings.firstSample = start;
  const int spp = jobEnd - start;
  const int step = checkpoint > 0 ? checkpoint : std::max(1, spp / 16);
  settings.spp = std::min(step, spp);
  {
    const CameraDesc cam = loaded.scene->camera();
    checkFilmMemory(settings.width > 0 ? settings.width : cam.width,
                    settings.height > 0 ? settings.height : cam.height, layers);
  }
  RenderSession session(loaded.scene, settings, loaded.scene->camera());
  session.enableLayers(layers);
  session.start();
  for (;;) {
    session.wait();
    const SessionStats st = session.stats();
    RenderFile part{"(this render)", snapshotToExr(session.snapshot(),
                                                   renderMetadata(*loaded.scene, session.settings(),
                                                                  session.camera(), st))};
    const ExrImage image = done ? mergeRenders({*done, std::move(part)}).image : part.image;
    RelMseEstimate estimate;
    if (targetFlag) {
      estimate = estimateRelMse(exrToSnapshot(image));
      ExrImage marked = image;
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.9g", target);
      marked.attributes.emplace_back("paprsek.target_relmse", buf);
      std::snprintf(buf, sizeof buf, "%.9g", estimate.relMse());
      marked.attributes.emplace_back("paprsek.estimated_relmse", buf);
      writeExr(*out, marked);
    } else {
      writeExr(*out, image);
    }
    if (!quiet) {
      const double eta = st.spp > 0 ? st.seconds * (double(spp) / st.spp - 1.0) : 0.0;
      std::fprintf(stderr, "checkpoint %s: samples %d..%d | %.2f Mrays/s | %s | ETA %s\n",
                   out->c_str(), jobFirst, start + st.spp - 1,
                   st.seconds > 0 ? st.rays / st.seconds * 1e-6 : 0.0,
                   formatSeconds(st.seconds).c_str(), formatSeconds(eta).c_str());
    }
    if (targetFlag && estimate.valid() && estimate.relMse() <= target) {
      if (!quiet)
        std::fprintf(stderr, "estimated relMSE %.4g reached the target %.4g at sample %d%s\n",
                     estimate.relMse(), target, start + st.spp - 1,
                     relMseEstimateIsUnbiased(settings.sampler)
                         ? ""
                         : " (an independent-samples estimate: it overstates the error of this "
                           "low-discrepancy sampler)");
      break;
    }
    if (st.spp >= spp) {
      if (targetFlag)
        std::fprintf(stderr,
                     "warning: estimated relMSE %.4g has not reached the target %.4g "
                     "in --spp %d\n",
                     estimate.relMse(), target, total);
      break;
    }
    session.continueTo(std::min(spp, st.spp + step));
  }
  session.stop();
  const std::string png = std::filesystem::path(*out).replace_extension(".png").string();
  const FilmSnapshot final = exrToSnapshot(readExr(*out));
  writePng(png, final.width, final.height, final.mean);
  if (!quiet) std::fprintf(stderr, "wrote %s and %s\n", out->c_str(), png.c_str());
  return 0;
}

}  // namespace paprsek::cli
