// The scene as data, exactly as a scene file (or a test) states it: camera, materials
// (materials/material_desc.h), their images and textures (textures/texture.h), shapes and
// their instances, lights, background. Every importer (the JSON format, OBJ, glTF) produces
// one; `Scene` (scene.h) builds the acceleration structure and the light distributions from
// it. Positions are double here so a far-from-origin scene can be re-centred before it is
// rounded to float.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>

#include "core/math.h"
#include "core/settings.h"
#include "materials/material_desc.h"
#include "scene/camera.h"

namespace paprsek {

/// A triangle mesh. Every optional attribute is empty or has one entry per position.
struct MeshDesc {
  std::string name;
  std::string field;  ///< where the scene file defines it (e.g. "shapes[3]"), for messages
  uint32_t material = 0;
  std::vector<dvec3> positions;
  std::vector<vec3> normals;  ///< optional per-vertex shading normals (same count as positions)
  std::vector<vec2> uv0, uv1;  ///< optional texture coordinates (glTF TEXCOORD_0, _1)
  /// Optional unit tangents (xyz) with the bitangent's sign in w: bitangent = w cross(n, t)
  /// (glTF TANGENT). The glTF loader generates them (MikkTSpace's rules, without its vertex
  /// splits) where a normal map needs them; a mesh still without them is normal-mapped in
  /// each triangle's dp/du, dp/dv frame.
  std::vector<glm::vec4> tangents;
  std::vector<glm::vec4> colors;  ///< optional linear RGBA vertex colours (glTF COLOR_0)
  std::vector<glm::uvec3> triangles;
  /// false: `positions` are world coordinates and the mesh is placed once, as given.
  /// true: they are the mesh's own coordinates, and it is placed by the SceneDesc::instances
  /// that name it (none: it is not rendered).
  bool instanced = false;
};

/// One placement of an instanced mesh (a glTF node's mesh primitive): its coordinates map to
/// the world by `toWorld` (affine; a negative determinant flips the winding, as glTF says).
struct InstanceDesc {
  uint32_t mesh = 0;  ///< index into SceneDesc::meshes (a mesh with `instanced` set)
  glm::dmat4 toWorld{1.0};
  std::string name;  ///< for messages (the glTF node)
};

struct SphereDesc {
  std::string name;
  std::string field;
  uint32_t material = 0;
  dvec3 center{0.0};
  double radius = 1.0;
};

/// A point light, or a spot light when it has a cone (glTF KHR_lights_punctual "point" and
/// "spot"; the spot's falloff is the spec's: a smooth square ramp from the outer to the inner
/// cone, see lights/light.h).
struct PointLightDesc {
  std::string name;
  dvec3 position{0.0};
  vec3 intensity{0.f};  ///< radiant intensity (W/sr) on the axis: irradiance I cos / d^2
  // Spot only.
  bool spot = false;
  vec3 direction{0.f, 0.f, -1.f};  ///< unit, where the spot points
  float innerConeAngle = 0.f;      ///< radians, full intensity inside
  float outerConeAngle = 0.7853982f;  ///< radians, dark outside; inner < outer <= pi / 2
};

/// A light from infinitely far away in one direction (glTF "directional"; a delta direction).
struct DirectionalLightDesc {
  std::string name;
  vec3 direction{0.f, -1.f, 0.f};  ///< unit, the direction the light travels
  vec3 irradiance{0.f};            ///< W/m^2 on a surface facing it
};

/// The camera as the scene file gives it, in world coordinates.
struct CameraSpec {
  dvec3 eye{0.0, 0.0, 0.0};
  dvec3 lookAt{0.0, 0.0, -1.0};
  vec3 up{0.f, 1.f, 0.f};
  float vfovDeg = 40.f;
  int width = 512;
  int height = 512;
};

/// An environment map, already loaded: non-negative linear RGB texels, equirectangular.
struct EnvironmentDesc {
  std::string file;
  int width = 0, height = 0;
  std::vector<vec3> texels;  ///< row-major from the top-left, radiance (scale applied)
  float rotationDeg = 0.f;   ///< about +Y
};

struct SceneDesc {
  std::string source;  ///< file the scene came from ("<embedded>" for the default)
  CameraSpec camera;
  std::vector<MaterialDesc> materials;
  std::vector<Image> images;          ///< decoded, referenced by `textures`
  std::vector<TextureDesc> textures;  ///< referenced by the materials' TextureRefs
  std::vector<MeshDesc> meshes;
  std::vector<InstanceDesc> instances;  ///< placements of the meshes with `instanced` set
  std::vector<SphereDesc> spheres;
  std::vector<PointLightDesc> pointLights;
  std::vector<DirectionalLightDesc> directionalLights;
  vec3 background{0.f};                        ///< constant radiance of escaped rays
  std::optional<EnvironmentDesc> environment;  ///< added to the background
  std::vector<SettingField> renderDefaults;    ///< the file's "render" object, applied in order
  std::vector<std::string> warnings;           ///< non-fatal problems found while loading
};

}  // namespace paprsek
