#include "viewer/display/display_policy.h"

namespace paprsek::viewer {

Fetch DisplayPolicy::decide(const SessionStats& st, double now, double seconds) const {
  if (st.epoch != epoch_ || source_ == Fetch::None) {
    if (st.spp > 0) return Fetch::Film;
    if (st.previewBlock > 0) return st.previewReady ? Fetch::Preview : Fetch::None;
    return st.samples > 0 ? Fetch::Film : Fetch::None;
  }
  if (source_ == Fetch::Preview) {
    if (st.spp > 0) return Fetch::Film;
    return stale_ ? Fetch::Preview : Fetch::None;
  }
  if (stale_ || (st.finished && !finished_)) return Fetch::Film;  // the final image: at once
  const bool changed = st.samples != samples_;
  if (changed && now - lastFetch_ >= refreshInterval(seconds)) return Fetch::Film;
  return Fetch::None;
}

bool DisplayPolicy::accept(Fetch what, const SessionStats& captured, bool empty, double now) {
  if (what == Fetch::None || empty) return false;
  if (captured.epoch < epoch_) return false;
  if (captured.epoch == epoch_ && source_ == Fetch::Film && what == Fetch::Preview) return false;
  epoch_ = captured.epoch;
  source_ = what;
  samples_ = captured.samples;
  finished_ = captured.finished;
  stale_ = false;
  lastFetch_ = now;
  return true;
}

}  // namespace paprsek::viewer
