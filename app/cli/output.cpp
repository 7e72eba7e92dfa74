#include "cli/output.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "cli/args.h"
#include "film/film.h"

namespace paprsek::cli {

void checkWritableFolder(const std::string& file, const std::string& flag) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::path(file).parent_path().empty() ? fs::path(".") : fs::path(file).parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw UsageError(flag + " " + file + ": folder '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw UsageError(flag + " " + file + ": folder '" + dir.string() + "' is not writable");
  if (fs::is_directory(file, ec)) throw UsageError(flag + " " + file + ": is a folder");
}

unsigned parseLayers(const std::string& text) {
  unsigned layers = 0;
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? comma : comma - start);
    if (item == "parts")
      layers |= kLayerParts;
    else if (item == "aovs")
      layers |= kLayerAovs;
    else if (item == "all")
      layers |= kOptionalLayers;
    else if (item != "none")
      throw UsageError("--layers: '" + item + "' is not a layer set (parts, aovs, all or none)");
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return layers;
}

ExrCompression parseCompression(const std::string& text) {
  ExrCompression c;
  if (!parseExrCompression(text, c))
    throw UsageError("--exr-compression: '" + text + "' is not zip, zips, piz, rle or none");
  return c;
}

PngBands::PngBands(const std::string& path, int width, int height, float exposure)
    : png_(std::make_unique<PngStream>(path, width, height)), exposure_(exposure), width_(width) {
  thread_ = std::thread([this] { run(); });
}

PngBands::~PngBands() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void PngBands::run() {
  for (;;) {
    std::vector<vec3> band;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || done_ || !queue_.empty(); });
      if (stop_ || queue_.empty()) return;
      band = std::move(queue_.front());
      queue_.pop_front();
    }
    cv_.notify_all();
    try {
      png_->writeLinearRows(band.data(), int(band.size() / size_t(width_)), exposure_);
    } catch (const IoError& e) {
      std::lock_guard lock(mutex_);
      error_ = e;
      stop_ = true;
      cv_.notify_all();
      return;
    }
  }
}

void PngBands::push(const FilmSnapshot& band) {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [&] { return stop_ || queue_.size() < 3; });
  if (stop_) return;  // failed: finish() reports it
  queue_.push_back(band.mean);
  cv_.notify_all();
}

double PngBands::finish() {
  const auto t0 = std::chrono::steady_clock::now();
  {
    std::lock_guard lock(mutex_);
    done_ = true;
  }
  cv_.notify_all();
  thread_.join();
  if (error_) throw *error_;
  png_->commit();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void checkFilmMemory(int width, int height, unsigned layers) {
  // The film (film.h) and, streaming it out, a band of 128 rows in the snapshot's and the
  // EXR's float layers; the rest (scene, libraries) is small beside a large film.
  const double pixels = double(width) * double(height);
  const double band = 2.0 * 128.0 * double(width) * (4 + 12 * (2 + (layers & kLayerParts ? 4 : 0) +
                                                              (layers & kLayerAovs ? 2 : 0)));
  const double need = double(filmBytesPerPixel(layers)) * pixels + band;
  const double have = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGE_SIZE));
  if (have > 0 && need > 0.8 * have) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "a %d x %d render needs about %.1f GiB of memory (%zu bytes per pixel for its "
                  "film%s); this machine has %.1f GiB (lower --width/--height%s)",
                  width, height, need / double(1ull << 30), filmBytesPerPixel(layers),
                  layers ? ", with --layers" : "", have / double(1ull << 30),
                  layers ? " or drop --layers" : "");
    throw UsageError(buf);
  }
}

// What the reference-noise figure rests on (metrics/reference_noise.h).
std::string referenceNoiseBasis(const ExrImage& ref) {
  const std::string* k = ref.attribute("paprsek.replicates");
  if (k && ref.layer("mean_variance"))
    return "from the spread of " + *k + " independently scrambled replicates";
  const std::string* sampler = ref.attribute("paprsek.setting.sampler");
  const std::string name = sampler ? *sampler : "independent";
  if (name == "sobol" || name == "zsobol")
    return "an independent-samples estimate, but the reference used " + name +
           ", whose real noise is usually far lower: this overstates it (merge independently "
           "seeded replicates for a direct estimate)";
  if (name == "correlated")
    return "per pixel; the reference's pixels share one sequence, so its errors are "
           "correlated across the image";
  return "from its per-pixel sample variance (independent samples)";
}

}  // namespace paprsek::cli
