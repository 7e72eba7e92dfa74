// RenderSession: renders a scene progressively on worker threads. The API the viewer and the
// command line share: start, stop, wait, pause, restart with new settings or camera, statistics
// and a consistent snapshot of the film at any moment.
//
// Work is a sequence of passes; pass p adds sppOfPass(p) samples (1, 1, 2, 2, 4, 4, 4, ...) to
// every pixel, tile by tile. A tile's passes merge in order and every sample draws from its own
// generator (pixel, sample index, seed), so the film at a given spp is bit-identical whatever
// the thread count. A restart bumps the epoch: in-flight tiles of the old epoch are dropped at
// merge time, the film is cleared, and the next pass starts at once.
//
// Under a learned survival (`--survival adrrs|ears`, learning/rrs_cache.h) or guiding
// (`--guiding`, learning/guide_cache.h) the passes also
// stop at the learning iterations' ends (1, 3, 7, 15, ... samples after the first): the next
// iteration's passes wait until every tile of the last one has merged and the cache is
// rebuilt from them, so the film is still the same whatever the thread count.
//
// Preview (off by default; the viewer turns it on): every epoch first renders one sample per
// block x block pixels into a separate low-resolution film, so a new camera shows an image
// after about 1/block^2 of a pass. The preview film never touches the full-resolution film,
// which stays bit-identical to a render without preview.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "film/film.h"
#include "integrator/path_tracer.h"
#include "learning/rrs_cache.h"
#include "core/settings.h"
#include "scene/scene.h"

namespace paprsek {

struct SessionStats {
  uint64_t epoch = 0;
  int spp = 0;                  ///< samples per pixel of every completed pass
  int targetSpp = 0;            ///< 0: unbounded
  uint64_t samples = 0;         ///< camera samples merged into the film (this epoch)
  uint64_t rays = 0;            ///< rays traced for them (primary, bounce and shadow)
  uint64_t invalidSamples = 0;  ///< NaN/Inf samples dropped
  uint64_t cappedPaths = 0;     ///< paths of an unbiased strategy stopped by the depth cap
  double seconds = 0.0;         ///< rendering time of this epoch (pauses excluded)
  /// CPU time the workers spent on this epoch's tiles, summed over the threads (thread CPU
  /// clocks). Unlike `seconds` it includes the tiles still in flight when setPaused(true) stops
  /// the clock (they finish, and merge, after the pause), and it excludes the time the workers'
  /// cores ran anything else: what an equal-time comparison of two sessions must balance.
  double cpuSeconds = 0.0;
  int threads = 0;  ///< worker threads this epoch's settings ask for
  double lastPassSeconds = 0.0;
  bool finished = false;  ///< target spp or time reached
  bool paused = false;
  bool previewReady = false;  ///< the preview film of this epoch is complete
  /// Learned survival (`adrrs`, `ears`): the learning iterations completed (0: none yet), and
  /// the size of the cache they built (nodes of its tree, bytes).
  int learnedIterations = 0;
  uint64_t learnedNodes = 0, learnedBytes = 0;
  /// `--guiding`: the guide's spatial nodes and bytes (the iterations are the same).
  uint64_t guideNodes = 0, guideBytes = 0;
  int previewBlock = 0;       ///< this epoch's preview block size (0: no preview)
};

/// Which film capture() copies.
enum class CaptureSource { Film, Preview };

/// One epoch seen consistently: its statistics, settings and camera, and a copy of its film
/// (or of its preview film, empty until the preview is complete). Pixels of the film copy may
/// hold more samples than stats.spp (a pass in progress), never fewer.
struct SessionCapture {
  SessionStats stats;
  RenderSettings settings;
  CameraDesc camera;  ///< the resolved camera (settings' resolution applied)
  FilmSnapshot image;
  /// A learned survival's cache as the capture was taken (null under the other strategies).
  std::shared_ptr<const learning::RrsState> learned;
  /// Under `--guiding`, if asked (RenderSession::setGuideShareImage): the guide's share image
  /// of the current iteration (RenderSession::guideShareImage); else null.
  std::shared_ptr<const std::vector<float>> guideShare;
};

class RenderSession {
 public:
  using ProgressCallback = std::function<void(const SessionStats&)>;

  /// `camera` overrides the scene's camera (local coordinates); its resolution is replaced
  /// by settings.width/height when those are non-zero.
  RenderSession(std::shared_ptr<const Scene> scene, const RenderSettings& settings,
                const CameraDesc& camera);
  ~RenderSession();
  RenderSession(const RenderSession&) = delete;
  RenderSession& operator=(const RenderSession&) = delete;

  /// Lifecycle: start, stop and restart may be called from any thread (not from the progress
  /// callback); the other calls too, at any time.
  void start();  ///< spawns the workers (resuming the accumulation after a stop); returns at once
  void stop();   ///< cancels in-flight tiles (start() renders them again) and joins the workers
  void wait();   ///< blocks until the target is reached or stop() is called
  void setPaused(bool paused);
  /// New settings and/or camera: clears the film and restarts accumulation.
  void restart(const RenderSettings& settings, const CameraDesc& camera);
  /// Raises the spp target of a finished accumulation and resumes it without clearing the
  /// film: the samples added are exactly those a render with the higher target would have
  /// drawn, and the time between finishing and continuing is not counted. Returns false (and
  /// does nothing) unless the epoch finished by reaching its spp target before the time limit.
  bool continueTo(int targetSpp);
  /// Called from a worker after every completed pass (keep it short).
  void setProgressCallback(ProgressCallback cb);

