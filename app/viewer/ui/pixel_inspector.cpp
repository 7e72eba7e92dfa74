#include "viewer/ui/pixel_inspector.h"

#include "viewer/ui/views.h"

namespace paprsek::viewer {

std::optional<PixelInfo> inspectPixel(const FilmSnapshot& s, const std::vector<vec3>* ref, int x,
                                      int y) {
  if (x < 0 || y < 0 || x >= s.width || y >= s.height || s.mean.empty()) return std::nullopt;
  const size_t i = size_t(y) * s.width + x;
  PixelInfo p;
  p.x = x;
  p.y = y;
  p.mean = s.mean[i];
  p.spp = i < s.spp.size() ? s.spp[i] : 0;
  if (i < s.variance.size()) {
    if (p.spp >= 2) p.standardError = glm::sqrt(s.variance[i] / float(p.spp));
    p.relStdError = relativeStandardError(s.mean[i], s.variance[i], p.spp);
  } else {
    p.relStdError = relativeStandardError(vec3(0.f), vec3(0.f), 0);
  }
  if (ref && ref->size() == s.mean.size()) p.reference = (*ref)[i];
  return p;
}

std::optional<glm::ivec2> pixelAt(float sx, float sy, float x0, float y0, float w, float h,
                                  int imageWidth, int imageHeight) {
  if (w <= 0.f || h <= 0.f) return std::nullopt;
  const float u = (sx - x0) / w, v = (sy - y0) / h;
  if (u < 0.f || v < 0.f || u >= 1.f || v >= 1.f) return std::nullopt;
  return glm::ivec2(std::min(int(u * float(imageWidth)), imageWidth - 1),
                    std::min(int(v * float(imageHeight)), imageHeight - 1));
}

}  // namespace paprsek::viewer
