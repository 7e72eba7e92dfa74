#include "viewer/presets/reference_state.h"

#include "io/io_error.h"
#include "metrics/error_metrics.h"
#include "scene/scene_fingerprint.h"

namespace paprsek::viewer {

void ReferenceState::setScene(std::shared_ptr<const Scene> scene) {
  scene_ = std::move(scene);
  fingerprint_.clear();
  restartMetrics();
}

RenderView ReferenceState::viewOf(const CameraDesc& camera) {
  if (fingerprint_.empty()) fingerprint_ = fingerprintHex(sceneFingerprint(*scene_));
  return renderViewOf(fingerprint_, scene_->origin(), camera);
}

std::string ReferenceState::read(const std::string& path, const RenderView& current,
                                 ReferenceImage& out) {
  try {
    out = loadReference(path, current);
    return "";
  } catch (const IoError& e) {
    feedback_.status(e.what(), true);
    feedback_.log("reference-error what=\"" + std::string(e.what()) + "\"");
    return e.what();
  }
}

std::string ReferenceState::install(ReferenceImage r, const std::string& path, bool automatic,
                                    int width, int height) {
  const std::string mismatch = referenceMismatch(r, width, height);
  if (!mismatch.empty()) {
    feedback_.status(mismatch, true);
    feedback_.log("reference-error what=\"" + mismatch + "\"");
    return mismatch;
  }
  image_ = std::move(r);
  cacheFile_ = automatic ? path : "";
  restartMetrics();
  feedback_.status("reference " + path, false);
  feedback_.log("reference path=" + path +
                " view=" + (image_.viewFromHeader ? "header" : "camera-at-loading"));
  return "";
}

void ReferenceState::clear() {
  image_ = {};
  cacheFile_.clear();
  feedback_.log("reference cleared=1");
}

void ReferenceState::restartMetrics() {
  a_.curve.clear();
  a_.valid = false;
  paused_.clear();
  loggedEpoch_ = 0;
}

void ReferenceState::updateComparability(const SessionCapture& cap) {
  const std::string why = empty() ? std::string() : referenceDifference(image_, viewOf(cap.camera));
  if (why == paused_) return;
  if (why.empty()) {
    feedback_.log("metrics-resumed epoch=" + std::to_string(cap.stats.epoch));
  } else {
    a_.valid = false;
    feedback_.log("metrics-paused epoch=" + std::to_string(cap.stats.epoch) + " why=\"" + why +
                  "\"");
  }
  paused_ = why;
  feedback_.redraw(1);
}

bool ReferenceState::measureInto(SideError& e, const FilmSnapshot& film, const SessionStats& st,
                                 double seconds, bool comparable) const {
  if (!comparable || !referenceMismatch(image_, film.width, film.height).empty()) {
    e.valid = false;
    return false;
  }
  e.metrics = computeErrorMetrics(film.mean, image_.mean);
  e.valid = true;
  e.curve.add(st.epoch, seconds, st.spp, e.metrics);
  return true;
}

void ReferenceState::measureA(const FilmSnapshot& film, const SessionStats& st, double seconds) {
  if (!measureInto(a_, film, st, seconds, !empty() && paused_.empty()) || loggedEpoch_ == st.epoch)
    return;
  loggedEpoch_ = st.epoch;
  feedback_.log("metrics epoch=" + std::to_string(st.epoch) + " spp=" + std::to_string(st.spp) +
                " relmse=" + fmt("%.6g", a_.metrics.relMse));
}

void ReferenceState::measure(SideError& e, const FilmSnapshot& film, const SessionCapture& cap,
                             double seconds) {
  measureInto(e, film, cap.stats, seconds,
              !empty() && referenceDifference(image_, viewOf(cap.camera)).empty());
}

}  // namespace paprsek::viewer
