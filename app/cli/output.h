// Output-file helpers shared by the subcommands.
#pragma once

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "film/film.h"
#include "io/exr.h"
#include "io/io_error.h"
#include "io/png.h"

namespace paprsek::cli {

/// What a reference's own-noise figure (metrics/reference_noise.h) rests on, in words: the
/// spread of replicates, or the per-pixel variance, and what that means under its sampler.
std::string referenceNoiseBasis(const ExrImage& ref);

/// Throws UsageError (naming `flag`) unless the folder of `file` exists and is writable and
/// `file` is not a folder, so a long render fails before it starts rather than when it is done.
void checkWritableFolder(const std::string& file, const std::string& flag = "-o");

/// `--layers` of render and reference: the optional film layers to keep and write, a comma
/// list of `parts` (emitted, direct_light, direct_bsdf, indirect), `aovs` (albedo, normal),
/// `all` or `none` (the default: the mean, its variance and the sample counts only).
/// Returns kOptionalLayers bits; throws UsageError.
unsigned parseLayers(const std::string& text);
/// `--exr-compression`; throws UsageError.
ExrCompression parseCompression(const std::string& text);
/// The EXR compression when none is given: RLE, lossless and about 4x faster than ZIP for
/// 10-25 % more bytes on renders (docs/measurements/performance/high-resolutions.md).
inline constexpr ExrCompression kDefaultCompression = ExrCompression::Rle;

/// A PNG of a film written from the bands of writeFilmExr, tone mapped and compressed on a
/// thread of its own while the EXR compresses (a few bands queued at most).
class PngBands {
 public:
  /// Throws IoError (the PNG cannot be created).
  PngBands(const std::string& path, int width, int height, float exposure);
  ~PngBands();  ///< unfinished: stops, and leaves no file
  PngBands(const PngBands&) = delete;
  PngBands& operator=(const PngBands&) = delete;
  void push(const FilmSnapshot& band);
  /// Waits for the last band and completes the file; returns the seconds it waited. Throws
  /// IoError.
  double finish();

 private:
  void run();
  std::unique_ptr<PngStream> png_;
  float exposure_;
  int width_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::vector<vec3>> queue_;
  bool done_ = false, stop_ = false;
  std::optional<IoError> error_;
  std::thread thread_;
};

/// Refuses (UsageError) a width x height film with `layers` that would not fit in this
/// machine's memory, before anything is allocated, with the figure.
void checkFilmMemory(int width, int height, unsigned layers);

}  // namespace paprsek::cli
