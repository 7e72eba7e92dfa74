#include "session/render_session.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <chrono>

#include "core/rng.h"
#include "integrator/path_tracer.h"

namespace paprsek {
namespace {

using Clock = std::chrono::steady_clock;

int resolveThreads(int requested) {
  if (requested > 0) return requested;
  const unsigned hc = std::thread::hardware_concurrency();
  return hc ? int(hc) : 1;
}

}  // namespace

struct RenderSession::Epoch {
  uint64_t id = 0;
  RenderSettings settings;
  CameraDesc cameraDesc;
  Camera camera;
  Film film;
  // Scheduling, guarded by the session mutex.
  int nextPass = 0, nextTile = 0, passFirstSample = 0;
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

  PathTracer tracer;

  Epoch(uint64_t id_, const Scene& scene, const RenderSettings& s, const CameraDesc& c)
      : id(id_), settings(s), cameraDesc(c), camera(c), film(c.width, c.height), tracer(scene, s) {
    tileNextPass = std::make_unique<std::atomic<int>[]>(film.tileCount());
    for (int i = 0; i < film.tileCount(); ++i) tileNextPass[i] = 0;
  }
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
  std::lock_guard lock(mutex_);
  beginEpoch(settings, camera);
}

RenderSession::~RenderSession() { stop(); }

void RenderSession::beginEpoch(const RenderSettings& settings, const CameraDesc& camera) {
  CameraDesc c = camera;
  if (settings.width > 0) c.width = settings.width;
  if (settings.height > 0) c.height = settings.height;
  const uint64_t id = epochId_.load() + 1;
  auto ep = std::make_shared<Epoch>(id, *scene_, settings, c);
  ep->lastPassEnd = Clock::now();
  ep->setRunning(!paused_ && !workers_.empty(), Clock::now());
  epoch_ = std::move(ep);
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
  {
    std::lock_guard lock(mutex_);
    epoch_->setRunning(false, Clock::now());
    beginEpoch(settings, camera);
  }
  if (respawn) startLocked();
  wake_.notify_all();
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

SessionStats RenderSession::stats() const {
  std::lock_guard lock(mutex_);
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
  s.lastPassSeconds = ep.lastPassSeconds;
  s.finished = ep.finished;
  s.paused = paused_;
  return s;
}

FilmSnapshot RenderSession::snapshot(unsigned layers) const {
  std::shared_ptr<Epoch> ep;
  {
    std::lock_guard lock(mutex_);
    ep = epoch_;
  }
  return ep->film.snapshot(layers);
}

bool RenderSession::nextItem(std::unique_lock<std::mutex>& lock, Item& item,
                             std::shared_ptr<Epoch>& out) {
  for (;;) {
    if (quit_) return false;
    Epoch& ep = *epoch_;
    if (!paused_ && !ep.finished && !ep.retry.empty()) {
      // Work a stop() cancelled, before anything new and lowest pass first: a tile's passes
      // merge in order, so a later pass of that tile waits for the earlier one.
      const auto first =
          std::min_element(ep.retry.begin(), ep.retry.end(),
                           [](const Item& a, const Item& b) { return a.pass < b.pass; });
      item = *first;
      ep.retry.erase(first);
      ++ep.inFlight;
      out = epoch_;
      return true;
    }
    if (!paused_ && !ep.finished && !ep.stopIssuing) {
      const RenderSettings& s = ep.settings;
      if (ep.nextTile == 0) {
        // About to start a pass: is another one wanted?
        const bool sppDone = s.spp > 0 && ep.passFirstSample >= s.spp;
        const bool timeDone = s.timeLimit > 0 && ep.seconds(Clock::now()) >= s.timeLimit;
        if (sppDone || timeDone) ep.stopIssuing = true;
      }
      if (!ep.stopIssuing) {
        int spp = sppOfPass(ep.nextPass);
        if (s.spp > 0) spp = std::min(spp, s.spp - ep.passFirstSample);
        item = Item{ep.id, ep.nextPass, ep.nextTile, ep.passFirstSample, spp};
        if (ep.nextTile == 0) ep.mergedPerPass.push_back(0);  // a new pass begins
        if (++ep.nextTile == ep.film.tileCount()) {
          ep.nextTile = 0;
          ep.passFirstSample += spp;
          ++ep.nextPass;
        }
        ++ep.inFlight;
        out = epoch_;
        return true;
      }
      if (ep.inFlight == 0 && !ep.finished) {
        ep.finished = true;
        ep.setRunning(false, Clock::now());
        finished_.notify_all();
      }
    }
    wake_.wait(lock);
  }
}

void RenderSession::workerLoop(int) {
  // Flush denormals to zero in this thread (Embree's recommendation, and our shading's).
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);

  TileBuffer buf;
  std::unique_lock lock(mutex_);
  for (;;) {
    Item item;
    std::shared_ptr<Epoch> ep;
    if (!nextItem(lock, item, ep)) return;
    lock.unlock();

    const TileRect rect = ep->film.tile(item.tile);
    buf.reset(rect);
    const PathTracer& tracer = ep->tracer;
    const Camera& cam = ep->camera;
    const uint64_t seed = ep->settings.seed;
    uint64_t rays = 0, capped = 0, invalid = 0, samples = 0;
    bool stale = false;
    for (int y = rect.y0; y < rect.y1 && !stale; ++y) {
      for (int x = rect.x0; x < rect.x1; ++x) {
        PixelAccum& acc = buf.at(x, y);
        const uint32_t pixelIndex = uint32_t(y) * uint32_t(cam.width()) + uint32_t(x);
        for (int s = item.firstSample; s < item.firstSample + item.spp; ++s) {
          Pcg32 rng = makeSampleRng(pixelIndex, uint32_t(s), seed);
          const vec2 j = rng.next2D();
          const PathSample ps = tracer.Li(cam.generateRay(float(x) + j.x, float(y) + j.y), rng);
          rays += ps.rays;
          capped += ps.capped;
          if (acc.add(ps))
            ++samples;
          else
            ++invalid;
        }
      }
      stale = epochId_.load(std::memory_order_relaxed) != item.epoch || quit_;
    }

    bool merged = false;
    if (!stale) {
      // Passes of one tile merge in order (only matters when tiles < threads).
      while (ep->tileNextPass[item.tile].load() != item.pass) {
        if (epochId_.load() != item.epoch || quit_) break;
        std::this_thread::yield();
      }
      merged = ep->film.merge(item.tile, buf, [&] {
        return epochId_.load() == item.epoch && ep->tileNextPass[item.tile].load() == item.pass;
      });
    }

    lock.lock();
    --ep->inFlight;
    if (!merged && quit_ && ep == epoch_) ep->retry.push_back(item);  // stopped, not restarted
    if (merged) {
      ep->tileNextPass[item.tile].fetch_add(1);
      ep->samples += samples;
      ep->rays += rays;
      ep->capped += capped;
      ep->invalid += invalid;
      if (++ep->mergedPerPass[item.pass] == ep->film.tileCount()) {
        ep->completedSpp += item.spp;
        const auto now = Clock::now();
        ep->lastPassSeconds = std::chrono::duration<double>(now - ep->lastPassEnd).count();
        ep->lastPassEnd = now;
        const bool sppDone = ep->settings.spp > 0 && ep->completedSpp >= ep->settings.spp;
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
