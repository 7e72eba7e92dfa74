// The subcommands of `paprsek`. Each returns the process exit code: 0 success, 1 failure
// (message printed), 2 usage error.
#pragma once

namespace paprsek::cli {

class Args;

int renderCommand(Args& args);

}  // namespace paprsek::cli
