#include "io/rgb_image.h"

#include <stb_image.h>

#include <algorithm>
#include <cctype>

#include "io/exr.h"
#include "io/io_error.h"

namespace paprsek {

RgbImage loadRgbImage(const std::string& path) {
  std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  RgbImage img;
  if (ext == ".hdr") {
    int w = 0, h = 0, c = 0;
    float* data = stbi_loadf(path.c_str(), &w, &h, &c, 3);
    if (!data)
      throw IoError(path, std::string("cannot read Radiance HDR: ") + stbi_failure_reason());
    img.width = w;
    img.height = h;
    img.pixels.resize(size_t(w) * h);
    for (size_t i = 0; i < img.pixels.size(); ++i)
      img.pixels[i] = vec3(data[3 * i], data[3 * i + 1], data[3 * i + 2]);
    stbi_image_free(data);
    return img;
  }
  if (ext != ".exr") throw IoError(path, "unsupported image type (use .exr or .hdr)");
  const ExrImage exr = readExr(path);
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

}  // namespace paprsek
