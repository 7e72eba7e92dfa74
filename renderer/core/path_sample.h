// What one path contributes to a pixel: its radiance, split into the lecture's contribution
// parts (figure 4), and the first hit's AOVs. The integrator writes it, the film adds it up;
// it lives here, below both.
#pragma once

#include <array>
#include <cstdint>

#include "core/math.h"

namespace paprsek {

/// Where a contribution came from (the lecture's figure 4 and the EXR layers).
enum class Part : uint8_t {
  Emitted,      ///< emitters and background seen directly from the camera
  DirectLight,  ///< light-sampled direct light at the first hit (its MIS weight applied)
  DirectBsdf,   ///< BSDF-sampled direct light at the first hit (its MIS weight applied)
  Indirect,     ///< everything else: light that bounced more than once
};
inline constexpr int kPartCount = 4;
inline constexpr std::array kPartNames = {"emitted", "direct_light", "direct_bsdf", "indirect"};

struct PathSample {
  vec3 L{0.f};
  vec3 parts[kPartCount] = {vec3(0.f), vec3(0.f), vec3(0.f), vec3(0.f)};
  vec3 albedo{0.f};  ///< first-hit reflectance (AOV)
  vec3 normal{0.f};  ///< first-hit shading normal, facing the camera (AOV)
  uint32_t rays = 0;
  bool capped = false;  ///< an unbiased strategy hit the max-depth safety cap

  /// Back to the empty sample, field by field: assigning a PathSample{} temporary costs
  /// partial-store forwarding stalls on the hot path.
  void clear() {
    L = albedo = normal = vec3(0.f);
    for (vec3& p : parts) p = vec3(0.f);
    rays = 0;
    capped = false;
  }
};
static_assert(sizeof(PathSample) == 7 * sizeof(vec3) + 8, "PathSample::clear resets every field");

}  // namespace paprsek
