// Loading a linear RGB float image for use as an environment map: OpenEXR (.exr) or Radiance
// RGBE (.hdr, io/radiance_hdr.h).
#pragma once

#include <string>
#include <vector>

#include "core/math.h"

namespace paprsek {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<vec3> pixels;  ///< row-major from the top-left
};

/// Throws IoError naming the file and the problem.
RgbImage loadRgbImage(const std::string& path);
/// An OpenEXR file held in memory (`name` for messages), as loadRgbImage reads one.
RgbImage decodeRgbExr(const std::string& bytes, const std::string& name);

}  // namespace paprsek
