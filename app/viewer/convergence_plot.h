// The reference panel's plot: relMSE against render time on log-log axes, with a guide of
// slope -1 through the latest point (an unbiased estimator's error falls along it). ImGui.
#pragma once

#include "viewer/reference.h"

namespace paprsek::viewer {

/// Draws the plot into a `width` x `height` area at the ImGui cursor.
void drawConvergencePlot(const ConvergenceLog& log, float width, float height);

}  // namespace paprsek::viewer
