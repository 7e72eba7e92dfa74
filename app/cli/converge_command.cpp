// `paprsek converge [SCENE] --ref REF.exr --time S --config 'k=v ...' [--config ...]
//  [-o PREFIX] [settings flags for all configurations]`: for each configuration, renders
// progressively and measures the error against the reference at 1, 2, 4, ... spp until S
// seconds of rendering are spent (the last point is where the time ran out). Writes PREFIX.csv
// (every point), PREFIX.md (efficiency table), PREFIX.gp and PREFIX.png (log-log plot, through
// gnuplot when it is installed).
//
// Time is honest: the session is stopped while the error is computed (RenderSession::
// continueTo), and its clock only runs while it renders. The configurations render with a seed
// the reference does not use, so their samples are independent of it.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <thread>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/output.h"
#include "io/atomic_file.h"
#include "io/render_merge.h"
#include "io/snapshot.h"
#include "metrics/convergence.h"
#include "metrics/reference_noise.h"
#include "scene/scene_fingerprint.h"
#include "session/convergence_run.h"

namespace paprsek::cli {
namespace {

bool hasKey(const std::vector<SettingField>& f, const std::string& key) {
  for (const SettingField& x : f)
    if (x.key == key) return true;
  return false;
}

}  // namespace

int convergeCommand(Args& args) {
  const std::optional<std::string> refPath = args.take("--ref");
  std::vector<std::string> configTexts;
  while (auto c = args.take("--config")) configTexts.push_back(*c);
  const std::optional<std::string> prefixArg = args.take("--output", "-o");
  const bool quiet = args.takeFlag("--quiet");
  const std::vector<SettingField> common = args.takeSettingFlags();
  const std::vector<std::string> pos = args.positionals();
  if (pos.size() > 1)
    throw UsageError("converge takes one scene file, got " + std::to_string(pos.size()));
  if (!refPath) throw UsageError("converge needs --ref REF.exr (see paprsek reference)");
  if (!hasKey(common, "time")) throw UsageError("converge needs --time S (per configuration)");
  if (configTexts.empty()) configTexts.push_back("direct=mis");
  std::vector<std::vector<SettingField>> configs;
  for (const std::string& t : configTexts) {
    std::vector<SettingField> f;
    const std::string err = parseConfig(t, f);
    if (!err.empty()) throw UsageError("--config '" + t + "': " + err);
    if (hasKey(f, "spp") || hasKey(f, "time") || hasKey(f, "first-sample"))
      throw UsageError("--config '" + t + "': spp, time and first-sample are converge's own");
    configs.push_back(std::move(f));
  }

  const LoadedScene loaded = loadScene(pos.empty() ? "" : pos[0]);
  const std::string prefix = prefixArg.value_or(loaded.name + "-converge");
  checkWritableFolder(prefix + ".csv");
  const RenderFile refFile{*refPath, readExr(*refPath)};
  const FilmSnapshot ref = exrToSnapshot(refFile.image);

  // The reference must show this scene, and its samples must be independent of ours.
  const std::string fp = fingerprintHex(sceneFingerprint(*loaded.scene));
  if (const std::string* rfp = refFile.image.attribute("paprsek.scene_fingerprint")) {
    if (*rfp != fp)
      throw UsageError("--ref " + *refPath + " is a render of a different scene (fingerprint " +
                       *rfp + ", this scene " + fp + ")");
  } else {
    std::fprintf(stderr, "warning: %s has no scene fingerprint; cannot check it shows this scene\n",
                 refPath->c_str());
  }
  std::set<uint64_t> refSeeds;
  uint64_t nextSeed = 0;
  if (refFile.image.attribute("paprsek.spp"))
    for (const SampleRange& r : sampleRangesOf(refFile)) {
      refSeeds.insert(r.seed);
      nextSeed = std::max(nextSeed, r.seed + 1);
    }

  std::vector<ConvergenceCurve> curves;
  int threads = 0;
  for (size_t i = 0; i < configs.size(); ++i) {
    std::vector<SettingField> flags = common;
    flags.insert(flags.end(), configs[i].begin(), configs[i].end());
    RenderSettings s = settingsFor(*loaded.scene, flags);
    if (!hasKey(flags, "seed")) s.seed = nextSeed;
    if (refSeeds.count(s.seed))
      throw UsageError("seed " + std::to_string(s.seed) +
                       " is one of the reference's; its "
                       "samples would not be independent of it (omit --seed)");
    const CameraDesc cam = loaded.scene->camera();
    const int w = s.width ? s.width : cam.width, h = s.height ? s.height : cam.height;
    if (w != ref.width || h != ref.height)
      throw UsageError("--ref " + *refPath + " is " + std::to_string(ref.width) + " x " +
                       std::to_string(ref.height) + " but the render is " + std::to_string(w) +
                       " x " + std::to_string(h));
    const int maxSpp = hasKey(common, "spp") ? settingsFor(*loaded.scene, common).spp : 0;
    if (!quiet)
      std::fprintf(stderr, "[%zu/%zu] %s\n", i + 1, configs.size(), configTexts[i].c_str());
    curves.push_back(measureConvergence(
        loaded.scene, s, loaded.scene->camera(), ref.mean, maxSpp, [&](const ConvergencePoint& p) {
          if (quiet) return;
          std::fprintf(stderr, "  %6d spp  %8.2f s  relMSE %.3e  MSE %.3e  NaN/Inf %llu\n", p.spp,
                       p.seconds, p.error.relMse, p.error.mse,
                       (unsigned long long)(p.invalidSamples + p.error.nonFinite));
        }));
    curves.back().label = configTexts[i];
    curves.back().config = configs[i];
    threads = s.threads > 0 ? s.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  }

  ConvergenceInfo info;
  info.scene = loaded.name;
  info.reference = std::filesystem::path(*refPath).filename().string();
  const std::string* refSpp = refFile.image.attribute("paprsek.spp");
  info.referenceSpp = refSpp ? *refSpp : "?";
  info.timeBudget = settingsFor(*loaded.scene, common).timeLimit;
  info.threads = threads;
  info.referenceNoiseRelMse = referenceNoiseRelMse(ref);
  info.referenceNoiseBasis = referenceNoiseBasis(refFile.image);

  const std::string png = prefix + ".png", gp = prefix + ".gp";
  writeFileAtomic(prefix + ".csv", convergenceCsv(curves));
  const std::string table = efficiencyMarkdown(curves, info);
  writeFileAtomic(prefix + ".md", table);
  writeFileAtomic(gp, gnuplotScript(curves, info, std::filesystem::path(png).string()));
  std::fputs(table.c_str(), stdout);
  const std::string cmd = "gnuplot '" + gp + "' 2>&1";
  if (gp.find('\'') == std::string::npos && std::system("command -v gnuplot >/dev/null") == 0 &&
      std::system(cmd.c_str()) == 0) {
    if (!quiet)
      std::fprintf(stderr, "wrote %s.csv, %s.md, %s\n", prefix.c_str(), prefix.c_str(),
                   png.c_str());
  } else {
    std::fprintf(stderr, "warning: no plot (gnuplot missing or failed); run gnuplot %s\n",
                 gp.c_str());
  }
  return 0;
}

}  // namespace paprsek::cli
