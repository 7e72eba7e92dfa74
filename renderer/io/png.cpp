#include "io/png.h"

#include <stb_image_write.h>

#include <string>

#include "io/atomic_file.h"
#include "io/io_error.h"

namespace paprsek {

float linearToSrgb(float v) {
  if (!(v > 0.f)) return 0.f;
  if (v >= 1.f) return 1.f;
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
}

std::vector<unsigned char> toSrgb8(const std::vector<vec3>& linear, float exposure) {
  const float scale = std::exp2(exposure);
  std::vector<unsigned char> out(linear.size() * 3);
  for (size_t i = 0; i < linear.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = linear[i][c] * scale;
      out[3 * i + c] =
          static_cast<unsigned char>(std::lround(255.f * linearToSrgb(std::isfinite(v) ? v : 0.f)));
    }
  return out;
}

void writePngRgb8(const std::string& path, int width, int height,
                  const std::vector<unsigned char>& rgb) {
  if (width <= 0 || height <= 0 || rgb.size() != size_t(width) * height * 3)
    throw IoError(path, "image has no pixels or the wrong size");
  std::string bytes;
  const auto sink = [](void* ctx, void* data, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), size_t(size));
  };
  if (!stbi_write_png_to_func(sink, &bytes, width, height, 3, rgb.data(), width * 3))
    throw IoError(path, "PNG encoding failed");
  writeFileAtomic(path, bytes);
}

void writePng(const std::string& path, int width, int height, const std::vector<vec3>& linear,
              float exposure) {
  writePngRgb8(path, width, height, toSrgb8(linear, exposure));
}

}  // namespace paprsek
