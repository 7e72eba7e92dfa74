// The A/B split's ImGui: the A/B tab (on/off, divider, copy and swap, the live table, B's
// settings) and the divider and labels over the image.
#include <algorithm>

#include "cli/args.h"
#include "imgui.h"
#include "viewer/ab/ab_compare.h"
#include "viewer/ui/convergence_plot.h"

namespace paprsek::viewer {

const unsigned AbCompare::kColourA = IM_COL32(90, 190, 255, 255);
const unsigned AbCompare::kColourB = IM_COL32(255, 140, 70, 255);

void AbCompare::drawTab(ViewerControls& controls, const SideA& a) {
  bool on = on_;
  if (ImGui::Checkbox("A/B split at equal time (B)", &on)) controls.ab(on);
  float split = float(split_);
  ImGui::PushItemWidth(-110.f);
  if (ImGui::SliderFloat("divider", &split, 0.f, 1.f, "%.2f")) controls.abSplit(double(split));
  ImGui::PopItemWidth();
  if (ImGui::Button("Copy A to B")) copyA(a.restart.settings());
  ImGui::SameLine();
  if (ImGui::Button("Swap A and B (Shift+B)")) controls.apply(Action::SwapAb);
  ImGui::TextWrapped(
      "A (left: the Render tab's settings) and B (right) render in turn with every thread, "
      "each for the same CPU time; a change to either, or to the camera, restarts both.");

  drawTable(a);

  ImGui::Spacing();
  ImGui::TextUnformatted("B's settings");
  ImGui::Separator();
  const RenderSettings& as = a.restart.settings();
  RenderSettings s = abSettingsFor(wanted_, as);
  ImGui::PushID("B");
  const bool changed = editor_.draw(s);
  ImGui::PopID();
  if (changed) {
    if (s.width != as.width || s.height != as.height)
      feedback_.status(abSettableProblem("width"), true);
    else if (const std::string err = validate(s); !err.empty())
      feedback_.status("B: " + err, true);
    else
      wanted_ = s;
  }
}

void AbCompare::drawTable(const SideA& side) const {
  if (!active() || !ImGui::BeginTable("ab", 3, ImGuiTableFlags_SizingStretchProp)) return;
  const SessionStats a = side.session->stats(), b = session_->stats();
  const SessionStats* st[2] = {&a, &b};
  const auto line = [&](const char* label, auto&& text) {
    ImGui::TableNextColumn();
    ImGui::TextDisabled("%s", label);
    for (int i = 0; i < 2; ++i) {
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(text(i).c_str());
    }
  };
  ImGui::TableNextColumn();
  ImGui::TableNextColumn();
  ImGui::TextColored(ImVec4(0.35f, 0.75f, 1.f, 1.f), "A");
  ImGui::TableNextColumn();
  ImGui::TextColored(ImVec4(1.f, 0.55f, 0.27f, 1.f), "B");
  line("settings",
       [&](int i) { return settingsDifferences(side.restart.activeSettings(), active_, i == 1); });
  line("spp", [&](int i) { return std::to_string(st[i]->spp); });
  line("render time", [&](int i) { return cli::formatSeconds(abSeconds(*st[i])); });
  line("samples/s", [&](int i) {
    const double t = abSeconds(*st[i]);
    return fmt("%.3f M", t > 0 ? double(st[i]->samples) / t * 1e-6 : 0.0);
  });
  const bool ref = side.error.valid && error_.valid;
  const auto relMse = [&](int i) {
    if (ref) return i ? error_.metrics.relMse : side.error.metrics.relMse;
    return estimate_[i].valid() ? estimate_[i].relMse() : 0.0;
  };
  line(ref ? "relMSE" : "est. relMSE", [&](int i) {
    return relMse(i) > 0 ? fmt("%.4g", relMse(i))
                         : "from " + std::to_string(RelMseEstimate::kMinSpp) + " spp";
  });
  line("efficiency", [&](int i) {
    const double t = abSeconds(*st[i]);
    return relMse(i) > 0 && t > 0 ? fmt("%.4g", 1.0 / (relMse(i) * t)) : std::string("-");
  });
  ImGui::EndTable();
  if (!ref)
    ImGui::TextDisabled(reference_.empty() ? "est.: the film's own estimate (no reference)"
                                           : "est.: the reference's view differs");
  const double tb = abSeconds(b);
  ImGui::TextDisabled(
      "time A / B %.3f, %llu switches (slices up to %.0f ms)", tb > 0 ? abSeconds(a) / tb : 0.0,
      static_cast<unsigned long long>(slicer_->switches()), slicer_->maxSlice() * 1e3);
  const PlotCurve refCurves[] = {{&side.error.curve, "A relMSE", kColourA},
                                 {&error_.curve, "B relMSE", kColourB}};
  const PlotCurve estCurves[] = {{&estimated_[0], "A est. relMSE", kColourA},
                                 {&estimated_[1], "B est. relMSE", kColourB}};
  drawConvergencePlot(ref ? refCurves : estCurves, ImGui::GetContentRegionAvail().x, 150.f);
}

void AbCompare::drawOverlay(const SideA& a, const Rect& r, const Display& display) const {
  if (!active() || !display.hasImage() || r.w <= 0) return;
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const float x = r.x + float(dividerColumn(split_, display.width())) /
                            float(std::max(display.width(), 1)) * r.w;
  dl->AddLine(ImVec2(x, r.y), ImVec2(x, r.y + r.h), IM_COL32(255, 255, 255, 220), 1.5f);
  const auto label = [&](const std::string& text, float lx, ImU32 colour) {
    const ImVec2 size = ImGui::CalcTextSize(text.c_str());
    const float ly = r.y + r.h - size.y - 8.f;
    dl->AddRectFilled(ImVec2(lx - 3.f, ly - 2.f), ImVec2(lx + size.x + 3.f, ly + size.y + 2.f),
                      IM_COL32(0, 0, 0, 170));
    dl->AddText(ImVec2(lx, ly), colour, text.c_str());
  };
  const RenderSettings& as = a.restart.activeSettings();
  const std::string textA = "A  " + settingsDifferences(as, active_, false) + "  " +
                            std::to_string(a.image.stats().spp) + " spp";
  const std::string textB = "B  " + settingsDifferences(as, active_, true) + "  " +
                            std::to_string(image_.stats().spp) + " spp";
  // Each beside the divider, A left of it and B right of it; moved inward, in one row without
  // overlapping, where the divider is near an edge of the image.
  const float wa = ImGui::CalcTextSize(textA.c_str()).x, wb = ImGui::CalcTextSize(textB.c_str()).x;
  const float left = r.x + 6.f, right = r.x + r.w - 6.f;
  float la = std::max(x - 6.f - wa, left), lb = std::max(x + 6.f, la + wa + 12.f);
  if (lb + wb > right) {
    lb = std::max(right - wb, left);
    la = std::max(std::min(la, lb - 12.f - wa), left);
  }
  label(textA, la, kColourA);
  label(textB, lb, kColourB);
}

}  // namespace paprsek::viewer
