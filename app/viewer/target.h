// --target-relmse: the film's own estimate of its relMSE (metrics/estimated_error.h, as `render
// --target-relmse` uses) for each film of A the viewer fetches; an epoch pauses once it reaches
// the target (Space resumes it; a restart resumes too, towards the target again).
#pragma once

#include <cstdint>

#include "film/film.h"
#include "metrics/estimated_error.h"
#include "session/render_session.h"
#include "viewer/feedback.h"

namespace paprsek::viewer {

class ErrorTarget {
 public:
  /// `target` 0: off.
  ErrorTarget(double target, Feedback& feedback) : target_(target), feedback_(feedback) {}

  bool on() const { return target_ > 0; }
  double target() const { return target_; }
  /// Estimates A's film just fetched (of `st`): true when it is the first of its epoch at the
  /// target (logged and said in the status line; the caller pauses).
  bool check(const FilmSnapshot& film, const SessionStats& st);

  /// The latest estimate, of the film of epoch epoch() rendered for seconds().
  const RelMseEstimate& estimate() const { return estimate_; }
  double seconds() const { return seconds_; }
  uint64_t epoch() const { return epoch_; }
  /// The epoch that reached the target last (0: none).
  uint64_t reachedEpoch() const { return reachedEpoch_; }

 private:
  double target_;
  Feedback& feedback_;
  RelMseEstimate estimate_;
  double seconds_ = 0;
  uint64_t epoch_ = 0;
  uint64_t reachedEpoch_ = 0;
};

}  // namespace paprsek::viewer
