// Merging renders saved as EXR snapshots (for `paprsek merge` and `paprsek reference`): a long
// render split into jobs that ran anywhere becomes the one render of all their samples. The
// inputs must be the same scene (fingerprint), camera and estimator settings, with sample
// ranges that do not overlap (snapshot/sample_ranges.h); the pixels merge exactly
// (film/snapshot_merge.h) and the statistics add up.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "io/exr.h"
#include "snapshot/sample_ranges.h"

namespace paprsek {

/// Why renders cannot be merged; the message names the files and the attribute.
class MergeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RenderFile {
  std::string path;  ///< for messages
  ExrImage image;
};

struct MergedRender {
  ExrImage image;
  std::vector<std::string> warnings;  ///< e.g. the scene was loaded from different paths
};

/// Throws MergeError.
MergedRender mergeRenders(const std::vector<RenderFile>& inputs);

/// The sample ranges a render holds: its `paprsek.sample_ranges`, or for files without one
/// the range given by its seed, first-sample and spp. Throws MergeError if it has neither.
std::vector<SampleRange> sampleRangesOf(const RenderFile& file);

/// True for the attributes that may differ between the parts of one render (statistics,
/// sample ranges, seed, spp target, time limit, threads).
bool isPerJobAttribute(const std::string& key);

}  // namespace paprsek
