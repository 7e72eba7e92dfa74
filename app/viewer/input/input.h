// The window's events as the viewer's actions: keys ImGui did not take, drags over the image
// (left orbits, or moves the A/B divider when pressed on it; middle and right pan), the wheel,
// and dropped files (a scene opens, an .exr becomes the reference). They take the paths of the
// script's commands (ScriptHost), so a scripted test exercises what a user does.
#pragma once

#include <string>
#include <vector>

#include "viewer/ab/ab_compare.h"
#include "viewer/display/screen.h"
#include "viewer/display/window.h"
#include "viewer/feedback.h"
#include "viewer/script.h"

namespace paprsek::viewer {

/// What the events act on, and where the image and the A/B divider are.
struct InputContext {
  ScriptHost& actions;
  const Screen& screen;  ///< the image's rectangle (it moves when the panel is hidden)
  glm::ivec2 imageSize;  ///< the render's, for the rectangle before the first image
  const AbCompare& ab;
  Feedback& feedback;
};

class Input {
 public:
  /// Acts on the events since the last call.
  void handle(const std::vector<InputEvent>& events, const InputContext& c);
  /// A mouse button went down over the image and is still held.
  bool dragging() const { return dragButton_ >= 0; }

 private:
  void drop(const std::vector<std::string>& paths, const InputContext& c);

  int dragButton_ = -1;
  vec2 lastCursor_{0.f};
  bool draggingDivider_ = false;
};

}  // namespace paprsek::viewer
