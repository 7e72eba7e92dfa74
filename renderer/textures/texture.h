// Textures as glTF 2.0 defines them: a decoded image, a sampler (wrap modes per axis, bilinear
// or nearest magnification) and, on the material's side, a reference that names the texture
// coordinate set and an optional KHR_texture_transform. Lookups are bilinear over the four
// nearest texels, each decoded to linear values first (sRGB colours through a 256-entry table),
// so filtering happens in linear space as the spec requires. There is no MIP map: a texture
// seen from far away aliases into noise that the pixel's samples average out (see
// docs/scene-format.md, "Textures", for what a texel costs and what MIP-mapping would need).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/math.h"

namespace paprsek {

using glm::vec4;

/// A decoded image: 1-4 unsigned channels of 8 or 16 bits per texel (grey, grey + alpha, RGB,
/// RGBA), row-major from the top-left texel (glTF's UV (0, 0) is the image's top-left corner).
struct Image {
  std::string name;  ///< for messages: the file, or the JSON path of an embedded image
  int width = 0, height = 0;
  int channels = 0;         ///< 1 to 4
  int bytesPerChannel = 1;  ///< 1 or 2 (16-bit PNG), native byte order
  std::vector<uint8_t> data;
  size_t texelBytes() const { return size_t(channels) * size_t(bytesPerChannel); }
  size_t bytes() const { return data.size(); }
  bool valid() const {
    return width > 0 && height > 0 && channels >= 1 && channels <= 4 &&
           (bytesPerChannel == 1 || bytesPerChannel == 2) &&
           data.size() == size_t(width) * size_t(height) * texelBytes();
  }
};

enum class TextureWrap : uint8_t { Repeat, ClampToEdge, MirroredRepeat };
enum class TextureFilter : uint8_t { Bilinear, Nearest };

/// A glTF texture: an image and its sampler.
struct TextureDesc {
  uint32_t image = 0;  ///< index into SceneDesc::images
  TextureWrap wrapS = TextureWrap::Repeat, wrapT = TextureWrap::Repeat;
  TextureFilter filter = TextureFilter::Bilinear;  ///< the sampler's magFilter
};

/// A material's use of a texture: which one, from which texture coordinate set, and the
/// KHR_texture_transform uv' = offset + R(rotation) (scale * uv), with R as the extension
/// defines it (rotation counter-clockwise in UV space, i.e. clockwise on the image).
struct TextureRef {
  int32_t texture = -1;  ///< index into SceneDesc::textures; -1: none
  uint8_t texCoord = 0;  ///< TEXCOORD_n: 0 or 1
  vec2 offset{0.f};
  vec2 scale{1.f};
  float rotation = 0.f;  ///< radians
  bool valid() const { return texture >= 0; }
  bool hasTransform() const { return offset != vec2(0.f) || scale != vec2(1.f) || rotation != 0.f; }
  vec2 transform(vec2 uv) const {
    if (!hasTransform()) return uv;
    const float c = std::cos(rotation), s = std::sin(rotation);
    const vec2 v = scale * uv;
    return offset + vec2(c * v.x + s * v.y, -s * v.x + c * v.y);
  }
};

/// A texture ready for lookups: the image's texels and the sampler. Cheap to copy (it points
/// into the image, which the Scene owns).
class Texture {
 public:
  Texture() = default;
  Texture(const Image& image, const TextureDesc& desc) : img_(&image), desc_(desc) {}

  /// The filtered value at `uv` as linear RGBA: grey images give (g, g, g, 1), grey + alpha
  /// (g, g, g, a), RGB (r, g, b, 1). `srgb`: the colour channels are sRGB-encoded (base colour,
  /// emissive) and are decoded to linear before filtering; alpha is always linear.
  vec4 sample(vec2 uv, bool srgb) const;
  /// One texel, decoded (x, y already wrapped into the image).
  vec4 texel(int x, int y, bool srgb) const;

  int width() const { return img_->width; }
  int height() const { return img_->height; }
  const TextureDesc& desc() const { return desc_; }

 private:
  const Image* img_ = nullptr;
  TextureDesc desc_;
};

/// sRGB transfer function, decoded to linear (IEC 61966-2-1).
float srgbToLinear(float v);

}  // namespace paprsek
