#include "learning/rrs_cache.h"

#include "learning/key_order.h"

#include <algorithm>
#include <cmath>

namespace paprsek::learning {

int directionBin(const vec3& d) {
  // Four bands of equal solid angle in z (equal steps of cos theta), and the four quadrants
  // of phi, which the signs of x and y give without an atan2.
  const int band = std::clamp(int((d.z + 1.f) * 2.f), 0, 3);  // NaN: 0
  const int quadrant = d.y >= 0.f ? (d.x >= 0.f ? 0 : 1) : (d.x < 0.f ? 2 : 3);
  return band + 4 * quadrant;
}

float rrsFactor(Survival strategy, const RrsCell& cell, const vec3& betaRel, float imageFactor) {
  if (!(cell.samples > 0.f)) return 1.f;
  const auto mean = [](const vec3& v) { return (v.x + v.y + v.z) * (1.f / 3.f); };
  if (strategy == Survival::Adrrs) {
    // The weight window of width 5 around the expected contribution 1 (Vorba and Krivanek
    // 2016, section 4: [2/(1+s), 2s/(1+s)]).
    const float expected = mean(betaRel * cell.lr);
    constexpr float kLow = 2.f / 6.f, kHigh = 10.f / 6.f;
    if (expected < kLow) return expected / kLow;
    if (expected > kHigh) return expected / kHigh;
    return 1.f;
  }
  const vec3 b2 = betaRel * betaRel;
  const float byMoment = std::sqrt(std::max(mean(b2 * cell.factorR), 0.f)) * imageFactor;
  const float byVariance = std::sqrt(std::max(mean(b2 * cell.factorS), 0.f)) * imageFactor;
  // The second moment decides roulette; splitting only where the variance agrees (a cell of
  // constant Lr has a second moment but no variance: splitting it would add cost and nothing
  // else). Where they disagree, neither.
  if (byMoment <= 1.f) return byMoment;
  return byVariance < 1.f ? 1.f : byVariance;
}

float clampFactor(float factor, int budget) {
  if (!std::isfinite(factor)) return 1.f;
  return std::clamp(factor, kMinFactor, std::min(kMaxFactor, float(std::max(budget, 1))));
}

const RrsCell& RrsState::lookup(const vec3& p, const vec3& d, uint32_t& key) const {
  const int bin = directionBin(d);
  const uint32_t leaf = tree.leafOf(p);
  key = leaf * kDirectionBins + uint32_t(bin);
  return cells[resolved.empty() ? size_t(bin) : resolved[key]];
}

void RrsState::resolve() {
  // Parents come before their children: one pass in node order.
  resolved.assign(cells.size(), 0);
  for (size_t n = 0; n < tree.nodeCount(); ++n)
    for (int b = 0; b < kDirectionBins; ++b) {
      const size_t i = n * kDirectionBins + b;
      resolved[i] = n == 0 || cells[i].samples >= kMinSamples
                        ? uint32_t(i)
                        : resolved[size_t(tree.parent(uint32_t(n))) * kDirectionBins + b];
    }
}

size_t RrsState::bytes() const {
  return sizeof(*this) + cells.capacity() * sizeof(RrsCell) +
         resolved.capacity() * sizeof(uint32_t) +
         pixelEstimate.capacity() * sizeof(vec3) + tree.nodeCount() * 12;
}

int rrsIterationEnd(int done) {
  int end = 1;
  while (end <= done && end < (1 << 30)) end = 2 * end + 1;
  return end;
}

RrsLearner::RrsLearner(Survival strategy, const vec3& lo, const vec3& hi, int width, int height,
                       int tileCount)
    : strategy_(strategy), width_(width), height_(height), tiles_(size_t(tileCount)) {
  auto s = std::make_shared<RrsState>();
  s->strategy = strategy;
  s->tree = SpatialTree(lo, hi);
  s->cells.assign(kDirectionBins, RrsCell{});
  s->width = width;
  s->height = height;
  state_ = std::move(s);
}

std::shared_ptr<const RrsState> RrsLearner::state() const {
  std::lock_guard lock(stateMutex_);
  return state_;
}

void RrsLearner::absorb(int tile, RrsTraining& t) {
  // Sorted by key, equal keys in sample order: the sums below are then the same whatever
  // thread rendered the tile.
  const std::vector<RrsRecord>& in = t.records;
  KeyedSums pass;
  for (const uint32_t i : orderByKey(in.size(), [&](uint32_t i) { return in[i].key; }, 32)) {
    const RrsRecord& r = in[i];
    if (pass.empty() || pass.back().first != r.key) pass.emplace_back(r.key, Sums{});
    Sums& s = pass.back().second;
    // Training data only steers the factors (any positive factor keeps the image unbiased):
    // a sample that is not finite is dropped rather than poisoning its cell.
    const dvec3 lr(r.lr);
    if (!std::isfinite(lr.x + lr.y + lr.z) || !std::isfinite(r.cost)) continue;
    s.samples += 1;
    s.cost += r.cost;
    s.sum += lr;
    s.sumSq += lr * lr;
  }
  Tile& dst = tiles_[size_t(tile)];
  std::lock_guard lock(dst.mutex);
  KeyedSums merged;
  merged.reserve(dst.sums.size() + pass.size());
  size_t i = 0, j = 0;
  while (i < dst.sums.size() || j < pass.size()) {
    if (j == pass.size() || (i < dst.sums.size() && dst.sums[i].first < pass[j].first)) {
      merged.push_back(dst.sums[i++]);
    } else if (i == dst.sums.size() || pass[j].first < dst.sums[i].first) {
      merged.push_back(pass[j++]);
    } else {
      merged.push_back(dst.sums[i++]);
      merged.back().second += pass[j++].second;
    }
  }
  dst.sums.swap(merged);
  if (std::isfinite(t.pixels.squareError)) dst.pixels += t.pixels;
  t.clear();
}

void RrsLearner::rebuild(const std::vector<vec3>& mean, int spp,
                         const std::function<void(RrsState&)>& finish) {
  const std::shared_ptr<const RrsState> prev = state();
  auto next = std::make_shared<RrsState>();
  next->strategy = strategy_;
  next->iteration = prev->iteration + 1;
  next->tree = prev->tree;
  next->width = width_;
  next->height = height_;

  // The iteration's statistics per node and bin: the leaves' from the tiles, in tile order,
  // then every node's children into it (children have higher indices than their parents).
  const size_t nodes = prev->tree.nodeCount();
  std::vector<Sums> sums(nodes * kDirectionBins);
  RrsPixelSums pixels;
  for (Tile& t : tiles_) {
    std::lock_guard lock(t.mutex);
    for (const auto& [key, s] : t.sums)
      if (key < sums.size()) sums[key] += s;
    pixels += t.pixels;
    t.sums.clear();
    t.sums.shrink_to_fit();
    t.pixels = {};
  }
  for (size_t n = nodes; n-- > 1;) {
    const size_t p = prev->tree.parent(uint32_t(n));
    for (int b = 0; b < kDirectionBins; ++b)
      sums[p * kDirectionBins + b] += sums[n * kDirectionBins + b];
  }

  // Where the leaves saw enough, finer cells for the next iteration. Their own cells start
  // empty: lookup() uses the parent's until they have learned.
  std::vector<double> leafWeight(nodes, 0.0);
  for (size_t n = 0; n < nodes; ++n)
    for (int b = 0; b < kDirectionBins; ++b)
      leafWeight[n] = std::max(leafWeight[n], sums[n * kDirectionBins + b].samples);
  next->tree.refine(leafWeight, kSplitSamples, kMaxNodes, kMaxTreeDepth);

  next->cells.assign(next->tree.nodeCount() * kDirectionBins, RrsCell{});
  for (size_t i = 0; i < sums.size(); ++i) {
    const Sums& s = sums[i];
    if (!(s.samples > 0)) continue;
    RrsCell& c = next->cells[i];
    const dvec3 m1 = s.sum / s.samples, m2 = s.sumSq / s.samples;
    const double cost = s.cost / s.samples;
    c.samples = float(s.samples);
    c.lr = vec3(m1);
    // A cell where no continuation traced a ray (every BSDF sample failed) has no cost to
    // weigh against: it learns nothing (factor 1).
    if (cost > 0) {
      c.factorR = vec3(m2 / cost);
      c.factorS = vec3(glm::max(m2 - m1 * m1, dvec3(0.0)) / cost);
    } else {
      c.samples = 0.f;
    }
  }

  // The pixel estimate: the film's mean, box-filtered.
  if (mean.size() == size_t(width_) * size_t(height_)) {
    const int r = spp < 16 ? 2 : 1;
    std::vector<vec3> rows(mean.size());
    next->pixelEstimate.resize(mean.size());
    const auto finite = [](const vec3& v) { return std::isfinite(v.x + v.y + v.z) ? v : vec3(0.f); };
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) {
        vec3 sum(0.f);
        const int x0 = std::max(x - r, 0), x1 = std::min(x + r, width_ - 1);
        for (int i = x0; i <= x1; ++i) sum += finite(mean[size_t(y) * width_ + i]);
        rows[size_t(y) * width_ + x] = sum / float(x1 - x0 + 1);
      }
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) {
        vec3 sum(0.f);
        const int y0 = std::max(y - r, 0), y1 = std::min(y + r, height_ - 1);
        for (int j = y0; j <= y1; ++j) sum += rows[size_t(j) * width_ + x];
        next->pixelEstimate[size_t(y) * width_ + x] = glm::max(sum / float(y1 - y0 + 1), vec3(0.f));
      }
  }

  // sqrt(C_px / V_px).
  double squareError = pixels.squareError, samples = pixels.errorSamples;
  for (const double e : pixels.largest)
    if (e > 0 && samples > 1) squareError -= e, samples -= 1;
  squareError = std::max(squareError, 0.0);
  if (!(samples > 0) && spp == 1 && !next->pixelEstimate.empty()) {
    squareError = 0;
    for (size_t i = 0; i < mean.size(); ++i) {
      const vec3 d = (mean[i] - next->pixelEstimate[i]) / (next->pixelEstimate[i] + 0.01f);
      const vec3 e = d * d;
      if (std::isfinite(e.x + e.y + e.z)) squareError += (double(e.x) + e.y + e.z) / 3.0;
    }
    samples = double(mean.size());
  }
  const double pixelCost = pixels.samples > 0 ? pixels.cost / pixels.samples : 0;
  const double f = samples > 0 && squareError > 0 && pixelCost > 0
                       ? std::sqrt(pixelCost / (squareError / samples))
                       : 1.0;
  next->imageFactor = std::isfinite(f) && f > 0 ? float(f) : 1.f;
  for (int b = 0; b < kDirectionBins; ++b) next->stats.continuations += sums[size_t(b)].samples;
  next->stats.cameraSamples = pixels.samples;
  next->stats.raysPerSample = pixelCost;
  next->stats.relativeSecondMoment = samples > 0 ? squareError / samples : 0;
  next->resolve();
  if (finish) finish(*next);
  std::lock_guard lock(stateMutex_);
  state_ = std::move(next);
}

}  // namespace paprsek::learning
