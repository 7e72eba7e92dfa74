// JSON text to a nlohmann::json tree for the scene loader, with errors a user can act on:
// malformed text gives its line and column; a number that overflows a double (1e999) and a key
// given twice in one object give the JSON path of the value (e.g. `shapes[3].radius`).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace paprsek {

/// Throws SceneError(source, path-or-empty, problem).
nlohmann::json parseJson(const std::string& text, const std::string& source);

}  // namespace paprsek
