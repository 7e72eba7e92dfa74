// Reads the JSON scene format (documented in README.md, "Scene format") into a SceneDesc.
// Every error is a SceneError naming the file, the field's JSON path and the problem.
#pragma once

#include <string>

#include "scene/scene_desc.h"

namespace paprsek {

/// Loads a scene file; relative paths inside it resolve against its folder.
SceneDesc loadSceneFile(const std::string& path);

/// Parses scene text. `source` names it in messages; `baseDir` resolves relative paths.
SceneDesc parseScene(const std::string& text, const std::string& source,
                     const std::string& baseDir);

/// The Cornell box of assets/scenes/cornell-box.json, compiled into the binary.
const std::string& embeddedDefaultScene();
inline constexpr const char* kEmbeddedSceneName = "<embedded cornell-box>";

}  // namespace paprsek
