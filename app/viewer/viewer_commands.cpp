// What the script, the keys and the panel do (ScriptHost, ViewerControls): each command in the
// same few lines whichever of them gives it, mostly handing it to the part that owns it.
#include <future>

#include "viewer/viewer_app.h"

namespace paprsek::viewer {
namespace {

// The value of field `key` of `s` (describe()'s text), "" when there is none.
std::string fieldValue(const RenderSettings& s, const std::string& key) {
  for (const SettingField& f : describe(s))
    if (f.key == key) return f.value;
  return "";
}

}  // namespace

// --- State -------------------------------------------------------------------------------------

// A's statistics, paused as the user (or the target) paused it: with A/B on, the session's
// own flag is the time slicing's.
SessionStats ViewerApp::stats() {
  SessionStats st = session_ ? session_->stats() : SessionStats{};
  st.paused = userPaused_;
  if (ab_.active()) st.finished = abDone(st, ab_.session().stats());  // or at B's time
  return st;
}

// While a change waits for its restart, nothing on screen counts as current; an image counts
// once it has been drawn (fetched is not enough: the frame cap may delay its drawing past the
// next script command).
int ViewerApp::shownSpp() {
  if (!session_ || restart_.pending() || ab_.pending(restart_.settings())) return -1;
  return a_.drawnSpp(session_->stats().epoch);
}

bool ViewerApp::showsCurrentEpoch() {
  return session_ && !restart_.pending() && !ab_.pending(restart_.settings()) &&
         a_.drawsEpoch(session_->stats().epoch);
}

std::string ViewerApp::renderedSetting(const std::string& key) {
  return session_ ? fieldValue(session_->settings(), key) : "";
}

// --- Settings, views, scenes, references -------------------------------------------------------

std::string ViewerApp::set(const std::string& key, const std::string& value) {
  RenderSettings s = restart_.settings();
  const std::string err = setField(s, key, value);
  if (err.empty()) changeSettings(s);
  return err;
}

void ViewerApp::changeSettings(const RenderSettings& s) {
  if (const std::string err = validate(s); !err.empty()) {
    setStatus(err, true);
    return;
  }
  restart_.setSettings(s);
}

std::string ViewerApp::view(const std::string& name) {
  const auto v = parseView(name);
  if (!v) return "unknown view '" + name + "'";
  if (needsReference(*v) && reference_.empty()) return "view " + name + " needs a reference";
  changeView(*v);
  return "";
}

void ViewerApp::changeView(View v) {
  if (needsReference(v) && reference_.empty()) {
    setStatus(
        std::string(kViewLabels[int(v)]) + " needs a reference (load one in the Reference tab)",
        true);
    return;
  }
  // The film gets the layers this view needs on first use (they start empty; the image keeps
  // its samples).
  const unsigned add = layersFor(v) & kOptionalLayers & ~session_->filmLayers();
  if (add) {
    try {
      session_->enableLayers(add);
      ab_.enableLayers(add);
      log("layers-enabled layers=" + std::to_string(session_->filmLayers()) +
          " spp=" + std::to_string(session_->stats().spp));
    } catch (const std::bad_alloc&) {
      setStatus(std::string(kViewLabels[int(v)]) + ": not enough memory for its film layer", true);
      return;
    }
  }
  if (const auto range = defaultLogRange(v); range && v != view_) {
    screen_->params().logLo = range->first;
    screen_->params().logHi = range->second;
  }
  // The learning views' images are traced once per learning iteration, only while shown.
  session_->setLearnedFactorImage(v == View::LearnedFactor);
  ab_.setLearnedFactorImage(v == View::LearnedFactor);
  session_->setGuideShareImage(v == View::GuideShare);
  ab_.setGuideShareImage(v == View::GuideShare);
  view_ = v;
  a_.invalidate();  // refetch with the layers this view needs
  ab_.invalidate();
  feedback_.redraw(2);
}

void ViewerApp::exposure(float stops) {
  screen_->params().exposure = stops;
  feedback_.redraw(1);
}

std::string ViewerApp::open(const std::string& path) {
  if (loading_.valid()) return "a scene is already loading";
  loadingPath_ = path;
  presets_.setLoading(nullptr);
  // A scene opened later keeps --env; its glTF scene and camera are its own defaults.
  cli::SceneOptions o;
  o.env = options_.sceneOptions.env;
  loading_ = std::async(std::launch::async, [path, o] { return cli::loadScene(path, o); });
  setStatus("loading " + path + " ...", false);
  return "";
}

std::string ViewerApp::loadReference(const std::string& path) {
  presets_.cancelReference("reference loaded");  // the user's wins
  ReferenceImage r;
  const RenderView view = reference_.viewOf(atResolution(restart_.camera(), restart_.settings()));
  if (const std::string err = reference_.read(path, view, r); !err.empty()) return err;
  return installReference(std::move(r), path, false);
}

// --- Camera and keys ---------------------------------------------------------------------------

Rect ViewerApp::imageRect() const {
  return screen_->imageRect(restart_.camera().width, restart_.camera().height);
}

void ViewerApp::orbit(float dx, float dy) {
  orbit_.orbit(dx, dy);
  restart_.setCamera(orbit_.desc());
  feedback_.redraw(1);
}

void ViewerApp::pan(float dx, float dy) {
  const Rect r = imageRect();
  orbit_.pan(dx, dy, r.h > 0 ? r.h : float(restart_.camera().height));
  restart_.setCamera(orbit_.desc());
  feedback_.redraw(1);
}

void ViewerApp::dolly(float steps) {
  orbit_.dolly(steps);
  restart_.setCamera(orbit_.desc());
  feedback_.redraw(1);
}

void ViewerApp::press(const KeyChord& chord) {
  if (const auto a = actionFor(chord)) apply(*a);
  feedback_.redraw(2);
}

void ViewerApp::apply(Action a) {
  RenderSettings s = restart_.settings();
  switch (a) {
    case Action::ExposureUp:
      screen_->params().exposure += 0.5f;
      break;
    case Action::ExposureDown:
      screen_->params().exposure -= 0.5f;
      break;
    case Action::ResetExposure:
      screen_->params().exposure = 0.f;
      break;
    case Action::TogglePause:
      userPaused_ = !userPaused_;
      pausedByTarget_ = false;
      applyPause();
      break;
    case Action::DirectMis:
      s.direct = DirectTechnique::Mis;
      break;
    case Action::DirectBsdf:
      s.direct = DirectTechnique::Bsdf;
      break;
    case Action::DirectLight:
      s.direct = DirectTechnique::Light;
      break;
    case Action::ToggleAb:
      ab(!ab_.on());
      break;
    case Action::SwapAb:
      swapAb();
      return;  // swapAb changes both sides' settings itself
    case Action::NextView:
      changeView(cycleView(view_, 1, !reference_.empty()));
      break;
    case Action::PreviousView:
      changeView(cycleView(view_, -1, !reference_.empty()));
      break;
    case Action::ToggleFilmic:
      screen_->params().filmic = !screen_->params().filmic;
      break;
    case Action::ResetCamera:
      orbit_.reset();
      restart_.setCamera(orbit_.desc());
      break;
    case Action::FrameScene:
      if (scene_.scene) orbit_.frame(scene_.scene->boundsMin(), scene_.scene->boundsMax());
      restart_.setCamera(orbit_.desc());
      break;
    case Action::Snapshot:
      snapshot();
      break;
    case Action::ToggleHelp:
      panel_.toggleHelp();
      break;
    case Action::ToggleInspector:
      panel_.toggleInspector();
      break;
    case Action::TogglePanel:
      screen_->togglePanel();
      break;
    case Action::CloseOverlay:
      panel_.closeHelp();
      break;
    case Action::Quit:
      quit(0);
      break;
  }
  if (!(s == restart_.settings())) changeSettings(s);
}

// --- A/B (ab/ab_compare.h) and the lecture presets (presets/presets.h) -------------------------

std::string ViewerApp::ab(bool on) {
  if (on == ab_.on()) return "";
  if (!session_) return "no scene is loaded";
  if (on) {
    ab_.turnOn(session_->stats(), restart_.settings());  // applyRestart starts B, restarts A
    panel_.select(Tab::Ab);
    reference_.clearCurve();
  } else {
    ab_.turnOff(sideA());
    reference_.clearCurve();  // its time axis was A's share
    applyPause();
    a_.invalidate();  // A alone fills the image again
  }
  feedback_.redraw(2);
  return "";
}

std::string ViewerApp::abSet(const std::string& key, const std::string& value) {
  return ab_.set(key, value, restart_.settings());
}

std::string ViewerApp::abSplit(double fraction) {
  if (const std::string err = ab_.setSplit(fraction); !err.empty()) return err;
  if (ab_.active()) uploadSplit();
  feedback_.redraw(1);
  return "";
}

void ViewerApp::swapAb() {
  RenderSettings a = restart_.settings();
  if (ab_.swap(a)) restart_.setSettings(a);
}

SessionStats ViewerApp::abStats(AbSide side) {
  if (side == AbSide::A) return stats();
  if (!ab_.active()) return SessionStats{};
  SessionStats st = ab_.session().stats();
  st.paused = userPaused_;
  st.finished = abDone(st, session_->stats());
  return st;
}

int ViewerApp::abShownSpp(AbSide side) {
  if (!ab_.active() || ab_.pending(restart_.settings())) return -1;
  if (side == AbSide::A) return shownSpp();
  return ab_.image().drawnSpp(ab_.session().stats().epoch);
}

std::string ViewerApp::abRenderedSetting(const std::string& key) {
  return ab_.active() ? fieldValue(ab_.session().settings(), key) : "";
}

std::string ViewerApp::preset(const std::string& name) {
  const Preset* p = findPreset(name);
  if (!p) return "unknown preset '" + name + "' (presets: " + presetNames() + ")";
  const std::string exeDir = executableDir();
  const std::string path = findScene(p->scene, exeDir);
  if (path.empty()) {
    std::string folders;
    for (const std::string& f : sceneFolders(exeDir)) (folders += folders.empty() ? "" : ", ") += f;
    return "preset " + name + ": its scene " + p->scene + " is in none of " + folders;
  }
  if (const std::string err = open(path); !err.empty()) return err;
  presets_.setLoading(p);  // applied by pollSceneLoad once the scene is installed
  return "";
}

std::string ViewerApp::applyPreset(const Preset& p) {
  if (!scene_.scene) return "no scene is loaded";
  RenderSettings a, b;
  const RenderSettings base = cli::settingsFor(*scene_.scene, options_.flags);
  if (const std::string err = presetSettings(p, base, a, b); !err.empty()) return err;
  const auto v = parseView(p.view);
  if (!v) return std::string("preset ") + p.name + ": unknown view '" + p.view + "'";
  restart_.setSettings(a);
  ab_.presetB(b);
  ab(true);  // already on: the changed settings restart both sides
  changeView(*v);
  presets_.setShown(&p);
  presets_.requestReference(p, referenceTarget(), reference_);
  panel_.unselect(Tab::Ab);
  panel_.select(Tab::Presets);
  setStatus(std::string("preset ") + p.name + ": " + p.title, false);
  log(std::string("preset name=") + p.name + " scene=" + scene_.name + " view=" + p.view + " a=\"" +
      settingsDifferences(a, b, false) + "\" b=\"" + settingsDifferences(a, b, true) + "\"");
  feedback_.redraw(2);
  return "";
}

void ViewerApp::quit(int exitCode) {
  quit_ = true;
  exitCode_ = exitCode;
}

}  // namespace paprsek::viewer
