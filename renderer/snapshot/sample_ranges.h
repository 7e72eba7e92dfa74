// Which samples a render holds: a list of (seed, first sample index, count) per pixel, written
// as the EXR attribute `paprsek.sample_ranges`, e.g. "0:0+256,0:512+256,7:0+64". Two renders are
// independent exactly when their ranges do not overlap (same seed and a shared sample index
// would repeat the very same random numbers), which is what `merge` checks.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace paprsek {

struct SampleRange {
  uint64_t seed = 0;
  uint64_t first = 0;
  uint64_t count = 0;
  uint64_t end() const { return first + count; }
  bool operator==(const SampleRange&) const = default;
};

std::string formatSampleRanges(const std::vector<SampleRange>& ranges);
/// nullopt if the text is not a valid list.
std::optional<std::vector<SampleRange>> parseSampleRanges(const std::string& text);

/// Sorted by (seed, first), empty ranges dropped, adjacent ranges of a seed joined.
std::vector<SampleRange> normalizeSampleRanges(std::vector<SampleRange> ranges);

/// The first pair of overlapping ranges between `a` and `b`, if any.
std::optional<std::pair<SampleRange, SampleRange>> findOverlap(const std::vector<SampleRange>& a,
                                                               const std::vector<SampleRange>& b);

/// The parts of `expected` that `have` does not cover, normalised (e.g. the samples a merge of
/// an incomplete set of jobs lacks). Empty when `have` holds every expected sample.
std::vector<SampleRange> missingSampleRanges(const std::vector<SampleRange>& expected,
                                             const std::vector<SampleRange>& have);

}  // namespace paprsek
