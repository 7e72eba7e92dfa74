// The subcommands of `paprsek`. Each returns the process exit code: 0 success, 1 failure
// (message printed), 2 usage error.
#pragma once

namespace paprsek::cli {

class Args;

int renderCommand(Args& args);
/// The interactive viewer (app/viewer). Without a display it prints a message pointing to
/// `paprsek render`; with `renderWithoutDisplay` it then renders headlessly instead.
int viewCommand(Args& args, bool renderWithoutDisplay);
int referenceCommand(Args& args);
int mergeCommand(Args& args);
int compareCommand(Args& args);
int convergeCommand(Args& args);

}  // namespace paprsek::cli
