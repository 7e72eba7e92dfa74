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
  for (size_t i = 0; i < n; ++i) pmf_[i] = static_cast<float>(cdf_[i + 1] - cdf_[i]);
}

uint32_t Distribution1D::sample(float u, float* uRemapped) const {
  // First index i with cdf_[i + 1] > u; bins of zero probability are never chosen. Short
  // lists (one light, a quad's two triangles) scan linearly: the same index, fewer branches.
  const size_t n = pmf_.size();
  const double ud = double(u);
  size_t i = 0;
  if (n <= 8) {
    while (i + 1 < n && !(cdf_[i + 1] > ud)) ++i;
  } else {
    const auto it = std::upper_bound(cdf_.begin() + 1, cdf_.end(), ud);
    i = std::min<size_t>(size_t(it - cdf_.begin()) - 1, n - 1);
  }
  while (pmf_[i] == 0.f && i > 0) --i;  // u == 1 rounding guard
  if (uRemapped) {
    const double w = cdf_[i + 1] - cdf_[i];
    const double r = w > 0.0 ? (double(u) - cdf_[i]) / w : 0.0;
    *uRemapped = std::min(static_cast<float>(r), 0x1.fffffep-1f);
  }
  return static_cast<uint32_t>(i);
}

}  // namespace paprsek
