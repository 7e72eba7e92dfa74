// The interactive viewer: a window showing the session's film as it converges, an orbit camera,
// panels for every setting, views, a reference, snapshots and scripted input. The UI thread
// owns GL and the window; the session's workers render in the background and never wait for
// the UI (they only wake it when a pass completes); snapshots are written by their own thread.
//
// One loop iteration: wait for input (or the next poll), apply input and the script, restart
// the session if the wanted camera or settings changed, fetch a new image if the display
// policy says so, and draw a frame if something changed and the frame-rate cap allows.
//
// ViewerApp owns A's render (scene, session, orbit camera, wanted settings, pause) and the
// loop, and composes the parts that own the rest (docs/viewer.md, "Code map"): the display
// and its pacing (display/), the A/B split (ab/), the reference and the presets (presets/),
// input (input/), the panel and overlays (ui/), snapshots and the error target. The script,
// the keys and the panel act through the same commands (ScriptHost, ViewerControls).
#pragma once

#include <future>
#include <memory>
#include <string>
#include <vector>

#include "cli/args.h"
#include "session/render_session.h"
#include "viewer/ab/ab_compare.h"
#include "viewer/controls.h"
#include "viewer/display/screen.h"
#include "viewer/display/shown_image.h"
#include "viewer/feedback.h"
#include "viewer/input/input.h"
#include "viewer/input/orbit_camera.h"
#include "viewer/presets/preset_state.h"
#include "viewer/presets/reference_state.h"
#include "viewer/restart_logic.h"
#include "viewer/script.h"
#include "viewer/snapshots.h"
#include "viewer/target.h"
#include "viewer/ui/panel.h"

namespace paprsek::viewer {

struct ViewerOptions {
  std::string scenePath;  ///< "" for the embedded Cornell box
  /// --gltf-scene, --camera, --env: how the first scene is opened (a dropped or opened glTF
  /// file keeps --env, and takes its own default scene and first camera)
  cli::SceneOptions sceneOptions;
  std::vector<SettingField> flags;
  std::string referencePath;
  std::string script;  ///< script text ("" for none)
  std::string snapshotFolder = "snapshots";
  float exposure = 0.f;
  int windowWidth = 0, windowHeight = 0;  ///< 0: fit the image
  int previewBlock = -1;                  ///< -1: chosen from the resolution; 0: off
  double maxFps = 30.0;
  /// --worker-nice: render workers this many nice levels below the UI thread (Linux), so a
  /// frame never waits for a core; 0 renders at the UI's priority (more samples/s on a machine
  /// busy with other jobs, slower frames).
  int workerNice = 10;
  bool log = false;     ///< machine-readable "[viewer] ..." lines on stdout (on with a script)
  unsigned layers = 0;  ///< optional film layers from the start (--layers); views add theirs
  /// --target-relmse: pause each epoch once the film's estimated relMSE is at most this (0: off)
  double targetRelMse = 0;
  /// --preset: a lecture preset applied once the scene (scenePath: the preset's) is loaded
  std::string preset;
};

class ViewerApp final : public ViewerControls {
 public:
  /// Opens the window and loads the scene; throws NoDisplayError, SceneError, UsageError.
  explicit ViewerApp(const ViewerOptions& options);
  ~ViewerApp() override;
  /// The loop; returns the exit code.
  int run();

  // ScriptHost (viewer_commands.cpp): the script drives the same paths as the mouse and keys.
  SessionStats stats() override;
  int shownSpp() override;
  bool showsCurrentEpoch() override;
  bool busy() override { return loading_.valid(); }
  std::string renderedSetting(const std::string& key) override;
  uint64_t framesDrawn() override { return screen_->frames(); }
  void requestFrame() override { feedback_.redraw(1); }
  int pendingSnapshots() override { return snapshots_.pending(); }
  int pendingScreenshots() override { return screen_->pendingScreenshots(); }
  void orbit(float dx, float dy) override;
  void pan(float dx, float dy) override;
  void dolly(float steps) override;
  void press(const KeyChord& chord) override;
  std::string set(const std::string& key, const std::string& value) override;
  std::string view(const std::string& name) override;
  void exposure(float stops) override;
  std::string loadReference(const std::string& path) override;
  bool referenceLoaded() override { return !reference_.empty(); }
  std::string open(const std::string& path) override;
  void snapshot() override;
  std::string ab(bool on) override;
  std::string abSet(const std::string& key, const std::string& value) override;
  std::string abSplit(double fraction) override;
  bool abOn() override { return ab_.on(); }
  SessionStats abStats(AbSide side) override;
  int abShownSpp(AbSide side) override;
  std::string abRenderedSetting(const std::string& key) override;
  std::string preset(const std::string& name) override;
  void screenshot(const std::string& path) override { screen_->screenshot(path); }
  void log(const std::string& line) override { feedback_.log(line); }
  void quit(int exitCode) override;

