// A material as data, exactly as a scene file (or a test) states it: its type and parameters.
// SceneDesc (scene/scene_desc.h) holds a list of them; the BSDF (bsdf.h) reads one.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "core/math.h"

namespace paprsek {

enum class MaterialType : uint8_t {
  Lambert,  ///< albedo / pi
  Ggx,      ///< GGX reflection, separable Smith G1, no Fresnel, tinted by `specular`
  Mirror,   ///< ideal specular reflection tinted by `specular` (a delta lobe)
};
inline constexpr std::array kMaterialTypeNames = {"lambert", "ggx", "mirror"};

struct MaterialDesc {
  std::string name;
  MaterialType type = MaterialType::Lambert;
  vec3 albedo{0.f};    ///< Lambert reflectance
  vec3 specular{0.f};  ///< GGX / mirror tint C
  float alpha = 0.f;   ///< GGX roughness (the D and G1 parameter)
  vec3 emission{0.f};  ///< emitted radiance (the pixel value when the surface is seen directly)
  bool twoSidedEmission = false;  ///< else only the front face (winding / outward) emits
  bool isEmissive() const { return !isBlack(emission); }
};

}  // namespace paprsek
