// OpenEXR files as layers of 32-bit float channels plus string attributes. The main layer has
// channels R, G, B; a layer "variance" has variance.R/G/B; a one-channel layer "spp" has spp.Y.
// Writing is atomic (see atomic_file.h). Reading accepts any scanline or tiled EXR (half or
// float, any data window) and groups its channels into layers the same way.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace paprsek {

struct ExrLayer {
  std::string name;         ///< "" for the main RGB layer
  int channels = 3;         ///< 3 (RGB) or 1 (Y)
  std::vector<float> data;  ///< width * height * channels, row-major from the top-left
};

struct ExrImage {
  int width = 0, height = 0;
  std::vector<ExrLayer> layers;
  std::vector<std::pair<std::string, std::string>> attributes;

  const ExrLayer* layer(const std::string& name) const;
  const std::string* attribute(const std::string& name) const;
};

/// Lossless compressions for writing. ZIP is the smallest and the slowest; RLE compresses a
/// render's floats nearly as well at a fraction of the time
/// (docs/measurements/performance/high-resolutions.md). Chunks compress in parallel on
/// OpenEXR's thread pool (all cores).
enum class ExrCompression { Zip, Zips, Piz, Rle, None };
const char* name(ExrCompression c);
/// Parses "zip", "zips", "piz", "rle" or "none"; false for anything else.
bool parseExrCompression(const std::string& text, ExrCompression& out);

struct ExrLayerSpec {
  std::string name;  ///< "" for the main RGB layer
  int channels = 3;  ///< 3 (RGB) or 1 (Y)
};
/// Fills rows [y0, y1) of every layer: band[k] has the name and channels of the k-th spec and
/// must get (y1 - y0) * width * channels floats, row-major.
using ExrBandFill = std::function<void(int y0, int y1, std::vector<ExrLayer>& band)>;

/// Writes an image band by band (`bandRows` rows at a time, so the image need never be in
/// memory whole), atomically, the file streamed to a temporary file that is renamed over
/// `path` when complete. Throws IoError (the destination is then unchanged).
void writeExrBands(const std::string& path, int width, int height,
                   const std::vector<ExrLayerSpec>& layers,
                   const std::vector<std::pair<std::string, std::string>>& attributes,
                   const ExrBandFill& fill, int bandRows = 64,
                   ExrCompression compression = ExrCompression::Zip);

/// Throws IoError.
void writeExr(const std::string& path, const ExrImage& image,
              ExrCompression compression = ExrCompression::Zip);
/// Throws IoError.
ExrImage readExr(const std::string& path);
/// The same for an OpenEXR file held in memory; `name` names it in messages.
ExrImage decodeExr(const std::string& bytes, const std::string& name);

}  // namespace paprsek
