// 8-bit sRGB PNG of a linear RGB image: multiplied by 2^exposure, clamped, encoded with the sRGB
// transfer curve (IEC 61966-2-1), written atomically through stb_image_write.
#pragma once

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

}  // namespace paprsek
