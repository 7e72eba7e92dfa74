#include "metrics/error_metrics.h"

namespace paprsek {

ErrorMetrics computeErrorMetrics(const std::vector<vec3>& image, const std::vector<vec3>& ref) {
  ErrorMetrics m;
  const size_t n = std::min(image.size(), ref.size());
  for (size_t i = 0; i < n; ++i) {
    if (!isFinite(image[i])) {
      ++m.nonFinite;
      continue;
    }
    if (!isFinite(ref[i])) continue;
    for (int c = 0; c < 3; ++c) {
      const double r = ref[i][c];
      const double d = double(image[i][c]) - r;
      m.mse += d * d;
      m.relMse += d * d / (r * r + 0.01);
      m.relAe += std::abs(d) / (std::abs(r) + 0.01);
      m.ae += std::abs(d);
    }
    ++m.pixels;
  }
  if (m.pixels) {
    const double k = 1.0 / (3.0 * double(m.pixels));
    m.mse *= k;
    m.relMse *= k;
    m.relAe *= k;
    m.ae *= k;
  }
  return m;
}

std::vector<float> relativeSquaredErrorImage(const std::vector<vec3>& image,
                                             const std::vector<vec3>& ref) {
  std::vector<float> out(std::min(image.size(), ref.size()), 0.f);
  for (size_t i = 0; i < out.size(); ++i) {
    float e = 0.f;
    for (int c = 0; c < 3; ++c) {
      const float d = image[i][c] - ref[i][c];
      e += d * d / (ref[i][c] * ref[i][c] + 0.01f);
    }
    out[i] = e / 3.f;
  }
  return out;
}

}  // namespace paprsek