  // ViewerControls: the panel's widgets, the same paths again.
  void apply(Action a) override;
  void changeSettings(const RenderSettings& s) override;
  void changeView(View v) override;

 private:
  // viewer_app.cpp: the scene and A's session, images, references, snapshots, the loop.
  void installScene(cli::LoadedScene loaded, const std::string& path);
  void pollSceneLoad();
  void applyRestart(double now);
  void applyPause();  ///< the user's (or the target's) pause, or A/B's time slicing
  void updateImage(double now);
  /// Redraws now and then while rendering: the statistics panel shows time and rate.
  void keepStatsFresh(bool rendering, double now);
  /// Shows A's fetched image (and measures it); `upload` false leaves the upload to the caller.
  bool acceptCapture(Fetch what, SessionCapture& cap, double now, bool upload = true);
  /// Makes the view images of the sides asked for (A only, without A/B) and uploads the image.
  void uploadView(bool sideA = true, bool sideB = true);
  /// The split of A's and B's view images at the divider.
  void uploadSplit();
  /// Checks `r` against the render (resolution) and makes it the reference: "" or the problem.
  std::string installReference(ReferenceImage r, const std::string& path, bool automatic);
  /// What a preset's reference is rendered for: the scene, camera and resolution as now set.
  ReferenceTarget referenceTarget() const;
  void snapshotAb();
  Metadata snapshotMetadata(const SessionCapture& cap, const FilmSnapshot& film,
                            const SideError& error) const;
  double idleWait() const;
  void drawFrame(double now);

  // viewer_commands.cpp
  void swapAb();
  /// A's and B's settings, A/B on and the view of `p`, on the scene just installed.
  std::string applyPreset(const Preset& p);
  void setStatus(const std::string& text, bool error) { feedback_.status(text, error); }
  Rect imageRect() const;
  SideA sideA() const { return {session_.get(), restart_, a_, reference_.errorA()}; }

  ViewerOptions options_;
  Feedback feedback_;
  std::unique_ptr<Screen> screen_;

  // A's render: the scene, its session, the camera and settings wanted, the pause.
  cli::LoadedScene scene_;
  std::string scenePath_;
  std::unique_ptr<RenderSession> session_;
  OrbitCamera orbit_;
  RestartLogic restart_;
  int previewBlock_ = 0;
  /// Paused by Space or by --target-relmse (the sessions' own pause flags are A/B's slicing).
  bool userPaused_ = false;
  bool pausedByTarget_ = false;  ///< a restart resumes rendering then
  ShownImage a_;                 ///< what the screen shows of it
  View view_ = View::Colour;
  std::future<cli::LoadedScene> loading_;
  std::string loadingPath_;

  ReferenceState reference_;
  PresetState presets_;
  ErrorTarget target_;
  Snapshots snapshots_;
  AbCompare ab_;
  Input input_;
  Panel panel_;

  // Script and exit.
  std::unique_ptr<ScriptRunner> script_;
  bool quit_ = false;
  int exitCode_ = 0;

  // Measurements: restarts, latency from a restart to its first image on screen.
  double restartTime_ = 0, restartMs_ = 0;
  uint64_t firstImageEpoch_ = 0, firstFilmEpoch_ = 0;  ///< awaited on screen (0: none)
  double statsTime_ = 0;  ///< when the panel's statistics were last redrawn
};

}  // namespace paprsek::viewer
