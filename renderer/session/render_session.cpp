#include "session/render_session.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <time.h>

#include <algorithm>
#include <chrono>

#ifdef __linux__
#include <cerrno>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include "core/rng.h"
#include "integrator/path_tracer.h"
#include "session/tile_render.h"

namespace paprsek {
namespace {

using Clock = std::chrono::steady_clock;

int resolveThreads(int requested) {
  if (requested > 0) return requested;
  const unsigned hc = std::thread::hardware_concurrency();
  return hc ? int(hc) : 1;
}

// CPU time of the calling thread, in nanoseconds.
uint64_t threadCpuNanos() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return uint64_t(t.tv_sec) * 1000000000ull + uint64_t(t.tv_nsec);
}

}  // namespace

struct RenderSession::Epoch {
  uint64_t id = 0;
  RenderSettings settings;
  CameraDesc cameraDesc;
  Camera camera;
  std::shared_ptr<Film> film;  // shared with the next epoch when the resolution is the same
  // Scheduling, guarded by the session mutex.
  int nextPass = 0, nextTile = 0;
  int passFirstSample;  // sample index of the next pass's first sample
  bool stopIssuing = false;
  int inFlight = 0;
  std::vector<RenderSession::Item> retry;  // dropped by stop(): issued again first on start()
  std::vector<int> mergedPerPass;
  int completedSpp = 0;
  double lastPassSeconds = 0.0;
  Clock::time_point lastPassEnd;
  // Time: accumulated active seconds plus the running interval.
  double activeSeconds = 0.0;
  Clock::time_point runningSince;
  bool running = false;
  bool finished = false;
  // Per tile: the next pass allowed to merge (keeps a tile's sums in sample order).
  std::unique_ptr<std::atomic<int>[]> tileNextPass;
  std::atomic<uint64_t> samples{0}, rays{0}, invalid{0}, capped{0};
  std::atomic<uint64_t> cpuNanos{0};  // workers' CPU time on this epoch's tiles
  // Preview (optional): one sample per previewBlock^2 pixels, issued before pass 0.
  int previewBlock = 0;
  std::shared_ptr<Film> preview;
  int previewNextTile = 0, previewMerged = 0;
  PathTracer tracer;  // built once per epoch (its light-selection distributions)
  Sampler sampler;
  // Learned survival: the learner, and the iterations rebuilt (guarded by the session mutex).
  std::unique_ptr<learning::RrsLearner> learner;
  std::unique_ptr<learning::GuideLearner> guide;  // `--guiding`
  // The guide share image of the current iteration, if asked for (guarded by the session mutex).
  std::shared_ptr<const std::vector<float>> guideShare;
  bool learns() const { return learner || guide; }
  int learnedIterations = 0;
  bool rebuilding = false;

