// Output-file helpers shared by the subcommands.
#pragma once

#include <string>

#include "io/exr.h"

namespace paprsek::cli {

/// What a reference's own-noise figure (metrics/reference_noise.h) rests on, in words: the
/// spread of replicates, or the per-pixel variance, and what that means under its sampler.
std::string referenceNoiseBasis(const ExrImage& ref);

/// Throws UsageError (naming `flag`) unless the folder of `file` exists and is writable and
/// `file` is not a folder, so a long render fails before it starts rather than when it is done.
void checkWritableFolder(const std::string& file, const std::string& flag = "-o");

}  // namespace paprsek::cli
