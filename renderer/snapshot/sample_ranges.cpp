#include "snapshot/sample_ranges.h"

#include <algorithm>
#include <charconv>

namespace paprsek {
namespace {

bool parseU64(const std::string& s, size_t b, size_t e, uint64_t& out) {
  if (b >= e) return false;
  const auto [p, ec] = std::from_chars(s.data() + b, s.data() + e, out);
  return ec == std::errc() && p == s.data() + e;
}

}  // namespace

std::string formatSampleRanges(const std::vector<SampleRange>& ranges) {
  std::string out;
  for (const SampleRange& r : ranges) {
    if (!out.empty()) out += ',';
    out += std::to_string(r.seed) + ':' + std::to_string(r.first) + '+' + std::to_string(r.count);
  }
  return out;
}

std::optional<std::vector<SampleRange>> parseSampleRanges(const std::string& text) {
  std::vector<SampleRange> out;
  size_t b = 0;
  while (b < text.size()) {
    size_t e = text.find(',', b);
    if (e == std::string::npos) e = text.size();
    const size_t colon = text.find(':', b), plus = text.find('+', b);
    SampleRange r;
    if (colon >= e || plus >= e || plus < colon || !parseU64(text, b, colon, r.seed) ||
        !parseU64(text, colon + 1, plus, r.first) || !parseU64(text, plus + 1, e, r.count))
      return std::nullopt;
    out.push_back(r);
    b = e + 1;
    if (e + 1 == text.size()) return std::nullopt;  // trailing comma
  }
  return out;
}

std::vector<SampleRange> normalizeSampleRanges(std::vector<SampleRange> ranges) {
  std::erase_if(ranges, [](const SampleRange& r) { return r.count == 0; });
  std::sort(ranges.begin(), ranges.end(), [](const SampleRange& a, const SampleRange& b) {
    return a.seed != b.seed ? a.seed < b.seed : a.first < b.first;
  });
  std::vector<SampleRange> out;
  for (const SampleRange& r : ranges) {
    if (!out.empty() && out.back().seed == r.seed && out.back().end() == r.first)
      out.back().count += r.count;
    else
      out.push_back(r);
  }
  return out;
}

std::optional<std::pair<SampleRange, SampleRange>> findOverlap(const std::vector<SampleRange>& a,
                                                               const std::vector<SampleRange>& b) {
  for (const SampleRange& x : a)
    for (const SampleRange& y : b)
      if (x.seed == y.seed && x.first < y.end() && y.first < x.end()) return std::make_pair(x, y);
  return std::nullopt;
}

std::vector<SampleRange> missingSampleRanges(const std::vector<SampleRange>& expected,
                                             const std::vector<SampleRange>& have) {
  const std::vector<SampleRange> got = normalizeSampleRanges(have);
  std::vector<SampleRange> out;
  for (const SampleRange& e : normalizeSampleRanges(expected)) {
    uint64_t at = e.first;  // the expected samples before `at` are accounted for
    for (const SampleRange& h : got) {
      if (h.seed != e.seed || h.end() <= at || h.first >= e.end()) continue;
      if (h.first > at) out.push_back({e.seed, at, h.first - at});
      at = std::max(at, h.end());
    }
    if (at < e.end()) out.push_back({e.seed, at, e.end() - at});
  }
  return normalizeSampleRanges(out);
}

}  // namespace paprsek