  /// Preview block size for the epochs that follow (and the current one, if it has issued no
  /// work yet); 0 or 1 turns the preview off.
  void setPreview(int block);

  /// Adds optional film layers (kLayerParts, kLayerAovs) to the current film and to every
  /// later one; they start empty (the image keeps its samples, see Film::enableLayers). A
  /// session holds none unless asked: they cost 104 and 28 bytes per pixel. Throws
  /// std::bad_alloc (the film is unchanged then).
  void enableLayers(unsigned layers);
  unsigned filmLayers() const { return filmLayers_.load(); }

  /// Workers started from now on run `steps` nice levels below the thread that starts them
  /// (0: at its priority; capped at 19). An interactive client keeps its own thread
  /// responsive this way: the workers take every cycle it leaves idle and yield the ones it
  /// needs. Linux only (elsewhere ignored).
  void setWorkerNice(int nice) { workerNice_.store(nice); }

  SessionStats stats() const;
  FilmSnapshot snapshot(unsigned layers = kLayerAll) const;
  /// Rows [y0, y1) of the current film: for writing a large film out band by band.
  FilmSnapshot snapshotRows(unsigned layers, int y0, int y1) const;
  SessionCapture capture(CaptureSource source, unsigned layers = kLayerAll) const;
  /// The same into `out`, reusing the memory of its image (see Film::snapshotInto).
  void capture(CaptureSource source, unsigned layers, SessionCapture& out) const;
  RenderSettings settings() const;
  CameraDesc camera() const;
  /// Under a learned survival, the cache the current iteration renders with; else null.
  std::shared_ptr<const learning::RrsState> learnedState() const;
  /// Under `--guiding`, the guide the current iteration samples with; else null.
  std::shared_ptr<const learning::GuideState> guideState() const;
  /// Under `--guiding`: the guide's and the BSDF's densities at the first vertex through the
  /// centre of pixel (x, y) (PathTracer::firstVertexDistributions); false where there is none.
  bool guideDistributions(int x, int y, int w, int h, std::vector<float>& guidePdf,
                          std::vector<float>& bsdfPdf) const;
  /// Whether each iteration's cache also holds the first-hit factor image
  /// (RrsState::firstHitFactor: one ray per pixel, traced while the next iteration waits).
  /// Off unless asked (the viewer's view of the factor); from the next iteration on.
  void setLearnedFactorImage(bool on) { factorImage_.store(on); }
  /// Whether each learning iteration under `--guiding` also makes the guide's share image:
  /// per pixel (row-major, the film's size), the guide's share of the directions at the first
  /// vertex through the pixel's centre (PathTracer::firstVertexGuideShare, NaN where there is
  /// none), with the guide the iteration samples with; one ray per pixel, traced while the
  /// next iteration waits. Off unless asked (the viewer's guide-share view); from the next
  /// iteration on.
  void setGuideShareImage(bool on) { shareImage_.store(on); }
  /// The current iteration's guide share image, if it was asked for; else null.
  std::shared_ptr<const std::vector<float>> guideShareImage() const;
  /// The decisions (vertex, factor, continuations) along the first branch of one path of
  /// pixel (x, y) under a learned survival: the last sample the film holds, traced again with
  /// the current cache (which rendered it unless an iteration ended since). Empty otherwise.
  std::vector<LearnedPath::Decision> learnedDecisions(int x, int y) const;
  const Scene& scene() const { return *scene_; }
  std::shared_ptr<const Scene> scenePtr() const { return scene_; }
  int threadCount() const;

  static int sppOfPass(int pass) { return pass < 4 ? 1 << (pass / 2) : 4; }

 private:
  struct Item {
    uint64_t epoch;
    int pass;  ///< -1: a preview tile
    int tile;
    int firstSample;
    int spp;
  };
  struct Epoch;  // one accumulation: settings, camera, film, pass bookkeeping

  void startLocked();  // with control_ held
  void stopLocked();
  void workerLoop(int index);
  bool nextItem(std::unique_lock<std::mutex>& lock, Item& item, std::shared_ptr<Epoch>& ep);
  std::shared_ptr<Epoch> makeEpoch(const RenderSettings& settings, const CameraDesc& camera,
                                   int previewBlock, const Epoch* previous) const;
  void installEpoch(std::shared_ptr<Epoch>& ep);  // under the lock; returns the old one in `ep`
  bool renderPreviewTile(Epoch& ep, const Item& item, TileBuffer& buf);
  SessionStats statsLocked() const;

  std::shared_ptr<const Scene> scene_;
  std::mutex control_;  // serialises start, stop and restart
  mutable std::mutex mutex_;
  std::condition_variable wake_;      // workers: work available / quit
  std::condition_variable finished_;  // wait(): epoch finished
  std::shared_ptr<Epoch> epoch_;
  std::atomic<uint64_t> epochId_{0};
  std::atomic<bool> quit_{false};  // read by workers between samples without the lock
  bool paused_ = false;
  int previewBlock_ = 0;
  std::atomic<unsigned> filmLayers_{0};
  std::atomic<int> workerNice_{0};
  std::atomic<bool> factorImage_{false};
  std::atomic<bool> shareImage_{false};
  ProgressCallback progress_;
  std::vector<std::thread> workers_;
};

}  // namespace paprsek
