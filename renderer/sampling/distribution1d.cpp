#include "sampling/distribution1d.h"

#include <algorithm>

namespace paprsek {

Distribution1D::Distribution1D(const std::vector<double>& weights) {
  const size_t n = weights.size();
  cdf_.assign(n + 1, 0.0);
  pmf_.assign(n, 0.f);
  for (size_t i = 0; i < n; ++i) cdf_[i + 1] = cdf_[i] + weights[i];
  total_ = cdf_[n];
  if (n == 0) return;
  if (!(total_ > 0.0)) {
    for (size_t i = 0; i <= n; ++i) cdf_[i] = double(i) / double(n);
  } else {
    for (size_t i = 1; i <= n; ++i) cdf_[i] /= total_;
  }
  cdf_[n] = 1.0;
  invWidth_.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double w = cdf_[i + 1] - cdf_[i];
    pmf_[i] = static_cast<float>(w);
    invWidth_[i] = w > 0.0 ? 1.0 / w : 0.0;
  }
}

uint32_t Distribution1D::sample(float u, float* uRemapped) const {
  // First index i with cdf_[i + 1] > u; bins of zero probability are never chosen. Short
  // lists (one light, a quad's two triangles) scan linearly: the same index, fewer branches.
  const size_t n = pmf_.size();
  if (n == 1) {  // one light, a one-triangle emitter
    if (uRemapped) *uRemapped = u;
    return 0;
  }
  const double ud = double(u);
  size_t i = 0;
  if (n <= 8) {
    // The number of inner edges at or below u, counted without an early exit: the exit's
    // branch goes either way at random (a quad light's two triangles).
    for (size_t k = 1; k < n; ++k) i += cdf_[k] <= ud;
  } else {
    const auto it = std::upper_bound(cdf_.begin() + 1, cdf_.end(), ud);
    i = std::min<size_t>(size_t(it - cdf_.begin()) - 1, n - 1);
  }
  while (pmf_[i] == 0.f && i > 0) --i;  // u == 1 rounding guard
  if (uRemapped) {
    const double r = (double(u) - cdf_[i]) * invWidth_[i];
    *uRemapped = std::min(static_cast<float>(r), 0x1.fffffep-1f);
  }
  return static_cast<uint32_t>(i);
}

}  // namespace paprsek
