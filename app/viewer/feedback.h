// What every part of the viewer reports through: the panel's status line (an error also goes
// to stderr), the machine-readable log on stdout ("[viewer] t=SECONDS WHAT key=value ...", with
// --log or a script: docs/viewer.md) and the frame pacer (a part that changed what the screen
// shows asks for frames; the viewer draws only then). ViewerApp owns the one instance and hands
// it to the parts.
#pragma once

#include <string>

#include "viewer/display/frame_pacer.h"

namespace paprsek::viewer {

/// Seconds on a steady clock.
double nowSeconds();
/// One number printed with `format`, e.g. fmt("%.3f", seconds): the log's and panel's fields.
std::string fmt(const char* format, double value);

class Feedback {
 public:
  Feedback(double maxFps, bool logging);

  FramePacer& pacer() { return pacer_; }
  /// Something on screen changed: draw `frames` more frames.
  void redraw(int frames = 1) { pacer_.request(frames); }

  /// Sets the status line (and redraws); an error also goes to stderr.
  void status(const std::string& text, bool error);
  const std::string& statusText() const { return status_; }
  bool statusError() const { return statusError_; }

  /// A log line; nothing unless logging.
  void log(const std::string& line) const;
  bool logging() const { return logging_; }

 private:
  FramePacer pacer_;
  bool logging_;
  double startTime_;
  std::string status_;
  bool statusError_ = false;
};

}  // namespace paprsek::viewer
