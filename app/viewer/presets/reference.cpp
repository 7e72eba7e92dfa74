#include "viewer/presets/reference.h"

#include <cmath>
#include <limits>

#include "io/exr.h"
#include "io/io_error.h"
#include "snapshot/snapshot.h"

namespace paprsek::viewer {

ReferenceImage loadReference(const std::string& path, const RenderView& current) {
  const ExrImage exr = readExr(path);
  std::string problem;
  const std::optional<RenderView> header = renderViewFromMetadata(exr.attributes, &problem);
  if (!problem.empty()) throw IoError(path, problem);
  const FilmSnapshot s = exrToSnapshot(exr);
  ReferenceImage r;
  r.view = header ? *header : current;
  r.viewFromHeader = header.has_value();
  r.path = path;
  r.width = s.width;
  r.height = s.height;
  r.mean = s.mean;
  return r;
}

std::string referenceMismatch(const ReferenceImage& ref, int width, int height) {
  if (ref.width == width && ref.height == height) return {};
  return ref.path + " is " + std::to_string(ref.width) + "x" + std::to_string(ref.height) +
         ", the render is " + std::to_string(width) + "x" + std::to_string(height);
}

std::string referenceDifference(const ReferenceImage& ref, const RenderView& image) {
  const std::string d = renderViewDifference(ref.view, image);
  return d.empty() ? d : "the render has " + d;
}

void ConvergenceLog::begin(uint64_t epoch) {
  if (epoch == epoch_) return;
  epoch_ = epoch;
  points_.clear();
}

void ConvergenceLog::add(uint64_t epoch, double seconds, int spp, const ErrorMetrics& m) {
  begin(epoch);
  if (!(seconds > 0) || !std::isfinite(m.relMse) || !(m.relMse > 0)) return;
  if (!points_.empty() && seconds <= points_.back().seconds) return;
  points_.push_back({seconds, spp, m});
  if (points_.size() > kMaxPoints) {  // thin out: keep every other point, and the latest
    std::vector<ErrorPoint> kept;
    for (size_t i = 0; i < points_.size(); i += 2) kept.push_back(points_[i]);
    if (kept.back().seconds != points_.back().seconds) kept.push_back(points_.back());
    points_ = std::move(kept);
  }
}

double ConvergenceLog::efficiency() const {
  if (points_.empty()) return 0.0;
  const ErrorPoint& p = points_.back();
  return 1.0 / (p.metrics.relMse * p.seconds);
}

double ConvergenceLog::slope() const {
  const size_t n = points_.size();
  if (n < 4) return std::numeric_limits<double>::quiet_NaN();
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int k = 0;
  for (size_t i = n / 2; i < n; ++i, ++k) {
    const double x = std::log(points_[i].seconds), y = std::log(points_[i].metrics.relMse);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double d = k * sxx - sx * sx;
  return d > 0 ? (k * sxy - sx * sy) / d : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace paprsek::viewer
