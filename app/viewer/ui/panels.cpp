// The side panel: render settings and pause, statistics, view, camera, reference, A/B, lecture
// presets, snapshots, scene. Every edit goes through the same paths as keys and scripts.
#include <cmath>
#include <cstdio>

#include "imgui.h"
#include "viewer/ui/convergence_plot.h"
#include "viewer/ui/panel.h"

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

void Panel::draw(const PanelView& v) {
  if (v.screen.panelShown()) drawPanel(v);
  drawBadges(v);
  v.ab.drawOverlay(v.a, imageRect(v), v.screen.display());
  drawLegend(v);
  drawInspector(v);
  if (showHelp_) drawHelp(v);
}

Rect Panel::imageRect(const PanelView& v) {
  return v.screen.imageRect(v.restart.camera().width, v.restart.camera().height);
}

void Panel::drawPanel(const PanelView& v) {
  const glm::ivec2 ws = v.screen.window().size();
  ImGui::SetNextWindowPos(ImVec2(float(ws.x) - kPanelWidth, 0.f));
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth, float(ws.y)));
  ImGui::Begin("paprsek", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoTitleBar);
  ImGui::Text("paprsek  %s", v.scene.name.c_str());
  ImGui::SameLine(kPanelWidth - 70.f);
  if (ImGui::SmallButton("help (H)")) toggleHelp();
  if (!v.scene.note.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.95f, 0.85f, 0.5f, 1.f));
    ImGui::TextWrapped("%s", v.scene.note.c_str());
    ImGui::PopStyleColor();
  }
  if (!v.feedback.statusText().empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, v.feedback.statusError() ? ImVec4(1.f, 0.45f, 0.35f, 1.f)
                                                                  : ImVec4(0.6f, 0.9f, 0.6f, 1.f));
    ImGui::TextWrapped("%s", v.feedback.statusText().c_str());
    ImGui::PopStyleColor();
  }
  drawStatsSection(v);
  if (ImGui::BeginTabBar("sections")) {
    auto tab = [&](const char* name, bool select, auto&& body) {
      if (ImGui::BeginTabItem(name, nullptr, select ? ImGuiTabItemFlags_SetSelected : 0)) {
        body();
        ImGui::EndTabItem();
      }
    };
    const unsigned select = select_;
    select_ = 0;
    const auto selected = [&](Tab t) { return (select & unsigned(t)) != 0; };
    tab("Render", false, [&] { drawRenderSection(v); });
    tab("View", false, [&] {
      drawViewSection(v);
      drawCameraSection(v);
    });
    tab("Reference", selected(Tab::Reference), [&] { drawReferenceSection(v); });
    tab("A/B", selected(Tab::Ab), [&] { v.ab.drawTab(v.controls, v.a); });
    tab("Presets", selected(Tab::Presets), [&] { drawPresetSection(v); });
    tab("Files", false, [&] {
      drawSnapshotSection(v);
      drawSceneSection(v);
    });
    ImGui::EndTabBar();
  }
  ImGui::End();
}

void Panel::drawTargetSection(const PanelView& v) {
  const ErrorTarget& t = v.target;
  if (!t.on() || !v.session) return;
  heading("Target error");
  const SessionStats st = v.session->stats();
  row("target relMSE", "%.4g", t.target());
  if (t.epoch() != st.epoch || !t.estimate().valid()) {
    ImGui::TextDisabled("estimated from %u spp on (now %d)", RelMseEstimate::kMinSpp, st.spp);
    return;
  }
  const double est = t.estimate().relMse();
  row("estimated", "%.4g", est);
  if (t.reachedEpoch() == st.epoch) {
    ImGui::Text("reached at %.1f s", t.seconds());
  } else {
    // The estimate is a variance over spp: it falls as 1 / time.
    row("predicted", "%s more", cli::formatSeconds(t.seconds() * (est / t.target() - 1.0)).c_str());
  }
  if (!relMseEstimateIsUnbiased(v.restart.activeSettings().sampler))
    ImGui::TextWrapped(
        "%s: an independent-samples estimate, too high for this sampler (stops "
        "late, never early)",
        name(v.restart.activeSettings().sampler));
}

void Panel::drawRenderSection(const PanelView& v) {
  const bool paused = v.session && v.paused;
  if (ImGui::Button(paused ? "Resume (Space)" : "Pause (Space)"))
    v.controls.apply(Action::TogglePause);
  ImGui::SameLine();
  ImGui::TextDisabled("every change restarts accumulation");
  drawTargetSection(v);
  RenderSettings s = v.restart.settings();
  if (settingsEditor_.draw(s)) v.controls.changeSettings(s);
}