  // Reuses `reuse` (the previous epoch's film) when it has the right size.
  Epoch(const Scene& scene, const RenderSettings& s, const CameraDesc& c,
        std::shared_ptr<Film> reuse, unsigned layers)
      : settings(s),
        cameraDesc(c),
        camera(c),
        film(std::move(reuse)),
        passFirstSample(s.firstSample),
        tracer(scene, s),
        sampler(Sampler::forSettings(s, c.width, c.height)) {
    if (!film || film->width() != c.width || film->height() != c.height)
      film = std::make_shared<Film>(c.width, c.height, 32, layers);
    film->enableLayers(layers);
    tileNextPass = std::make_unique<std::atomic<int>[]>(film->tileCount());
    for (int i = 0; i < film->tileCount(); ++i) tileNextPass[i] = 0;
    if (isLearned(s.survival))
      learner = std::make_unique<learning::RrsLearner>(s.survival, scene.boundsMin(),
                                                       scene.boundsMax(), c.width, c.height,
                                                       film->tileCount());
    if (s.guiding != Guiding::Off)
      guide = std::make_unique<learning::GuideLearner>(
          scene.boundsMin(), scene.boundsMax(), film->tileCount(), 1.f - s.guideProbability,
          s.guideMix == GuideMix::Learned);
  }
  // The learning iteration that sample `done` (counted from the first) belongs to.
  static int iterationOf(int done) {
    int k = 0;
    while (learning::rrsIterationEnd(done) > (2 << k) - 1) ++k;
    return k;
  }
  void setPreview(int block, unsigned layers, std::shared_ptr<Film> reuse = nullptr) {
    previewBlock = block > 1 ? block : 0;
    preview.reset();
    if (!previewBlock) return;
    const int w = (film->width() + previewBlock - 1) / previewBlock;
    const int h = (film->height() + previewBlock - 1) / previewBlock;
    preview = reuse && reuse->width() == w && reuse->height() == h
                  ? std::move(reuse)
                  : std::make_shared<Film>(w, h, 32, layers);
    preview->enableLayers(layers);
  }
  bool issuedNothing() const { return nextPass == 0 && nextTile == 0 && previewNextTile == 0; }
  bool previewReady() const { return preview && previewMerged == preview->tileCount(); }
  double seconds(Clock::time_point now) const {
    return activeSeconds +
           (running ? std::chrono::duration<double>(now - runningSince).count() : 0.0);
  }
  void setRunning(bool r, Clock::time_point now) {
    if (r == running) return;
    if (running) activeSeconds += std::chrono::duration<double>(now - runningSince).count();
    running = r;
    runningSince = now;
  }
};

RenderSession::RenderSession(std::shared_ptr<const Scene> scene, const RenderSettings& settings,
                             const CameraDesc& camera)
    : scene_(std::move(scene)) {
  std::shared_ptr<Epoch> ep = makeEpoch(settings, camera, 0, nullptr);
  std::lock_guard lock(mutex_);
  installEpoch(ep);
}

RenderSession::~RenderSession() { stop(); }

// A new epoch reuses the previous one's films (a generation bump clears them lazily, see
// film.h); allocating a new one, when the resolution changed, happens outside the lock so that
// the workers and stats() never wait for it (a fresh 512 x 512 film is 46 MB of page faults).
std::shared_ptr<RenderSession::Epoch> RenderSession::makeEpoch(const RenderSettings& settings,
                                                               const CameraDesc& camera,
                                                               int previewBlock,
                                                               const Epoch* previous) const {
  CameraDesc c = camera;
  if (settings.width > 0) c.width = settings.width;
  if (settings.height > 0) c.height = settings.height;
  const unsigned layers = filmLayers_.load();
  auto ep = std::make_shared<Epoch>(*scene_, settings, c, previous ? previous->film : nullptr,
                                    layers);
  ep->setPreview(previewBlock, layers, previous ? previous->preview : nullptr);
  return ep;
}

void RenderSession::installEpoch(std::shared_ptr<Epoch>& ep) {
  const uint64_t id = epochId_.load() + 1;
  ep->id = id;
  ep->film->beginGeneration(id);
  if (ep->preview) ep->preview->beginGeneration(id);
  ep->lastPassEnd = Clock::now();
  ep->setRunning(!paused_ && !workers_.empty(), Clock::now());
  std::swap(epoch_, ep);
  epochId_.store(id);
}

// Lifecycle calls (start, stop, restart) hold control_ throughout, so that calls from
// different threads cannot interleave (e.g. a start() reviving workers a stop() is joining);
// lock order: control_, then mutex_.
void RenderSession::start() {
  std::lock_guard control(control_);
  startLocked();
}

void RenderSession::startLocked() {
  std::lock_guard lock(mutex_);
  if (!workers_.empty()) return;
  quit_ = false;
  const int n = resolveThreads(epoch_->settings.threads);
  epoch_->setRunning(!paused_ && !epoch_->finished, Clock::now());
  for (int i = 0; i < n; ++i) workers_.emplace_back([this, i] { workerLoop(i); });
}

void RenderSession::stop() {
  std::lock_guard control(control_);
  stopLocked();
}

