// Snapshots from the viewer: a background thread writes each one as a multi-layer EXR (every
// layer, full metadata) and a PNG of what the display showed, so neither rendering nor the UI
// waits for the encoder or the disk. Jobs are never dropped: the destructor writes what is
// queued before it returns. Writes are atomic (renderer/io).
#pragma once

#include <condition_variable>
#include <ctime>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/settings.h"
#include "film/film.h"
#include "snapshot/snapshot.h"

namespace paprsek::viewer {

struct SnapshotJob {
  std::string exrPath, pngPath;
  FilmSnapshot film;
  Metadata metadata;
  int pngWidth = 0, pngHeight = 0;
  std::vector<unsigned char> pngRgb;  ///< 8-bit sRGB RGB, top row first (as displayed)
  /// A/B: the second side's EXR (written after the first; none when the path is empty).
  std::string exrPathB;
  FilmSnapshot filmB;
  Metadata metadataB;
};

struct SnapshotResult {
  bool ok = false;
  std::string exrPath, pngPath, exrPathB;
  std::string error;  ///< when !ok: the file and the problem
};

class SnapshotWriter {
 public:
  SnapshotWriter() = default;
  ~SnapshotWriter();
  SnapshotWriter(const SnapshotWriter&) = delete;
  SnapshotWriter& operator=(const SnapshotWriter&) = delete;

  /// Called from the writer thread after each job (e.g. to wake the UI).
  void setNotify(std::function<void()> notify);
  void enqueue(SnapshotJob job);
  /// Jobs queued or being written.
  int pending() const;
  /// Results finished since the last call.
  std::vector<SnapshotResult> takeResults();
  /// Blocks until every queued job is written.
  void waitIdle();
  /// `folder/stem`, or `folder/stem-2`, -3... so that no existing file and no stem reserved
  /// before has it with any of the extensions `exts` (e.g. {".exr", ".png"}).
  std::string reserveStem(const std::string& folder, const std::string& stem,
                          const std::vector<std::string>& exts);

 private:
  void run();

  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<SnapshotJob> queue_;
  std::vector<SnapshotResult> results_;
  int busy_ = 0;
  bool quit_ = false;
  std::vector<std::string> reserved_;
  std::function<void()> notify_;
  std::thread thread_;
};

/// The file name stem of a snapshot: scene, local time, the estimator's main settings and the
/// sampler and spp, e.g. "cornell-box_20261213-101502_mis-balance-power-rr-albedo_sobol_64spp".
std::string snapshotStem(const std::string& sceneName, const RenderSettings& s, int spp,
                         std::time_t when);
/// The settings part of snapshotStem, e.g. "mis-balance-power-rr-albedo_sobol".
std::string snapshotSettingsPart(const RenderSettings& s);

/// The stems of an A/B snapshot: an EXR of each side and the PNG of the split, e.g.
/// "cornell-box_20261213-101502_A_bsdf-balance-power-rr-albedo_sobol_64spp",
/// "..._B_light-balance-power-rr-albedo_sobol_128spp" and
/// "..._AB_bsdf-balance-power-rr-albedo_sobol_vs_light-balance-power-rr-albedo_sobol".
struct AbStems {
  std::string a, b, split;
};
AbStems abSnapshotStems(const std::string& sceneName, const RenderSettings& a, int sppA,
                        const RenderSettings& b, int sppB, std::time_t when);

}  // namespace paprsek::viewer
