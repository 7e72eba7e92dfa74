#include "viewer/ui/setting_choices.h"

#include <cstdio>
#include <cstdlib>

namespace paprsek::viewer {
namespace {

template <size_t N>
std::vector<const char*> names(const std::array<const char*, N>& table) {
  return {table.begin(), table.end()};
}

}  // namespace

// One line per choice field of RenderSettings (tests/viewer/setting_choices_test.cpp fails when
// a field with named values has none).
std::vector<const char*> settingChoices(const std::string& key) {
  if (key == "estimator") return names(kEstimatorNames);
  if (key == "direct") return names(kDirectTechniqueNames);
  if (key == "heuristic") return names(kMisHeuristicNames);
  if (key == "lights") return names(kLightSelectionNames);
  if (key == "survival") return names(kSurvivalNames);
  if (key == "env-sampling") return names(kEnvSamplingNames);
  if (key == "sampler") return names(kSamplerNames);
  if (key == "light-sampling") return names(kLightSamplingNames);
  if (key == "tree-importance") return names(kTreeImportanceNames);
  if (key == "guiding") return names(kGuidingNames);
  if (key == "guide-mix") return names(kGuideMixNames);
  return {};
}

bool settingMatters(const RenderSettings& s, const std::string& key) {
  if (key == "heuristic") return s.direct == DirectTechnique::Mis;
  if (key == "threshold") return s.survival == Survival::Threshold;
  if (key == "guide-probability" || key == "guide-mix") return s.guiding != Guiding::Off;
  if (key == "sampler-spp") return s.sampler == SamplerType::ZSobol;
  if (key == "tree-importance")
    return s.lights == LightSelection::Tree || s.lights == LightSelection::Auto;
  // (A learned survival plays roulette from rr-start only in its first iteration.)
  if (key == "rr-start")
    return s.survival == Survival::RrAlbedo || s.survival == Survival::RrRatio ||
           s.survival == Survival::RrThroughput || isLearned(s.survival);
  return true;
}

std::string settingDisplayValue(const RenderSettings& s, const SettingField& f) {
  char* end = nullptr;
  const double v = std::strtod(f.value.c_str(), &end);
  if (f.value.empty() || *end || f.value.find_first_of(".eE") == std::string::npos) return f.value;
  for (int digits = 3; digits <= 9; ++digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    RenderSettings probe = s;
    if (setField(probe, f.key, buf).empty() && probe == s) return buf;
  }
  return f.value;
}

const char* settingHelp(const std::string& key) {
  if (key == "estimator")
    return "the bundle the settings start from: best (measured defaults) or lecture (independent "
           "samples, roulette from the first hit, balance heuristic, power pick, area sampling)";
  if (key == "direct")
    return "direct light: MIS of both techniques, BSDF sampling or light sampling";
  if (key == "heuristic") return "MIS weights: balance or power (exponent 2) heuristic";
  if (key == "lights")
    return "which lights get a shadow ray at a vertex: all, or one emitter picked uniformly, by "
           "power, by the lecture's heuristic, by the light tree (power, distance, orientation), "
           "or auto: the tree with many emitters or a glossy surface, power otherwise";
  if (key == "survival") return "how paths end (the rr-* strategies are unbiased)";
  if (key == "env-sampling") return "how the environment is sampled";
  if (key == "sampler")
    return "random numbers: independent PCG32, Owen-scrambled Sobol', Sobol' with blue-noise "
           "pixel order, or one sequence for all pixels";
  if (key == "sampler-spp")
    return "zsobol: the spp its blue noise is laid out for (0: the spp target)";
  if (key == "light-sampling")
    return "emitting triangles sampled by area, by solid angle, or by solid angle where large";
  if (key == "tree-importance")
    return "light tree: weigh nodes by the BSDF's lobe (glossy: near the mirror direction) or "
           "by the cosine alone";
  if (key == "max-depth")
    return "scattering vertices per path (a safety cap for unbiased strategies)";
  if (key == "guiding")
    return "path guiding: directions also drawn from the incident light learned per region";
  if (key == "guide-probability")
    return "share of the directions drawn from the guide (under guide-mix learned: until a "
           "region has learned its own)";
  if (key == "guide-mix")
    return "the guide's share learned per region (least second moment) or fixed everywhere";
  if (key == "rr-start") return "first vertex where Russian roulette may end a path";
  if (key == "threshold") return "throughput cut-off of the threshold strategy";
  if (key == "width" || key == "height") return "film resolution (0: the scene camera's)";
  if (key == "seed") return "random seed";
  if (key == "spp") return "target samples per pixel (0: until stopped)";
  if (key == "time") return "time limit in seconds (0: none)";
  if (key == "threads") return "worker threads (0: all cores)";
  return "";
}

}  // namespace paprsek::viewer
