// The reference panel's plot: relMSE against render time on log-log axes, with a guide of
// slope -1 through the latest point of the first curve (an unbiased estimator's error falls
// along it). With A/B on it draws a curve per side, labelled. ImGui.
#pragma once

#include <span>

#include "viewer/presets/reference.h"

namespace paprsek::viewer {

struct PlotCurve {
  const ConvergenceLog* log = nullptr;
  const char* label = "";
  unsigned colour = 0;  ///< ImU32 (IM_COL32)
};

/// Draws the curves into a `width` x `height` area at the ImGui cursor.
void drawConvergencePlot(std::span<const PlotCurve> curves, float width, float height);
/// One curve, labelled "relMSE vs seconds".
void drawConvergencePlot(const ConvergenceLog& log, float width, float height);

}  // namespace paprsek::viewer
