#include "metrics/image_regions.h"

#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/io_error.h"

namespace paprsek {

std::vector<ImageRegion> loadImageRegions(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw IoError(path, std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("regions") || !j["regions"].is_array())
    throw IoError(path, "expected {\"regions\": [...]}");
  std::vector<ImageRegion> out;
  for (size_t i = 0; i < j["regions"].size(); ++i) {
    const auto& r = j["regions"][i];
    const std::string field = "regions[" + std::to_string(i) + "]";
    if (!r.is_object() || !r.contains("name") || !r["name"].is_string() || !r.contains("box") ||
        !r["box"].is_array() || r["box"].size() != 4)
      throw IoError(path, field + ": expected {\"name\": \"...\", \"box\": [x0, y0, x1, y1]}");
    ImageRegion reg;
    reg.name = r["name"].get<std::string>();
    float b[4];
    for (int k = 0; k < 4; ++k) {
      if (!r["box"][k].is_number()) throw IoError(path, field + ".box: not a number");
      b[k] = r["box"][k].get<float>();
    }
    if (!(0 <= b[0] && b[0] < b[2] && b[2] <= 1 && 0 <= b[1] && b[1] < b[3] && b[3] <= 1))
      throw IoError(path, field + ".box: needs 0 <= x0 < x1 <= 1 and 0 <= y0 < y1 <= 1");
    reg.x0 = b[0], reg.y0 = b[1], reg.x1 = b[2], reg.y1 = b[3];
    out.push_back(reg);
  }
  return out;
}

void regionPixels(const ImageRegion& r, int width, int height, int& x0, int& y0, int& x1, int& y1) {
  x0 = std::clamp(int(std::floor(r.x0 * width)), 0, width - 1);
  y0 = std::clamp(int(std::floor(r.y0 * height)), 0, height - 1);
  x1 = std::clamp(int(std::ceil(r.x1 * width)), x0 + 1, width);
  y1 = std::clamp(int(std::ceil(r.y1 * height)), y0 + 1, height);
}

ErrorMetrics regionErrorMetrics(const std::vector<vec3>& image, const std::vector<vec3>& ref,
                                int width, int height, const ImageRegion& region) {
  int x0, y0, x1, y1;
  regionPixels(region, width, height, x0, y0, x1, y1);
  std::vector<vec3> a, b;
  a.reserve(size_t(x1 - x0) * (y1 - y0));
  b.reserve(a.capacity());
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      a.push_back(image[size_t(y) * width + x]);
      b.push_back(ref[size_t(y) * width + x]);
    }
  return computeErrorMetrics(a, b);
}

}  // namespace paprsek
