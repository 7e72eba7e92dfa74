// 8-bit sRGB PNG of a linear RGB image: multiplied by 2^exposure, clamped, encoded with the sRGB
// transfer curve (IEC 61966-2-1), written atomically through libpng, row by row (PngStream),
// so a large image is encoded as it is produced, without a second copy of it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/math.h"

namespace paprsek {

float linearToSrgb(float v);
/// Tone maps to 8-bit sRGB RGB bytes (3 per pixel). Non-finite values become black.
std::vector<unsigned char> toSrgb8(const std::vector<vec3>& linear, float exposure);
/// Throws IoError.
void writePng(const std::string& path, int width, int height, const std::vector<vec3>& linear,
              float exposure = 0.f);
void writePngRgb8(const std::string& path, int width, int height,
                  const std::vector<unsigned char>& rgb);

/// A PNG written as its rows arrive: rows go in top to bottom, commit() completes the file
/// and renames it into place (atomic_file.h); destroyed uncommitted, it leaves nothing.
/// zlib level 1 and the Sub filter: at 2048 x 2048 about 5x faster than stb_image_write's
/// best and within 10-20 % of its size (docs/measurements/performance/high-resolutions.md).
/// Throws IoError.
class PngStream {
 public:
  PngStream(const std::string& path, int width, int height);
  ~PngStream();
  PngStream(const PngStream&) = delete;
  PngStream& operator=(const PngStream&) = delete;
  /// `rows` rows of width * 3 bytes (sRGB RGB).
  void writeRows(const unsigned char* rgb, int rows);
  /// Linear rows, tone mapped as toSrgb8.
  void writeLinearRows(const vec3* linear, int rows, float exposure);
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace paprsek
