// Colour maps of the false-colour views, shared by the display shader (uploaded as a uniform
// table, so the GPU and the legend can never disagree) and the legend drawn by the panels.
// GL-free.
#pragma once

#include <span>
#include <vector>

#include "core/math.h"

namespace paprsek::viewer {

/// Perceptually uniform sequential map (matplotlib's viridis, sampled at 9 evenly spaced
/// points; interpolated linearly), t in [0, 1], clamped.
std::span<const vec3> falseColourTable();
vec3 falseColour(float t);

/// Position in [0, 1] of `value` on a log10 scale from `lo` to `hi` (both > 0); values <= 0
/// map to 0.
float logScalePosition(float value, float lo, float hi);

/// The powers of ten within [lo, hi] (legend ticks), e.g. 1e-3, 1e-2, 1e-1, 1.
std::vector<float> decadeTicks(float lo, float hi);

}  // namespace paprsek::viewer
