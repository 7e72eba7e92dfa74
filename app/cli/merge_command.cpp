// `paprsek merge A.exr B.exr ... -o OUT.exr`: combines independent renders of one scene and
// settings (e.g. the jobs of `paprsek reference --job J --jobs K`) into the render of all their
// samples: spp-weighted mean, pooled variance, summed statistics. Refuses renders of different
// scenes, cameras or settings, and renders that share samples. Writes OUT.exr and a PNG beside.
// `--expect RANGES` (e.g. "0:0+256", what `paprsek reference ... --print-range` prints) refuses
// a set that lacks some of those samples, naming them: the merge of a job array with a job
// missing or cut short. With --expect a single render is accepted (a job array of one).
#include <cstdio>
#include <filesystem>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/output.h"
#include "io/png.h"
#include "snapshot/render_merge.h"
#include "snapshot/sample_ranges.h"
#include "snapshot/snapshot.h"

namespace paprsek::cli {

int mergeCommand(Args& args) {
  const std::optional<std::string> out = args.take("--output", "-o");
  const float exposure = parseFloat(args.take("--exposure").value_or("0"), "--exposure");
  const std::optional<std::string> expectText = args.take("--expect");
  const bool quiet = args.takeFlag("--quiet");
  const std::vector<std::string> inputs = args.positionals();
  if (!out) throw UsageError("merge needs -o OUT.exr");
  std::optional<std::vector<SampleRange>> expected;
  if (expectText) {
    expected = parseSampleRanges(*expectText);
    if (!expected || expected->empty())
      throw UsageError("--expect: '" + *expectText +
                       "' is not a list of sample ranges SEED:FIRST+COUNT[,...]");
  }
  if (inputs.size() < (expected ? 1u : 2u))
    throw UsageError(expected ? "merge needs at least one render"
                              : "merge needs at least two renders");
  checkWritableFolder(*out);

  std::vector<RenderFile> files;
  for (const std::string& path : inputs) files.push_back({path, readExr(path)});
  MergedRender merged;
  try {
    merged = mergeRenders(files);
  } catch (const MergeError& e) {
    std::fprintf(stderr, "paprsek: cannot merge: %s\n", e.what());
    return 1;
  }
  if (expected) {
    const std::vector<SampleRange> have = sampleRangesOf({*out, merged.image});
    const std::vector<SampleRange> missing = missingSampleRanges(*expected, have);
    if (!missing.empty()) {
      std::fprintf(stderr,
                   "paprsek: cannot merge: incomplete: samples %s are missing (expected %s, "
                   "the %zu renders hold %s)\n",
                   formatSampleRanges(missing).c_str(), expectText->c_str(), files.size(),
                   formatSampleRanges(have).c_str());
      return 1;
    }
  }
  for (const std::string& w : merged.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  writeExr(*out, merged.image);
  const FilmSnapshot snap = exrToSnapshot(merged.image);
  const std::string png = std::filesystem::path(*out).replace_extension(".png").string();
  writePng(png, snap.width, snap.height, snap.mean, exposure);
  if (!quiet) {
    const std::string* spp = merged.image.attribute("paprsek.spp");
    const std::string* ranges = merged.image.attribute("paprsek.sample_ranges");
    std::fprintf(stderr, "merged %zu renders: %s spp (samples %s) -> %s and %s\n", files.size(),
                 spp ? spp->c_str() : "?", ranges ? ranges->c_str() : "?", out->c_str(),
                 png.c_str());
    // What the error layers estimate (metrics/reference_noise.h).
    const std::string* reps = merged.image.attribute("paprsek.replicates");
    const std::string* sampler = merged.image.attribute("paprsek.setting.sampler");
    if (reps)
      std::fprintf(stderr,
                   "%s independently seeded replicates: layer mean_variance estimates the "
                   "variance of each pixel's mean from their spread (valid under any sampler)\n",
                   reps->c_str());
    else if (sampler && (*sampler == "sobol" || *sampler == "zsobol"))
      std::fprintf(stderr,
                   "note: the pooled variance is an independent-samples estimate; under %s the "
                   "real error is usually far lower (merge renders of different --seed and equal "
                   "spp for a direct estimate)\n",
                   sampler->c_str());
  }
  return 0;
}

}  // namespace paprsek::cli