void RenderSession::stopLocked() {
  std::vector<std::thread> threads;
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
    if (epoch_) epoch_->setRunning(false, Clock::now());
    threads.swap(workers_);  // workers_ only changes under mutex_
  }
  wake_.notify_all();
  finished_.notify_all();
  for (std::thread& t : threads) t.join();
}

int RenderSession::threadCount() const {
  std::lock_guard lock(mutex_);
  return int(workers_.size());
}

void RenderSession::wait() {
  std::unique_lock lock(mutex_);
  finished_.wait(lock, [&] { return quit_ || workers_.empty() || epoch_->finished; });
}

void RenderSession::setPaused(bool paused) {
  {
    std::lock_guard lock(mutex_);
    paused_ = paused;
    epoch_->setRunning(!paused && !workers_.empty() && !epoch_->finished, Clock::now());
  }
  wake_.notify_all();
}

void RenderSession::restart(const RenderSettings& settings, const CameraDesc& camera) {
  std::lock_guard control(control_);
  const bool respawn = [&] {
    std::lock_guard lock(mutex_);
    return !workers_.empty() && resolveThreads(settings.threads) != int(workers_.size());
  }();
  if (respawn) stopLocked();
  int block;
  std::shared_ptr<Epoch> previous;
  {
    std::lock_guard lock(mutex_);
    block = previewBlock_;
    previous = epoch_;
  }
  std::shared_ptr<Epoch> ep = makeEpoch(settings, camera, block, previous.get());
  previous.reset();
  {
    std::lock_guard lock(mutex_);
    epoch_->setRunning(false, Clock::now());
    installEpoch(ep);  // `ep` now holds the old epoch: freed below, outside the lock
  }
  ep.reset();
  if (respawn) startLocked();
  wake_.notify_all();
}

void RenderSession::setPreview(int block) {
  std::lock_guard lock(mutex_);
  previewBlock_ = block > 1 ? block : 0;
  if (!epoch_->issuedNothing()) return;
  epoch_->setPreview(previewBlock_, filmLayers_.load());
  if (epoch_->preview) epoch_->preview->beginGeneration(epoch_->id);
}

bool RenderSession::continueTo(int targetSpp) {
  {
    std::lock_guard lock(mutex_);
    Epoch& ep = *epoch_;
    if (!ep.finished || ep.completedSpp >= targetSpp) return false;
    const RenderSettings& s = ep.settings;
    if (s.spp > 0 && ep.completedSpp < s.spp) return false;  // stopped by time, not by spp
    if (s.timeLimit > 0 && ep.seconds(Clock::now()) >= s.timeLimit) return false;
    ep.settings.spp = targetSpp;
    ep.finished = false;
    ep.stopIssuing = false;
    ep.setRunning(!paused_ && !workers_.empty(), Clock::now());
  }
  wake_.notify_all();
  return true;
}

void RenderSession::setProgressCallback(ProgressCallback cb) {
  std::lock_guard lock(mutex_);
  progress_ = std::move(cb);
}

RenderSettings RenderSession::settings() const {
  std::lock_guard lock(mutex_);
  return epoch_->settings;
}

CameraDesc RenderSession::camera() const {
  std::lock_guard lock(mutex_);
  return epoch_->cameraDesc;
}

bool RenderSession::guideDistributions(int x, int y, int w, int h, std::vector<float>& guidePdf,
                                       std::vector<float>& bsdfPdf) const {
  std::shared_ptr<Epoch> ep;
  {
    std::lock_guard lock(mutex_);
    ep = epoch_;
  }
  guidePdf.clear();
  bsdfPdf.clear();
  if (!ep->guide || x < 0 || y < 0 || x >= ep->camera.width() || y >= ep->camera.height())
    return false;
  const std::shared_ptr<const learning::GuideState> guide = ep->guide->state();
  return ep->tracer.firstVertexDistributions(
      ep->camera.generateRay(float(x) + 0.5f, float(y) + 0.5f), *guide, w, h, guidePdf, bsdfPdf);
}

std::shared_ptr<const learning::GuideState> RenderSession::guideState() const {
  std::lock_guard lock(mutex_);
  return epoch_->guide ? epoch_->guide->state() : nullptr;
}

