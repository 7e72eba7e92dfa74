// Reads the JSON scene format (documented in docs/scene-format.md) into a SceneDesc.
// Every error is a SceneError naming the file, the field's JSON path and the problem.
#pragma once

#include <string>

#include "io/rgb_image.h"
#include "scene/scene_desc.h"

namespace paprsek {

/// Loads a scene file; relative paths inside it resolve against its folder.
SceneDesc loadSceneFile(const std::string& path);

/// Parses scene text. `source` names it in messages; `baseDir` resolves relative paths.
SceneDesc parseScene(const std::string& text, const std::string& source,
                     const std::string& baseDir);

/// An environment map from a decoded image: checked (size; NaN or infinite texels are a
/// SceneError naming `source`, `field` and the image), negative texels clamped to zero with a
/// warning, scaled by `scale`.
EnvironmentDesc environmentFromImage(RgbImage img, const std::string& imageName, float scale,
                                     const std::string& source, const std::string& field,
                                     std::vector<std::string>& warnings);

/// The Cornell box of assets/scenes/cornell-box.json, compiled into the binary.
const std::string& embeddedDefaultScene();
inline constexpr const char* kEmbeddedSceneName = "<embedded cornell-box>";

/// assets/envmaps/studio.exr, compiled into the binary: the environment of a glTF file that
/// has no light of its own.
const std::string& embeddedStudioEnvironment();
inline constexpr const char* kDefaultEnvironmentName = "<embedded studio.exr>";

}  // namespace paprsek
