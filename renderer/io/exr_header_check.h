// A structural check of an OpenEXR file's headers before OpenEXR parses them. OpenEXR 3.1
// trusts the size field of each header attribute and allocates it up front, so a 1 KB file
// that claims a 1.7 GB string attribute makes it allocate (and clear) 1.7 GB. This walks the
// attribute list (layout from the OpenEXR file format documentation, "Header") and rejects
// sizes that overrun the file.
#pragma once

#include <string>
#include <string_view>

namespace paprsek {

/// Throws IoError(path, problem) if `bytes` cannot be a well-formed OpenEXR file's headers.
void checkExrHeaders(std::string_view bytes, const std::string& path);

}  // namespace paprsek