std::shared_ptr<const std::vector<float>> RenderSession::guideShareImage() const {
  std::lock_guard lock(mutex_);
  return epoch_->guideShare;
}

std::shared_ptr<const learning::RrsState> RenderSession::learnedState() const {
  std::lock_guard lock(mutex_);
  return epoch_->learner ? epoch_->learner->state() : nullptr;
}

std::vector<LearnedPath::Decision> RenderSession::learnedDecisions(int x, int y) const {
  std::shared_ptr<Epoch> ep;
  int spp;
  {
    std::lock_guard lock(mutex_);
    ep = epoch_;
    spp = ep->completedSpp;
  }
  std::vector<LearnedPath::Decision> out;
  if (!ep->learner || spp < 1 || x < 0 || y < 0 || x >= ep->camera.width() ||
      y >= ep->camera.height())
    return out;
  const std::shared_ptr<const learning::RrsState> state = ep->learner->state();
  PathSampler smp = ep->sampler.start(uint32_t(x), uint32_t(y),
                                      uint32_t(ep->settings.firstSample + spp - 1));
  const vec2 j = smp.get2D(dims::kCamera);
  LearnedPath lp;
  lp.state = state.get();
  lp.pixelEstimate = state->pixel(x, y);
  lp.decisions = &out;
  (void)ep->tracer.LiLearned(ep->camera.generateRay(float(x) + j.x, float(y) + j.y), smp, lp);
  return out;
}

SessionStats RenderSession::stats() const {
  std::lock_guard lock(mutex_);
  return statsLocked();
}

SessionStats RenderSession::statsLocked() const {
  const Epoch& ep = *epoch_;
  SessionStats s;
  s.epoch = ep.id;
  s.spp = ep.completedSpp;
  s.targetSpp = ep.settings.spp;
  s.samples = ep.samples.load();
  s.rays = ep.rays.load();
  s.invalidSamples = ep.invalid.load();
  s.cappedPaths = ep.capped.load();
  s.seconds = ep.seconds(Clock::now());
  s.cpuSeconds = 1e-9 * double(ep.cpuNanos.load());
  s.threads = resolveThreads(ep.settings.threads);
  s.lastPassSeconds = ep.lastPassSeconds;
  s.finished = ep.finished;
  s.paused = paused_;
  s.previewReady = ep.previewReady();
  s.previewBlock = ep.previewBlock;
  s.learnedIterations = ep.learnedIterations;
  if (ep.learner) {
    const std::shared_ptr<const learning::RrsState> st = ep.learner->state();
    s.learnedNodes = st->tree.nodeCount();
    s.learnedBytes = st->bytes();
  }
  if (ep.guide) {
    const std::shared_ptr<const learning::GuideState> st = ep.guide->state();
    s.guideNodes = st->tree.nodeCount();
    s.guideBytes = st->bytes();
  }
  return s;
}

void RenderSession::enableLayers(unsigned layers) {
  // control_ keeps restart() from making an epoch meanwhile with the old layer set.
  std::lock_guard control(control_);
  const unsigned before = filmLayers_.fetch_or(layers & kOptionalLayers);
  std::shared_ptr<Film> film, preview;
  {
    std::lock_guard lock(mutex_);
    film = epoch_->film;
    preview = epoch_->preview;
  }
  try {
    film->enableLayers(layers);
    if (preview) preview->enableLayers(layers);
  } catch (const std::bad_alloc&) {
    filmLayers_.store(before);
    throw;
  }
}

FilmSnapshot RenderSession::snapshotRows(unsigned layers, int y0, int y1) const {
  std::shared_ptr<Epoch> ep;
  {
    std::lock_guard lock(mutex_);
    ep = epoch_;
  }
  return ep->film->snapshot(layers, ep->id, y0, y1);
}

FilmSnapshot RenderSession::snapshot(unsigned layers) const {
  std::shared_ptr<Epoch> ep;
  {
    std::lock_guard lock(mutex_);
    ep = epoch_;
  }
  return ep->film->snapshot(layers, ep->id);
}

