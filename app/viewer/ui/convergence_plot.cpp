#include "viewer/ui/convergence_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "imgui.h"

namespace paprsek::viewer {

void drawConvergencePlot(const ConvergenceLog& log, float width, float height) {
  const PlotCurve curve{&log, "relMSE vs seconds", IM_COL32(90, 190, 255, 255)};
  drawConvergencePlot(std::span<const PlotCurve>(&curve, 1), width, height);
}

void drawConvergencePlot(std::span<const PlotCurve> curves, float width, float height) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float left = 34.f, bottom = 16.f;  // room for the labels
  const ImVec2 a(p0.x + left, p0.y + 4.f), b(p0.x + width - 4.f, p0.y + height - bottom);
  ImGui::Dummy(ImVec2(width, height));
  dl->AddRectFilled(a, b, IM_COL32(20, 20, 24, 255));
  dl->AddRect(a, b, IM_COL32(90, 90, 100, 255));
  size_t most = 0;
  for (const PlotCurve& c : curves) most = std::max(most, c.log->points().size());
  if (curves.empty() || most < 2) {
    dl->AddText(ImVec2(a.x + 6.f, a.y + 6.f), IM_COL32(150, 150, 150, 255),
                "relMSE vs time: waiting for samples");
    return;
  }
  // Whole decades around the data, at least one in each direction.
  double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
  for (const PlotCurve& c : curves)
    for (const ErrorPoint& p : c.log->points()) {
      const double x = std::log10(p.seconds), y = std::log10(p.metrics.relMse);
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  x0 = std::floor(x0), x1 = std::max(std::ceil(x1), x0 + 1);
  y0 = std::floor(y0), y1 = std::max(std::ceil(y1), y0 + 1);
  auto map = [&](double x, double y) {
    return ImVec2(a.x + float((x - x0) / (x1 - x0)) * (b.x - a.x),
                  b.y - float((y - y0) / (y1 - y0)) * (b.y - a.y));
  };
  char label[32];
  for (double x = x0; x <= x1 + 1e-9; x += 1) {
    const ImVec2 q = map(x, y0);
    dl->AddLine(ImVec2(q.x, a.y), ImVec2(q.x, b.y), IM_COL32(50, 50, 58, 255));
    std::snprintf(label, sizeof label, "1e%+.0f", x);
    const float tw = ImGui::CalcTextSize(label).x;
    dl->AddText(ImVec2(std::clamp(q.x - 0.5f * tw, p0.x, b.x - tw), b.y + 1.f),
                IM_COL32(150, 150, 150, 255), label);
  }
  for (double y = y0; y <= y1 + 1e-9; y += 1) {
    const ImVec2 q = map(x0, y);
    dl->AddLine(ImVec2(a.x, q.y), ImVec2(b.x, q.y), IM_COL32(50, 50, 58, 255));
    std::snprintf(label, sizeof label, "1e%+.0f", y);
    dl->AddText(ImVec2(p0.x, q.y - 7.f), IM_COL32(150, 150, 150, 255), label);
  }
  dl->PushClipRect(a, b, true);
  // Slope -1 through the latest point of the first curve that has one.
  const ConvergenceLog* guide = nullptr;
  for (const PlotCurve& c : curves)
    if (!guide && !c.log->points().empty()) guide = c.log;
  const ErrorPoint& last = guide->points().back();
  const double lx = std::log10(last.seconds), ly = std::log10(last.metrics.relMse);
  dl->AddLine(map(x0, ly + (lx - x0)), map(x1, ly - (x1 - lx)), IM_COL32(200, 200, 90, 160), 1.f);
  std::vector<ImVec2> line;
  for (const PlotCurve& c : curves) {
    line.clear();
    for (const ErrorPoint& p : c.log->points())
      line.push_back(map(std::log10(p.seconds), std::log10(p.metrics.relMse)));
    if (line.size() >= 2)
      dl->AddPolyline(line.data(), int(line.size()), c.colour, 0, 1.5f);
    else if (line.size() == 1)
      dl->AddCircleFilled(line[0], 2.f, c.colour);
  }
  dl->PopClipRect();
  dl->AddText(ImVec2(a.x + 6.f, a.y + 4.f), IM_COL32(200, 200, 90, 255), "slope -1");
  float y = a.y + 4.f;
  for (const PlotCurve& c : curves) {
    dl->AddText(ImVec2(b.x - ImGui::CalcTextSize(c.label).x - 6.f, y), c.colour, c.label);
    y += ImGui::GetTextLineHeight();
  }
}

}  // namespace paprsek::viewer
