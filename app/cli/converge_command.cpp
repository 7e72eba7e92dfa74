// `paprsek converge [SCENE] --ref REF.exr (--time S | --spp N) --config 'k=v ...' [--config ...]
//  [-o PREFIX] [settings flags for all configurations]`: for each configuration, renders
// progressively and measures the error against the reference at 1, 2, 4, ... spp until S
// seconds of rendering are spent (the last point is where the time ran out) or N spp are
// reached. Writes PREFIX.csv (every point), PREFIX.md (efficiency table), PREFIX.gp and
// PREFIX.png (log-log plot, through gnuplot when it is installed).
//
// Spread over jobs (e.g. scripts/slurm/submit-converge.sh): `--only I` measures configuration I
// (0-based) of the same command line and writes PREFIX.part-I.json (metrics/convergence_part.h)
// instead; `paprsek converge --combine PART.json ... -o PREFIX` then writes the four files of
// one converge over all of them, refusing parts of different sweeps and naming missing ones.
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
#include "metrics/convergence.h"
#include "metrics/convergence_part.h"
#include "metrics/reference_noise.h"
#include "scene/scene_fingerprint.h"
#include "session/convergence_run.h"
#include "snapshot/render_merge.h"
#include "snapshot/snapshot.h"

namespace paprsek::cli {
namespace {

bool hasKey(const std::vector<SettingField>& f, const std::string& key) {
  for (const SettingField& x : f)
    if (x.key == key) return true;
  return false;
}

/// PREFIX.csv, .md, .gp and .png (through gnuplot); the table also goes to stdout.
void writeOutputs(const std::string& prefix, const std::vector<ConvergenceCurve>& curves,
                  const ConvergenceInfo& info, bool quiet) {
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
}

/// `converge --combine PART.json ... -o PREFIX`.
int combineParts(const std::vector<std::string>& paths, const std::optional<std::string>& prefix,
                 bool quiet) {
  if (!prefix) throw UsageError("converge --combine needs -o PREFIX");
  if (paths.empty())
    throw UsageError("converge --combine needs the part files (PREFIX.part-I.json)");
  checkWritableFolder(*prefix + ".csv");
  std::vector<ConvergencePart> parts;
  try {
    for (const std::string& p : paths) parts.push_back(parseConvergencePart(readFile(p), p));
    const CombinedConvergence all = combineConvergenceParts(parts, paths);
    writeOutputs(*prefix, all.curves, all.info, quiet);
  } catch (const ConvergencePartError& e) {
    std::fprintf(stderr, "paprsek: cannot combine: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace

int convergeCommand(Args& args) {
  const std::optional<std::string> refPath = args.take("--ref");
  std::vector<std::string> configTexts;
  while (auto c = args.take("--config")) configTexts.push_back(*c);
  const std::optional<std::string> prefixArg = args.take("--output", "-o");
  const std::optional<std::string> onlyArg = args.take("--only");
  const bool combine = args.takeFlag("--combine");
  const bool quiet = args.takeFlag("--quiet");
  const std::vector<SettingField> common = args.takeSettingFlags();
  const SceneOptions sceneOptions = takeSceneOptions(args);
  const std::vector<std::string> pos = args.positionals();
  if (combine) {
    if (refPath || !configTexts.empty() || onlyArg || !common.empty())
      throw UsageError(
          "converge --combine takes only part files and -o PREFIX (the parts hold "
          "the sweep's settings)");
    return combineParts(pos, prefixArg, quiet);
  }
  if (pos.size() > 1)
    throw UsageError("converge takes one scene file, got " + std::to_string(pos.size()));
  if (!refPath) throw UsageError("converge needs --ref REF.exr (see paprsek reference)");
  if (!hasKey(common, "time") && !hasKey(common, "spp"))
    throw UsageError("converge needs --time S or --spp N (per configuration)");
  if (configTexts.empty()) configTexts.push_back("direct=mis");
  std::optional<size_t> only;
  if (onlyArg) {
    char* end = nullptr;
    const long i = std::strtol(onlyArg->c_str(), &end, 10);
    if (onlyArg->empty() || *end || i < 0 || size_t(i) >= configTexts.size())
      throw UsageError("--only: '" + *onlyArg + "' is not a configuration index 0.." +
                       std::to_string(configTexts.size() - 1) + " (there are " +
                       std::to_string(configTexts.size()) + " configurations)");
    only = size_t(i);
  }
  std::vector<std::vector<SettingField>> configs;
  for (const std::string& t : configTexts) {
    std::vector<SettingField> f;
    const std::string err = parseConfig(t, f);
    if (!err.empty()) throw UsageError("--config '" + t + "': " + err);
    if (hasKey(f, "spp") || hasKey(f, "time") || hasKey(f, "first-sample"))
      throw UsageError("--config '" + t + "': spp, time and first-sample are converge's own");
    configs.push_back(std::move(f));
  }

  const LoadedScene loaded = loadScene(pos.empty() ? "" : pos[0], sceneOptions);
  const std::string prefix = prefixArg.value_or(loaded.name + "-converge");
  const std::string partPath =
      only ? prefix + ".part-" + std::to_string(*only) + ".json" : std::string();
  checkWritableFolder(only ? partPath : prefix + ".csv");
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
    if (only && i != *only) continue;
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
  info.sppBudget = hasKey(common, "spp") ? settingsFor(*loaded.scene, common).spp : 0;
  info.threads = threads;
  info.referenceNoiseRelMse = referenceNoiseRelMse(ref);
  info.referenceNoiseBasis = referenceNoiseBasis(refFile.image);

  if (only) {
    ConvergencePart part{int(*only), configTexts, info, curves.front()};
    writeFileAtomic(partPath, convergencePartJson(part));
    if (!quiet) std::fprintf(stderr, "wrote %s\n", partPath.c_str());
    return 0;
  }
  writeOutputs(prefix, curves, info, quiet);
  return 0;
}

}  // namespace paprsek::cli
