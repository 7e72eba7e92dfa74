// The S key's snapshots: the folder they go to (--snapshots, the Files tab's field), the writer
// thread (snapshot_writer.h), the metadata the viewer adds to the render's, and what the last
// one wrote (the status line, the log, the Files tab).
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"
#include "session/render_session.h"
#include "viewer/display/display.h"
#include "viewer/feedback.h"
#include "viewer/presets/reference.h"
#include "viewer/snapshot_writer.h"
#include "viewer/ui/views.h"

namespace paprsek::viewer {

class Snapshots {
 public:
  Snapshots(std::string folder, Feedback& feedback);

  std::string& folder() { return folder_; }
  /// Jobs queued or being written.
  int pending() const { return writer_.pending(); }
  const std::string& lastExr() const { return lastExr_; }
  const std::string& lastPng() const { return lastPng_; }

  /// `folder/stem`, or `folder/stem-2`, -3 ... that no file or reservation has with any of
  /// the extensions `exts`.
  std::string reserve(const std::string& stem, const std::vector<std::string>& exts);
  /// Queues `job` for the writer thread.
  void save(SnapshotJob job);
  /// Reports the jobs written since the last call.
  void poll();
  /// Waits for the jobs queued and reports failures on stderr (the viewer's exit).
  void finish();

  /// The render's metadata of `cap` and the viewer's: the view, exposure and tone curve, the
  /// film's partial layers, and the reference (may be null) with `metrics` against it (may be
  /// null).
  static Metadata metadata(const Scene& scene, const SessionCapture& cap, const FilmSnapshot& film,
                           View view, const DisplayParams& params, const ReferenceImage* reference,
                           const ErrorMetrics* metrics);

 private:
  Feedback& feedback_;
  std::string folder_;
  SnapshotWriter writer_;
  std::string lastExr_, lastPng_;
};

}  // namespace paprsek::viewer
