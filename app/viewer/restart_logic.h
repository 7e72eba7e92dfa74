// When the viewer restarts accumulation. Camera moves and settings edits only record what is
// wanted; once per UI frame takeRestart() compares it with what the session renders, so a drag
// that moves the camera many times in a frame restarts once, and an edit that changes nothing
// (a zero-length drag, re-selecting the same option) restarts nothing. GL-free.
#pragma once

#include <string>

#include "core/settings.h"
#include "scene/camera.h"

namespace paprsek::viewer {

class RestartLogic {
 public:
  RestartLogic() = default;
  RestartLogic(const RenderSettings& settings, const CameraDesc& camera)
      : active_{settings, camera}, wanted_{settings, camera} {}

  void setSettings(const RenderSettings& s) { wanted_.settings = s; }
  void setCamera(const CameraDesc& c) { wanted_.camera = c; }
  /// What the viewer wants rendered (the panels edit this).
  const RenderSettings& settings() const { return wanted_.settings; }
  const CameraDesc& camera() const { return wanted_.camera; }
  /// What the session renders.
  const RenderSettings& activeSettings() const { return active_.settings; }
  const CameraDesc& activeCamera() const { return active_.camera; }

  /// The wanted state differs from what the session renders.
  bool pending() const {
    return !(wanted_.camera == active_.camera) || !(wanted_.settings == active_.settings);
  }
  /// The cause of a needed restart ("camera", "settings" or "camera+settings"), or "" when the
  /// session already renders what is wanted. Marks the wanted state as active.
  std::string takeRestart();

 private:
  struct State {
    RenderSettings settings;
    CameraDesc camera;
  };
  State active_, wanted_;
};

/// `c` at the resolution of `s` (its width and height where set): the camera a session renders.
inline CameraDesc atResolution(CameraDesc c, const RenderSettings& s) {
  if (s.width > 0) c.width = s.width;
  if (s.height > 0) c.height = s.height;
  return c;
}

}  // namespace paprsek::viewer
