// The scene as data, exactly as a scene file (or a test) states it: camera, materials
// (materials/material_desc.h), shapes, lights, background. `Scene` (scene.h) builds the
// acceleration structure and the light distributions from it. Positions are double here so a
// far-from-origin scene can be re-centred before it is rounded to float.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/math.h"
#include "core/settings.h"
#include "materials/material_desc.h"
#include "scene/camera.h"

namespace paprsek {

struct MeshDesc {
  std::string name;
  std::string field;  ///< where the scene file defines it (e.g. "shapes[3]"), for messages
  uint32_t material = 0;
  std::vector<dvec3> positions;
  std::vector<vec3> normals;  ///< optional per-vertex shading normals (same count as positions)
  std::vector<glm::uvec3> triangles;
};

struct SphereDesc {
  std::string name;
  std::string field;
  uint32_t material = 0;
  dvec3 center{0.0};
  double radius = 1.0;
};

struct PointLightDesc {
  std::string name;
  dvec3 position{0.0};
  vec3 intensity{0.f};  ///< radiant intensity (W/sr): irradiance I cos / d^2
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
  std::vector<MeshDesc> meshes;
  std::vector<SphereDesc> spheres;
  std::vector<PointLightDesc> pointLights;
  vec3 background{0.f};                        ///< constant radiance of escaped rays
  std::optional<EnvironmentDesc> environment;  ///< added to the background
  std::vector<SettingField> renderDefaults;    ///< the file's "render" object, applied in order
  std::vector<std::string> warnings;           ///< non-fatal problems found while loading
};

}  // namespace paprsek
