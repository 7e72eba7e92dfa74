#include "metrics/false_colour.h"

#include <cmath>

namespace paprsek {

vec3 falseColour(float t) {
  // Control points of the ramp, evenly spaced in t.
  static const vec3 kRamp[] = {{0.00f, 0.00f, 0.00f},
                               {0.10f, 0.10f, 0.60f},
                               {0.70f, 0.15f, 0.65f},
                               {1.00f, 0.55f, 0.10f},
                               {1.00f, 1.00f, 1.00f}};
  constexpr int kLast = int(sizeof kRamp / sizeof kRamp[0]) - 1;
  const float x = std::clamp(t, 0.f, 1.f) * kLast;
  const int i = std::min(int(x), kLast - 1);
  return glm::mix(kRamp[i], kRamp[i + 1], x - float(i));
}

std::vector<unsigned char> falseColourLog10(const std::vector<float>& values, float lo, float hi) {
  std::vector<unsigned char> out(values.size() * 3);
  const float span = hi > lo ? hi - lo : 1.f;
  for (size_t i = 0; i < values.size(); ++i) {
    const float v = values[i];
    vec3 c;
    if (!std::isfinite(v))
      c = vec3(0.f, 1.f, 0.f);
    else
      c = falseColour(v > 0.f ? (std::log10(v) - lo) / span : 0.f);
    for (int k = 0; k < 3; ++k) out[3 * i + k] = (unsigned char)std::lround(255.f * c[k]);
  }
  return out;
}

}  // namespace paprsek