SessionCapture RenderSession::capture(CaptureSource source, unsigned layers) const {
  SessionCapture c;
  capture(source, layers, c);
  return c;
}

void RenderSession::capture(CaptureSource source, unsigned layers, SessionCapture& c) const {
  std::shared_ptr<Epoch> ep;
  bool previewReady = false;
  {
    std::lock_guard lock(mutex_);
    ep = epoch_;
    c.stats = statsLocked();
    c.settings = ep->settings;
    c.camera = ep->cameraDesc;
    previewReady = ep->previewReady();
    c.learned = ep->learner ? ep->learner->state() : nullptr;
    c.guideShare = ep->guideShare;
  }
  // The copy happens outside the session lock (tile by tile, under the tile locks).
  if (source == CaptureSource::Film)
    ep->film->snapshotInto(c.image, layers, ep->id);
  else if (previewReady)
    ep->preview->snapshotInto(c.image, layers, ep->id);
  else
    c.image = FilmSnapshot{};
}

bool RenderSession::nextItem(std::unique_lock<std::mutex>& lock, Item& item,
                             std::shared_ptr<Epoch>& out) {
  for (;;) {
    if (quit_) return false;
    Epoch& ep = *epoch_;
    if (!paused_ && !ep.finished && !ep.retry.empty()) {
      // Work a stop() cancelled, before anything new and lowest pass first (preview tiles are
      // pass -1): a tile's passes merge in order, so a later pass waits for the earlier one.
      const auto first =
          std::min_element(ep.retry.begin(), ep.retry.end(),
                           [](const Item& a, const Item& b) { return a.pass < b.pass; });
      item = *first;
      ep.retry.erase(first);
      ++ep.inFlight;
      out = epoch_;
      return true;
    }
    if (!paused_ && !ep.finished && !ep.stopIssuing && ep.preview &&
        ep.previewNextTile < ep.preview->tileCount()) {
      item = Item{ep.id, -1, ep.previewNextTile++, 0, 1};
      ++ep.inFlight;
      out = epoch_;
      return true;
    }
    if (!paused_ && !ep.finished && !ep.stopIssuing) {
      const RenderSettings& s = ep.settings;
      const int issued = ep.passFirstSample - s.firstSample;  // samples per pixel so far
      if (ep.nextTile == 0) {
        // About to start a pass: is another one wanted?
        const bool sppDone = s.spp > 0 && issued >= s.spp;
        const bool timeDone = s.timeLimit > 0 && ep.seconds(Clock::now()) >= s.timeLimit;
        if (sppDone || timeDone) ep.stopIssuing = true;
      }
      // A learned survival's next iteration waits for the cache of the last.
      const bool waitForCache = ep.learns() && ep.nextTile == 0 &&
                                Epoch::iterationOf(issued) > ep.learnedIterations;
      if (!ep.stopIssuing && !waitForCache) {
        int spp = sppOfPass(ep.nextPass);
        if (s.spp > 0) spp = std::min(spp, s.spp - issued);
        if (ep.learns()) spp = std::min(spp, learning::rrsIterationEnd(issued) - issued);
        item = Item{ep.id, ep.nextPass, ep.nextTile, ep.passFirstSample, spp};
        if (ep.nextTile == 0) ep.mergedPerPass.push_back(0);  // a new pass begins
        if (++ep.nextTile == ep.film->tileCount()) {
          ep.nextTile = 0;
          ep.passFirstSample += spp;
          ++ep.nextPass;
        }
        ++ep.inFlight;
        out = epoch_;
        return true;
      }
      if (ep.stopIssuing && ep.inFlight == 0 && ep.retry.empty() && !ep.finished) {
        ep.finished = true;
        ep.setRunning(false, Clock::now());
        finished_.notify_all();
      }
    }
    wake_.wait(lock);
  }
}

