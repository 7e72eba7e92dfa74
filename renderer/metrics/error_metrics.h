// Error of an image against a reference, with the metric definitions of tev (Tom94/tev) so
// users feel at home: per pixel and channel d = img - ref,
//   MSE     = mean d^2
//   relMSE  = mean d^2 / (ref^2 + 0.01)
//   relAE   = mean |d| / (ref + 0.01)          (relative absolute error)
//   AE      = mean |d|
// averaged over the three channels and all pixels where both values are finite; pixels where
// the image is NaN or infinite are counted instead.
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"

namespace paprsek {

struct ErrorMetrics {
  double mse = 0, relMse = 0, relAe = 0, ae = 0;
  uint64_t pixels = 0;     ///< pixels that entered the means
  uint64_t nonFinite = 0;  ///< image pixels with a NaN or Inf channel (skipped)
};

/// Both images must have the same size (checked by the caller).
ErrorMetrics computeErrorMetrics(const std::vector<vec3>& image, const std::vector<vec3>& ref);

/// Per-pixel relative squared error d^2 / (ref^2 + 0.01), channel-averaged (for error views).
std::vector<float> relativeSquaredErrorImage(const std::vector<vec3>& image,
                                             const std::vector<vec3>& ref);

}  // namespace paprsek