void Panel::drawStatsSection(const PanelView& v) {
  if (!v.session) return;
  const SessionStats st = v.session->stats();
  const double sps = st.seconds > 0 ? double(st.samples) / st.seconds : 0.0;
  const double rps = st.seconds > 0 ? double(st.rays) / st.seconds : 0.0;
  if (!ImGui::BeginTable("stats", 4, ImGuiTableFlags_SizingStretchProp)) return;
  auto cell = [](const char* label, const char* fmt, auto... values) {
    ImGui::TableNextColumn();
    ImGui::TextDisabled("%s", label);
    ImGui::TableNextColumn();
    ImGui::Text(fmt, values...);
  };
  char spp[48];
  if (st.targetSpp > 0)
    std::snprintf(spp, sizeof spp, "%d / %d", st.spp, st.targetSpp);
  else
    std::snprintf(spp, sizeof spp, "%d", st.spp);
  cell("spp", "%s%s", spp, st.finished ? " done" : v.paused ? " paused" : "");
  cell("elapsed", "%s", cli::formatSeconds(st.seconds).c_str());
  cell("samples/s", "%.3f M", sps * 1e-6);
  cell("rays/s", "%.3f M", rps * 1e-6);
  cell("per pass", "%.0f ms", st.lastPassSeconds * 1e3);
  cell("NaN/Inf", "%llu", static_cast<unsigned long long>(st.invalidSamples));
  cell("epoch", "%llu", static_cast<unsigned long long>(st.epoch));
  cell("threads", "%d", v.session->threadCount());
  const Fetch source = v.image.source();
  cell("showing", "%s",
       source == Fetch::Preview ? "preview"
       : source == Fetch::Film  ? "film"
                                : "-");
  cell("capped", "%llu", static_cast<unsigned long long>(st.cappedPaths));
  cell("UI frame", "%.1f ms", v.screen.lastFrameMs());
  cell("restart", "%.2f ms", v.restartMs);
  ImGui::EndTable();
}

void Panel::drawViewSection(const PanelView& v) {
  ImGui::PushItemWidth(-110.f);
  if (ImGui::BeginCombo("view (V)", kViewLabels[int(v.view)])) {
    const bool guiding =
        v.restart.settings().guiding != Guiding::Off ||
        (v.ab.active() && v.ab.session().settings().guiding != Guiding::Off);
    for (int i = 0; i < kViewCount; ++i) {
      if (!listedView(View(i), guiding) && int(v.view) != i) continue;
      const bool usable = !needsReference(View(i)) || !v.reference.empty();
      if (ImGui::Selectable(kViewLabels[i], int(v.view) == i,
                            usable ? 0 : ImGuiSelectableFlags_Disabled))
        v.controls.changeView(View(i));
    }
    ImGui::EndCombo();
  }
  DisplayParams& p = v.screen.params();
  ImGui::SliderFloat("exposure (E)", &p.exposure, -10.f, 10.f, "%.1f stops");
  ImGui::Checkbox("filmic curve (T)", &p.filmic);
  if (v.screen.display().encoding() == Encoding::LogScalar) {
    float lo = std::log10(p.logLo), hi = std::log10(p.logHi);
    if (ImGui::DragFloatRange2("log10 range", &lo, &hi, 0.05f, -8.f, 4.f, "%.1f", "%.1f")) {
      p.logLo = std::pow(10.f, lo);
      p.logHi = std::pow(10.f, std::max(hi, lo + 0.1f));
    }
  }
  ImGui::Checkbox("pixel inspector (I)", &showInspector_);
  ImGui::PopItemWidth();
}

void Panel::drawCameraSection(const PanelView& v) {
  heading("Camera");
  if (ImGui::Button("Reset (R)")) v.controls.apply(Action::ResetCamera);
  ImGui::SameLine();
  if (ImGui::Button("Frame scene (F)")) v.controls.apply(Action::FrameScene);
  const CameraDesc c = v.restart.camera();
  const dvec3 o = v.scene.scene ? v.scene.scene->origin() : dvec3(0.0);
  const dvec3 eye = dvec3(c.eye) + o, target = dvec3(v.orbit.target()) + o;
  row("eye", "%.3g %.3g %.3g", eye.x, eye.y, eye.z);
  row("target", "%.3g %.3g %.3g", target.x, target.y, target.z);
  row("distance", "%.4g", v.orbit.distance());
  row("yaw / pitch", "%.1f / %.1f deg", glm::degrees(v.orbit.yaw()), glm::degrees(v.orbit.pitch()));
  ImGui::TextDisabled("left drag orbit, middle/right drag pan, wheel dolly");
}

