// Overlays on the image: the help (H), the pixel inspector under the cursor, the false-colour
// legend and the preview / paused badges.
#include <algorithm>
#include <cstdio>

#include "imgui.h"
#include "viewer/ui/colormap.h"
#include "viewer/ui/panel.h"
#include "viewer/ui/pixel_inspector.h"

namespace paprsek::viewer {
namespace {

constexpr ImGuiWindowFlags kOverlay =
    ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
    ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav;

ImU32 colour(const vec3& c) {
  return IM_COL32(int(c.x * 255.f + 0.5f), int(c.y * 255.f + 0.5f), int(c.z * 255.f + 0.5f), 255);
}

}  // namespace

void Panel::drawHelp(const PanelView& v) {
  const glm::ivec2 ws = v.screen.window().size();
  ImGui::SetNextWindowPos(ImVec2(0.5f * float(ws.x), 0.5f * float(ws.y)), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(0.92f);
  if (!ImGui::Begin("Keys and mouse", &showHelp_,
                    ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse)) {
    ImGui::End();
    return;
  }
  if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_RowBg)) {
    for (const KeyBinding& b : keyBindings()) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(chordLabel(b.chord).c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(b.description);
    }
    for (const MouseBinding& m : mouseBindings()) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(m.gesture);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(m.description);
    }
    ImGui::EndTable();
  }
  ImGui::End();
}

void Panel::drawInspector(const PanelView& v) {
  const FilmSnapshot& shown = v.image.film();
  if (!showInspector_ || v.dragging || shown.empty() || ImGui::GetIO().WantCaptureMouse) return;
  const Rect r = imageRect(v);
  const vec2 c = v.screen.window().cursor();
  const auto px = pixelAt(c.x, c.y, r.x, r.y, r.w, r.h, shown.width, shown.height);
  if (!px) return;
  // With A/B on, the side under the cursor.
  const bool sideB = v.ab.active() && px->x >= dividerColumn(v.ab.split(), shown.width);
  const FilmSnapshot& film = sideB ? v.ab.image().film() : shown;
  if (film.width != shown.width || film.height != shown.height) return;
  const auto info = inspectPixel(film, v.reference.mean(), px->x, px->y);
  if (!info) return;
  ImGui::BeginTooltip();
  ImGui::Text(
      "%spixel %d, %d%s", v.ab.active() ? (sideB ? "B  " : "A  ") : "", info->x, info->y,
      (sideB ? v.ab.image().source() : v.image.source()) == Fetch::Preview ? "  (preview)" : "");
  ImGui::Text("value     %.5g  %.5g  %.5g", info->mean.x, info->mean.y, info->mean.z);
  if (info->spp >= 2) {
    ImGui::Text("std error %.3g  %.3g  %.3g", info->standardError.x, info->standardError.y,
                info->standardError.z);
    ImGui::Text("rel. std error %.3g", info->relStdError);
    if (v.session)
      if (const char* caveat = standardErrorCaveat(v.session->settings().sampler))
        ImGui::TextDisabled("(%s)", caveat);
  }
  ImGui::Text("spp       %u", info->spp);
  // A learned survival: its decisions along one path of this pixel.
  const RenderSession* session = sideB ? &v.ab.session() : v.session;
  if (session && isLearned(session->settings().survival)) {
    const auto decisions = session->learnedDecisions(info->x, info->y);
    if (!decisions.empty()) {
      ImGui::Text("%s factor per vertex (last sample, current cache):",
                  name(session->settings().survival));
      for (const LearnedPath::Decision& d : decisions)
        ImGui::Text("  vertex %d  n = %.3g  %s %d", d.depth, d.factor,
                    d.factor < 1.f ? "roulette:" : d.factor > 1.f ? "split:" : "kept:",
                    d.continuations);
    }
  }
  if (session && session->settings().guiding != Guiding::Off) drawGuide(*session, info->x, info->y);
  if (info->reference) {
    const vec3 ref = *info->reference, d = info->mean - ref;
    ImGui::Text("reference %.5g  %.5g  %.5g", ref.x, ref.y, ref.z);
    ImGui::Text("difference %.3g  %.3g  %.3g", d.x, d.y, d.z);
  }
  ImGui::EndTooltip();
}

// Two latitude-longitude images (theta down from +z, phi across), each in false colour on a
// log scale over three decades below its own largest density.
void Panel::drawGuide(const RenderSession& session, int x, int y) {
  constexpr int kW = 64, kH = 32;
  constexpr float kCell = 3.f;
  if (!session.guideDistributions(x, y, kW, kH, guidePdf_, bsdfPdf_)) {
    ImGui::TextDisabled("guide: no vertex to guide here, or nothing learned yet");
    return;
  }
  ImGui::TextUnformatted("first vertex: the guide (learned incident light) | the BSDF");
  ImGui::TextDisabled("densities over the sphere, +z at the top; 3 decades of false colour");
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const auto draw = [&](const std::vector<float>& pdf, float x0) {
    float top = 0.f;
    for (const float v : pdf) top = std::max(top, v);
    for (int j = 0; j < kH; ++j)
      for (int i = 0; i < kW; ++i) {
        const float v = pdf[size_t(j) * kW + i];
        const float t = top > 0.f && v > 0.f ? std::clamp(std::log10(v / top) / 3.f + 1.f, 0.f, 1.f)
                                             : 0.f;
        const ImVec2 a(x0 + float(i) * kCell, p.y + float(j) * kCell);
        dl->AddRectFilled(a, ImVec2(a.x + kCell, a.y + kCell),
                          v > 0.f ? colour(falseColour(t)) : IM_COL32(40, 40, 40, 255));
      }
  };
  draw(guidePdf_, p.x);
  draw(bsdfPdf_, p.x + kW * kCell + 8.f);
  ImGui::Dummy(ImVec2(2 * kW * kCell + 8.f, kH * kCell));
}

