#include "metrics/reference_noise.h"

namespace paprsek {
namespace {

template <typename Weight>
std::optional<double> floorOf(const FilmSnapshot& ref, Weight weight) {
  const size_t n = ref.mean.size();
  if (n > 0 && ref.meanVariance.size() == n) {
    double sum = 0;
    uint64_t count = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!isFinite(ref.mean[i]) || !isFinite(ref.meanVariance[i])) continue;
      for (int c = 0; c < 3; ++c) sum += weight(ref.mean[i][c]) * ref.meanVariance[i][c];
      ++count;
    }
    return count ? sum / (3.0 * double(count)) : 0.0;
  }
  if (ref.variance.size() != n || ref.spp.size() != n || n == 0) return std::nullopt;
  double sum = 0;
  uint64_t count = 0;
  for (size_t i = 0; i < n; ++i) {
    if (ref.spp[i] == 0 || !isFinite(ref.mean[i]) || !isFinite(ref.variance[i])) continue;
    for (int c = 0; c < 3; ++c) sum += weight(ref.mean[i][c]) * ref.variance[i][c] / ref.spp[i];
    ++count;
  }
  return count ? sum / (3.0 * double(count)) : 0.0;
}

}  // namespace

std::optional<double> referenceNoiseRelMse(const FilmSnapshot& ref) {
  return floorOf(ref, [](double r) { return 1.0 / (r * r + 0.01); });
}

std::optional<double> referenceNoiseMse(const FilmSnapshot& ref) {
  return floorOf(ref, [](double) { return 1.0; });
}

}  // namespace paprsek
