// A discrete distribution over n items proportional to non-negative weights, sampled by binary
// search on the cumulative sums (kept in double so long lists stay exact). Used for picking a
// light, a triangle of an emissive mesh, and a row or column of an environment map.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace paprsek {

class Distribution1D {
 public:
  Distribution1D() = default;
  /// Weights must be finite and >= 0. When all are zero the distribution is uniform.
  explicit Distribution1D(const std::vector<double>& weights);

  size_t size() const { return pmf_.size(); }
  bool empty() const { return pmf_.empty(); }
  double total() const { return total_; }

  /// Index with probability pmf(i); `u` in [0,1). `uRemapped` (optional) receives u rescaled
  /// to [0,1) inside the chosen bin, so one random number can drive a second decision.
  uint32_t sample(float u, float* uRemapped = nullptr) const;
  float pmf(uint32_t i) const { return pmf_[i]; }

 private:
  std::vector<double> cdf_;  // size n + 1, cdf_[0] = 0, cdf_[n] = 1
  std::vector<float> pmf_;
  std::vector<double> invWidth_;  // 1 / (cdf_[i + 1] - cdf_[i]), 0 for empty bins
  double total_ = 0.0;
};

}  // namespace paprsek
