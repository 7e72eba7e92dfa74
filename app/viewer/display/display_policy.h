// Which image the viewer shows, and when it fetches a new one from the session. After a
// restart it keeps the old image until the new epoch has something to show (the preview, or
// full-resolution samples), then shows the preview until the first full-resolution pass is
// complete, then the film, refetched whenever samples were merged, but not more often than
// refreshInterval(): every 0.1 s at first, slowing down as the render converges (to 1 s after
// 18 s), since a copy, an upload and a frame cost a software-GL machine more than the late,
// invisible changes are worth. An image of an older epoch, or the preview after the film was
// shown, is never shown. GL-free.
#pragma once

#include <algorithm>
#include <cstdint>

#include "session/render_session.h"

namespace paprsek::viewer {

enum class Fetch { None, Preview, Film };

class DisplayPolicy {
 public:
  explicit DisplayPolicy(double minInterval = 0.1, double maxInterval = 1.0)
      : minInterval_(minInterval), maxInterval_(maxInterval) {}

  /// Seconds between refetches of a film rendered for `seconds`.
  double refreshInterval(double seconds) const {
    return std::clamp(minInterval_ + 0.05 * seconds, minInterval_, maxInterval_);
  }

  /// What to fetch now, given the session's statistics.
  Fetch decide(const SessionStats& st, double now) const { return decide(st, now, st.seconds); }
  /// The same with the refresh interval of a film rendered for `seconds` (A/B: both sides'
  /// time together, so the pair is refetched at the cadence of one render).
  Fetch decide(const SessionStats& st, double now, double seconds) const;
  /// The film is shown and has samples the shown image lacks (whatever the interval says): a
  /// side fetched along with the other side's refetch.
  bool hasNewSamples(const SessionStats& st) const {
    return st.epoch == epoch_ && source_ == Fetch::Film && st.samples != samples_;
  }
  /// Records a fetched image (the statistics capture() returned with it). False when it must
  /// not be shown: empty, of an older epoch, or a preview after this epoch's film.
  bool accept(Fetch what, const SessionStats& captured, bool empty, double now);
  /// The shown image must be refetched (the view needs other layers).
  void invalidate() { stale_ = true; }

  uint64_t shownEpoch() const { return epoch_; }
  Fetch shownSource() const { return source_; }

 private:
  double minInterval_, maxInterval_;
  uint64_t epoch_ = 0;
  Fetch source_ = Fetch::None;
  uint64_t samples_ = 0;
  bool finished_ = false;
  bool stale_ = false;
  double lastFetch_ = -1e30;
};

}  // namespace paprsek::viewer
