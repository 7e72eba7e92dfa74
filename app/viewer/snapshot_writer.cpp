#include "viewer/snapshot_writer.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "io/exr.h"
#include "io/io_error.h"
#include "io/png.h"

namespace paprsek::viewer {

SnapshotWriter::~SnapshotWriter() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SnapshotWriter::setNotify(std::function<void()> notify) {
  std::lock_guard lock(mutex_);
  notify_ = std::move(notify);
}

void SnapshotWriter::enqueue(SnapshotJob job) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(job));
    if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
  }
  wake_.notify_all();
}

int SnapshotWriter::pending() const {
  std::lock_guard lock(mutex_);
  return int(queue_.size()) + busy_;
}

std::vector<SnapshotResult> SnapshotWriter::takeResults() {
  std::lock_guard lock(mutex_);
  return std::exchange(results_, {});
}

void SnapshotWriter::waitIdle() {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [&] { return queue_.empty() && busy_ == 0; });
}

void SnapshotWriter::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return quit_ || !queue_.empty(); });
    if (queue_.empty()) return;  // quit, and everything is written
    SnapshotJob job = std::move(queue_.front());
    queue_.pop_front();
    ++busy_;
    lock.unlock();

    SnapshotResult r;
    r.exrPath = job.exrPath;
    r.pngPath = job.pngPath;
    r.exrPathB = job.exrPathB;
    try {
      std::filesystem::create_directories(std::filesystem::path(job.exrPath).parent_path());
      writeExr(job.exrPath, snapshotToExr(job.film, job.metadata));
      if (!job.exrPathB.empty()) writeExr(job.exrPathB, snapshotToExr(job.filmB, job.metadataB));
      if (!job.pngPath.empty()) writePngRgb8(job.pngPath, job.pngWidth, job.pngHeight, job.pngRgb);
      r.ok = true;
    } catch (const IoError& e) {
      r.error = e.what();
    } catch (const std::exception& e) {
      r.error = job.exrPath + ": " + e.what();
    }

    lock.lock();
    --busy_;
    results_.push_back(std::move(r));
    if (notify_) notify_();
    if (queue_.empty() && busy_ == 0) idle_.notify_all();
  }
}

namespace {
std::string dateText(std::time_t when) {
  char date[32];
  std::tm tm{};
  localtime_r(&when, &tm);
  std::strftime(date, sizeof date, "%Y%m%d-%H%M%S", &tm);
  return date;
}
}  // namespace

std::string snapshotSettingsPart(const RenderSettings& s) {
  std::string part = std::string(name(s.direct)) + "-" + name(s.heuristic) + "-" +
                     name(s.lights) + "-" + name(s.survival);
  // Guiding only where it is on, so unguided names stay as they were; a fixed mix names its
  // probability (the learned mix starts from it, but learns its own).
  if (s.guiding != Guiding::Off) {
    part += std::string("-") + name(s.guiding);
    if (s.guideMix == GuideMix::Fixed) {
      char p[24];
      std::snprintf(p, sizeof p, "-fixed%g", double(s.guideProbability));
      part += p;
    }
  }
  return part + "_" + name(s.sampler);
}

std::string snapshotStem(const std::string& sceneName, const RenderSettings& s, int spp,
                         std::time_t when) {
  return sceneName + "_" + dateText(when) + "_" + snapshotSettingsPart(s) + "_" +
         std::to_string(spp) + "spp";
}

AbStems abSnapshotStems(const std::string& sceneName, const RenderSettings& a, int sppA,
                        const RenderSettings& b, int sppB, std::time_t when) {
  const std::string base = sceneName + "_" + dateText(when) + "_";
  return {base + "A_" + snapshotSettingsPart(a) + "_" + std::to_string(sppA) + "spp",
          base + "B_" + snapshotSettingsPart(b) + "_" + std::to_string(sppB) + "spp",
          base + "AB_" + snapshotSettingsPart(a) + "_vs_" + snapshotSettingsPart(b)};
}

std::string SnapshotWriter::reserveStem(const std::string& folder, const std::string& stem,
                                        const std::vector<std::string>& exts) {
  namespace fs = std::filesystem;
  std::lock_guard lock(mutex_);
  for (int i = 1;; ++i) {
    const std::string candidate =
        (fs::path(folder) / (i == 1 ? stem : stem + "-" + std::to_string(i))).string();
    bool taken = std::find(reserved_.begin(), reserved_.end(), candidate) != reserved_.end();
    std::error_code ec;
    for (const std::string& e : exts) taken = taken || fs::exists(candidate + e, ec);
    if (!taken) {
      reserved_.push_back(candidate);
      return candidate;
    }
  }
}

}  // namespace paprsek::viewer
