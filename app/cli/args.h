// Command-line parsing shared by the subcommands: positional arguments, `--flag value` pairs,
// the RenderSettings flags (every field of describe(), e.g. --direct mis), and the scene
// argument (a file, or the embedded Cornell box when omitted).
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/settings.h"
#include "scene/scene.h"

namespace paprsek::cli {

/// A user error on the command line: printed as "paprsek: <message>", exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  Args(int argc, char** argv, int first);
  /// Takes `--name value` (or `-n value`); nullopt if absent.
  std::optional<std::string> take(const std::string& name, const std::string& alias = "");
  /// Takes a valueless `--name`.
  bool takeFlag(const std::string& name);
  /// Takes every RenderSettings flag (validated), in command-line order of keys.
  std::vector<SettingField> takeSettingFlags();
  /// Remaining positional arguments; throws if any unknown `--flag` is left.
  std::vector<std::string> positionals();

 private:
  std::vector<std::string> args_;
  std::vector<bool> used_;
};

struct LoadedScene {
  std::shared_ptr<const Scene> scene;
  std::string name;  ///< file stem or "cornell-box"
  /// What the user should know about how the scene is lit or seen (the default environment
  /// of a glTF file without lights), said once on the terminal; the viewer's panel shows it.
  std::string note;
};

/// How a scene file is opened: a glTF file's scene and camera (--gltf-scene, --camera) and an
/// environment map that replaces the scene's (--env).
struct SceneOptions {
  int gltfScene = -1;   ///< -1: the file's default scene
  std::string camera;   ///< a camera node's name or index; "": the first
  std::string env;      ///< an .exr or .hdr; "": the scene's (a glTF without lights: the studio)
  bool operator==(const SceneOptions&) const = default;
};
/// Takes --gltf-scene N, --camera NAME|INDEX and --env FILE.
SceneOptions takeSceneOptions(Args& args);

/// Loads a scene file (.json, .gltf, .glb), or the embedded default when `path` is empty;
/// prints warnings and the note to stderr. Throws SceneError (UsageError for options that do
/// not apply to the file).
LoadedScene loadScene(const std::string& path, const SceneOptions& options = {});

/// True for a path the scene loaders open: .json, .gltf or .glb (any case).
bool isScenePath(const std::string& path);

/// Settings: the `best` estimator's bundle (core/settings.h, applyEstimator: the commands'
/// defaults; the library's RenderSettings{} keeps the lecture's, for the tests), then an
/// estimator the scene's "render" object or the command line names, then the scene's other
/// fields, then `flags` (the command line wins).
RenderSettings settingsFor(const Scene& scene, const std::vector<SettingField>& flags);

/// A float command-line value; throws UsageError naming `flag`.
float parseFloat(const std::string& text, const std::string& flag);

/// The value of --target-relmse: a positive finite number; throws UsageError naming the flag.
double parseTargetRelMse(const std::string& text);

/// Human-readable duration, e.g. "1m 05s" or "3.2 s".
std::string formatSeconds(double s);

}  // namespace paprsek::cli
