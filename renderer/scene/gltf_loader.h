// Reads glTF 2.0 scenes (.gltf with its .bin and images, or binary .glb) into a SceneDesc:
// the node hierarchy's meshes as instances (a mesh used by several nodes once), their
// metallic-roughness materials and textures, KHR_lights_punctual lights and the chosen
// camera. Parsing is tinygltf's; images are decoded by libpng and libjpeg-turbo through its
// image-loading hook. Every problem is a SceneError naming the file, the JSON path or
// accessor index, and the problem; nothing the file states is allocated before it has been
// checked against what the file holds. What is read, what warns and what is ignored:
// docs/scene-format.md, "glTF". The loader's files and what each owns: gltf_reader.h.
#pragma once

#include <glm/mat4x4.hpp>
#include <string>

#include "scene/scene_desc.h"

namespace paprsek {

struct GltfOptions {
  /// The scene to render: -1 the file's default `scene` (or scene 0 without one).
  int scene = -1;
  /// The camera: a camera node's name, or the index of a camera among the scene's camera
  /// nodes in depth-first order (decimal). Empty: the first camera node. A file without
  /// one gets a camera framing the scene's bounds.
  std::string camera;
  /// The larger side of the image when the file gives a camera's aspect ratio (or none).
  int imageSize = 800;
};

/// True for a path ending in .gltf or .glb (any case).
bool isGltfPath(const std::string& path);

/// Loads a glTF file. Throws SceneError.
SceneDesc loadGltfFile(const std::string& path, const GltfOptions& options = {});

/// Parses a glTF file held in memory (`bytes`: the .gltf's JSON or a .glb). `source` names it
/// in messages; `baseDir` resolves relative URIs (empty: external files are refused).
SceneDesc parseGltf(const std::string& bytes, const std::string& source,
                    const std::string& baseDir, const GltfOptions& options = {});

/// Appends a loaded glTF scene to another (the JSON format's `gltf` shape): its images,
/// textures, materials, meshes, instances and lights, with indices offset past `into`'s own;
/// every instance and light is moved by `transform` (applied after the glTF's own world
/// matrices). `into` keeps its camera, background, environment and render defaults; the
/// glTF's camera is dropped. Warnings are appended.
void appendGltf(SceneDesc& into, SceneDesc gltf, const glm::dmat4& transform);

}  // namespace paprsek
