// The side panel: render settings and pause, statistics, view, camera, reference, A/B, lecture
// presets, snapshots, scene. Every edit goes through the same paths as keys and scripts.
#include <cstdio>

#include "imgui.h"
#include "viewer/ui/convergence_plot.h"
#include "viewer/viewer_app.h"

namespace paprsek::viewer {
namespace {

constexpr float kPanelWidth = Screen::kPanelWidth;

bool inputPath(const char* label, std::string& value) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, "%s", value.c_str());
  const bool enter = ImGui::InputText(label, buf, sizeof buf, ImGuiInputTextFlags_EnterReturnsTrue);
  value = buf;
  return enter;
}

void heading(const char* text) {
  ImGui::Spacing();
  ImGui::TextUnformatted(text);
  ImGui::Separator();
}

void row(const char* label, const char* fmt, ...) IM_FMTARGS(2);
void row(const char* label, const char* fmt, ...) {
  ImGui::TextUnformatted(label);
  ImGui::SameLine(150.f);
  va_list args;
  va_start(args, fmt);
  ImGui::TextV(fmt, args);
  va_end(args);
}

}  // namespace

void ViewerApp::drawPanel() {
  const glm::ivec2 ws = screen_->window().size();
  ImGui::SetNextWindowPos(ImVec2(float(ws.x) - kPanelWidth, 0.f));
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth, float(ws.y)));
  ImGui::Begin("paprsek", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoTitleBar);
  ImGui::Text("paprsek  %s", scene_.name.c_str());
  ImGui::SameLine(kPanelWidth - 70.f);
  if (ImGui::SmallButton("help (H)")) showHelp_ = !showHelp_;
  if (!scene_.note.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.95f, 0.85f, 0.5f, 1.f));
    ImGui::TextWrapped("%s", scene_.note.c_str());
    ImGui::PopStyleColor();
  }
  if (!feedback_.statusText().empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, feedback_.statusError() ? ImVec4(1.f, 0.45f, 0.35f, 1.f)
                                                                 : ImVec4(0.6f, 0.9f, 0.6f, 1.f));
    ImGui::TextWrapped("%s", feedback_.statusText().c_str());
    ImGui::PopStyleColor();
  }
  drawStatsSection();
  if (ImGui::BeginTabBar("sections")) {
    auto tab = [&](const char* name, bool select, auto&& body) {
      if (ImGui::BeginTabItem(name, nullptr, select ? ImGuiTabItemFlags_SetSelected : 0)) {
        body();
        ImGui::EndTabItem();
      }
    };
    const bool showReference = selectReferenceTab_, showAb = selectAbTab_,
               showPreset = selectPresetTab_;
    selectReferenceTab_ = selectAbTab_ = selectPresetTab_ = false;
    tab("Render", false, [&] { drawRenderSection(); });
    tab("View", false, [&] {
      drawViewSection();
      drawCameraSection();
    });
    tab("Reference", showReference, [&] { drawReferenceSection(); });
    tab("A/B", showAb, [&] { ab_.drawTab(*this, sideA()); });
    tab("Presets", showPreset, [&] { drawPresetSection(); });
    tab("Files", false, [&] {
      drawSnapshotSection();
      drawSceneSection();
    });
    ImGui::EndTabBar();
  }
  ImGui::End();
}

void ViewerApp::drawTargetSection() {
  if (!(options_.targetRelMse > 0) || !session_) return;
  heading("Target error");
  const SessionStats st = session_->stats();
  row("target relMSE", "%.4g", options_.targetRelMse);
  if (estimateEpoch_ != st.epoch || !estimate_.valid()) {
    ImGui::TextDisabled("estimated from %u spp on (now %d)", RelMseEstimate::kMinSpp, st.spp);
    return;
  }
  const double est = estimate_.relMse();
  row("estimated", "%.4g", est);
  if (targetReachedEpoch_ == st.epoch) {
    ImGui::Text("reached at %.1f s", estimateSeconds_);
  } else {
    // The estimate is a variance over spp: it falls as 1 / time.
    row("predicted", "%s more",
        cli::formatSeconds(estimateSeconds_ * (est / options_.targetRelMse - 1.0)).c_str());
  }
  if (!relMseEstimateIsUnbiased(restart_.activeSettings().sampler))
    ImGui::TextWrapped(
        "%s: an independent-samples estimate, too high for this sampler (stops "
        "late, never early)",
        name(restart_.activeSettings().sampler));
}

void ViewerApp::drawRenderSection() {
  const bool paused = session_ && userPaused_;
  if (ImGui::Button(paused ? "Resume (Space)" : "Pause (Space)")) apply(Action::TogglePause);
  ImGui::SameLine();
  ImGui::TextDisabled("every change restarts accumulation");
  drawTargetSection();
  RenderSettings s = restart_.settings();
  if (settingsEditor_.draw(s)) changeSettings(s);
}

