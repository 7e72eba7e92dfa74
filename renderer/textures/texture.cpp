#include "textures/texture.h"

#include <array>
#include <cstring>

namespace paprsek {
namespace {

// The 8-bit sRGB decode table (exact for every code value).
const std::array<float, 256>& srgbTable() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[i] = srgbToLinear(float(i) / 255.f);
    return t;
  }();
  return table;
}

// Wraps an integer texel coordinate into [0, n).
int wrap(int i, int n, TextureWrap mode) {
  switch (mode) {
    case TextureWrap::ClampToEdge:
      return std::clamp(i, 0, n - 1);
    case TextureWrap::MirroredRepeat: {
      const int period = 2 * n;
      int m = i % period;
      if (m < 0) m += period;
      return m < n ? m : period - 1 - m;
    }
    case TextureWrap::Repeat:
      break;
  }
  int m = i % n;
  return m < 0 ? m + n : m;
}

// floor() of a texel coordinate as an int, safe for huge or non-finite coordinates (a
// texture coordinate from a file can be anything): the result stays within +-2^30, which
// every wrap mode maps into the image.
int floorToInt(float x, float* frac) {
  if (!(std::abs(x) < 1e9f)) {
    *frac = 0.f;
    return 0;
  }
  const float f = std::floor(x);
  *frac = x - f;
  return int(f);
}

}  // namespace

float srgbToLinear(float v) {
  return v <= 0.04045f ? v * (1.f / 12.92f) : std::pow((v + 0.055f) * (1.f / 1.055f), 2.4f);
}

vec4 Texture::texel(int x, int y, bool srgb) const {
  const Image& im = *img_;
  const size_t i = (size_t(y) * size_t(im.width) + size_t(x)) * im.texelBytes();
  float c[4];
  if (im.bytesPerChannel == 1) {
    const uint8_t* p = im.data.data() + i;
    const auto& table = srgbTable();
    const auto colour = [&](int k) { return srgb ? table[p[k]] : float(p[k]) * (1.f / 255.f); };
    switch (im.channels) {
      case 1:
        c[0] = c[1] = c[2] = colour(0), c[3] = 1.f;
        break;
      case 2:
        c[0] = c[1] = c[2] = colour(0), c[3] = float(p[1]) * (1.f / 255.f);
        break;
      case 3:
        c[0] = colour(0), c[1] = colour(1), c[2] = colour(2), c[3] = 1.f;
        break;
      default:
        c[0] = colour(0), c[1] = colour(1), c[2] = colour(2), c[3] = float(p[3]) * (1.f / 255.f);
        break;
    }
  } else {
    uint16_t q[4];
    for (int k = 0; k < im.channels; ++k)
      std::memcpy(&q[k], im.data.data() + i + 2 * size_t(k), sizeof(uint16_t));
    const auto value = [&](int k) { return float(q[k]) * (1.f / 65535.f); };
    const auto colour = [&](int k) { return srgb ? srgbToLinear(value(k)) : value(k); };
    switch (im.channels) {
      case 1:
        c[0] = c[1] = c[2] = colour(0), c[3] = 1.f;
        break;
      case 2:
        c[0] = c[1] = c[2] = colour(0), c[3] = value(1);
        break;
      case 3:
        c[0] = colour(0), c[1] = colour(1), c[2] = colour(2), c[3] = 1.f;
        break;
      default:
        c[0] = colour(0), c[1] = colour(1), c[2] = colour(2), c[3] = value(3);
        break;
    }
  }
  return vec4(c[0], c[1], c[2], c[3]);
}

vec4 Texture::sample(vec2 uv, bool srgb) const {
  const int w = img_->width, h = img_->height;
  // Texel centres sit at (i + 1/2) / size.
  float fx, fy;
  const int x0 = floorToInt(uv.x * float(w) - 0.5f, &fx);
  const int y0 = floorToInt(uv.y * float(h) - 0.5f, &fy);
  if (desc_.filter == TextureFilter::Nearest) {
    const int x = wrap(fx < 0.5f ? x0 : x0 + 1, w, desc_.wrapS);
    const int y = wrap(fy < 0.5f ? y0 : y0 + 1, h, desc_.wrapT);
    return texel(x, y, srgb);
  }
  const int xa = wrap(x0, w, desc_.wrapS), xb = wrap(x0 + 1, w, desc_.wrapS);
  const int ya = wrap(y0, h, desc_.wrapT), yb = wrap(y0 + 1, h, desc_.wrapT);
  const vec4 top = glm::mix(texel(xa, ya, srgb), texel(xb, ya, srgb), fx);
  const vec4 bottom = glm::mix(texel(xa, yb, srgb), texel(xb, yb, srgb), fx);
  return glm::mix(top, bottom, fy);
}

}  // namespace paprsek
