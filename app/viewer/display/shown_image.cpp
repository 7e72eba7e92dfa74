#include "viewer/display/shown_image.h"

#include <utility>

namespace paprsek::viewer {

SessionCapture& ShownImage::fetch(RenderSession& session, Fetch what, View view) {
  session.capture(what == Fetch::Film ? CaptureSource::Film : CaptureSource::Preview,
                  kLayerVariance | layersFor(view), spare_);
  return spare_;
}

bool ShownImage::accept(Fetch what, SessionCapture& cap, double now) {
  if (!policy_.accept(what, cap.stats, cap.image.empty(), now)) return false;
  if (what == Fetch::Preview)
    film_ = expandPreview(cap.image, cap.stats.previewBlock, cap.camera.width, cap.camera.height);
  else
    std::swap(film_, cap.image);
  stats_ = cap.stats;
  learned_ = cap.learned;
  guideShare_ = cap.guideShare;
  source_ = what;
  return true;
}

const ViewImage& ShownImage::makeView(View view, const std::vector<vec3>* reference) {
  LearnedImages learned;
  if (learned_ && !learned_->firstHitFactor.empty()) learned.factor = &learned_->firstHitFactor;
  learned.guideShare = guideShare_.get();
  if (!makeViewImage(view, film_, reference, view_, learned) &&
      !makeNoDataImage(view, film_, view_))
    makeViewImage(View::Colour, film_, nullptr, view_);
  return view_;
}

void ShownImage::restart() {
  policy_ = DisplayPolicy();
  stats_ = {};
  learned_.reset();
  guideShare_.reset();
  source_ = drawnSource_ = Fetch::None;
  drawnEpoch_ = 0;
  drawnSpp_ = -1;
}

void ShownImage::clear() {
  restart();
  film_ = {};
  view_ = {};
}

void ShownImage::drew() {
  drawnEpoch_ = stats_.epoch;
  drawnSpp_ = stats_.spp;
  drawnSource_ = source_;
}

}  // namespace paprsek::viewer
