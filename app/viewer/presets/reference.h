// A reference image and the render's error against it over time: the metrics of
// renderer/metrics (tev's definitions) recorded per epoch, so the panel can plot error against
// time on log-log axes (an unbiased estimator's relMSE falls with slope -1) and show the
// efficiency 1 / (relMSE x seconds) (lecture §11). The metrics mean something only while the
// render shows the reference's view (scene and camera, snapshot/render_view.h): referenceDifference
// says when it does not. GL-free.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "metrics/error_metrics.h"
#include "snapshot/render_view.h"

namespace paprsek::viewer {

struct ReferenceImage {
  std::string path;
  int width = 0, height = 0;
  std::vector<vec3> mean;
  /// The scene and camera it shows: from its header (`paprsek.camera.*`, scene fingerprint),
  /// or for a file without paprsek metadata the view the viewer had when it was loaded.
  RenderView view;
  bool viewFromHeader = false;
  bool empty() const { return mean.empty(); }
};

/// Reads an EXR (its main RGB layer and its view). Without paprsek metadata the view is
/// `current`, the viewer's view at loading time. Throws IoError naming the file (and the
/// header attribute, for camera metadata that does not parse).
ReferenceImage loadReference(const std::string& path, const RenderView& current);
/// "" while a render of `image`'s view is comparable with the reference, else why not, e.g.
/// "the render has a different camera.eye (... against the reference's ...)".
std::string referenceDifference(const ReferenceImage& ref, const RenderView& image);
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
