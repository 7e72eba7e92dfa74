// The reference the render is compared with -- the user's (--ref, `ref`, the Reference tab, a
// dropped .exr) or a preset's, from the cache -- and the error of each side shown against it
// over time (A's here; B's is the A/B split's, measured by the same rule). The metrics mean
// something only for the view the reference shows: they pause (with the reason in the panel and
// the log) while the render's camera or scene differs, and resume on the first image of a
// comparable view (e.g. after R).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "session/render_session.h"
#include "viewer/feedback.h"
#include "viewer/presets/reference.h"

namespace paprsek::viewer {

/// One side's error against the reference: the latest metrics and their curve over the side's
/// rendering time.
struct SideError {
  ErrorMetrics metrics;
  bool valid = false;
  ConvergenceLog curve;
};

class ReferenceState {
 public:
  explicit ReferenceState(Feedback& feedback) : feedback_(feedback) {}

  /// A new scene: the views compared are its own (its fingerprint is computed when first
  /// needed), and A's metrics start over.
  void setScene(std::shared_ptr<const Scene> scene);
  /// The view of a render of `camera` (at its resolution) of the scene.
  RenderView viewOf(const CameraDesc& camera);

  bool empty() const { return image_.empty(); }
  const ReferenceImage& image() const { return image_; }
  /// The reference's mean, or null without a reference.
  const std::vector<vec3>* mean() const { return empty() ? nullptr : &image_.mean; }
  /// The cache file of the preset's reference loaded ("" for the user's, or none).
  const std::string& cacheFile() const { return cacheFile_; }

  /// Reads the EXR `path` into `out` (its view from its header, else `current`): "" or the
  /// problem (also in the status line and the log).
  std::string read(const std::string& path, const RenderView& current, ReferenceImage& out);
  /// Checks `r` against a `width` x `height` render and makes it the reference (`automatic`: a
  /// preset's cache file): "" or the problem (also in the status line and the log).
  std::string install(ReferenceImage r, const std::string& path, bool automatic, int width,
                      int height);
  /// Drops the reference (a scene's that is left, or a preset's that another does not share).
  void clear();

  /// A's metrics start over (a new scene, or A/B turned on or off: the curve's time axis).
  void restartMetrics();
  void clearCurve() { a_.curve.clear(); }
  /// Whether A's image fetched is comparable with the reference; logs when that changes.
  void updateComparability(const SessionCapture& cap);
  /// Why A's image is not comparable ("" when it is, or without a reference).
  const std::string& pausedWhy() const { return paused_; }
  /// A's film just fetched (of `st`, rendered for `seconds`): its metrics and a point of its
  /// curve while comparable (the first of each epoch logged).
  void measureA(const FilmSnapshot& film, const SessionStats& st, double seconds);
  /// The same for another side's film (B's, captured in `cap`) into `e`.
  void measure(SideError& e, const FilmSnapshot& film, const SessionCapture& cap, double seconds);
  const SideError& errorA() const { return a_; }

 private:
  /// `film`'s metrics into `e` when `comparable` and of the reference's size.
  bool measureInto(SideError& e, const FilmSnapshot& film, const SessionStats& st, double seconds,
                   bool comparable) const;

  Feedback& feedback_;
  std::shared_ptr<const Scene> scene_;
  std::string fingerprint_;  ///< of scene_, computed when first needed
  ReferenceImage image_;
  std::string cacheFile_;
  SideError a_;
  std::string paused_;
  uint64_t loggedEpoch_ = 0;  ///< the epoch whose first metrics were logged
};

}  // namespace paprsek::viewer
