#include "viewer/viewer_app.h"

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "scene/scene_error.h"

namespace paprsek::viewer {
namespace {

// Preview blocks so the preview has about 128 x 128 pixels: 1/16 of a 512 x 512 pass.
int autoPreviewBlock(int width, int height) {
  const double k = std::sqrt(double(width) * height / (128.0 * 128.0));
  return std::clamp(int(std::lround(k)), 2, 32);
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
      target_(options.targetRelMse, feedback_),
      snapshots_(options.snapshotFolder, feedback_),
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
  log("start renderer=\"" + screen_->window().glRenderer() + "\" window=" + std::to_string(w) +
      "x" + std::to_string(h));
}

ViewerApp::~ViewerApp() {
  // Order matters: the workers and the writer may wake the window, so they stop first.
  presets_.cancelReference("quit");
  ab_.stop();
  if (session_) session_->stop();
  session_.reset();
  snapshots_.finish();
}

// --- Scene and session -------------------------------------------------------------------------

void ViewerApp::installScene(cli::LoadedScene loaded, const std::string& path) {
  ab_.stop();  // with A/B on, applyRestart starts B again on the new scene
  if (session_) session_->stop();
  session_.reset();
  scene_ = std::move(loaded);
  scenePath_ = path;
  panel_.setSceneField(path);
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
  session_->setLearnedFactorImage(view_ == View::LearnedFactor);
  session_->setGuideShareImage(view_ == View::GuideShare);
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

// --- Images ------------------------------------------------------------------------------------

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
    if (target_.check(a_.film(), cap.stats) && !userPaused_) {
      userPaused_ = true;
      pausedByTarget_ = true;
      applyPause();
    }
    // With A/B on, over A's share of the time (ab_split.h), as B's curve.
    reference_.measureA(a_.film(), cap.stats,
                        ab_.active() ? abSeconds(cap.stats) : cap.stats.seconds);
    if (ab_.active()) ab_.measureA(a_.film(), cap);
  }
  if (!upload) return true;
  uploadView(true, false);
  feedback_.redraw(1);
  return true;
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

// --- References and snapshots ------------------------------------------------------------------

std::string ViewerApp::installReference(ReferenceImage r, const std::string& path, bool automatic) {
  const CameraDesc c = restart_.camera();
  const RenderSettings& s = restart_.settings();
  if (const std::string err =
          reference_.install(std::move(r), path, automatic, s.width ? s.width : c.width,
                             s.height ? s.height : c.height);
      !err.empty())
    return err;
  panel_.setReferenceField(path);
  panel_.select(Tab::Reference);
  a_.invalidate();
  ab_.referenceChanged();
  return "";
}

ReferenceTarget ViewerApp::referenceTarget() const {
  return {scene_, scenePath_, restart_.camera(), restart_.settings()};
}

Metadata ViewerApp::snapshotMetadata(const SessionCapture& cap, const FilmSnapshot& film,
                                     const SideError& error) const {
  return Snapshots::metadata(*scene_.scene, cap, film, view_, screen_->params(),
                             reference_.empty() ? nullptr : &reference_.image(),
                             error.valid ? &error.metrics : nullptr);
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
  const SessionCapture meta{cap.stats, cap.settings, cap.camera, {}};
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
  job.metadata = snapshotMetadata(meta, job.film, reference_.errorA());
  const std::string stem = snapshots_.reserve(
      snapshotStem(scene_.name, meta.settings, meta.stats.spp, std::time(nullptr)),
      {".exr", ".png"});
  job.exrPath = stem + ".exr";
  job.pngPath = stem + ".png";
  snapshots_.save(std::move(job));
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
  job.exrPath = snapshots_.reserve(stems.a, {".exr"}) + ".exr";
  job.exrPathB = snapshots_.reserve(stems.b, {".exr"}) + ".exr";
  job.pngPath = snapshots_.reserve(stems.split, {".png"}) + ".png";
  job.metadata = snapshotMetadata(metaA, job.film, reference_.errorA());
  job.metadataB = snapshotMetadata(metaB, job.filmB, ab_.error());
  ab_.finishSnapshot(job, ca.stats, cb.stats);
  snapshots_.save(std::move(job));
}

// --- The loop ----------------------------------------------------------------------------------

double ViewerApp::idleWait() const {
  if (script_ && !script_->done()) return 0.01;
  if (loading_.valid()) return 0.05;
  if (!session_) return -1;
  const SessionStats st = session_->stats();
  const SessionStats bst = ab_.active() ? ab_.session().stats() : SessionStats{};
  const bool done = ab_.active() ? abDone(st, bst) && abDone(bst, st) : st.finished;
  if (done || userPaused_) return snapshots_.pending() ? 0.1 : -1.0;
  const bool current =
      a_.fetchedEpoch() == st.epoch && (!ab_.active() || ab_.image().fetchedEpoch() == bst.epoch);
  return current ? 0.1 : 0.02;
}

int ViewerApp::run() {
  while (!quit_) {
    screen_->window().waitEvents(feedback_.pacer().waitSeconds(nowSeconds(), idleWait()));
    if (screen_->window().shouldClose()) break;
    const double now = nowSeconds();
    input_.handle(
        screen_->window().takeEvents(),
        {*this, *screen_, {restart_.camera().width, restart_.camera().height}, ab_, feedback_});
    pollSceneLoad();
    presets_.poll(referenceTarget(), reference_, [this](ReferenceImage r, const std::string& path) {
      return installReference(std::move(r), path, true);
    });
    if (script_) script_->step(*this, now);
    applyRestart(now);
    updateImage(now);
    snapshots_.poll();
    if (feedback_.pacer().shouldDraw(nowSeconds())) drawFrame(nowSeconds());
  }
  // Statistics of this run (for the docs' figures and the tests).
  if (session_ && feedback_.logging()) {
    const SessionStats st = session_->stats();
    const SideError& e = reference_.errorA();
    log("stats epoch=" + std::to_string(st.epoch) + " spp=" + std::to_string(st.spp) +
        " seconds=" + fmt("%.3f", st.seconds) +
        " samples_per_s=" + fmt("%.0f", st.seconds > 0 ? double(st.samples) / st.seconds : 0) +
        " mrays_per_s=" + fmt("%.3f", st.seconds > 0 ? double(st.rays) / st.seconds * 1e-6 : 0) +
        screen_->frameFields() + " cpu_s=" + fmt("%.3f", processCpuSeconds()) +
        " ui_thread_cpu_s=" + fmt("%.3f", threadCpuSeconds()) +
        (e.valid ? " mse=" + fmt("%.6g", e.metrics.mse) + " relmse=" +
                       fmt("%.6g", e.metrics.relMse) + " relae=" + fmt("%.6g", e.metrics.relAe) +
                       " efficiency=" + fmt("%.6g", e.curve.efficiency())
                 : std::string()) +
        ab_.statsFields(sideA()));
  }
  log("quit code=" + std::to_string(exitCode_));
  return exitCode_;
}

void ViewerApp::drawFrame(double now) {
  screen_->beginFrame();
  panel_.draw({.controls = *this,
               .feedback = feedback_,
               .screen = *screen_,
               .scene = scene_,
               .session = session_.get(),
               .restart = restart_,
               .orbit = orbit_,
               .image = a_,
               .view = view_,
               .paused = userPaused_,
               .restartMs = restartMs_,
               .previewBlock = previewBlock_,
               .loading = loading_,
               .loadingPath = loadingPath_,
               .reference = reference_,
               .target = target_,
               .ab = ab_,
               .a = sideA(),
               .presets = presets_,
               .snapshots = snapshots_,
               .dragging = input_.dragging()});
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