void ViewerApp::drawStatsSection() {
  if (!session_) return;
  const SessionStats st = session_->stats();
  const double sps = st.seconds > 0 ? double(st.samples) / st.seconds : 0.0;
  const double rps = st.seconds > 0 ? double(st.rays) / st.seconds : 0.0;
  if (!ImGui::BeginTable("stats", 4, ImGuiTableFlags_SizingStretchProp)) return;
  auto cell = [](const char* label, const char* fmt, auto... v) {
    ImGui::TableNextColumn();
    ImGui::TextDisabled("%s", label);
    ImGui::TableNextColumn();
    ImGui::Text(fmt, v...);
  };
  char spp[48];
  if (st.targetSpp > 0)
    std::snprintf(spp, sizeof spp, "%d / %d", st.spp, st.targetSpp);
  else
    std::snprintf(spp, sizeof spp, "%d", st.spp);
  cell("spp", "%s%s", spp, st.finished ? " done" : userPaused_ ? " paused" : "");
  cell("elapsed", "%s", cli::formatSeconds(st.seconds).c_str());
  cell("samples/s", "%.3f M", sps * 1e-6);
  cell("rays/s", "%.3f M", rps * 1e-6);
  cell("per pass", "%.0f ms", st.lastPassSeconds * 1e3);
  cell("NaN/Inf", "%llu", static_cast<unsigned long long>(st.invalidSamples));
  cell("epoch", "%llu", static_cast<unsigned long long>(st.epoch));
  cell("threads", "%d", session_->threadCount());
  cell("showing", "%s",
       a_.source() == Fetch::Preview ? "preview"
       : a_.source() == Fetch::Film  ? "film"
                                     : "-");
  cell("capped", "%llu", static_cast<unsigned long long>(st.cappedPaths));
  cell("UI frame", "%.1f ms", screen_->lastFrameMs());
  cell("restart", "%.2f ms", restartMs_);
  ImGui::EndTable();
}

void ViewerApp::drawViewSection() {
  ImGui::PushItemWidth(-110.f);
  if (ImGui::BeginCombo("view (V)", kViewLabels[int(view_)])) {
    for (int i = 0; i < kViewCount; ++i) {
      const bool usable = !needsReference(View(i)) || !reference_.empty();
      if (ImGui::Selectable(kViewLabels[i], int(view_) == i,
                            usable ? 0 : ImGuiSelectableFlags_Disabled))
        changeView(View(i));
    }
    ImGui::EndCombo();
  }
  ImGui::SliderFloat("exposure (E)", &screen_->params().exposure, -10.f, 10.f, "%.1f stops");
  ImGui::Checkbox("filmic curve (T)", &screen_->params().filmic);
  if (screen_->display().encoding() == Encoding::LogScalar) {
    float lo = std::log10(screen_->params().logLo), hi = std::log10(screen_->params().logHi);
    if (ImGui::DragFloatRange2("log10 range", &lo, &hi, 0.05f, -8.f, 4.f, "%.1f", "%.1f")) {
      screen_->params().logLo = std::pow(10.f, lo);
      screen_->params().logHi = std::pow(10.f, std::max(hi, lo + 0.1f));
    }
  }
  ImGui::Checkbox("pixel inspector (I)", &showInspector_);
  ImGui::PopItemWidth();
}

void ViewerApp::drawCameraSection() {
  heading("Camera");
  if (ImGui::Button("Reset (R)")) apply(Action::ResetCamera);
  ImGui::SameLine();
  if (ImGui::Button("Frame scene (F)")) apply(Action::FrameScene);
  const CameraDesc c = restart_.camera();
  const dvec3 o = scene_.scene ? scene_.scene->origin() : dvec3(0.0);
  const dvec3 eye = dvec3(c.eye) + o, target = dvec3(orbit_.target()) + o;
  row("eye", "%.3g %.3g %.3g", eye.x, eye.y, eye.z);
  row("target", "%.3g %.3g %.3g", target.x, target.y, target.z);
  row("distance", "%.4g", orbit_.distance());
  row("yaw / pitch", "%.1f / %.1f deg", glm::degrees(orbit_.yaw()), glm::degrees(orbit_.pitch()));
  ImGui::TextDisabled("left drag orbit, middle/right drag pan, wheel dolly");
}

