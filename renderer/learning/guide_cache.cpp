#include "learning/guide_cache.h"

#include "learning/key_order.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace paprsek::learning {

void ShareSums::add(const GuideRecord& r) {
  if (!(r.pdfGuide >= 0.f)) return;  // the guide was not read there
  samples += 1;
  if (!(r.e2 > 0.f) || !std::isfinite(r.e2) || !(r.pdfMix > 0.f) || !std::isfinite(r.pdfMix))
    return;  // a zero contributes nothing whatever the share; bad data nothing at all
  for (size_t j = 0; j < kShareGrid.size(); ++j) {
    const double a = kShareGrid[j];
    const double q = a * double(r.pdfBsdf) + (1.0 - a) * double(r.pdfGuide);
    // A share under which the direction could not be drawn, yet it carried light: that
    // share would miss it (an infinite moment).
    moment[j] += q > 0.0 ? double(r.e2) * r.pdfMix / q : std::numeric_limits<double>::infinity();
  }
}

float ShareSums::best() const {
  size_t b = kShareGrid.size() - 1;
  for (size_t j = kShareGrid.size() - 1; j-- > 0;)
    if (moment[j] < moment[b]) b = j;
  return kShareGrid[b];
}

size_t GuideState::bytes() const {
  size_t b = sizeof(*this) + tree.nodeCount() * 12 + bsdfShare.capacity() * sizeof(float);
  for (const DTree& t : trees) b += sizeof(DTree) + t.bytes();
  return b;
}

GuideLearner::GuideLearner(const vec3& lo, const vec3& hi, int tileCount, float bsdfShare,
                           bool learnShare)
    : tiles_(size_t(tileCount)), initialShare_(bsdfShare), learnShare_(learnShare) {
  auto s = std::make_shared<GuideState>();
  s->tree = SpatialTree(lo, hi);
  s->trees.assign(kGuideFaces, DTree());
  s->bsdfShare.assign(kGuideFaces, bsdfShare);
  state_ = std::move(s);
}

std::shared_ptr<const GuideState> GuideLearner::state() const {
  std::lock_guard lock(stateMutex_);
  return state_;
}

namespace {

// The union of two key-sorted lists, a key in both with a's value += b's.
template <typename K, typename V>
std::vector<std::pair<K, V>> mergeSorted(const std::vector<std::pair<K, V>>& a,
                                         const std::vector<std::pair<K, V>>& b) {
  std::vector<std::pair<K, V>> out;
  out.reserve(a.size() + b.size());
  size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && a[i].first < b[j].first)) {
      out.push_back(a[i++]);
    } else if (i == a.size() || b[j].first < a[i].first) {
      out.push_back(b[j++]);
    } else {
      out.push_back(a[i++]);
      out.back().second += b[j++].second;
    }
  }
  return out;
}

}  // namespace

void GuideLearner::absorb(int tile, std::vector<GuideRecord>& records) {
  // Sorted by key, equal keys in sample order: the sums are the same whatever thread rendered
  // the tile.
  const auto keyOf = [&](uint32_t i) {
    return (uint64_t(records[i].leaf) << 32) | records[i].cell;
  };
  std::vector<std::pair<uint64_t, Acc>> pass;
  std::vector<std::pair<uint32_t, ShareSums>> passShares;
  for (const uint32_t i : orderByKey(records.size(), keyOf, 48)) {
    const uint64_t key = keyOf(i);
    if (learnShare_) {
      if (passShares.empty() || passShares.back().first != records[i].leaf)
        passShares.emplace_back(records[i].leaf, ShareSums{});
      passShares.back().second.add(records[i]);
    }
    const float w = records[i].weight;
    if (!(w >= 0.f) || !std::isfinite(w)) continue;  // a zero still counts as a sample
    if (pass.empty() || pass.back().first != key) pass.emplace_back(key, Acc{});
    pass.back().second.sum += w;
    pass.back().second.samples += 1;
  }
  records.clear();
  Tile& t = tiles_[size_t(tile)];
  std::lock_guard lock(t.mutex);
  t.runs.push_back(Run{std::move(pass), std::move(passShares), 1});
  // Two runs of as many passes merge, the earlier one's sums first: the grouping of each
  // sum follows from the tile's pass count alone.
  while (t.runs.size() >= 2 && t.runs[t.runs.size() - 2].passes == t.runs.back().passes) {
    Run later = std::move(t.runs.back());
    t.runs.pop_back();
    Run& earlier = t.runs.back();
    earlier.sums = mergeSorted(earlier.sums, later.sums);
    earlier.shares = mergeSorted(earlier.shares, later.shares);
    earlier.passes += later.passes;
  }
}

