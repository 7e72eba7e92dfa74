// The side panel and the overlays on the image (ImGui): the statistics on top; the Render,
// View, Reference, A/B, Presets and Files tabs; the help (H), the pixel inspector under the
// cursor, the false-colour legend, the A/B divider and the preview / paused / loading badges.
// What they show is handed in each frame (PanelView, references to the live state: a widget's
// edit shows in what is drawn after it); every edit goes through the paths of the keys and the
// script (ViewerControls). The panel owns only its widgets' state: which overlays are open, the
// tab to select once, the text fields and A's settings editor.
#pragma once

#include <future>
#include <string>

#include "cli/args.h"
#include "session/render_session.h"
#include "viewer/ab/ab_compare.h"
#include "viewer/controls.h"
#include "viewer/display/screen.h"
#include "viewer/display/shown_image.h"
#include "viewer/feedback.h"
#include "viewer/input/orbit_camera.h"
#include "viewer/presets/preset_state.h"
#include "viewer/presets/reference_state.h"
#include "viewer/restart_logic.h"
#include "viewer/snapshots.h"
#include "viewer/target.h"
#include "viewer/ui/settings_panel.h"

namespace paprsek::viewer {

/// Tabs a change selects once (several may be asked for in one frame).
enum class Tab : unsigned { Reference = 1, Ab = 2, Presets = 4 };

/// What the panel and the overlays show and act on.
struct PanelView {
  ViewerControls& controls;
  Feedback& feedback;  ///< the status line
  Screen& screen;      ///< the window, the display's parameters, the frame time
  const cli::LoadedScene& scene;
  const RenderSession* session;  ///< A's
  const RestartLogic& restart;   ///< A's settings and camera
  const OrbitCamera& orbit;
  const ShownImage& image;  ///< A's
  const View& view;
  const bool& paused;  ///< by Space or the target
  double restartMs;
  int previewBlock;
  const std::future<cli::LoadedScene>& loading;  ///< a scene loading (valid()), of loadingPath
  const std::string& loadingPath;
  const ReferenceState& reference;
  const ErrorTarget& target;
  AbCompare& ab;
  SideA a;
  const PresetState& presets;
  Snapshots& snapshots;
  bool dragging;  ///< a drag over the image: no pixel inspector
};

class Panel {
 public:
  /// The panel (unless hidden) and the overlays of a frame.
  void draw(const PanelView& v);

  void toggleHelp() { showHelp_ = !showHelp_; }
  void closeHelp() { showHelp_ = false; }
  void toggleInspector() { showInspector_ = !showInspector_; }
  /// Selects `tab` in the next frame, or no longer.
  void select(Tab tab) { select_ |= unsigned(tab); }
  void unselect(Tab tab) { select_ &= ~unsigned(tab); }
  /// The Reference tab's path field (a reference loaded) and the Files tab's scene field (a
  /// scene installed).
  void setReferenceField(const std::string& path) { referenceField_ = path; }
  void setSceneField(const std::string& path) { sceneField_ = path; }

 private:
  // panels.cpp
  void drawPanel(const PanelView& v);
  void drawStatsSection(const PanelView& v);
  void drawRenderSection(const PanelView& v);
  void drawTargetSection(const PanelView& v);
  void drawViewSection(const PanelView& v);
  void drawCameraSection(const PanelView& v);
  void drawReferenceSection(const PanelView& v);
  void drawPresetSection(const PanelView& v);
  void drawSnapshotSection(const PanelView& v);
  void drawSceneSection(const PanelView& v);
  // overlays.cpp
  void drawHelp(const PanelView& v);
  void drawInspector(const PanelView& v);
  void drawLegend(const PanelView& v);
  void drawBadges(const PanelView& v);
  /// Under --guiding: the guide's and the BSDF's densities at the pixel's first vertex.
  void drawGuide(const RenderSession& session, int x, int y);
  /// Where the image is drawn (the panel may have been hidden meanwhile).
  static Rect imageRect(const PanelView& v);

  bool showHelp_ = false, showInspector_ = true;
  unsigned select_ = 0;  ///< Tab bits
  std::string referenceField_, sceneField_;
  SettingsEditor settingsEditor_;  ///< A's
  std::vector<float> guidePdf_, bsdfPdf_;  ///< drawGuide's, their memory reused
};

}  // namespace paprsek::viewer
