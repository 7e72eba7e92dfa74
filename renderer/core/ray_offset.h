// Robust spawn points for secondary rays: move a surface point off its surface along the
// geometric normal by a fixed number of float ulps (so the offset scales with the magnitude of
// the coordinates), with a small absolute offset near the origin where ulps vanish. This is the
// method of Waechter and Binder, "A Fast and Robust Method for Avoiding Self-Intersection",
// Ray Tracing Gems (2019), ch. 6; it assumes the hit point was reconstructed from the surface
// (barycentrics or sphere projection), not as o + t d.
#pragma once

#include <bit>
#include <cstdint>

#include "core/math.h"

namespace paprsek {

/// p moved to the side of `n` (a unit normal, pointing where the new ray goes).
inline vec3 offsetRayOrigin(const vec3& p, const vec3& n) {
  constexpr float kOrigin = 1.f / 32.f;
  constexpr float kFloatScale = 1.f / 65536.f;
  constexpr float kIntScale = 256.f;
  vec3 out;
  for (int i = 0; i < 3; ++i) {
    const int32_t of = static_cast<int32_t>(kIntScale * n[i]);
    const int32_t bits = std::bit_cast<int32_t>(p[i]);
    const float pi = std::bit_cast<float>(bits + (p[i] < 0.f ? -of : of));
    out[i] = std::abs(p[i]) < kOrigin ? p[i] + kFloatScale * n[i] : pi;
  }
  return out;
}

}  // namespace paprsek
