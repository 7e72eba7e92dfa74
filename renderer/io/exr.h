// OpenEXR files as layers of 32-bit float channels plus string attributes. The main layer has
// channels R, G, B; a layer "variance" has variance.R/G/B; a one-channel layer "spp" has spp.Y.
// Writing is atomic (see atomic_file.h). Reading accepts any scanline or tiled EXR (half or
// float, any data window) and groups its channels into layers the same way.
#pragma once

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

/// Throws IoError.
void writeExr(const std::string& path, const ExrImage& image);
/// Throws IoError.
ExrImage readExr(const std::string& path);

}  // namespace paprsek
