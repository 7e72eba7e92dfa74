#include "viewer/ui/colormap.h"

#include <array>

namespace paprsek::viewer {
namespace {

// viridis (van der Walt & Smith, matplotlib, CC0) at t = 0, 1/8, ..., 1.
constexpr std::array kViridis = {
    vec3(0.267004f, 0.004874f, 0.329415f), vec3(0.282623f, 0.140926f, 0.457517f),
    vec3(0.229739f, 0.322361f, 0.545706f), vec3(0.172719f, 0.448791f, 0.557885f),
    vec3(0.127568f, 0.566949f, 0.550556f), vec3(0.157851f, 0.683765f, 0.501686f),
    vec3(0.369214f, 0.788888f, 0.382914f), vec3(0.678489f, 0.863742f, 0.189503f),
    vec3(0.993248f, 0.906157f, 0.143936f),
};

}  // namespace

std::span<const vec3> falseColourTable() { return kViridis; }

vec3 falseColour(float t) {
  const float x = std::clamp(std::isfinite(t) ? t : 0.f, 0.f, 1.f) * float(kViridis.size() - 1);
  const int i = std::min(int(x), int(kViridis.size()) - 2);
  return glm::mix(kViridis[i], kViridis[i + 1], x - float(i));
}

float logScalePosition(float value, float lo, float hi) {
  if (!(value > 0.f)) return 0.f;
  const float a = std::log10(lo), b = std::log10(hi);
  return std::clamp((std::log10(value) - a) / (b - a), 0.f, 1.f);
}

std::vector<float> decadeTicks(float lo, float hi) {
  std::vector<float> out;
  for (int e = int(std::ceil(std::log10(lo) - 1e-4f)); e <= int(std::floor(std::log10(hi) + 1e-4f));
       ++e)
    out.push_back(std::pow(10.f, float(e)));
  return out;
}

}  // namespace paprsek::viewer