void ViewerApp::drawReferenceSection() {
  ImGui::PushItemWidth(-60.f);
  const bool enter = inputPath("##ref", referenceField_);
  ImGui::PopItemWidth();
  ImGui::SameLine();
  if ((ImGui::Button("Load") || enter) && !referenceField_.empty()) loadReference(referenceField_);
  if (reference_.empty()) {
    ImGui::TextDisabled("an EXR path, a dropped .exr, or --ref");
    return;
  }
  if (!reference_.pausedWhy().empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.f, 0.75f, 0.3f, 1.f));
    ImGui::TextWrapped("Metrics and plot paused: %s.", reference_.pausedWhy().c_str());
    ImGui::PopStyleColor();
    ImGui::TextWrapped("%s", reference_.image().viewFromHeader
                                 ? "R (camera reset) brings back the scene's camera."
                                 : "The reference has no paprsek metadata: it counts as showing "
                                   "the view it was loaded in (R: the scene's camera).");
    return;
  }
  if (!reference_.errorA().valid) {
    ImGui::TextDisabled("waiting for the first full-resolution pass");
    return;
  }
  row("MSE", "%.4g", reference_.errorA().metrics.mse);
  row("relMSE", "%.4g", reference_.errorA().metrics.relMse);
  row("relative AE", "%.4g", reference_.errorA().metrics.relAe);
  row("efficiency", "%.4g  1/(relMSE s)", reference_.errorA().curve.efficiency());
  const double slope = reference_.errorA().curve.slope();
  if (std::isfinite(slope)) row("slope", "%.2f  (unbiased: -1)", slope);
  if (reference_.errorA().metrics.nonFinite) row("non-finite px", "%llu", (unsigned long long)reference_.errorA().metrics.nonFinite);
  if (ab_.active()) {
    ImGui::TextDisabled("A/B: A's metrics above; both sides' curves over their own time");
    const PlotCurve curves[] = {
        {&reference_.errorA().curve, "A relMSE vs seconds", AbCompare::kColourA},
        {&ab_.error().curve, "B relMSE vs seconds", AbCompare::kColourB}};
    drawConvergencePlot(curves, ImGui::GetContentRegionAvail().x, 150.f);
  } else {
    drawConvergencePlot(reference_.errorA().curve, ImGui::GetContentRegionAvail().x, 150.f);
  }
}

void ViewerApp::drawSnapshotSection() {
  heading("Snapshot");
  if (ImGui::Button("Save EXR + PNG (S)")) snapshot();
  if (const int n = writer_.pending()) {
    ImGui::SameLine();
    ImGui::Text("writing %d...", n);
  }
  ImGui::PushItemWidth(-60.f);
  inputPath("folder", snapshotFolder_);
  ImGui::PopItemWidth();
  if (!lastExr_.empty()) {
    ImGui::TextWrapped("%s", lastExr_.c_str());
    ImGui::TextWrapped("%s", lastPng_.c_str());
  }
}

void ViewerApp::drawPresetSection() {
  ImGui::PushItemWidth(-1.f);
  if (ImGui::BeginCombo("##preset", presets_.shown() ? presets_.shown()->title : "a comparison of the lecture")) {
    for (const Preset& p : presets())
      if (ImGui::Selectable(p.title, presets_.shown() == &p))
        if (const std::string err = preset(p.name); !err.empty()) setStatus(err, true);
    ImGui::EndCombo();
  }
  ImGui::PopItemWidth();
  if (presets_.loading()) ImGui::Text("loading %s ...", presets_.loading()->scene);
  if (!presets_.shown()) {
    ImGui::TextWrapped(
        "A preset opens its scene with two settings side by side (the A/B split at equal "
        "time), the view, the lecture's claim and the figure measured. Also: paprsek view "
        "--preset NAME (--preset list).");
    return;
  }
  ImGui::TextDisabled("--preset %s", presets_.shown()->name);
  ImGui::TextDisabled("scene %s, view %s", presets_.shown()->scene, presets_.shown()->view);
  presets_.drawReferenceStatus();
  heading("The lecture");
  ImGui::TextWrapped("%s", presets_.shown()->claim);
  heading("Measured");
  ImGui::TextWrapped("%s", presets_.shown()->measured);
  ImGui::TextDisabled("%s", presets_.shown()->source);
  heading("Live (A left, B right)");
  if (!ab_.active()) {
    ImGui::TextDisabled(ab_.on() ? "B is starting" : "A/B is off (B key, or load the preset again)");
    return;
  }
  ab_.drawTable(sideA());
}

void ViewerApp::drawSceneSection() {
  heading("Scene");
  ImGui::PushItemWidth(-60.f);
  const bool enter = inputPath("##scene", sceneField_);
  ImGui::PopItemWidth();
  ImGui::SameLine();
  if ((ImGui::Button("Open") || enter) && !sceneField_.empty()) open(sceneField_);
  if (loading_.valid()) ImGui::Text("loading %s ...", loadingPath_.c_str());
  if (!scene_.scene) return;
  row("source", "%s", scene_.scene->source().c_str());
  row("triangles", "%zu", scene_.scene->triangleCount());
  row("spheres", "%zu", scene_.scene->spheres().size());
  row("lights", "%zu", scene_.scene->lights().size());
  ImGui::TextDisabled("or drop a .json, .gltf or .glb on the window");
}

}  // namespace paprsek::viewer
