// What the screen shows of one render session (A's; with A/B on, B's beside it): when to fetch
// a new image (DisplayPolicy), the image fetched (the film, or the preview expanded to full
// size) with its statistics, the view image made of it for the display, and what the last
// frame drew, which is what the script's waits see (fetched is not enough: the frame cap may
// delay the drawing past the next script command). GL-free.
#pragma once

#include <cstdint>
#include <vector>

#include "session/render_session.h"
#include "viewer/display/display_policy.h"
#include "viewer/ui/views.h"

namespace paprsek::viewer {

class ShownImage {
 public:
  /// What to fetch now (DisplayPolicy::decide), at the refresh interval of a film rendered for
  /// `seconds`.
  Fetch decide(const SessionStats& st, double now, double seconds) const {
    return policy_.decide(st, now, seconds);
  }
  bool hasNewSamples(const SessionStats& st) const { return policy_.hasNewSamples(st); }
  /// The shown image must be fetched again (the view needs other layers, or the reference
  /// changed).
  void invalidate() { policy_.invalidate(); }
  uint64_t fetchedEpoch() const { return policy_.shownEpoch(); }

  /// `what` of `session` into the spare capture, with the layers `view` needs and the variance.
  SessionCapture& fetch(RenderSession& session, Fetch what, View view);
  /// Shows a fetched image unless the policy refuses it (DisplayPolicy::accept); a film is
  /// swapped in, so `cap` keeps the old image's memory for the next capture.
  bool accept(Fetch what, SessionCapture& cap, double now);
  /// Shows `film` as it is (a snapshot's copy, when the policy refused its capture).
  void show(const FilmSnapshot& film) { film_ = film; }
  /// The view image of the shown film; where `view` has no data, a learning view's no-data
  /// image (makeNoDataImage), else the colour view (a preview); `reference` (may be null) is
  /// the reference's mean.
  const ViewImage& makeView(View view, const std::vector<vec3>* reference);

  /// A new session: its epochs count from 1 again, so the image shown is of no epoch (it stays
  /// on screen until the first image of the new one).
  void restart();
  /// restart(), and the image shown dropped.
  void clear();
  /// The frame just drawn shows the image fetched.
  void drew();

  const FilmSnapshot& film() const { return film_; }
  const SessionStats& stats() const { return stats_; }
  /// A learned survival's cache as the shown image was fetched (null otherwise).
  const learning::RrsState* learned() const { return learned_.get(); }
  Fetch source() const { return source_; }
  const ViewImage& view() const { return view_; }
  /// The spp of the image on screen when it is the film of `epoch`, else -1.
  int drawnSpp(uint64_t epoch) const {
    return drawnSource_ == Fetch::Film && drawnEpoch_ == epoch ? drawnSpp_ : -1;
  }
  /// An image (preview or film) of `epoch` is on screen.
  bool drawsEpoch(uint64_t epoch) const {
    return drawnSource_ != Fetch::None && drawnEpoch_ == epoch;
  }

 private:
  DisplayPolicy policy_;
  SessionCapture spare_;  ///< refetches reuse its memory (see Film::snapshotInto)
  FilmSnapshot film_;
  SessionStats stats_;  ///< of the image fetched (maybe not yet drawn)
  std::shared_ptr<const learning::RrsState> learned_;  ///< its learned cache, if any
  std::shared_ptr<const std::vector<float>> guideShare_;  ///< its guide share image, if any
  Fetch source_ = Fetch::None;
  ViewImage view_;  ///< its memory reused
  uint64_t drawnEpoch_ = 0;
  int drawnSpp_ = -1;
  Fetch drawnSource_ = Fetch::None;
};

}  // namespace paprsek::viewer