void GuideLearner::rebuild() {
  const std::shared_ptr<const GuideState> prev = state();
  // This iteration's energies in the structure it sampled with: tiles in tile order.
  std::vector<DTree> recording;
  recording.reserve(prev->trees.size());
  for (const DTree& t : prev->trees) recording.push_back(t.emptied());
  std::vector<double> samples(prev->tree.nodeCount(), 0.0);  // per spatial node
  std::vector<ShareSums> shares(learnShare_ ? prev->trees.size() : 0);
  for (Tile& t : tiles_) {
    std::lock_guard lock(t.mutex);
    for (const Run& run : t.runs) {
      for (const auto& [leaf, sums] : run.shares)
        if (leaf < shares.size()) shares[leaf] += sums;
      for (const auto& [key, acc] : run.sums) {
        const uint32_t bin = uint32_t(key >> 32);
        if (bin >= recording.size()) continue;
        recording[bin].addToCell(uint32_t(key), acc.sum);
        samples[bin / kGuideFaces] += acc.samples;
      }
    }
    std::vector<Run>().swap(t.runs);
  }
  auto next = std::make_shared<GuideState>();
  next->iteration = prev->iteration + 1;
  next->tree = prev->tree;
  next->trees.resize(prev->trees.size());
  next->bsdfShare = prev->bsdfShare;
  for (size_t n = 0; n < recording.size(); ++n) {
    if (!prev->tree.isLeaf(uint32_t(n / kGuideFaces))) continue;
    // The share that would have made this iteration's estimates the least noisy, judged
    // with the guide it sampled (the first trained iteration keeps the initial share: the
    // untrained guide is not the one the next iteration samples).
    if (learnShare_ && prev->trained() && shares[n].samples >= kShareMinSamples)
      next->bsdfShare[n] = shares[n].best();
    recording[n].sumUp();
    // Each leaf's energy over the square of twice its side (a sample's box, its leaf's size).
    if (recording[n].energy() > 0) recording[n] = recording[n].filtered();
    // A leaf that learned nothing this time keeps what it knew.
    next->trees[n] = recording[n].energy() > 0 ? recording[n].refined() : prev->trees[n];
  }
  // Finer cells where the samples were many: children start from their parent's tree.
  const size_t before = next->tree.nodeCount();
  // The paper's threshold, c sqrt(2^k) after iteration k: the leaves grow as the square root
  // of the iterations' doubling budgets (a constant c split a 512 x 512 film's octree into
  // 8,000 nodes, 155 MiB of trees, by 32 spp).
  next->tree.refine(samples, kGuideSplitSamples * std::sqrt(std::ldexp(1.0, prev->iteration)),
                    kGuideMaxNodes, 20);
  next->trees.resize(next->tree.nodeCount() * kGuideFaces);
  next->bsdfShare.resize(next->tree.nodeCount() * kGuideFaces);
  for (size_t n = before; n < next->tree.nodeCount(); ++n)
    for (uint32_t f = 0; f < kGuideFaces; ++f) {
      const size_t from = next->tree.parent(uint32_t(n)) * kGuideFaces + f;
      next->trees[n * kGuideFaces + f] = next->trees[from];
      next->bsdfShare[n * kGuideFaces + f] = next->bsdfShare[from];
    }
  std::lock_guard lock(stateMutex_);
  state_ = std::move(next);
}

}  // namespace paprsek::learning