// A preview pixel (px, py) is one path through the centre of the full-resolution block
// [px*k, px*k+k) x [py*k, py*k+k) (clamped to the image), traced with the full camera; its
// generators use their own seed so they never repeat a full-resolution sample's.
bool RenderSession::renderPreviewTile(Epoch& ep, const Item& item, TileBuffer& buf) {
  Film& film = *ep.preview;
  const TileRect rect = film.tile(item.tile);
  buf.reset(rect);
  const PathTracer& tracer = ep.tracer;
  const Camera& cam = ep.camera;
  const int k = ep.previewBlock;
  const uint64_t seed = mix64(ep.settings.seed ^ 0x5052455649455721ull);  // "PREVIEW!"
  for (int y = rect.y0; y < rect.y1; ++y) {
    for (int x = rect.x0; x < rect.x1; ++x) {
      const float cx = 0.5f * float(x * k + std::min((x + 1) * k, cam.width()));
      const float cy = 0.5f * float(y * k + std::min((y + 1) * k, cam.height()));
      Pcg32 rng = makeSampleRng(uint32_t(y) * uint32_t(film.width()) + uint32_t(x), 0, seed);
      buf.at(x, y).add(tracer.Li(cam.generateRay(cx, cy), rng));
    }
    if (epochId_.load(std::memory_order_relaxed) != item.epoch || quit_) return false;
  }
  return film.merge(item.tile, buf, item.epoch, [] { return true; });
}