void Panel::drawLegend(const PanelView& v) {
  const Encoding e = v.screen.display().encoding();
  if (!v.screen.display().hasImage() ||
      (e != Encoding::LogScalar && e != Encoding::Signed && e != Encoding::Fraction))
    return;
  const Rect r = imageRect(v);
  // Above the A/B labels, which sit a line high at the image's foot (AbCompare::drawOverlay).
  const float lift = v.ab.active() ? ImGui::GetTextLineHeight() + 6.f : 0.f;
  ImGui::SetNextWindowPos(ImVec2(r.x + 10.f, r.y + r.h - 10.f - lift), ImGuiCond_Always,
                          ImVec2(0.f, 1.f));
  ImGui::SetNextWindowBgAlpha(0.75f);
  ImGui::Begin("legend", nullptr, kOverlay);
  ImGui::TextUnformatted(kViewLabels[int(v.view)]);
  const float w = 260.f, h = 14.f;
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  if (e == Encoding::LogScalar || e == Encoding::Fraction) {
    const int steps = 64;
    for (int i = 0; i < steps; ++i) {
      const float t0 = float(i) / steps, t1 = float(i + 1) / steps;
      dl->AddRectFilledMultiColor(ImVec2(p.x + t0 * w, p.y), ImVec2(p.x + t1 * w, p.y + h),
                                  colour(falseColour(t0)), colour(falseColour(t1)),
                                  colour(falseColour(t1)), colour(falseColour(t0)));
    }
    ImGui::Dummy(ImVec2(w, h + 16.f));
    const DisplayParams& params = v.screen.params();
    char label[32];
    const auto tick = [&](float value, float position) {
      const float x = p.x + position * w;
      dl->AddLine(ImVec2(x, p.y + h), ImVec2(x, p.y + h + 4.f), IM_COL32(230, 230, 230, 255));
      std::snprintf(label, sizeof label, "%g", value);
      // Centred on its tick, kept inside the bar's width.
      const float tw = ImGui::CalcTextSize(label).x;
      const float tx = std::clamp(x - 0.5f * tw, p.x, p.x + w - tw);
      dl->AddText(ImVec2(tx, p.y + h + 3.f), IM_COL32(230, 230, 230, 255), label);
    };
    if (e == Encoding::Fraction)
      for (int i = 0; i <= 4; ++i) tick(0.25f * float(i), 0.25f * float(i));
    else
      for (float t : decadeTicks(params.logLo, params.logHi))
        tick(t, logScalePosition(t, params.logLo, params.logHi));
    if (v.view == View::LearnedFactor) {
      ImGui::TextDisabled("below 1: roulette, above 1: splitting (continuations per vertex)");
      ImGui::TextDisabled("grey: no decision there (no hit, a mirror) or nothing learned yet");
    }
    if (v.view == View::GuideShare) {
      ImGui::TextDisabled("0: the BSDF draws every direction, 1: the guide (at most 0.95)");
      ImGui::TextDisabled("grey: nothing to guide there (no hit, a mirror, a light) or nothing "
                          "learned yet");
    }
    if (v.view == View::RelStdError) {
      ImGui::TextDisabled("grey: no estimate (fewer than 2 samples)");
      if (v.session)
        if (const char* caveat = standardErrorCaveat(v.session->settings().sampler))
          ImGui::TextDisabled("%s", caveat);
    }
  } else {
    ImGui::TextColored(ImVec4(0.45f, 0.6f, 1.f, 1.f), "blue: darker than the reference");
    ImGui::TextColored(ImVec4(1.f, 0.5f, 0.35f, 1.f), "red: brighter than the reference");
    ImGui::TextDisabled("channel mean x 2^exposure, d / (1 + |d|)");
  }
  ImGui::End();
}

void Panel::drawBadges(const PanelView& v) {
  const bool preview = v.image.source() == Fetch::Preview;
  const bool paused = v.session && v.paused;
  if (!preview && !paused && !v.loading.valid()) return;
  const Rect r = imageRect(v);
  ImGui::SetNextWindowPos(ImVec2(r.x + 10.f, r.y + 10.f));
  ImGui::SetNextWindowBgAlpha(0.6f);
  ImGui::Begin("badges", nullptr, kOverlay);
  if (preview) ImGui::Text("preview (1 sample per %dx%d block)", v.previewBlock, v.previewBlock);
  if (paused) ImGui::TextColored(ImVec4(1.f, 0.8f, 0.3f, 1.f), "paused");
  if (v.loading.valid()) ImGui::Text("loading %s ...", v.loadingPath.c_str());
  ImGui::End();
}

}  // namespace paprsek::viewer
