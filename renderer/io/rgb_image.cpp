#include "io/rgb_image.h"

#include <algorithm>
#include <cctype>

#include "io/atomic_file.h"
#include "io/exr.h"
#include "io/io_error.h"
#include "io/radiance_hdr.h"

namespace paprsek {

namespace {
RgbImage rgbOfExr(const ExrImage& exr, const std::string& path);
}  // namespace

RgbImage loadRgbImage(const std::string& path) {
  std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".hdr") return decodeRadianceHdr(readFile(path), path);
  if (ext != ".exr") throw IoError(path, "unsupported image type (use .exr or .hdr)");
  return rgbOfExr(readExr(path), path);
}

RgbImage decodeRgbExr(const std::string& bytes, const std::string& name) {
  return rgbOfExr(decodeExr(bytes, name), name);
}

namespace {
RgbImage rgbOfExr(const ExrImage& exr, const std::string& path) {
  RgbImage img;
  const ExrLayer* l = exr.layer("");
  if (!l && !exr.layers.empty()) l = &exr.layers.front();
  if (!l) throw IoError(path, "OpenEXR file has no channels");
  img.width = exr.width;
  img.height = exr.height;
  img.pixels.resize(size_t(exr.width) * exr.height);
  for (size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = l->channels == 3 ? vec3(l->data[3 * i], l->data[3 * i + 1], l->data[3 * i + 2])
                                     : vec3(l->data[i]);
  return img;
}
}  // namespace

}  // namespace paprsek
