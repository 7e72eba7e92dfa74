// The window and what it shows: the Window (GLFW, the GL context, ImGui), the Display and its
// parameters (exposure, tone curve, false-colour range), the layout (the image fitted into the
// window beside the side panel, or into all of it with the panel hidden), each frame's drawing
// and its time (the panel's "UI frame", the log's stats line), and screenshots of the window.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "viewer/display/display.h"
#include "viewer/display/window.h"
#include "viewer/feedback.h"

namespace paprsek::viewer {

/// A rectangle in window coordinates (y down).
struct Rect {
  float x = 0, y = 0, w = 0, h = 0;
};

class Screen {
 public:
  static constexpr float kPanelWidth = 360.f;

  /// Opens the window (throws NoDisplayError) and compiles the display's shaders.
  Screen(const std::string& title, int width, int height, Feedback& feedback);

  Window& window() { return *window_; }
  const Window& window() const { return *window_; }
  Display& display() { return *display_; }
  const Display& display() const { return *display_; }
  DisplayParams& params() { return params_; }

  bool panelShown() const { return showPanel_; }
  void togglePanel() { showPanel_ = !showPanel_; }
  /// Where the image is drawn: the display's image (before the first one, a `width` x
  /// `height` image) fitted into the window beside the panel; empty when nothing fits.
  Rect imageRect(int width, int height) const;

  /// Starts a frame (and its clock): ImGui's windows are drawn next.
  void beginFrame();
  /// Draws the image into `image` under ImGui's windows, takes the screenshots due and shows
  /// the frame.
  void endFrame(const Rect& image, double now);
  uint64_t frames() const { return frames_; }
  double lastFrameMs() const { return lastFrameMs_; }
  /// " frames=N frame_ms_mean=... _median=... _p95=... _max=..." for the log's stats line.
  std::string frameFields() const;

  /// The whole window, UI included, into the PNG `path` on the third frame from now (ImGui's
  /// windows appear a frame after they are first drawn).
  void screenshot(const std::string& path);
  int pendingScreenshots() const { return int(screenshots_.size()); }

 private:
  void takeScreenshots();

  Feedback& feedback_;
  std::unique_ptr<Window> window_;
  std::unique_ptr<Display> display_;  // after window_: destroyed while the GL context lives
  DisplayParams params_;
  bool showPanel_ = true;
  double frameStart_ = 0;
  uint64_t frames_ = 0;
  std::vector<double> frameMs_;
  double lastFrameMs_ = 0;
  struct PendingScreenshot {
    std::string path;
    int frames = 3;
  };
  std::vector<PendingScreenshot> screenshots_;
};

}  // namespace paprsek::viewer
