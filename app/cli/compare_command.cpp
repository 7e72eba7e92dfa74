// `paprsek compare IMG REF [--error-png FILE] [--range LO:HI] [--regions FILE]`: error metrics
// of an image against a reference (tev's definitions, metrics/error_metrics.h), the part of
// them the reference's own noise explains, optionally a false-colour PNG of the per-pixel
// relative squared error on a log10 scale, and the metrics inside named regions
// (metrics/image_regions.h). Warns on stderr when the two are not of the same scene and camera
// (snapshot/render_view.h): the metrics then compare different pictures.
#include <cstdio>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/output.h"
#include "io/png.h"
#include "metrics/error_metrics.h"
#include "metrics/false_colour.h"
#include "metrics/image_regions.h"
#include "metrics/reference_noise.h"
#include "snapshot/render_merge.h"
#include "snapshot/render_view.h"
#include "snapshot/snapshot.h"

namespace paprsek::cli {
namespace {

std::string sppOf(const ExrImage& img) {
  const std::string* spp = img.attribute("paprsek.spp");
  return spp ? *spp + " spp" : "no paprsek metadata";
}

// The warning when IMG and REF do not show the same view, or when that cannot be checked.
void warnIfNotComparable(const std::string& imgPath, const ExrImage& img,
                         const std::string& refPath, const ExrImage& ref) {
  std::string imgProblem, refProblem;
  const auto iv = renderViewFromMetadata(img.attributes, &imgProblem);
  const auto rv = renderViewFromMetadata(ref.attributes, &refProblem);
  for (const auto& [path, problem] : {std::pair{&imgPath, &imgProblem}, {&refPath, &refProblem}})
    if (!problem->empty())
      std::fprintf(stderr, "warning: %s: %s; cannot check that both show the same view\n",
                   path->c_str(), problem->c_str());
  if (iv && rv) {
    if (const std::string d = renderViewDifference(*rv, *iv); !d.empty())
      std::fprintf(stderr,
                   "warning: %s is not comparable with the reference %s: %s; the metrics below "
                   "compare different pictures\n",
                   imgPath.c_str(), refPath.c_str(), d.c_str());
  } else if (imgProblem.empty() && refProblem.empty()) {
    std::fprintf(stderr,
                 "note: %s has no paprsek camera metadata; cannot check that both show the same "
                 "scene and camera\n",
                 (iv ? refPath : imgPath).c_str());
  }
}

}  // namespace

int compareCommand(Args& args) {
  const std::optional<std::string> errorPng = args.take("--error-png");
  const std::string range = args.take("--range").value_or("-6:0");
  const std::optional<std::string> regionsFile = args.take("--regions");
  const std::vector<std::string> pos = args.positionals();
  if (pos.size() != 2) throw UsageError("compare takes IMG and REF (two EXR files)");
  const size_t colon = range.find(':');
  if (colon == std::string::npos) throw UsageError("--range: give LO:HI (log10), e.g. -6:0");
  const float lo = parseFloat(range.substr(0, colon), "--range");
  const float hi = parseFloat(range.substr(colon + 1), "--range");
  if (!(hi > lo)) throw UsageError("--range: HI must exceed LO");
  if (errorPng) checkWritableFolder(*errorPng, "--error-png");

  const ExrImage imgExr = readExr(pos[0]), refExr = readExr(pos[1]);
  if (imgExr.width != refExr.width || imgExr.height != refExr.height)
    throw UsageError(pos[0] + " is " + std::to_string(imgExr.width) + " x " +
                     std::to_string(imgExr.height) + " but " + pos[1] + " is " +
                     std::to_string(refExr.width) + " x " + std::to_string(refExr.height));
  if (imgExr.attribute("paprsek.spp") && refExr.attribute("paprsek.spp")) {
    const auto a = sampleRangesOf({pos[0], imgExr}), b = sampleRangesOf({pos[1], refExr});
    if (findOverlap(a, b))
      std::fprintf(stderr,
                   "warning: %s and %s share samples (same seed and sample indices): "
                   "the error below is underestimated\n",
                   pos[0].c_str(), pos[1].c_str());
  }
  warnIfNotComparable(pos[0], imgExr, pos[1], refExr);
  const FilmSnapshot img = exrToSnapshot(imgExr), ref = exrToSnapshot(refExr);
  const ErrorMetrics m = computeErrorMetrics(img.mean, ref.mean);

  std::printf("image      %s (%s)\n", pos[0].c_str(), sppOf(imgExr).c_str());
  std::printf("reference  %s (%s)\n", pos[1].c_str(), sppOf(refExr).c_str());
  std::printf("MSE        %.6e\n", m.mse);
  std::printf("relMSE     %.6e\n", m.relMse);
  std::printf("relAE      %.6e\n", m.relAe);
  std::printf("AE         %.6e\n", m.ae);
  std::printf("NaN/Inf    %llu pixel(s)\n", (unsigned long long)m.nonFinite);
  if (const auto floor = referenceNoiseRelMse(ref)) {
    std::printf("reference noise: relMSE %.3e (%.1f%% of the measured; %s)\n", *floor,
                m.relMse > 0 ? 100.0 * *floor / m.relMse : 0.0,
                referenceNoiseBasis(refExr).c_str());
  }
  if (regionsFile) {
    std::printf("%-24s %8s %14s %14s %14s\n", "region", "pixels", "MSE", "relMSE", "relAE");
    for (const ImageRegion& r : loadImageRegions(*regionsFile)) {
      const ErrorMetrics rm = regionErrorMetrics(img.mean, ref.mean, img.width, img.height, r);
      std::printf("%-24s %8llu %14.6e %14.6e %14.6e\n", r.name.c_str(),
                  (unsigned long long)rm.pixels, rm.mse, rm.relMse, rm.relAe);
    }
  }
  if (errorPng) {
    const std::vector<float> e = relativeSquaredErrorImage(img.mean, ref.mean);
    writePngRgb8(*errorPng, img.width, img.height, falseColourLog10(e, lo, hi));
    std::printf("wrote %s (relative squared error, log10 from %g to %g)\n", errorPng->c_str(), lo,
                hi);
  }
  return 0;
}

}  // namespace paprsek::cli
