// Output-file helpers shared by the subcommands.
#pragma once

#include <string>

namespace paprsek::cli {

/// Throws UsageError (naming `flag`) unless the folder of `file` exists and is writable and
/// `file` is not a folder, so a long render fails before it starts rather than when it is done.
void checkWritableFolder(const std::string& file, const std::string& flag = "-o");

}  // namespace paprsek::cli
