// The A/B split at equal time (ab_split.h) as the viewer shows it: B's session beside A's (B's
// settings as edited and as rendered), the time slicer between them, B's image on screen and
// its error against the reference, each side's own error estimate over its rendering time, the
// split image composed of both, B's part of the split snapshot, the statistics of the log, the
// A/B tab and the divider and labels over the image. A's session, settings and image are
// ViewerApp's: the calls that need them are handed them as a SideA.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "metrics/estimated_error.h"
#include "session/render_session.h"
#include "viewer/ab/ab_split.h"
#include "viewer/controls.h"
#include "viewer/display/screen.h"
#include "viewer/display/shown_image.h"
#include "viewer/feedback.h"
#include "viewer/presets/reference_state.h"
#include "viewer/restart_logic.h"
#include "viewer/snapshot_writer.h"
#include "viewer/ui/settings_panel.h"

namespace paprsek::viewer {

/// A's side, as the split compares B with it.
struct SideA {
  RenderSession* session = nullptr;
  const RestartLogic& restart;  ///< A's settings and camera as edited and as rendered
  const ShownImage& image;
  const SideError& error;  ///< against the reference
};

/// What the split fetches of each side now.
struct AbFetch {
  Fetch a = Fetch::None, b = Fetch::None;
  bool rendering = false;  ///< either side still renders
};

/// What B's session is started with besides A's camera and settings.
struct AbStart {
  std::shared_ptr<const Scene> scene;
  int previewBlock = 0;
  int workerNice = 0;
  bool paused = false;  ///< by the user or a target
};

/// The fields in which `b` differs from `a` ("direct=light max-depth=8", with `a`'s values
/// unless `ofB`), or "same settings".
std::string settingsDifferences(const RenderSettings& a, const RenderSettings& b, bool ofB);

class AbCompare {
 public:
  /// The sides' colours (ImU32) in labels and plots.
  static const unsigned kColourA, kColourB;

  AbCompare(Feedback& feedback, ReferenceState& reference)
      : feedback_(feedback), reference_(reference) {}
  ~AbCompare() { stop(); }
  AbCompare(const AbCompare&) = delete;
  AbCompare& operator=(const AbCompare&) = delete;

  /// A/B is wanted (B key, `ab on`, a preset); B's session starts with A's next restart.
  bool on() const { return on_; }
  /// B's session renders.
  bool active() const { return on_ && session_ != nullptr; }
  /// A/B is wanted but B's session is missing or renders other settings than wanted.
  bool pending(const RenderSettings& a) const;
  /// B's session (only while active()).
  const RenderSession& session() const { return *session_; }
  const ShownImage& image() const { return image_; }
  const SideError& error() const { return error_; }
  double split() const { return split_; }

  /// Turns A/B on (`a`: A's statistics so far, logged as the single render's rate); A's next
  /// restart starts B.
  void turnOn(const SessionStats& a, const RenderSettings& aSettings);
  /// Turns A/B off (logging both sides' statistics) and frees B's session.
  void turnOff(const SideA& a);
  /// B's field `key` (`ab-set`): "" or the problem.
  std::string set(const std::string& key, const std::string& value, const RenderSettings& a);
  /// The divider at `fraction` of the image width: "" or the problem.
  std::string setSplit(double fraction);
  /// A's settings become B's and B's become `a`'s; false (the status line says why) when A/B is
  /// off or B's settings do not fit A.
  bool swap(RenderSettings& a);
  /// A preset's B, with the divider in the middle.
  void presetB(const RenderSettings& b);
  /// B starts as a copy of A.
  void copyA(const RenderSettings& a) { wanted_ = a; }

  /// A has just restarted: B renders its settings from the same camera, its session started
  /// or restarted (A/B turns off, saying so, when B's film does not fit in memory).
  void restart(const SideA& a, const AbStart& s);
  /// Frees B's session (A is left paused: the caller resumes it).
  void stop();
  /// The user's pause (or a target's) over both sides; false without B (A's is the caller's).
  bool setPaused(bool paused);

