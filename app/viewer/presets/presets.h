// The lecture's comparisons as viewer presets (`paprsek view --preset NAME`, the panel's
// Presets tab): for each, the scene, A's and B's settings (shown side by side with the A/B
// split at equal time), the view, the lecture's claim and the figure measured in
// docs/measurements or docs/performance.md. GL-free: the table, the scene lookup and the
// settings it yields are unit-tested without a display.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/settings.h"

namespace paprsek::viewer {

struct Preset {
  const char* name;   ///< `--preset NAME`
  const char* title;  ///< one line, for menus
  const char* scene;  ///< a file of assets/scenes (installed: share/paprsek/scenes)
  /// Set on both sides (keys and values of the `set` command), then A's and B's own.
  std::vector<SettingField> both, a, b;
  const char* view;      ///< a view name (views.h)
  const char* claim;     ///< the lecture's claim, a sentence or two
  const char* measured;  ///< the figure measured, quoted
  const char* source;    ///< the document it comes from (repository-relative)
};

/// Every preset, in the lecture's order.
const std::vector<Preset>& presets();
/// The preset named `name`, or null.
const Preset* findPreset(std::string_view name);
/// "fig2-bsdf-light, fig2-light-mis, ...".
std::string presetNames(const char* separator = ", ");

/// A's and B's settings of a preset on top of `base` (the scene's defaults and the command
/// line's flags). Returns the problem naming the preset and the field, or "".
std::string presetSettings(const Preset& p, const RenderSettings& base, RenderSettings& a,
                           RenderSettings& b);

/// The folders where scenes are looked for, first match wins: an installed copy's
/// EXE_DIR/../share/paprsek/scenes, then assets/scenes in EXE_DIR and each folder above it (a
/// build inside the source tree), then assets/scenes of the working directory.
std::vector<std::string> sceneFolders(const std::string& exeDir);
/// The path of scene file `file` in sceneFolders(exeDir), or "" when it is in none.
std::string findScene(const std::string& file, const std::string& exeDir);
/// The folder of the running executable ("" when unknown).
std::string executableDir();

}  // namespace paprsek::viewer
