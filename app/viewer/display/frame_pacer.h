// Frame pacing for software OpenGL: the viewer draws only when something changed (input, a new
// image, a status message) and never more often than `maxFps`; between frames it blocks in the
// window system's event wait, so an idle viewer uses no CPU. GL-free.
#pragma once

#include <algorithm>

namespace paprsek::viewer {

class FramePacer {
 public:
  explicit FramePacer(double maxFps = 30.0) : interval_(1.0 / maxFps) {}

  /// Something changed: draw `frames` more frames (ImGui needs two or three to settle after
  /// input: hover, focus, widget sizes).
  void request(int frames = 1) { pending_ = std::max(pending_, frames); }
  bool wantsFrame() const { return pending_ > 0; }
  /// True when a frame is wanted and the rate cap allows it now.
  bool shouldDraw(double now) const { return pending_ > 0 && now - last_ >= interval_; }
  void drew(double now) {
    last_ = now;
    if (pending_ > 0) --pending_;
  }
  /// How long to block waiting for events: until the cap allows the wanted frame, else
  /// `idleWait` (the time until the caller next needs to poll; a negative value: forever).
  double waitSeconds(double now, double idleWait) const {
    if (pending_ > 0) return std::max(0.0, interval_ - (now - last_));
    return idleWait;
  }
  double interval() const { return interval_; }

 private:
  double interval_;
  double last_ = -1e30;
  int pending_ = 1;
};

}  // namespace paprsek::viewer
