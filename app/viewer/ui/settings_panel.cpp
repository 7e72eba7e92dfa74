#include "viewer/ui/settings_panel.h"

#include <cstring>

#include "imgui.h"

namespace paprsek::viewer {

bool SettingsEditor::draw(RenderSettings& s) {
  bool changed = false;
  ImGui::PushItemWidth(-130.f);
  for (const SettingField& f : describe(s)) {
    ImGui::PushID(f.key.c_str());
    ImGui::BeginDisabled(!settingMatters(s, f.key));
    const std::vector<const char*> choices = settingChoices(f.key);
    if (!choices.empty()) {
      int current = 0;
      for (size_t i = 0; i < choices.size(); ++i)
        if (f.value == choices[i]) current = int(i);
      if (ImGui::Combo(f.key.c_str(), &current, choices.data(), int(choices.size()))) {
        if (f.key == "estimator") {  // a bundle: every field it sets
          if (const auto e = parseEnum<Estimator>(choices[size_t(current)], kEstimatorNames)) {
            applyEstimator(s, *e);
            changed = true;
          }
        } else {
          changed |= setField(s, f.key, choices[size_t(current)]).empty();
        }
      }
    } else {
      // Text while editing, applied on Enter or when the field loses focus.
      std::string& text = text_[f.key];
      char buf[64];
      const std::string value = settingDisplayValue(s, f);
      std::snprintf(buf, sizeof buf, "%s", text.empty() ? value.c_str() : text.c_str());
      ImGui::InputText(f.key.c_str(), buf, sizeof buf, ImGuiInputTextFlags_CharsNoBlank);
      if (ImGui::IsItemActive()) text = buf;
      if (ImGui::IsItemDeactivatedAfterEdit()) {
        RenderSettings probe = s;
        const std::string err = setField(probe, f.key, buf);
        if (err.empty()) {
          changed |= !(probe == s);
          s = probe;
          errors_.erase(f.key);
        } else {
          errors_[f.key] = err;
        }
        text.clear();
      } else if (!ImGui::IsItemActive()) {
        text.clear();
      }
    }
    if (const char* help = settingHelp(f.key); *help && ImGui::IsItemHovered())
      ImGui::SetTooltip("%s", help);
    ImGui::EndDisabled();
    if (auto e = errors_.find(f.key); e != errors_.end())
      ImGui::TextColored(ImVec4(1.f, 0.4f, 0.3f, 1.f), "%s", e->second.c_str());
    ImGui::PopID();
  }
  ImGui::PopItemWidth();
  return changed;
}

}  // namespace paprsek::viewer