void RenderSession::workerLoop(int) {
  // Flush denormals to zero in this thread (Embree's recommendation, and our shading's).
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#ifdef __linux__
  // Linux's nice is per thread: this lowers the worker only, not the process. The worker
  // started at its creator's nice value.
  if (const int steps = workerNice_.load(); steps > 0) {
    const id_t tid = id_t(syscall(SYS_gettid));
    errno = 0;
    const int current = getpriority(PRIO_PROCESS, tid);
    if (errno == 0) (void)setpriority(PRIO_PROCESS, tid, std::min(current + steps, 19));
  }
#endif

  TileBuffer buf;
  learning::RrsTraining training;
  std::vector<learning::GuideRecord> guideTraining;
  std::unique_lock lock(mutex_);
  for (;;) {
    Item item;
    std::shared_ptr<Epoch> ep;
    if (!nextItem(lock, item, ep)) return;
    lock.unlock();
    const uint64_t cpu0 = threadCpuNanos();
    if (item.pass < 0) {
      const bool merged = renderPreviewTile(*ep, item, buf);
      ep->cpuNanos += threadCpuNanos() - cpu0;
      lock.lock();
      --ep->inFlight;
      if (!merged && quit_ && ep == epoch_) ep->retry.push_back(item);  // stopped, not restarted
      if (merged && ++ep->previewMerged == ep->preview->tileCount() && progress_ && ep == epoch_) {
        ProgressCallback cb = progress_;
        lock.unlock();
        cb(stats());
        lock.lock();
      }
      continue;
    }

    const TileRect rect = ep->film->tile(item.tile);
    buf.reset(rect);
    TileCounts counts;
    // The iteration's cache cannot change while its tiles render (nextItem's barrier).
    const std::shared_ptr<const learning::RrsState> learned =
        ep->learner ? ep->learner->state() : nullptr;
    const std::shared_ptr<const learning::GuideState> guide =
        ep->guide ? ep->guide->state() : nullptr;
    guideTraining.clear();
    training.clear();
    const bool stale = !renderTile(
        ep->tracer, ep->camera, item.firstSample, item.spp, ep->sampler, buf, counts,
        [&] { return epochId_.load(std::memory_order_relaxed) != item.epoch || quit_; },
        TileLearning{learned.get(), ep->learner ? &training : nullptr, guide.get(),
                     ep->guide ? &guideTraining : nullptr});

    bool merged = false;
    if (!stale) {
      // Passes of one tile merge in order (only matters when tiles < threads).
      while (ep->tileNextPass[item.tile].load() != item.pass) {
        if (epochId_.load() != item.epoch || quit_) break;
        std::this_thread::yield();
      }
      merged = ep->film->merge(item.tile, buf, item.epoch, [&] {
        return epochId_.load() == item.epoch && ep->tileNextPass[item.tile].load() == item.pass;
      });
      // Still before the tile's next pass may merge: its training arrives in pass order.
      if (merged && ep->learner) ep->learner->absorb(item.tile, training);
      if (merged && ep->guide) ep->guide->absorb(item.tile, guideTraining);
    }
    ep->cpuNanos += threadCpuNanos() - cpu0;

    lock.lock();
    --ep->inFlight;
    if (!merged && quit_ && ep == epoch_) ep->retry.push_back(item);  // stopped, not restarted
    if (merged) {
      ep->tileNextPass[item.tile].fetch_add(1);
      ep->samples += counts.samples;
      ep->rays += counts.rays;
      ep->capped += counts.capped;
      ep->invalid += counts.invalid;
      if (++ep->mergedPerPass[item.pass] == ep->film->tileCount()) {
        ep->completedSpp += item.spp;
        const auto now = Clock::now();
        ep->lastPassSeconds = std::chrono::duration<double>(now - ep->lastPassEnd).count();
        ep->lastPassEnd = now;
        const bool sppDone = ep->settings.spp > 0 && ep->completedSpp >= ep->settings.spp;
        if (ep->learns() &&
            ep->completedSpp == learning::rrsIterationEnd(ep->completedSpp - 1)) {
          // The last pass of a learning iteration: every tile of it has merged (a tile's
          // passes merge in order, so passes complete in order). Rebuild the cache outside
          // the lock; the next iteration's passes wait for it.
          ep->rebuilding = true;
          const int spp = ep->completedSpp;
          lock.unlock();
          const FilmSnapshot film = ep->film->snapshot(0, ep->id);
          std::function<void(learning::RrsState&)> finish;
          if (factorImage_.load())
            finish = [&](learning::RrsState& st) {
              const Camera& cam = ep->camera;
              st.firstHitFactor.resize(size_t(cam.width()) * cam.height());
              for (int y = 0; y < cam.height(); ++y)
                for (int x = 0; x < cam.width(); ++x)
                  st.firstHitFactor[size_t(y) * cam.width() + x] = ep->tracer.firstVertexFactor(
                      cam.generateRay(float(x) + 0.5f, float(y) + 0.5f), st, st.pixel(x, y));
            };
          if (ep->learner) ep->learner->rebuild(film.mean, spp, finish);
          std::shared_ptr<const std::vector<float>> share;
          if (ep->guide) {
            ep->guide->rebuild();
            if (shareImage_.load()) {
              const std::shared_ptr<const learning::GuideState> st = ep->guide->state();
              const Camera& cam = ep->camera;
              auto img = std::make_shared<std::vector<float>>(size_t(cam.width()) * cam.height());
              for (int y = 0; y < cam.height(); ++y)
                for (int x = 0; x < cam.width(); ++x)
                  (*img)[size_t(y) * cam.width() + x] = ep->tracer.firstVertexGuideShare(
                      cam.generateRay(float(x) + 0.5f, float(y) + 0.5f), *st);
              share = std::move(img);
            }
          }
          lock.lock();
          ep->guideShare = std::move(share);  // none unless asked: never an older guide's
          ep->rebuilding = false;
          ++ep->learnedIterations;
          wake_.notify_all();
        }
        if (sppDone || (ep->stopIssuing && ep->inFlight == 0 && ep->retry.empty())) {
          ep->finished = true;
          ep->setRunning(false, now);
          finished_.notify_all();
        }
        if (progress_ && ep == epoch_) {
          ProgressCallback cb = progress_;
          lock.unlock();
          cb(stats());
          lock.lock();
        }
      }
    }
    if (ep->stopIssuing && ep->inFlight == 0 && ep->retry.empty() && !ep->finished &&
        ep == epoch_) {
      ep->finished = true;
      ep->setRunning(false, Clock::now());
      finished_.notify_all();
    }
  }
}

}  // namespace paprsek
