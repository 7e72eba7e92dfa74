#include "metrics/estimated_error.h"

#include <algorithm>
#include <stdexcept>

namespace paprsek {

void RelMseEstimate::add(const FilmSnapshot& band) {
  const size_t n = band.mean.size();
  if (band.variance.size() != n || band.spp.size() != n)
    throw std::invalid_argument("RelMseEstimate::add needs the variance and spp layers");
  for (size_t i = 0; i < n; ++i) {
    minSpp_ = std::min(minSpp_, band.spp[i]);
    if (band.spp[i] == 0 || !isFinite(band.mean[i]) || !isFinite(band.variance[i])) {
      ++skipped_;
      continue;
    }
    for (int c = 0; c < 3; ++c) {
      // E[m^2] = r^2 + Var(m): m^2 - Var(m) estimates the reference's r^2 without the upward
      // bias that would make the estimate low where the noise is large.
      const double m = band.mean[i][c], v = double(band.variance[i][c]) / double(band.spp[i]);
      sum_ += v / (std::max(m * m - v, 0.0) + 0.01);
    }
    ++pixels_;
  }
}

RelMseEstimate estimateRelMse(const FilmSnapshot& film) {
  RelMseEstimate e;
  e.add(film);
  return e;
}

bool relMseEstimateIsUnbiased(SamplerType sampler) {
  return sampler == SamplerType::Independent || sampler == SamplerType::Correlated;
}

}  // namespace paprsek
