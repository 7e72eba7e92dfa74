// The error of a render estimated from its own film, without a reference: the relMSE of
// error_metrics.h (tev's relative squared error d^2 / (ref^2 + 0.01), averaged over pixels and
// channels) with the variance of each pixel's mean, s^2 / n (sample variance over spp), for
// the expected d^2 and m^2 - s^2 / n (m the pixel's mean; E[m^2] = r^2 + Var(m)) for the
// reference's r^2. What `--target-relmse` stops on.
//
// Honest for the sampler: with `independent` (and `correlated`, whose pixels share one stream
// but each pixel's samples are still independent) s^2 / n is an unbiased estimate of the
// variance of the mean. Under `sobol` and `zsobol` the samples of a pixel are stratified, the
// real variance of the mean is lower (docs/measurements/sampling.md: often several times), and
// this overstates the error: a stopping rule on it is conservative there (it renders longer
// than needed, never stops early). With few samples s^2 is itself noisy and, for the skewed
// distributions of path tracing, usually too small: see kMinSpp.
#pragma once

#include <cstdint>

#include "core/settings.h"
#include "film/film.h"

namespace paprsek {

class RelMseEstimate {
 public:
  /// Below this many samples in any pixel the estimate is not trusted (valid() is false):
  /// a rare bright path is missing from most pixels' first samples, so s^2 / n would be low.
  static constexpr uint32_t kMinSpp = 16;

  /// Adds a film, or a band of one (variance and spp layers needed: throws
  /// std::invalid_argument without them). Pixels with a non-finite mean or variance are
  /// skipped, as computeErrorMetrics skips them.
  void add(const FilmSnapshot& band);
  /// Mean over the pixels and channels added so far; 0 before any.
  double relMse() const { return pixels_ ? sum_ / (3.0 * double(pixels_)) : 0.0; }
  /// The fewest samples of any pixel added (0 before any).
  uint32_t minSpp() const { return pixels_ || skipped_ ? minSpp_ : 0; }
  /// Every pixel has at least kMinSpp samples.
  bool valid() const { return (pixels_ || skipped_) && minSpp_ >= kMinSpp; }
  uint64_t pixels() const { return pixels_; }

 private:
  double sum_ = 0;
  uint64_t pixels_ = 0, skipped_ = 0;
  uint32_t minSpp_ = UINT32_MAX;
};

/// The estimate of a whole film.
RelMseEstimate estimateRelMse(const FilmSnapshot& film);

/// True for the samplers under which the estimate is an unbiased one (independent,
/// correlated); false where it overstates the error (sobol, zsobol).
bool relMseEstimateIsUnbiased(SamplerType sampler);

}  // namespace paprsek
