// Writes a whole file or nothing: the bytes go to a temporary file in the same folder, which is
// flushed and then renamed over the destination. A crash or a full disk leaves the old file (or
// no file), never half a file.
#pragma once

#include <string>
#include <string_view>

namespace paprsek {

/// Throws IoError naming `path` and the reason (folder missing, not writable, disk full...).
void writeFileAtomic(const std::string& path, std::string_view bytes);

/// Reads a whole file; throws IoError.
std::string readFile(const std::string& path);

}  // namespace paprsek
