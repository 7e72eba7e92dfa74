#include "viewer/target.h"

#include <string>

namespace paprsek::viewer {

bool ErrorTarget::check(const FilmSnapshot& film, const SessionStats& st) {
  if (!on() || film.variance.empty()) return false;
  estimate_ = estimateRelMse(film);
  seconds_ = st.seconds;
  epoch_ = st.epoch;
  if (!estimate_.valid() || estimate_.relMse() > target_ || reachedEpoch_ == st.epoch) return false;
  reachedEpoch_ = st.epoch;
  // The samples of the film estimated (its fewest per pixel): the session's stats are read
  // before its film is copied, while the workers go on, so st.spp can be a pass or two behind
  // the film.
  const uint32_t spp = estimate_.minSpp();
  feedback_.log("target-reached epoch=" + std::to_string(st.epoch) + " spp=" + std::to_string(spp) +
                " seconds=" + fmt("%.3f", st.seconds) + " estimated_relmse=" +
                fmt("%.6g", estimate_.relMse()) + " target=" + fmt("%.6g", target_));
  feedback_.status("estimated relMSE " + fmt("%.3g", estimate_.relMse()) +
                       " reached the target at " + std::to_string(spp) +
                       " spp: paused (Space resumes)",
                   false);
  return true;
}

}  // namespace paprsek::viewer
