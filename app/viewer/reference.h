// A reference image and the render's error against it over time: the metrics of
// renderer/metrics (tev's definitions) recorded per epoch, so the panel can plot error against
// time on log-log axes (an unbiased estimator's relMSE falls with slope -1) and show the
// efficiency 1 / (relMSE x seconds) (lecture §11). GL-free.
#pragma once

#include <string>
#include <vector>

#include "metrics/error_metrics.h"

namespace paprsek::viewer {

struct ReferenceImage {
  std::string path;
  int width = 0, height = 0;
  std::vector<vec3> mean;
  bool empty() const { return mean.empty(); }
};

/// Reads an EXR (its main RGB layer). Throws IoError naming the file.
ReferenceImage loadReference(const std::string& path);
/// "" when the reference fits a width x height render, else the problem, e.g.
/// "ref.exr is 256x256, the render is 512x512".
std::string referenceMismatch(const ReferenceImage& ref, int width, int height);

struct ErrorPoint {
  double seconds = 0;
  int spp = 0;
  ErrorMetrics metrics;
};

/// Error against the reference over one epoch's time.
class ConvergenceLog {
 public:
  static constexpr size_t kMaxPoints = 2048;

  /// Starts a new curve when `epoch` differs from the current one.
  void begin(uint64_t epoch);
  /// Adds a point; ignored unless seconds grew (the same film twice) and relMSE is finite and
  /// positive. Beyond kMaxPoints the older points are thinned out.
  void add(uint64_t epoch, double seconds, int spp, const ErrorMetrics& m);
  void clear() { points_.clear(); }

  const std::vector<ErrorPoint>& points() const { return points_; }
  uint64_t epoch() const { return epoch_; }
  /// 1 / (relMSE x seconds) of the latest point; 0 without points.
  double efficiency() const;
  /// Least-squares slope of log relMSE against log seconds over the later half of the points
  /// (the early ones are dominated by the first passes); NaN with fewer than 4 points.
  double slope() const;

 private:
  uint64_t epoch_ = 0;
  std::vector<ErrorPoint> points_;
};

}  // namespace paprsek::viewer
