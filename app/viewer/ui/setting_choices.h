// What the settings panel needs to know about RenderSettings fields beyond describe(): the
// names a choice field may take (from the name tables in core/settings.h) and which
// parameters matter for the current settings. GL-free.
#pragma once

#include <string>
#include <vector>

#include "core/settings.h"

namespace paprsek::viewer {

/// The names a choice field may take; empty for numeric fields.
std::vector<const char*> settingChoices(const std::string& key);
/// False for a parameter the current settings ignore (e.g. threshold unless survival is
/// threshold), so the panel can grey it out.
bool settingMatters(const RenderSettings& s, const std::string& key);
/// The field's value as the panel shows it: the shortest text that sets the same value (the
/// float 0.01 shows as "0.01", not as its nine-digit expansion).
std::string settingDisplayValue(const RenderSettings& s, const SettingField& field);
/// A one-line explanation of a field for the panel's tooltips ("" when there is none).
const char* settingHelp(const std::string& key);

}  // namespace paprsek::viewer
