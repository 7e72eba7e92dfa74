// The learners' reduction order: the indices of n records sorted by a key, equal keys in
// record order (a stable LSD radix sort on the key's low `bits`, a byte a pass). The learners
// sum a tile's training samples in this order, so the sums do not depend on which thread
// rendered the tile, and sorting stays linear in the samples. A byte that is the same in every
// key is skipped (the high bits of a small tree's node numbers, most passes).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace paprsek::learning {

template <typename Key>
std::vector<uint32_t> orderByKey(size_t n, Key&& key, int bits) {
  std::vector<std::pair<uint64_t, uint32_t>> a(n), b(n);
  const uint64_t mask = bits >= 64 ? ~uint64_t(0) : (uint64_t(1) << bits) - 1;
  uint64_t anyOne = 0, allOne = mask;
  for (size_t i = 0; i < n; ++i) {
    a[i] = {uint64_t(key(uint32_t(i))) & mask, uint32_t(i)};
    anyOne |= a[i].first;
    allOne &= a[i].first;
  }
  std::array<uint32_t, 257> count;
  for (int shift = 0; shift < bits; shift += 8) {
    if ((((anyOne ^ allOne) >> shift) & 0xffu) == 0) continue;  // one value of this byte
    count.fill(0u);
    for (const auto& e : a) ++count[((e.first >> shift) & 0xffu) + 1];
    for (size_t d = 1; d < count.size(); ++d) count[d] += count[d - 1];
    for (const auto& e : a) b[count[(e.first >> shift) & 0xffu]++] = e;
    std::swap(a, b);
  }
  std::vector<uint32_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = a[i].second;
  return order;
}

}  // namespace paprsek::learning
