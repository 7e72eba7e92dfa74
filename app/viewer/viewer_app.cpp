#include "viewer/viewer_app.h"

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>

#include "io/io_error.h"
#include "metrics/error_metrics.h"
#include "scene/scene_error.h"

namespace paprsek::viewer {

namespace {

// Preview blocks so the preview has about 128 x 128 pixels: 1/16 of a 512 x 512 pass.
int autoPreviewBlock(int width, int height) {
  const double k = std::sqrt(double(width) * height / (128.0 * 128.0));
  return std::clamp(int(std::lround(k)), 2, 32);
}

// The value of field `key` of `s` (describe()'s text), "" when there is none.
std::string fieldValue(const RenderSettings& s, const std::string& key) {
  for (const SettingField& f : describe(s))
    if (f.key == key) return f.value;
  return "";
}

// CPU time of the whole process (workers, UI, the software rasteriser's threads) and of the UI
// thread alone: the viewer's cost measured independently of what else the machine runs.
double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}
double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace

ViewerApp::ViewerApp(const ViewerOptions& options)
    : options_(options),
      feedback_(options.maxFps, options.log || !options.script.empty()),
      reference_(feedback_),
      presets_(feedback_, options.workerNice),
      snapshotFolder_(options.snapshotFolder),
      ab_(feedback_, reference_) {
  if (!options_.script.empty())
    script_ = std::make_unique<ScriptRunner>(parseScript(options_.script));

  cli::LoadedScene loaded = cli::loadScene(options_.scenePath, options_.sceneOptions);
  const RenderSettings s = cli::settingsFor(*loaded.scene, options_.flags);
  const CameraDesc cam = atResolution(loaded.scene->camera(), s);
  int w = options_.windowWidth, h = options_.windowHeight;
  if (w <= 0 || h <= 0) {
    // Fit the image at 1:1 where it fits a common screen, beside the panel.
    const float scale = std::min({1.f, 1400.f / float(cam.width), 900.f / float(cam.height)});
    w = int(float(cam.width) * scale + Screen::kPanelWidth);
    h = std::max(int(float(cam.height) * scale), 600);
  }
  screen_ = std::make_unique<Screen>("paprsek", w, h, feedback_);
  screen_->params().exposure = options_.exposure;
  writer_.setNotify([] { Window::wake(); });
  installScene(std::move(loaded), options_.scenePath);
  ab_.copyA(restart_.settings());  // B starts as a copy of A
  // --ref first: a preset then keeps the user's reference instead of its cached one.
  if (!options_.referencePath.empty()) {
    const std::string err = loadReference(options_.referencePath);
    if (!err.empty()) std::fprintf(stderr, "paprsek: %s\n", err.c_str());
  }
  if (!options_.preset.empty()) {
    const Preset* p = findPreset(options_.preset);
    if (!p) throw cli::UsageError("--preset: unknown preset '" + options_.preset + "'");
    if (const std::string err = applyPreset(*p); !err.empty()) throw cli::UsageError(err);
  }
  log("start renderer=\"" + screen_->window().glRenderer() + "\" window=" + std::to_string(w) + "x" +
      std::to_string(h));
}

ViewerApp::~ViewerApp() {
  // Order matters: the workers and the writer may wake the window, so they stop first.
  presets_.cancelReference("quit");
  ab_.stop();
  if (session_) session_->stop();
  session_.reset();
  writer_.waitIdle();
  for (const SnapshotResult& r : writer_.takeResults())
    if (!r.ok) std::fprintf(stderr, "paprsek: snapshot failed: %s\n", r.error.c_str());
}

// --- Scene and session ------------------------------------------------------------------------

void ViewerApp::installScene(cli::LoadedScene loaded, const std::string& path) {
  ab_.stop();  // with A/B on, applyRestart starts B again on the new scene
  if (session_) session_->stop();
  session_.reset();
  scene_ = std::move(loaded);
  scenePath_ = path;
  sceneField_ = path;
  const RenderSettings s = cli::settingsFor(*scene_.scene, options_.flags);
  const CameraDesc cam = atResolution(scene_.scene->camera(), s);
  orbit_ = OrbitCamera(cam, orbitTarget(cam, scene_.scene->boundsMin(), scene_.scene->boundsMax()));
  restart_ = RestartLogic(s, orbit_.desc());
  a_.restart();
  previewBlock_ =
      options_.previewBlock >= 0 ? options_.previewBlock : autoPreviewBlock(cam.width, cam.height);
  session_ = std::make_unique<RenderSession>(scene_.scene, s, orbit_.desc());
  session_->enableLayers(options_.layers | (layersFor(view_) & kOptionalLayers));
  session_->setPreview(previewBlock_);
  session_->setProgressCallback([](const SessionStats&) { Window::wake(); });
  // The workers below the UI thread (and the GL driver's threads it starts): they take what
  // the UI leaves idle, and a frame never waits for a tile to let go of a core.
  session_->setWorkerNice(options_.workerNice);
  userPaused_ = pausedByTarget_ = false;  // a new scene renders
  session_->start();
  restartTime_ = nowSeconds();
  firstImageEpoch_ = firstFilmEpoch_ = session_->stats().epoch;
  reference_.setScene(scene_.scene);
  // A reference belongs to the scene it was rendered from.
  if (!reference_.empty() && !path.empty() && path != options_.scenePath) reference_.clear();
  if (needsReference(view_) && reference_.empty()) view_ = View::Colour;
  screen_->window().setTitle("paprsek - " + scene_.name);
  log("scene name=" + scene_.name + " resolution=" + std::to_string(cam.width) + "x" +
      std::to_string(cam.height) + " threads=" + std::to_string(session_->threadCount()) +
      " preview_block=" + std::to_string(previewBlock_));
  feedback_.redraw(2);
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

void ViewerApp::pollSceneLoad() {
  if (!loading_.valid() || loading_.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return;
  const Preset* preset = presets_.loading();
  presets_.setLoading(nullptr);
  try {
    installScene(loading_.get(), loadingPath_);
    setStatus("opened " + loadingPath_, false);
    presets_.setShown(nullptr);  // another scene: no preset, unless one asked for it
    if (!preset) presets_.cancelReference("another scene");
    if (preset)
      if (const std::string err = applyPreset(*preset); !err.empty()) setStatus(err, true);
  } catch (const SceneError& e) {
    setStatus(std::string("scene error: ") + e.what(), true);
    log("scene-error what=\"" + std::string(e.what()) + "\"");
  } catch (const std::exception& e) {
    setStatus(loadingPath_ + ": " + e.what(), true);
  }
  loading_ = {};
}

void ViewerApp::changeSettings(const RenderSettings& s) {
  if (const std::string err = validate(s); !err.empty()) {
    setStatus(err, true);
    return;
  }
  restart_.setSettings(s);
}

void ViewerApp::applyRestart(double now) {
  if (!session_) return;
  // With A/B on, any change restarts both sides, so that they start together.
  const bool bMissing = ab_.on() && !ab_.active();
  const bool bChanged = ab_.pending(restart_.settings()) && !bMissing;
  if (!restart_.pending() && !bMissing && !bChanged) return;
  // At most one restart per frame interval: mouse motion arrives faster than frames are drawn,
  // and the preview of an epoch nobody sees is wasted work.
  if (now - restartTime_ < feedback_.pacer().interval()) {
    feedback_.redraw(1);
    return;
  }
  const RestartLogic before = restart_;
  std::string cause = restart_.takeRestart();
  if (bMissing || bChanged)
    cause += std::string(cause.empty() ? "" : "+") + (bMissing ? "ab-on" : "b-settings");
  if (cause.empty()) return;
  const double t0 = nowSeconds();
  try {
    session_->restart(restart_.settings(), restart_.camera());
  } catch (const std::bad_alloc&) {
    // E.g. a resolution too large for memory: keep rendering what was rendered.
    const CameraDesc wanted = atResolution(restart_.camera(), restart_.settings());
    restart_ = RestartLogic(before.activeSettings(), before.activeCamera());
    session_->start();  // in case the restart stopped the workers to change their number
    setStatus("not enough memory for a " + std::to_string(wanted.width) + "x" +
                  std::to_string(wanted.height) + " film",
              true);
    return;
  }
  if (ab_.on())
    ab_.restart(sideA(), {scene_.scene, previewBlock_, options_.workerNice, userPaused_});
  restartMs_ = (nowSeconds() - t0) * 1e3;
  restartTime_ = now;
  if (pausedByTarget_) {  // the new view renders towards the target again
    userPaused_ = false;
    pausedByTarget_ = false;
  }
  applyPause();
  const SessionStats st = session_->stats();
  firstImageEpoch_ = firstFilmEpoch_ = st.epoch;
  log("restart epoch=" + std::to_string(st.epoch) + " cause=" + cause +
      " restart_ms=" + fmt("%.2f", restartMs_) + " direct=" + name(restart_.settings().direct) +
      ab_.restartFields());
}

void ViewerApp::applyPause() {
  if (!ab_.setPaused(userPaused_) && session_) session_->setPaused(userPaused_);
}

SideA ViewerApp::sideA() const { return {session_.get(), restart_, a_, reference_.errorA()}; }

// --- Images -----------------------------------------------------------------------------------

void ViewerApp::updateImage(double now) {
  if (!session_) return;
  const SessionStats st = session_->stats();
  if (ab_.active()) {
    const AbFetch f = ab_.decide(a_, st, now);
    if (f.a == Fetch::None && f.b == Fetch::None) return keepStatsFresh(f.rendering, now);
    const bool a =
        f.a != Fetch::None && acceptCapture(f.a, a_.fetch(*session_, f.a, view_), now, false);
    const bool b = f.b != Fetch::None && ab_.fetch(f.b, view_, now);
    if (!a && !b) return;
    uploadView(a, b);
    feedback_.redraw(1);
    return;
  }
  const Fetch what = a_.decide(st, now, st.seconds);
  if (what == Fetch::None) return keepStatsFresh(!st.finished, now);
  acceptCapture(what, a_.fetch(*session_, what, view_), now);
}

void ViewerApp::keepStatsFresh(bool rendering, double now) {
  if (rendering && !userPaused_ && now - statsTime_ > 0.5) {
    statsTime_ = now;
    feedback_.redraw(1);
  }
}

bool ViewerApp::acceptCapture(Fetch what, SessionCapture& cap, double now, bool upload) {
  if (!a_.accept(what, cap, now)) return false;
  statsTime_ = now;
  reference_.updateComparability(cap);
  if (what == Fetch::Film) {
    checkTarget(cap);
    // With A/B on, over A's share of the time (ab_split.h), as B's curve.
    reference_.measureA(a_.film(), cap.stats,
                        ab_.active() ? abSeconds(cap.stats) : cap.stats.seconds);
  }
  if (what == Fetch::Film && ab_.active()) ab_.measureA(a_.film(), cap);
  if (!upload) return true;
  uploadView(true, false);
  feedback_.redraw(1);
  return true;
}

// --target-relmse: the estimate of the film just fetched; the epoch pauses once it reaches the
// target (Space resumes it; a restart resumes too, towards the target again).
void ViewerApp::checkTarget(const SessionCapture& cap) {
  if (!(options_.targetRelMse > 0) || a_.film().variance.empty()) return;
  estimate_ = estimateRelMse(a_.film());
  estimateSeconds_ = cap.stats.seconds;
  estimateEpoch_ = cap.stats.epoch;
  if (!estimate_.valid() || estimate_.relMse() > options_.targetRelMse ||
      targetReachedEpoch_ == cap.stats.epoch)
    return;
  targetReachedEpoch_ = cap.stats.epoch;
  if (!userPaused_) {
    userPaused_ = true;
    pausedByTarget_ = true;
    applyPause();
  }
  // The samples of the film estimated (its fewest per pixel): the session's stats are read
  // before its film is copied, while the workers go on, so cap.stats.spp can be a pass or two
  // behind the film.
  const uint32_t spp = estimate_.minSpp();
  log("target-reached epoch=" + std::to_string(cap.stats.epoch) +
      " spp=" + std::to_string(spp) + " seconds=" + fmt("%.3f", cap.stats.seconds) +
      " estimated_relmse=" + fmt("%.6g", estimate_.relMse()) +
      " target=" + fmt("%.6g", options_.targetRelMse));
  setStatus("estimated relMSE " + fmt("%.3g", estimate_.relMse()) + " reached the target at " +
                std::to_string(spp) + " spp: paused (Space resumes)",
            false);
}

void ViewerApp::uploadView(bool sideA, bool sideB) {
  const std::vector<vec3>* ref = reference_.mean();
  if (sideA) a_.makeView(view_, ref);
  if (!ab_.active()) return screen_->display().upload(a_.view());
  if (sideB) ab_.makeView(view_, ref);
  uploadSplit();
}

void ViewerApp::uploadSplit() {
  if (const ViewImage* split = ab_.compose(a_.view())) screen_->display().upload(*split);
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
  view_ = v;
  a_.invalidate();  // refetch with the layers this view needs
  ab_.invalidate();
  feedback_.redraw(2);
}

std::string ViewerApp::loadReference(const std::string& path) {
  presets_.cancelReference("reference loaded");  // the user's wins
  ReferenceImage r;
  const RenderView view = reference_.viewOf(atResolution(restart_.camera(), restart_.settings()));
  if (const std::string err = reference_.read(path, view, r); !err.empty()) return err;
  return installReference(std::move(r), path, false);
}

std::string ViewerApp::installReference(ReferenceImage r, const std::string& path,
                                        bool automatic) {
  const CameraDesc c = restart_.camera();
  const RenderSettings& s = restart_.settings();
  if (const std::string err = reference_.install(std::move(r), path, automatic,
                                                 s.width ? s.width : c.width,
                                                 s.height ? s.height : c.height);
      !err.empty())
    return err;
  referenceField_ = path;
  selectReferenceTab_ = true;
  a_.invalidate();
  ab_.referenceChanged();
  return "";
}

ReferenceTarget ViewerApp::referenceTarget() const {
  return {scene_, scenePath_, restart_.camera(), restart_.settings()};
}

// --- Snapshots and screenshots ----------------------------------------------------------------

Metadata ViewerApp::snapshotMetadata(const SessionCapture& cap, const FilmSnapshot& film,
                                     const ErrorMetrics* metrics) {
  Metadata meta = renderMetadata(*scene_.scene, cap.settings, cap.camera, cap.stats);
  meta.emplace_back("paprsek.viewer.view", kViewNames[int(view_)]);
  if (const std::string partial = partialLayerNames(film.partialLayers); !partial.empty())
    meta.emplace_back("paprsek.partial_layers", partial);
  meta.emplace_back("paprsek.viewer.exposure", fmt("%.9g", screen_->params().exposure));
  meta.emplace_back("paprsek.viewer.filmic", screen_->params().filmic ? "1" : "0");
  if (!reference_.empty()) {
    meta.emplace_back("paprsek.reference", reference_.image().path);
    if (metrics) {
      meta.emplace_back("paprsek.error.mse", fmt("%.9g", metrics->mse));
      meta.emplace_back("paprsek.error.relmse", fmt("%.9g", metrics->relMse));
      meta.emplace_back("paprsek.error.relae", fmt("%.9g", metrics->relAe));
    }
  }
  return meta;
}

void ViewerApp::snapshot() {
  if (!session_) return;
  if (ab_.active()) return snapshotAb();
  SessionCapture cap = session_->capture(CaptureSource::Film, kLayerAll);
  if (cap.stats.spp == 0) {
    setStatus("nothing to save yet: the first full-resolution pass is not complete", true);
    log("snapshot-error what=\"no full-resolution pass yet\"");
    return;
  }
  const SessionStats st = cap.stats;
  const RenderSettings settings = cap.settings;
  const CameraDesc camera = cap.camera;
  SnapshotJob job;
  job.film = cap.image;  // a copy: the screen shows it too
  // Show exactly what is saved, so the PNG is the screen's image of this film.
  if (!acceptCapture(Fetch::Film, cap, nowSeconds())) {
    a_.show(job.film);
    uploadView();
  }
  job.pngRgb = screen_->display().renderRgb8(screen_->params());
  job.pngWidth = screen_->display().width();
  job.pngHeight = screen_->display().height();
  SessionCapture meta;
  meta.stats = st;
  meta.settings = settings;
  meta.camera = camera;
  job.metadata = snapshotMetadata(meta, job.film, reference_.errorA().valid ? &reference_.errorA().metrics : nullptr);
  const std::string stem = writer_.reserveStem(
      snapshotFolder_, snapshotStem(scene_.name, settings, st.spp, std::time(nullptr)),
      {".exr", ".png"});
  job.exrPath = stem + ".exr";
  job.pngPath = stem + ".png";
  setStatus("saving " + job.exrPath + " ...", false);
  writer_.enqueue(std::move(job));
}

// Both films (an EXR each, named after their side and settings) and one PNG of the split as
// the screen shows it.
void ViewerApp::snapshotAb() {
  SessionCapture ca = session_->capture(CaptureSource::Film, kLayerAll);
  SessionCapture cb = ab_.captureFilm();
  if (ca.stats.spp == 0 || cb.stats.spp == 0) {
    setStatus("nothing to save yet: A and B each need a complete full-resolution pass", true);
    log("snapshot-error what=\"no full-resolution pass of both A/B sides yet\"");
    return;
  }
  SnapshotJob job;
  job.film = ca.image;
  job.filmB = cb.image;
  const SessionCapture metaA{ca.stats, ca.settings, ca.camera, {}};
  const SessionCapture metaB{cb.stats, cb.settings, cb.camera, {}};
  const double now = nowSeconds();
  // Show exactly what is saved.
  if (!acceptCapture(Fetch::Film, ca, now, false)) a_.show(job.film);
  ab_.showSnapshot(cb, job.filmB, now);
  uploadView();
  feedback_.redraw(1);
  job.pngRgb = screen_->display().renderRgb8(screen_->params());
  job.pngWidth = screen_->display().width();
  job.pngHeight = screen_->display().height();
  const AbStems stems = abSnapshotStems(scene_.name, ca.settings, ca.stats.spp, cb.settings,
                                        cb.stats.spp, std::time(nullptr));
  job.exrPath = writer_.reserveStem(snapshotFolder_, stems.a, {".exr"}) + ".exr";
  job.exrPathB = writer_.reserveStem(snapshotFolder_, stems.b, {".exr"}) + ".exr";
  job.pngPath = writer_.reserveStem(snapshotFolder_, stems.split, {".png"}) + ".png";
  const SideError& ea = reference_.errorA();
  const SideError& eb = ab_.error();
  job.metadata = snapshotMetadata(metaA, job.film, ea.valid ? &ea.metrics : nullptr);
  job.metadataB = snapshotMetadata(metaB, job.filmB, eb.valid ? &eb.metrics : nullptr);
  ab_.finishSnapshot(job, ca.stats, cb.stats);
  setStatus("saving " + job.exrPath + " ...", false);
  writer_.enqueue(std::move(job));
}

void ViewerApp::pollSnapshots() {
  for (const SnapshotResult& r : writer_.takeResults()) {
    if (r.ok) {
      lastExr_ = r.exrPath;
      lastPng_ = r.pngPath;
      setStatus("saved " + r.exrPath + (r.exrPathB.empty() ? "" : ", " + r.exrPathB) + " and " +
                    r.pngPath,
                false);
      log("snapshot exr=" + r.exrPath + " png=" + r.pngPath +
          (r.exrPathB.empty() ? std::string() : " exr_b=" + r.exrPathB));
    } else {
      setStatus("snapshot failed: " + r.error, true);
      log("snapshot-error what=\"" + r.error + "\"");
    }
  }
}

void ViewerApp::screenshot(const std::string& path) { screen_->screenshot(path); }

// --- Camera and keys ------------------------------------------------------------------------

void ViewerApp::handleEvents() {
  input_.handle(screen_->window().takeEvents(),
                {*this, *screen_, {restart_.camera().width, restart_.camera().height}, ab_,
                 feedback_});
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
      showHelp_ = !showHelp_;
      break;
    case Action::ToggleInspector:
      showInspector_ = !showInspector_;
      break;
    case Action::TogglePanel:
      screen_->togglePanel();
      break;
    case Action::CloseOverlay:
      showHelp_ = false;
      break;
    case Action::Quit:
      quit(0);
      break;
  }
  if (!(s == restart_.settings())) changeSettings(s);
}

// --- A/B (ab/ab_compare.h) and the lecture presets (presets/presets.h) -----------------------

std::string ViewerApp::ab(bool on) {
  if (on == ab_.on()) return "";
  if (!session_) return "no scene is loaded";
  if (on) {
    ab_.turnOn(session_->stats(), restart_.settings());  // applyRestart starts B, restarts A
    selectAbTab_ = true;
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
  selectAbTab_ = false;
  selectPresetTab_ = true;
  setStatus(std::string("preset ") + p.name + ": " + p.title, false);
  log(std::string("preset name=") + p.name + " scene=" + scene_.name + " view=" + p.view +
      " a=\"" + settingsDifferences(a, b, false) + "\" b=\"" + settingsDifferences(a, b, true) +
      "\"");
  feedback_.redraw(2);
  return "";
}

// --- Small things -----------------------------------------------------------------------------

void ViewerApp::setStatus(const std::string& text, bool error) { feedback_.status(text, error); }

void ViewerApp::log(const std::string& line) { feedback_.log(line); }

void ViewerApp::quit(int exitCode) {
  quit_ = true;
  exitCode_ = exitCode;
}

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

std::string ViewerApp::set(const std::string& key, const std::string& value) {
  RenderSettings s = restart_.settings();
  const std::string err = setField(s, key, value);
  if (err.empty()) changeSettings(s);
  return err;
}

std::string ViewerApp::view(const std::string& name) {
  const auto v = parseView(name);
  if (!v) return "unknown view '" + name + "'";
  if (needsReference(*v) && reference_.empty()) return "view " + name + " needs a reference";
  changeView(*v);
  return "";
}

void ViewerApp::exposure(float stops) {
  screen_->params().exposure = stops;
  feedback_.redraw(1);
}

Rect ViewerApp::imageRect() const {
  return screen_->imageRect(restart_.camera().width, restart_.camera().height);
}

double ViewerApp::idleWait() const {
  if (script_ && !script_->done()) return 0.01;
  if (loading_.valid()) return 0.05;
  if (!session_) return -1;
  const SessionStats st = session_->stats();
  const SessionStats bst = ab_.active() ? ab_.session().stats() : SessionStats{};
  const bool done = ab_.active() ? abDone(st, bst) && abDone(bst, st) : st.finished;
  if (done || userPaused_) return writer_.pending() ? 0.1 : -1.0;
  const bool current =
      a_.fetchedEpoch() == st.epoch && (!ab_.active() || ab_.image().fetchedEpoch() == bst.epoch);
  return current ? 0.1 : 0.02;
}

// --- The loop ---------------------------------------------------------------------------------

int ViewerApp::run() {
  while (!quit_) {
    screen_->window().waitEvents(feedback_.pacer().waitSeconds(nowSeconds(), idleWait()));
    if (screen_->window().shouldClose()) break;
    const double now = nowSeconds();
    handleEvents();
    pollSceneLoad();
    presets_.poll(referenceTarget(), reference_,
                  [this](ReferenceImage r, const std::string& path) {
                    return installReference(std::move(r), path, true);
                  });
    if (script_) script_->step(*this, now);
    applyRestart(now);
    updateImage(now);
    pollSnapshots();
    if (feedback_.pacer().shouldDraw(nowSeconds())) drawFrame(nowSeconds());
  }
  // Statistics of this run (for the docs' figures and the tests).
  if (session_ && feedback_.logging()) {
    const SessionStats st = session_->stats();
    log("stats epoch=" + std::to_string(st.epoch) + " spp=" + std::to_string(st.spp) +
        " seconds=" + fmt("%.3f", st.seconds) +
        " samples_per_s=" + fmt("%.0f", st.seconds > 0 ? double(st.samples) / st.seconds : 0) +
        " mrays_per_s=" + fmt("%.3f", st.seconds > 0 ? double(st.rays) / st.seconds * 1e-6 : 0) +
        screen_->frameFields() + " cpu_s=" + fmt("%.3f", processCpuSeconds()) +
        " ui_thread_cpu_s=" + fmt("%.3f", threadCpuSeconds()) +
        (reference_.errorA().valid ? " mse=" + fmt("%.6g", reference_.errorA().metrics.mse) + " relmse=" +
                            fmt("%.6g", reference_.errorA().metrics.relMse) + " relae=" + fmt("%.6g", reference_.errorA().metrics.relAe) +
                            " efficiency=" + fmt("%.6g", reference_.errorA().curve.efficiency())
                      : std::string()) +
        ab_.statsFields(sideA()));
  }
  log("quit code=" + std::to_string(exitCode_));
  return exitCode_;
}

void ViewerApp::drawFrame(double now) {
  screen_->beginFrame();
  if (screen_->panelShown()) drawPanel();
  drawBadges();
  ab_.drawOverlay(sideA(), imageRect(), screen_->display());
  drawLegend();
  drawInspector();
  if (showHelp_) drawHelp();
  screen_->endFrame(imageRect(), now);
  a_.drew();
  ab_.drew();

  // The first frames that show an image (any, then the film) of the latest epoch: how long
  // after the restart.
  const SessionStats& shown = a_.stats();
  const auto latency = [&](const char* what) {
    log(std::string(what) + " epoch=" + std::to_string(shown.epoch) +
        " source=" + (a_.source() == Fetch::Film ? "film" : "preview") +
        " latency_ms=" + fmt("%.1f", (nowSeconds() - restartTime_) * 1e3) +
        " frame_ms=" + fmt("%.2f", screen_->lastFrameMs()));
  };
  if (firstImageEpoch_ && shown.epoch == firstImageEpoch_) {
    latency("first-image");
    firstImageEpoch_ = 0;
  }
  if (firstFilmEpoch_ && shown.epoch == firstFilmEpoch_ && a_.source() == Fetch::Film) {
    latency("first-film");
    firstFilmEpoch_ = 0;
  }
}

}  // namespace paprsek::viewer
