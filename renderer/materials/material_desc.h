// A material as data, exactly as a scene file (or a test) states it: its type and parameters.
// SceneDesc (scene/scene_desc.h) holds a list of them; the BSDF (bsdf.h) reads one, with its
// textures applied at the shading point (scene/ evaluates them).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "core/math.h"
#include "textures/texture.h"

namespace paprsek {

enum class MaterialType : uint8_t {
  Lambert,  ///< albedo / pi
  Ggx,      ///< GGX reflection, separable Smith G1, no Fresnel, tinted by `specular`
  Mirror,   ///< ideal specular reflection tinted by `specular` (a delta lobe)
  /// glTF 2.0's metallic-roughness model (the spec's appendix B): a Lambertian base under a
  /// GGX specular layer with Schlick's Fresnel (F0 from the IOR for dielectrics, the base
  /// colour for metals), mixed by `metallic`; alpha = roughness^2. With `transmission`
  /// (KHR_materials_transmission) part of the dielectric base is a rough dielectric that
  /// refracts with index `ior` (KHR_materials_ior), tinted by the base colour.
  /// KHR_materials_specular scales the dielectric layer.
  MetallicRoughness,
};
inline constexpr std::array kMaterialTypeNames = {"lambert", "ggx", "mirror", "pbr"};

/// glTF's alphaMode: opaque; MASK: a cut-out, the surface exists where alpha >= the cut-off
/// (rays pass through elsewhere); BLEND: the surface is hit with probability alpha (stochastic
/// transparency, as a path tracer renders a blended surface: Cycles does the same).
enum class AlphaMode : uint8_t { Opaque, Mask, Blend };
inline constexpr std::array kAlphaModeNames = {"OPAQUE", "MASK", "BLEND"};

struct MaterialDesc {
  std::string name;
  MaterialType type = MaterialType::Lambert;
  vec3 albedo{0.f};    ///< Lambert reflectance
  vec3 specular{0.f};  ///< GGX / mirror tint C
  float alpha = 0.f;   ///< GGX roughness (the D and G1 parameter)
  vec3 emission{0.f};  ///< emitted radiance (the pixel value when the surface is seen directly)
  bool twoSidedEmission = false;  ///< else only the front face (winding / outward) emits

  // MetallicRoughness only (glTF names in brackets; factors multiply their textures).
  vec3 baseColor{1.f};         ///< [baseColorFactor] rgb, linear
  float baseAlpha = 1.f;       ///< [baseColorFactor] a
  float metallic = 1.f;        ///< [metallicFactor]
  float roughness = 1.f;       ///< [roughnessFactor]; GGX alpha = roughness^2
  float transmission = 0.f;    ///< [KHR_materials_transmission transmissionFactor]
  float ior = 1.5f;            ///< [KHR_materials_ior ior]
  float specularFactor = 1.f;  ///< [KHR_materials_specular specularFactor]
  vec3 specularColor{1.f};     ///< [KHR_materials_specular specularColorFactor]
  float normalScale = 1.f;     ///< [normalTexture.scale]
  AlphaMode alphaMode = AlphaMode::Opaque;
  float alphaCutoff = 0.5f;
  TextureRef baseColorTexture;          ///< sRGB rgb, linear alpha
  TextureRef metallicRoughnessTexture;  ///< linear: roughness in G, metallic in B
  TextureRef normalTexture;             ///< tangent-space normal map, linear
  TextureRef emissiveTexture;           ///< sRGB rgb, multiplies `emission`
  TextureRef transmissionTexture;       ///< linear: transmission in R

  bool isEmissive() const { return !isBlack(emission); }
  /// Emission that varies over the surface (an emissive texture scales it).
  bool hasEmissionTexture() const { return isEmissive() && emissiveTexture.valid(); }
  /// Any texture read at a shading point.
  bool textured() const {
    return baseColorTexture.valid() || metallicRoughnessTexture.valid() || normalTexture.valid() ||
           emissiveTexture.valid() || transmissionTexture.valid();
  }
  /// Rays may pass through the surface where its alpha says so.
  bool cutsOut() const {
    return type == MaterialType::MetallicRoughness && alphaMode != AlphaMode::Opaque;
  }
};

}  // namespace paprsek
