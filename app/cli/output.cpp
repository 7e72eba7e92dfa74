#include "cli/output.h"

#include <unistd.h>

#include <filesystem>

#include "cli/args.h"

namespace paprsek::cli {

void checkWritableFolder(const std::string& file, const std::string& flag) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::path(file).parent_path().empty() ? fs::path(".") : fs::path(file).parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw UsageError(flag + " " + file + ": folder '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw UsageError(flag + " " + file + ": folder '" + dir.string() + "' is not writable");
  if (fs::is_directory(file, ec)) throw UsageError(flag + " " + file + ": is a folder");
}

}  // namespace paprsek::cli
