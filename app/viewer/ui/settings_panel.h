// The settings editor: one widget per RenderSettings field, generated from describe() and set
// through setField(), so a field added to settings.h appears here with no work (as a text
// field; a named choice needs one line in the choice table of settings_panel.cpp to become a
// combo box). Fields that do not matter for the current survival strategy are greyed out.
#pragma once

#include <map>
#include <string>

#include "core/settings.h"
#include "viewer/ui/setting_choices.h"

namespace paprsek::viewer {

class SettingsEditor {
 public:
  /// Draws the widgets (inside an ImGui window); true when `s` changed.
  bool draw(RenderSettings& s);

 private:
  std::map<std::string, std::string> text_;    ///< numeric fields being edited
  std::map<std::string, std::string> errors_;  ///< the last rejected value's problem
};

}  // namespace paprsek::viewer
