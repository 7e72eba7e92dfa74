// The scenes the benchmarks measure: the two asset scenes and "heavy", the Cornell box with a
// displaced icosphere of 327,680 triangles inside (a scene where ray traversal, not shading,
// dominates, like the 317k-triangle scene of the design card's raw Embree figures).
// `--smoke` (see bench_main.h) shrinks everything so a CTest run takes a second.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/settings.h"
#include "scene/scene.h"

namespace paprsek::bench {

struct BenchScene {
  std::string name;
  std::shared_ptr<const Scene> scene;
  RenderSettings settings;  ///< the scene's defaults, resolution shrunk in smoke mode
};

/// "cornell-box", "veach-mis" or "heavy"; built once and cached. Throws SceneError.
const BenchScene& benchScene(const std::string& name);
const std::vector<std::string>& benchSceneNames();

/// True after `--smoke` was given to the benchmark's main.
bool smokeMode();
void setSmokeMode(bool on);

}  // namespace paprsek::bench
