#include "viewer/convergence_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "imgui.h"

namespace paprsek::viewer {

void drawConvergencePlot(const ConvergenceLog& log, float width, float height) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float left = 34.f, bottom = 16.f;  // room for the labels
  const ImVec2 a(p0.x + left, p0.y + 4.f), b(p0.x + width - 4.f, p0.y + height - bottom);
  ImGui::Dummy(ImVec2(width, height));
  dl->AddRectFilled(a, b, IM_COL32(20, 20, 24, 255));
  dl->AddRect(a, b, IM_COL32(90, 90, 100, 255));
  const auto& pts = log.points();
  if (pts.size() < 2) {
    dl->AddText(ImVec2(a.x + 6.f, a.y + 6.f), IM_COL32(150, 150, 150, 255),
                "relMSE vs time: waiting for samples");
    return;
  }
  // Whole decades around the data, at least one in each direction.
  double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
  for (const ErrorPoint& p : pts) {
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
  // Slope -1 through the latest point.
  const double lx = std::log10(pts.back().seconds), ly = std::log10(pts.back().metrics.relMse);
  dl->AddLine(map(x0, ly + (lx - x0)), map(x1, ly - (x1 - lx)), IM_COL32(200, 200, 90, 160), 1.f);
  std::vector<ImVec2> line;
  line.reserve(pts.size());
  for (const ErrorPoint& p : pts)
    line.push_back(map(std::log10(p.seconds), std::log10(p.metrics.relMse)));
  dl->AddPolyline(line.data(), int(line.size()), IM_COL32(90, 190, 255, 255), 0, 1.5f);
  dl->PopClipRect();
  dl->AddText(ImVec2(a.x + 6.f, a.y + 4.f), IM_COL32(200, 200, 90, 255), "slope -1");
  dl->AddText(ImVec2(b.x - ImGui::CalcTextSize("relMSE vs seconds").x - 6.f, a.y + 4.f),
              IM_COL32(90, 190, 255, 255), "relMSE vs seconds");
}

}  // namespace paprsek::viewer
