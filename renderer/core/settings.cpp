#include "core/settings.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace paprsek {
namespace {

template <typename T>
bool parseNumber(std::string_view text, T& out) {
  if (text.empty()) return false;
  if constexpr (std::is_floating_point_v<T>) {
    // std::from_chars for double is available in GCC 11+; strtod for portability of locale.
    std::string tmp(text);
    char* end = nullptr;
    const double v = std::strtod(tmp.c_str(), &end);
    if (end != tmp.c_str() + tmp.size() || !std::isfinite(v)) return false;
    out = static_cast<T>(v);
    return true;
  } else {
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
    return ec == std::errc() && ptr == text.data() + text.size();
  }
}

template <typename E, size_t N>
std::string setEnum(E& field, std::string_view value, const std::array<const char*, N>& names) {
  if (auto v = parseEnum<E>(value, names)) {
    field = *v;
    return {};
  }
  return "'" + std::string(value) + "' is not one of " + joinNames(names, ", ");
}

template <typename T>
std::string setNumber(T& field, std::string_view value, T lo, T hi) {
  T v{};
  if (!parseNumber(value, v)) return "'" + std::string(value) + "' is not a number";
  if (v < lo || v > hi)
    return "'" + std::string(value) + "' is out of range [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]";
  field = v;
  return {};
}

// Shortest text that reads back as the same value (0.01f prints "0.01", not "0.00999999978").
template <typename T>
std::string formatShortest(T v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

bool RenderSettings::sameEstimator(const RenderSettings& o) const {
  RenderSettings a = *this, b = o;
  a.spp = b.spp = 0;
  a.timeLimit = b.timeLimit = 0;
  a.threads = b.threads = 0;
  a.firstSample = b.firstSample = 0;
  a.estimator = b.estimator;  // a label: the fields are the estimator
  return a == b;
}

bool learnsInIterations(const RenderSettings& s) {
  return isLearned(s.survival) || s.guiding != Guiding::Off;
}

void applyEstimator(RenderSettings& s, Estimator e) {
  s.estimator = e;
  s.direct = DirectTechnique::Mis;
  s.survival = Survival::RrAlbedo;
  s.envSampling = EnvSampling::Mis;
  s.lightSampling = LightSampling::Area;
  s.treeImportance = TreeImportance::Bsdf;
  if (e == Estimator::Lecture) {
    s.sampler = SamplerType::Independent;
    s.rrStartDepth = 1;
    s.heuristic = MisHeuristic::Balance;
    s.lights = LightSelection::Power;
  } else {
    s.sampler = SamplerType::Sobol;
    s.rrStartDepth = 3;
    s.heuristic = MisHeuristic::Power;
    s.lights = LightSelection::Auto;
  }
}

std::vector<SettingField> describe(const RenderSettings& s) {
  return {
      {"estimator", name(s.estimator)},
      {"direct", name(s.direct)},
      {"heuristic", name(s.heuristic)},
      {"lights", name(s.lights)},
      {"survival", name(s.survival)},
      {"env-sampling", name(s.envSampling)},
      {"sampler", name(s.sampler)},
      {"light-sampling", name(s.lightSampling)},
      {"tree-importance", name(s.treeImportance)},
      {"guiding", name(s.guiding)},
      {"guide-probability", formatShortest(s.guideProbability)},
      {"guide-mix", name(s.guideMix)},
      {"sampler-spp", std::to_string(s.samplerSpp)},
      {"max-depth", std::to_string(s.maxDepth)},
      {"rr-start", std::to_string(s.rrStartDepth)},
      {"threshold", formatShortest(s.threshold)},
      {"width", std::to_string(s.width)},
      {"height", std::to_string(s.height)},
      {"seed", std::to_string(s.seed)},
      {"first-sample", std::to_string(s.firstSample)},
      {"spp", std::to_string(s.spp)},
      {"time", formatShortest(s.timeLimit)},
      {"threads", std::to_string(s.threads)},
  };
}

// Limits: resolution up to 16384 per side (a 16k x 16k film already needs ~40 GiB of sums),
// depth up to 100000.
std::string setField(RenderSettings& s, std::string_view key, std::string_view value) {
  // The label only: applyEstimator sets the bundle (the command line's settingsFor and the
  // viewer's panel call it), so reading fields back in any order restores them exactly.
  if (key == "estimator") return setEnum(s.estimator, value, kEstimatorNames);
  if (key == "direct") return setEnum(s.direct, value, kDirectTechniqueNames);
  if (key == "heuristic") return setEnum(s.heuristic, value, kMisHeuristicNames);
  if (key == "lights") return setEnum(s.lights, value, kLightSelectionNames);
  if (key == "survival") return setEnum(s.survival, value, kSurvivalNames);
  if (key == "env-sampling") return setEnum(s.envSampling, value, kEnvSamplingNames);
  if (key == "sampler") return setEnum(s.sampler, value, kSamplerNames);
  if (key == "light-sampling") return setEnum(s.lightSampling, value, kLightSamplingNames);
  if (key == "tree-importance") return setEnum(s.treeImportance, value, kTreeImportanceNames);
  if (key == "guiding") return setEnum(s.guiding, value, kGuidingNames);
  // Below 1: where the guide has learned nothing of a direction the BSDF must still reach it.
  if (key == "guide-probability") return setNumber(s.guideProbability, value, 0.f, 0.95f);
  if (key == "guide-mix") return setEnum(s.guideMix, value, kGuideMixNames);
  if (key == "sampler-spp") return setNumber(s.samplerSpp, value, 0, 1 << 30);
  if (key == "max-depth") return setNumber(s.maxDepth, value, 1, 100000);
  if (key == "rr-start") return setNumber(s.rrStartDepth, value, 1, 100000);
  if (key == "threshold") return setNumber(s.threshold, value, 0.f, 1.f);
  if (key == "width") return setNumber(s.width, value, 0, 16384);
  if (key == "height") return setNumber(s.height, value, 0, 16384);
  if (key == "seed")
    return setNumber(s.seed, value, uint64_t(0), std::numeric_limits<uint64_t>::max());
  if (key == "first-sample") return setNumber(s.firstSample, value, 0, 1 << 30);
  if (key == "spp") return setNumber(s.spp, value, 0, 1 << 30);
  if (key == "time") return setNumber(s.timeLimit, value, 0.0, 1e9);
  if (key == "threads") return setNumber(s.threads, value, 0, 1024);
  return "unknown setting '" + std::string(key) + "'";
}

std::string validate(const RenderSettings& s) {
  RenderSettings copy = s;
  for (const auto& f : describe(s)) {
    const std::string err = setField(copy, f.key, f.value);
    if (!err.empty()) return f.key + ": " + err;
  }
  return {};
}

}  // namespace paprsek
