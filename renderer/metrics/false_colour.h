// False-colour pictures of a per-pixel error: log10 of the value mapped linearly from
// [lo, hi] onto a black - blue - magenta - orange - white ramp (dark = small error). Values
// that are not finite show as bright green, so NaNs stand out.
#pragma once

#include <vector>

#include "core/math.h"

namespace paprsek {

/// The ramp at t in [0, 1] (clamped).
vec3 falseColour(float t);

/// 8-bit RGB bytes (3 per value); zero maps to the bottom of the ramp.
std::vector<unsigned char> falseColourLog10(const std::vector<float>& values, float log10Lo,
                                            float log10Hi);

}  // namespace paprsek