  /// Both sides' fetches, at the refresh cadence of one render of their summed time.
  AbFetch decide(const ShownImage& a, const SessionStats& sa, double now) const;
  /// Fetches and shows `what` of B (and measures a film): false when refused.
  bool fetch(Fetch what, View view, double now);
  /// Shows B's film `cap` of a snapshot, `copy` of it when the fetch policy refuses it.
  void showSnapshot(SessionCapture& cap, const FilmSnapshot& copy, double now);
  /// A's film just fetched: its own error estimate over its rendering time.
  void measureA(const FilmSnapshot& film, const SessionCapture& cap) {
    measure(AbSide::A, film, cap);
  }
  /// B's view image; then the split of `a` and B at the divider (null when `a` is empty).
  void makeView(View view, const std::vector<vec3>* reference);
  const ViewImage* compose(const ViewImage& a);
  void enableLayers(unsigned layers);
  /// B's session keeps the first-hit factor image of a learned survival (the factor view).
  void setLearnedFactorImage(bool on) {
    factorImage_ = on;
    if (session_) session_->setLearnedFactorImage(on);
  }
  /// B's session keeps the guide share image under guiding (the guide-share view).
  void setGuideShareImage(bool on) {
    shareImage_ = on;
    if (session_) session_->setGuideShareImage(on);
  }
  /// B's image is fetched again (the view needs other layers).
  void invalidate() { image_.invalidate(); }
  /// A new reference: B's image is fetched again and its curve starts over.
  void referenceChanged();
  void drew() { image_.drew(); }

  /// B's film for a snapshot (every layer).
  SessionCapture captureFilm() { return session_->capture(CaptureSource::Film, kLayerAll); }
  /// The divider as a white column of the snapshot's PNG, and the A/B fields of both EXRs'
  /// metadata (`a`, `b`: the sides' statistics captured).
  void finishSnapshot(SnapshotJob& job, const SessionStats& a, const SessionStats& b) const;

  /// " ab=1 ab_a_seconds=... ..." for the log's stats line, "" while inactive.
  std::string statsFields(const SideA& a) const;
  /// " b_epoch=N b_direct=..." for the log's restart line, "" while inactive.
  std::string restartFields() const;

  /// The A/B tab. ImGui.
  void drawTab(ViewerControls& controls, const SideA& a);
  /// Each side's settings, spp, time, rate, error and efficiency, and both error curves.
  void drawTable(const SideA& a) const;
  /// The divider and each side's label over the image drawn into `r` from `display`.
  void drawOverlay(const SideA& a, const Rect& r, const Display& display) const;
  /// A cursor at window x is on the divider over the image drawn into `r`.
  bool onDivider(float x, const Rect& r) const {
    return active() && nearDivider(x, r.x, r.w, split_, 6.0);
  }

 private:
  void start(const SideA& a, const AbStart& s);
  bool accept(Fetch what, SessionCapture& cap, double now);
  void measure(AbSide side, const FilmSnapshot& film, const SessionCapture& cap);

  Feedback& feedback_;
  ReferenceState& reference_;
  bool on_ = false;
  double split_ = 0.5;
  RenderSettings wanted_;  ///< as edited (width and height follow A's: abSettingsFor)
  RenderSettings active_;  ///< what B's session renders
  std::unique_ptr<RenderSession> session_;
  bool factorImage_ = false;
  bool shareImage_ = false;
  std::unique_ptr<AbTimeSlicer> slicer_;  ///< while B's session exists
  ShownImage image_;
  SideError error_;              ///< against the reference, over B's rendering time
  RelMseEstimate estimate_[2];   ///< each side's own error estimate (no reference needed)
  ConvergenceLog estimated_[2];  ///< ... over its rendering time
  ViewImage splitImage_;
  SettingsEditor editor_;
};

}  // namespace paprsek::viewer
