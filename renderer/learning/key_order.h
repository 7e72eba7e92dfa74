// The learners' reduction order: the indices of n records sorted by a key, equal keys in
// record order (a stable LSD radix sort, 16 bits a pass over the key's low `bits`). The
// learners sum a tile's training samples in this order, so the sums do not depend on which
// thread rendered the tile, and sorting stays linear in the samples.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace paprsek::learning {

template <typename Key>
std::vector<uint32_t> orderByKey(size_t n, Key&& key, int bits) {
  std::vector<uint32_t> order(n), tmp(n);
  for (size_t i = 0; i < n; ++i) tmp[i] = uint32_t(i);
  std::vector<uint32_t> count(65537);
  for (int shift = 0; shift < bits; shift += 16) {
    std::fill(count.begin(), count.end(), 0u);
    for (const uint32_t i : tmp) ++count[((uint64_t(key(i)) >> shift) & 0xffffu) + 1];
    for (size_t b = 1; b < count.size(); ++b) count[b] += count[b - 1];
    for (const uint32_t i : tmp) order[count[(uint64_t(key(i)) >> shift) & 0xffffu]++] = i;
    std::swap(order, tmp);
  }
  return tmp;
}

}  // namespace paprsek::learning
