// Scripted input for tests, demos and measurements: `paprsek view SCENE --script "cmd; cmd"`
// (or --script FILE, one command per line, '#' comments). Commands drive the viewer through
// the same paths as the mouse and keyboard, and wait for the renderer where asked:
//   wait-spp N          until the current epoch has N spp on screen (or its target is reached)
//   wait-preview        until an image of the current epoch is on screen
//   wait-epoch N        until the session has restarted to epoch N (e.g. by real input)
//   wait-setting K V    until the session renders with setting K = V (e.g. after a key)
//   wait-frames N       until N more frames were drawn
//   wait-snapshots      until every snapshot is written
//   wait-paused         until the session is paused (e.g. by --target-relmse)
//   wait-ab-spp N       until both A/B sides have N spp on screen (or reached their target)
//   wait-ab-setting K V until B's session renders with setting K = V
//   wait-reference      until a reference is loaded (e.g. a preset's, from the cache or
//                       rendered in the background: viewer/presets/reference_cache.h)
//   sleep S             seconds
//   orbit DX DY         a left drag of (DX, DY) pixels      pan DX DY   a middle drag
//   dolly STEPS         wheel steps (positive: towards the target)
//   key CHORD           a key press, e.g. key 2, key shift+e, key space
//   set KEY VALUE       a RenderSettings field, as the panel sets it (e.g. set max-depth 8)
//   view NAME           a view (colour, rel-std-error, direct-light, ...)
//   exposure STOPS      ref FILE.exr      open SCENE.json
//   ab on | ab off      the A/B split at equal time (as the B key): A, the settings of
//                       `set`, left of the divider; B right of it; turning it on restarts both
//   ab-set KEY VALUE    a RenderSettings field of B, the keys and values of `set` (B renders
//                       at A's resolution: width and height are set for both with `set`);
//                       allowed while A/B is off (B keeps its settings for the next `ab on`)
//   ab-split X          the divider at X (0..1) of the image width
//   preset NAME         a lecture preset (viewer/presets/presets.h), as the panel's Presets
//                       tab: opens its scene, then sets A, B, A/B on and the view
//                       (wait-setting and wait-ab-setting wait for them)
//   snapshot            as the S key (with A/B on: an EXR of each side and the split PNG)
//   screenshot FILE.png the whole window, UI included (waits until it is written)
//   timeout S           the longest any later wait may take (default 120 s; then exit 3)
//   quit
// GL-free: the viewer implements ScriptHost.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "session/render_session.h"
#include "viewer/ab/ab_split.h"
#include "viewer/input/keymap.h"

namespace paprsek::viewer {

class ScriptError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScriptCommand {
  std::string name;
  std::vector<std::string> args;
  int index = 0;  ///< 1-based position in the script, for messages
};

/// Parses and checks a script (command names, argument counts and numbers). Throws ScriptError
/// naming the command: "script command 3 'orbit 10': orbit needs 2 arguments (DX DY)".
std::vector<ScriptCommand> parseScript(std::string_view text);

/// What the script can do to and ask of the viewer.
class ScriptHost {
 public:
  virtual ~ScriptHost() = default;
  virtual SessionStats stats() = 0;
  /// spp of the image on screen when it is the current epoch's film, -1 otherwise.
  virtual int shownSpp() = 0;
  /// An image (preview or film) of the current epoch is on screen.
  virtual bool showsCurrentEpoch() = 0;
  virtual bool busy() = 0;  ///< a scene is loading
  /// The value of a RenderSettings field (describe()'s text) the session renders with.
  virtual std::string renderedSetting(const std::string& key) = 0;
  virtual uint64_t framesDrawn() = 0;
  /// `wait-frames` wants frames drawn: a paused, finished or unchanging view draws none on
  /// its own.
  virtual void requestFrame() {}
  virtual int pendingSnapshots() = 0;
  virtual int pendingScreenshots() = 0;
  virtual void orbit(float dx, float dy) = 0;
  virtual void pan(float dx, float dy) = 0;
  virtual void dolly(float steps) = 0;
  virtual void press(const KeyChord& chord) = 0;
  /// The problem, or "".
  virtual std::string set(const std::string& key, const std::string& value) = 0;
  virtual std::string view(const std::string& name) = 0;
  virtual void exposure(float stops) = 0;
  virtual std::string loadReference(const std::string& path) = 0;
  /// A reference is loaded.
  virtual bool referenceLoaded() { return false; }
  virtual std::string open(const std::string& path) = 0;
  virtual void snapshot() = 0;
  // A/B (viewer/ab/ab_split.h). Each returns the problem, or "".
  virtual std::string ab(bool on) = 0;
  virtual std::string abSet(const std::string& key, const std::string& value) = 0;
  virtual std::string abSplit(double fraction) = 0;
  virtual bool abOn() = 0;
  /// Of one side (A or B): its session's statistics, and the spp of its image on screen when
  /// that is the current epoch's film (-1 otherwise, or with A/B off).
  virtual SessionStats abStats(AbSide side) = 0;
  virtual int abShownSpp(AbSide side) = 0;
  /// The value of a field B's session renders with ("" with A/B off).
  virtual std::string abRenderedSetting(const std::string& key) = 0;
  /// Loads a lecture preset (viewer/presets/presets.h); the problem, or "".
  virtual std::string preset(const std::string& name) {
    return "presets are not available here ('" + name + "')";
  }
  virtual void screenshot(const std::string& path) = 0;
  virtual void log(const std::string& line) = 0;
  virtual void quit(int exitCode) = 0;
};

class ScriptRunner {
 public:
  explicit ScriptRunner(std::vector<ScriptCommand> commands) : commands_(std::move(commands)) {}
  /// Runs commands until one has to wait (or the script ends); call once per loop iteration.
  void step(ScriptHost& host, double now);
  bool done() const { return next_ >= commands_.size(); }
  /// True while a command waits on something that may arrive without input (the viewer then
  /// polls instead of blocking in the event wait).
  bool waiting() const { return !done(); }

 private:
  /// True when the command is complete.
  bool run(const ScriptCommand& c, ScriptHost& host, double now);

  std::vector<ScriptCommand> commands_;
  size_t next_ = 0;
  bool started_ = false;  ///< the current command has begun (its start time/frame recorded)
  bool acted_ = false;    ///< the current command has done its action and now waits
  double startTime_ = 0;
  uint64_t startFrame_ = 0;
  double timeout_ = 120.0;
};

}  // namespace paprsek::viewer
