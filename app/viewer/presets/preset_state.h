// The lecture preset shown (presets.h) and its reference (reference_cache.h): the preset whose
// scene is loading, the one shown once it is applied, and its reference -- read from the cache
// off the UI thread (the first image does not wait for the file), or else rendered by a third
// session below the A/B workers, written atomically into the cache (the writer and metadata of
// `paprsek reference`) and loaded, with a progress bar in the Presets tab. Leaving the preset or
// opening another scene cancels the render. The user's reference (--ref, `ref`, the panel)
// always wins: a preset then renders none, and loading one cancels a render in progress.
#pragma once

#include <functional>
#include <future>
#include <memory>
#include <string>

#include "cli/args.h"
#include "session/render_session.h"
#include "viewer/feedback.h"
#include "viewer/presets/presets.h"
#include "viewer/presets/reference_state.h"

namespace paprsek::viewer {

/// The render a preset's reference is for: the scene, and the camera and settings (their
/// resolution) as now wanted.
struct ReferenceTarget {
  const cli::LoadedScene& scene;
  const std::string& scenePath;
  const CameraDesc& camera;
  const RenderSettings& settings;
};

class PresetState {
 public:
  /// Makes `r` (from `path`, a cache file) the reference: "" or the problem.
  using Install = std::function<std::string(ReferenceImage r, const std::string& path)>;

  /// The reference renders `workerNice` + 9 nice levels below the UI (capped at 19).
  PresetState(Feedback& feedback, int workerNice) : feedback_(feedback), workerNice_(workerNice) {}
  PresetState(const PresetState&) = delete;
  PresetState& operator=(const PresetState&) = delete;

  /// The preset shown (null after another scene), and the one to apply once its scene loads.
  const Preset* shown() const { return shown_; }
  void setShown(const Preset* p) { shown_ = p; }
  const Preset* loading() const { return loading_; }
  void setLoading(const Preset* p) { loading_ = p; }

  /// Loads `p`'s cached reference, or starts rendering it; nothing while the user's reference
  /// is loaded. `useCache` false renders it even when the cache has a file (found unreadable).
  void requestReference(const Preset& p, const ReferenceTarget& t, ReferenceState& reference,
                        bool useCache = true);
  /// Stops a reference read or render in progress (its partial film is dropped), logging `why`.
  void cancelReference(const char* why);
  /// Once per loop: writes and loads a finished render, installs a cached reference once read
  /// (and renders it again when unreadable).
  void poll(const ReferenceTarget& t, ReferenceState& reference, const Install& install);

  /// The Presets tab's line on the reference: the render's progress bar, or the cache's last
  /// word. ImGui.
  void drawReferenceStatus() const;

 private:
  void pollRender(const ReferenceTarget& t, ReferenceState& reference, const Install& install);
  void pollRead(const ReferenceTarget& t, ReferenceState& reference, const Install& install);
  void cacheStatus(const std::string& text, bool error);
  /// The cache's problem `why` in the Presets tab, the status line and the log.
  void cacheFailed(const std::string& why);

  Feedback& feedback_;
  const int workerNice_;
  const Preset* shown_ = nullptr;
  const Preset* loading_ = nullptr;
  /// The background render of a missing reference.
  struct Render {
    std::unique_ptr<RenderSession> session;
    std::string path;   ///< the cache file it becomes
    int shownSpp = -1;  ///< of the progress bar drawn
  };
  Render render_;
  /// A cached reference being read off the UI thread.
  struct Read {
    std::future<ReferenceImage> image;  ///< holds the read's IoError, if any
    std::string path;
    const Preset* preset = nullptr;  ///< rendered again if the file turns out unreadable
    double started = 0;
  };
  Read read_;
  std::string cacheStatus_;  ///< the cache's last word, for the Presets tab
  bool cacheError_ = false;
};

}  // namespace paprsek::viewer
