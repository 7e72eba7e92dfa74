// Radiance RGBE (.hdr) images: the header, the "-Y height +X width" resolution line and flat
// or run-length encoded scanlines (Greg Ward, "Real Pixels", Graphics Gems II, 1991; the
// Radiance file format notes). Written here rather than taken from stb_image, whose Debian
// build loops forever on a run of length zero and allocates whatever size a header claims.
#pragma once

#include <string>
#include <string_view>

#include "io/rgb_image.h"

namespace paprsek {

/// Decodes the bytes of a .hdr file; throws IoError(path, problem).
RgbImage decodeRadianceHdr(std::string_view bytes, const std::string& path);

}  // namespace paprsek
