// Named rectangular regions of an image, in fractions of its width and height so that one
// file serves every resolution (e.g. the 16 plate x light regions of Veach's MIS scene), and
// the error metrics inside each.
//
// File format (JSON): {"regions": [{"name": "plate1/light1", "box": [x0, y0, x1, y1]}, ...]}
// with 0 <= x0 < x1 <= 1 and 0 <= y0 < y1 <= 1, measured from the top-left corner.
#pragma once

#include <string>
#include <vector>

#include "metrics/error_metrics.h"

namespace paprsek {

struct ImageRegion {
  std::string name;
  float x0 = 0, y0 = 0, x1 = 1, y1 = 1;
};

/// Throws IoError naming the file and the problem.
std::vector<ImageRegion> loadImageRegions(const std::string& path);

/// Pixel bounds of a region in a width x height image (half-open, at least one pixel).
void regionPixels(const ImageRegion& r, int width, int height, int& x0, int& y0, int& x1, int& y1);

/// Error metrics of the pixels inside the region.
ErrorMetrics regionErrorMetrics(const std::vector<vec3>& image, const std::vector<vec3>& ref,
                                int width, int height, const ImageRegion& region);

}  // namespace paprsek
