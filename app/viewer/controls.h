// What the panel's widgets do: the paths the keys and the script take (ScriptHost), so that a
// change made in the panel is the same change as the key's or the script command's. ViewerApp
// implements it.
#pragma once

#include "core/settings.h"
#include "viewer/input/keymap.h"
#include "viewer/script.h"
#include "viewer/ui/views.h"

namespace paprsek::viewer {

class ViewerControls : public ScriptHost {
 public:
  /// A key's action (keymap.h).
  virtual void apply(Action a) = 0;
  /// A's settings as edited (checked first; a problem goes to the status line).
  virtual void changeSettings(const RenderSettings& s) = 0;
  virtual void changeView(View v) = 0;
};

}  // namespace paprsek::viewer
