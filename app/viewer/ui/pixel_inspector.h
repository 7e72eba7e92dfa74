// The pixel inspector: what the viewer shows about the pixel under the cursor. GL-free.
#pragma once

#include <optional>
#include <vector>

#include "film/film.h"

namespace paprsek::viewer {

struct PixelInfo {
  int x = 0, y = 0;
  vec3 mean{0.f};
  vec3 standardError{0.f};  ///< sqrt(variance / spp) per channel; 0 when spp < 2
  float relStdError = 0.f;  ///< see relativeStandardError() (NaN when spp < 2)
  uint32_t spp = 0;
  std::optional<vec3> reference;
};

/// Pixel (x, y) of a snapshot (and of the reference, when it has the snapshot's size);
/// nullopt outside the image.
std::optional<PixelInfo> inspectPixel(const FilmSnapshot& snap, const std::vector<vec3>* reference,
                                      int x, int y);

/// The image pixel under a screen position, for an image drawn into the screen rectangle
/// (x0, y0, w, h); nullopt outside it.
std::optional<glm::ivec2> pixelAt(float screenX, float screenY, float x0, float y0, float w,
                                  float h, int imageWidth, int imageHeight);

}  // namespace paprsek::viewer