void Panel::drawReferenceSection(const PanelView& v) {
  ImGui::PushItemWidth(-60.f);
  const bool enter = inputPath("##ref", referenceField_);
  ImGui::PopItemWidth();
  ImGui::SameLine();
  if ((ImGui::Button("Load") || enter) && !referenceField_.empty())
    v.controls.loadReference(referenceField_);
  const ReferenceState& ref = v.reference;
  if (ref.empty()) {
    ImGui::TextDisabled("an EXR path, a dropped .exr, or --ref");
    return;
  }
  if (!ref.pausedWhy().empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.f, 0.75f, 0.3f, 1.f));
    ImGui::TextWrapped("Metrics and plot paused: %s.", ref.pausedWhy().c_str());
    ImGui::PopStyleColor();
    ImGui::TextWrapped("%s", ref.image().viewFromHeader
                                 ? "R (camera reset) brings back the scene's camera."
                                 : "The reference has no paprsek metadata: it counts as showing "
                                   "the view it was loaded in (R: the scene's camera).");
    return;
  }
  const SideError& e = ref.errorA();
  if (!e.valid) {
    ImGui::TextDisabled("waiting for the first full-resolution pass");
    return;
  }
  row("MSE", "%.4g", e.metrics.mse);
  row("relMSE", "%.4g", e.metrics.relMse);
  row("relative AE", "%.4g", e.metrics.relAe);
  row("efficiency", "%.4g  1/(relMSE s)", e.curve.efficiency());
  const double slope = e.curve.slope();
  if (std::isfinite(slope)) row("slope", "%.2f  (unbiased: -1)", slope);
  if (e.metrics.nonFinite) row("non-finite px", "%llu", (unsigned long long)e.metrics.nonFinite);
  if (v.ab.active()) {
    ImGui::TextDisabled("A/B: A's metrics above; both sides' curves over their own time");
    const PlotCurve curves[] = {{&e.curve, "A relMSE vs seconds", AbCompare::kColourA},
                                {&v.ab.error().curve, "B relMSE vs seconds", AbCompare::kColourB}};
    drawConvergencePlot(curves, ImGui::GetContentRegionAvail().x, 150.f);
  } else {
    drawConvergencePlot(e.curve, ImGui::GetContentRegionAvail().x, 150.f);
  }
}

void Panel::drawSnapshotSection(const PanelView& v) {
  heading("Snapshot");
  if (ImGui::Button("Save EXR + PNG (S)")) v.controls.snapshot();
  if (const int n = v.snapshots.pending()) {
    ImGui::SameLine();
    ImGui::Text("writing %d...", n);
  }
  ImGui::PushItemWidth(-60.f);
  inputPath("folder", v.snapshots.folder());
  ImGui::PopItemWidth();
  if (!v.snapshots.lastExr().empty()) {
    ImGui::TextWrapped("%s", v.snapshots.lastExr().c_str());
    ImGui::TextWrapped("%s", v.snapshots.lastPng().c_str());
  }
}

void Panel::drawPresetSection(const PanelView& v) {
  const Preset* shown = v.presets.shown();
  ImGui::PushItemWidth(-1.f);
  if (ImGui::BeginCombo("##preset", shown ? shown->title : "a comparison of the lecture")) {
    for (const Preset& p : presets())
      if (ImGui::Selectable(p.title, shown == &p))
        if (const std::string err = v.controls.preset(p.name); !err.empty())
          v.feedback.status(err, true);
    ImGui::EndCombo();
  }
  ImGui::PopItemWidth();
  if (v.presets.loading()) ImGui::Text("loading %s ...", v.presets.loading()->scene);
  if (!shown) {
    ImGui::TextWrapped(
        "A preset opens its scene with two settings side by side (the A/B split at equal "
        "time), the view, the lecture's claim and the figure measured. Also: paprsek view "
        "--preset NAME (--preset list).");
    return;
  }
  ImGui::TextDisabled("--preset %s", shown->name);
  ImGui::TextDisabled("scene %s, view %s", shown->scene, shown->view);
  v.presets.drawReferenceStatus();
  heading("The lecture");
  ImGui::TextWrapped("%s", shown->claim);
  heading("Measured");
  ImGui::TextWrapped("%s", shown->measured);
  ImGui::TextDisabled("%s", shown->source);
  heading("Live (A left, B right)");
  if (!v.ab.active()) {
    ImGui::TextDisabled(v.ab.on() ? "B is starting"
                                  : "A/B is off (B key, or load the preset again)");
    return;
  }
  v.ab.drawTable(v.a);
}

void Panel::drawSceneSection(const PanelView& v) {
  heading("Scene");
  ImGui::PushItemWidth(-60.f);
  const bool enter = inputPath("##scene", sceneField_);
  ImGui::PopItemWidth();
  ImGui::SameLine();
  if ((ImGui::Button("Open") || enter) && !sceneField_.empty()) v.controls.open(sceneField_);
  if (v.loading.valid()) ImGui::Text("loading %s ...", v.loadingPath.c_str());
  const Scene* scene = v.scene.scene.get();
  if (!scene) return;
  row("source", "%s", scene->source().c_str());
  row("triangles", "%zu", scene->triangleCount());
  row("spheres", "%zu", scene->spheres().size());
  row("lights", "%zu", scene->lights().size());
  ImGui::TextDisabled("or drop a .json, .gltf or .glb on the window");
}

}  // namespace paprsek::viewer
