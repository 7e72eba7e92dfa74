// A/B at equal time: two render sessions of the same camera, A (the panel's settings) and B (a
// second set), shown left and right of a draggable vertical divider. GL-free parts:
//
// AbScheduler: both sessions have every worker thread, and the viewer keeps exactly one of them
// unpaused: the one behind in rendering time, where a side's time is the CPU time its workers
// spent on its tiles divided by its thread count (SessionStats::cpuSeconds / threads). CPU time,
// not the session's wall-clock `seconds`: when a session is paused, the tiles it has in flight
// still finish (and merge) while the other side's workers start, and the wall clock of neither
// side would charge them honestly. The running side keeps running until it leads by more than
// a slice: 2 % of the time so far, between 10 and 40 ms, so the totals differ by at most about
// 2 % once each side has rendered half a second, and by at most 40 ms later on, with a switch
// per 20-80 ms of rendering time.
//
// The divider: a fraction of the image width; columns left of it show A, the rest B.
#pragma once

#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "core/settings.h"
#include "session/render_session.h"
#include "viewer/ui/views.h"

namespace paprsek::viewer {

enum class AbSide { A = 0, B = 1, None = 2 };

/// The rendering time an equal-time comparison balances: CPU seconds per worker thread.
double abSeconds(const SessionStats& st);
/// A side is done: its session finished (its spp or time target), or the other side's did and
/// this one has rendered as long. The first side to reach its own target sets the time both
/// get, so targets keep the comparison at equal time too.
bool abDone(const SessionStats& self, const SessionStats& other);

class AbScheduler {
 public:
  explicit AbScheduler(double maxSlice = 0.04, double minSlice = 0.01, double fraction = 0.02)
      : maxSlice_(maxSlice), minSlice_(minSlice), fraction_(fraction) {}
  /// Which side renders now, given each side's time (abSeconds) and whether it wants to
  /// render (not finished, not paused by the user or a target). Remembers its choice.
  AbSide decide(double aSeconds, double bSeconds, bool aRunnable, bool bRunnable);
  AbSide running() const { return running_; }
  /// New epochs on both sides: A first.
  void reset() { running_ = AbSide::None; }
  /// The lead that makes the running side give way, at these times.
  double slice(double aSeconds, double bSeconds) const;
  double maxSlice() const { return maxSlice_; }
  /// Switches so far (for the statistics).
  uint64_t switches() const { return switches_; }

 private:
  double maxSlice_, minSlice_, fraction_;
  AbSide running_ = AbSide::None;
  uint64_t switches_ = 0;
};

/// AbScheduler on its own thread, against two running sessions: every `poll` seconds it reads
/// both sessions' statistics and leaves only the side behind unpaused (the side going off is
/// paused first, so its cores pass to the other). On its own thread so that the split stays
/// equal whatever the UI does (a software-GL frame may take 100 ms). GL-free; the sessions
/// must outlive it; its destructor leaves both paused.
class AbTimeSlicer {
 public:
  AbTimeSlicer(RenderSession& a, RenderSession& b, double maxSlice = 0.04, double poll = 0.005);
  ~AbTimeSlicer();
  AbTimeSlicer(const AbTimeSlicer&) = delete;
  AbTimeSlicer& operator=(const AbTimeSlicer&) = delete;

  /// Pauses both (the user's pause, or a target reached) or resumes the slicing.
  void setPaused(bool paused);
  /// Both sessions began new epochs: the one behind (A on a tie) runs first.
  void restarted();
  uint64_t switches() const;
  AbSide running() const;
  double maxSlice() const { return maxSlice_; }

 private:
  void run();
  void stepLocked();

  RenderSession& a_;
  RenderSession& b_;
  const double maxSlice_, poll_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  AbScheduler scheduler_;
  AbSide applied_ = AbSide::None;
  bool paused_ = false, quit_ = false, force_ = true;
  std::thread thread_;
};

/// The first image column of B for a divider at `fraction` (clamped to [0, 1]) of `width`.
int dividerColumn(double fraction, int width);
/// The divider fraction under a cursor at window x, over an image drawn from rectX, rectW wide.
double dividerFraction(double cursorX, double rectX, double rectW);
/// A cursor at window x is within `tolerance` pixels of the divider drawn over that image.
bool nearDivider(double cursorX, double rectX, double rectW, double fraction, double tolerance);

/// Columns [0, column) of `a` and [column, width) of `b` into `out` (its memory reused). `b`
/// empty, or of another size or encoding (e.g. B still shows a preview's colour image in a
/// false-colour view), leaves B's side black. False when `a` is empty.
bool composeSplit(const ViewImage& a, const ViewImage& b, int column, ViewImage& out);

/// B renders at A's resolution (the two sides are one image): B's settings with A's width
/// and height.
RenderSettings abSettingsFor(const RenderSettings& b, const RenderSettings& a);

/// "" when `key` may be set for B, else why not (width and height follow A).
std::string abSettableProblem(const std::string& key);

}  // namespace paprsek::viewer
