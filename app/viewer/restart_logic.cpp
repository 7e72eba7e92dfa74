#include "viewer/restart_logic.h"

namespace paprsek::viewer {

std::string RestartLogic::takeRestart() {
  const bool camera = !(wanted_.camera == active_.camera);
  const bool settings = !(wanted_.settings == active_.settings);
  active_ = wanted_;
  if (camera && settings) return "camera+settings";
  if (camera) return "camera";
  if (settings) return "settings";
  return {};
}

}  // namespace paprsek::viewer
