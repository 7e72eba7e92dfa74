// PNG (libpng) and JPEG (libjpeg-turbo's libjpeg API) images decoded from memory, for the glTF
// importer's textures. Hostile input is expected: every dimension is checked against fixed
// limits and against what the compressed bytes can possibly hold before anything is allocated,
// and libpng's and libjpeg's errors (longjmp) become IoError naming the image.
// This layer (io/) is below textures/: the loader moves a DecodedImage into a paprsek::Image.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace paprsek {

/// Texels row-major from the top-left: 1-4 channels (grey, grey + alpha, RGB, RGBA) of 8 or 16
/// bits (16: native byte order).
struct DecodedImage {
  int width = 0, height = 0;
  int channels = 0;
  int bytesPerChannel = 1;
  std::vector<uint8_t> data;
};

/// Largest side, and largest number of texels, of an image we decode.
inline constexpr int kMaxImageSide = 16384;
inline constexpr size_t kMaxImageTexels = size_t(1) << 28;

/// True if the bytes start with the PNG signature / a JPEG SOI marker.
bool isPng(const uint8_t* bytes, size_t size);
bool isJpeg(const uint8_t* bytes, size_t size);

/// PNG: 1, 2, 4, 8 and 16-bit grey, grey + alpha, RGB, RGBA, palette (expanded to RGB, or RGBA
/// with a tRNS chunk); below 8 bits expanded to 8. Throws IoError(name, problem).
DecodedImage decodePng(const uint8_t* bytes, size_t size, const std::string& name);
/// JPEG: grey stays one channel, everything else becomes RGB (CMYK is refused).
/// Throws IoError(name, problem).
DecodedImage decodeJpeg(const uint8_t* bytes, size_t size, const std::string& name);
/// By the signature: PNG or JPEG, anything else refused. Throws IoError(name, problem).
DecodedImage decodeImage(const uint8_t* bytes, size_t size, const std::string& name);

}  // namespace paprsek
