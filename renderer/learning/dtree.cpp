#include "learning/dtree.h"

#include <algorithm>
#include <cmath>

namespace paprsek::learning {

float atan2Positive(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float hi = std::max(ax, ay), lo = std::min(ax, ay);
  if (!(ax + ay > 0.f)) return 0.f;  // also NaN
  float t = lo / hi, base = 0.f;  // atan(lo / hi) in [0, pi / 4]
  if (t > 0.414213562f) {  // tan(pi / 8): atan(t) = pi / 4 + atan((t - 1) / (t + 1))
    t = (t - 1.f) / (t + 1.f);
    base = 0.25f * kPi;
  }
  const float z = t * t;
  float a = base + ((((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z -
                     3.33329491539e-1f) * z * t + t);
  if (ay > ax) a = 0.5f * kPi - a;  // the octant above the diagonal
  if (x < 0.f) a = kPi - a;
  if (y < 0.f) a = 2.f * kPi - a;
  return a;
}

vec2 directionToSquare(const vec3& d) {
  const float cosTheta = std::clamp(d.z, -1.f, 1.f);
  const float phi = atan2Positive(d.y, d.x);
  const vec2 p((cosTheta + 1.f) * 0.5f, phi * (0.5f / kPi));
  // Just below 1: a quadrant test p >= 0.5 must never see 1 (NaN goes to 0).
  constexpr float kBelowOne = 0x1.fffffep-1f;
  return vec2(std::clamp(std::isnan(p.x) ? 0.f : p.x, 0.f, kBelowOne),
              std::clamp(std::isnan(p.y) ? 0.f : p.y, 0.f, kBelowOne));
}

vec3 squareToDirection(const vec2& p) {
  const float cosTheta = 2.f * p.x - 1.f;
  const float sinTheta = std::sqrt(std::max(0.f, 1.f - cosTheta * cosTheta));
  float sinPhi, cosPhi;
  ::sincosf(2.f * kPi * p.y, &sinPhi, &cosPhi);
  return vec3(sinTheta * cosPhi, sinTheta * sinPhi, cosTheta);
}

DTree::DTree() : nodes_(1), energy_(1, Energy{}) {}

int DTree::quadrant(vec2& p) {
  const int qx = p.x >= 0.5f, qy = p.y >= 0.5f;
  p.x = p.x * 2.f - float(qx);
  p.y = p.y * 2.f - float(qy);
  return qx | (qy << 1);
}

vec3 DTree::sample(vec2 u, float& pdf, uint32_t& cell) const {
  vec2 origin(0.f);
  float size = 1.f;
  float density = 1.f / (4.f * kPi);
  uint32_t n = 0;
  for (;;) {
    const Node& node = nodes_[n];
    // u.x picks the half in u, then u.y the quadrant within it, each by its share: a 2D warp
    // that keeps the stratification of u (a node without energy: uniform, shares 1/4).
    const std::array<float, 4>& sc = node.scale;
    const float pLeft = (sc[0] + sc[2]) * 0.25f;
    int qx;
    if (u.x < pLeft) {
      qx = 0;
      u.x = u.x / pLeft;
    } else {
      qx = 1;
      u.x = (u.x - pLeft) / (1.f - pLeft);
    }
    const float a = sc[qx], b = sc[qx | 2];
    const float pLow = a + b > 0.f ? a / (a + b) : 0.5f;
    int qy;
    if (u.y < pLow) {
      qy = 0;
      u.y = u.y / pLow;
    } else {
      qy = 1;
      u.y = (u.y - pLow) / (1.f - pLow);
    }
    u = glm::clamp(u, vec2(0.f), vec2(0x1.fffffep-1f));
    const int q = qx | (qy << 1);
    size *= 0.5f;
    origin += vec2(float(qx), float(qy)) * size;
    density *= sc[q];
    if (!node.child[q]) {
      cell = n * 4 + uint32_t(q);
      break;
    }
    n = node.child[q];
  }
  pdf = density;
  return squareToDirection(origin + u * size);
}

float DTree::walk(vec2 p, uint32_t& cell) const {
  float density = 1.f / (4.f * kPi);
  uint32_t n = 0;
  for (;;) {
    const Node& node = nodes_[n];
    const int q = quadrant(p);
    density *= node.scale[q];
    if (!node.child[q]) {
      cell = n * 4 + uint32_t(q);
      return density;
    }
    n = node.child[q];
  }
}

float DTree::pdfSquare(vec2 p) const {
  uint32_t cell;
  return walk(p, cell);
}

float DTree::pdf(const vec3& d, uint32_t& cell) const { return walk(directionToSquare(d), cell); }

void DTree::record(const vec3& d, float weight) {
  if (!(weight > 0.f) || !std::isfinite(weight)) return;
  vec2 p = directionToSquare(d);
  uint32_t n = 0;
  for (;;) {
    const int q = quadrant(p);
    energy_[n][q] += weight;
    if (!nodes_[n].child[q]) return;
    n = nodes_[n].child[q];
  }
}

DTree DTree::emptied() const {
  DTree t = *this;
  for (Energy& e : t.energy_) e = {};  // (the scales stay: it samples as this one)
  return t;
}

void DTree::deposit(uint32_t n, vec2 o, float size, vec2 lo, vec2 hi, double density) {
  const float half = size * 0.5f;
  for (int q = 0; q < 4; ++q) {
    const vec2 qo = o + vec2(float(q & 1), float(q >> 1)) * half;
    const double w = double(std::min(hi.x, qo.x + half)) - std::max(lo.x, qo.x);
    const double h = double(std::min(hi.y, qo.y + half)) - std::max(lo.y, qo.y);
    if (!(w > 0.0) || !(h > 0.0)) continue;
    if (const uint32_t c = nodes_[n].child[q])
      deposit(c, qo, half, lo, hi, density);
    else
      energy_[n][q] += float(density * w * h);
  }
}

DTree DTree::filtered() const {
  DTree out = emptied();
  // Every leaf of this tree, with its square: a walk from the root.
  struct Item {
    uint32_t n;
    vec2 o;
    float size;
  };
  std::vector<Item> stack{{0u, vec2(0.f), 1.f}};
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    const float half = it.size * 0.5f;
    for (int q = 0; q < 4; ++q) {
      const vec2 qo = it.o + vec2(float(q & 1), float(q >> 1)) * half;
      if (const uint32_t c = nodes_[it.n].child[q]) {
        stack.push_back({c, qo, half});
        continue;
      }
      const double e = energy_[it.n][q];
      if (!(e > 0.0)) continue;
      // The box: the leaf's square grown by half its side each way, clipped in u, its area
      // within the square (so the leaf's energy is kept whole).
      const vec2 lo = qo - vec2(half * 0.5f), hi = qo + vec2(half * 1.5f);
      const float ulo = std::max(lo.x, 0.f), uhi = std::min(hi.x, 1.f);
      const double density = e / (double(uhi - ulo) * (hi.y - lo.y));
      // v wraps: the parts of the box below 0 and above 1 land at the other end.
      for (const float shift : {-1.f, 0.f, 1.f}) {
        const vec2 plo(ulo, lo.y + shift), phi(uhi, hi.y + shift);
        if (phi.y > 0.f && plo.y < 1.f) out.deposit(0, vec2(0.f), 1.f, plo, phi, density);
      }
    }
  }
  out.sumUp();
  return out;
}

uint32_t DTree::leafCell(const vec3& d) const {
  uint32_t cell;
  walk(directionToSquare(d), cell);
  return cell;
}

void DTree::addToCell(uint32_t cell, double weight) {
  if (cell / 4 < nodes_.size() && weight > 0 && std::isfinite(weight))
    energy_[cell / 4][cell % 4] += float(weight);
}

void DTree::sumUp() {
  // Children come after their parents: from the last node back, each quadrant that has a
  // child takes that child's sum.
  for (size_t n = nodes_.size(); n-- > 0;)
    for (int q = 0; q < 4; ++q)
      if (const uint32_t c = nodes_[n].child[q]) energy_[n][q] = float(sum(c));
}

int DTree::depth() const {
  // Nodes are created parent first: a child's depth is its parent's plus one.
  std::vector<int> d(nodes_.size(), 1);
  int deepest = 1;
  for (size_t n = 0; n < nodes_.size(); ++n)
    for (const uint32_t c : nodes_[n].child)
      if (c) deepest = std::max(deepest, d[c] = d[n] + 1);
  return deepest;
}

// Fills node `dst` of this tree from the square that node `src` of `from` covers (src = ~0u:
// a leaf of `from` whose energy, times srcScale, spreads evenly over the square).
void DTree::build(const DTree& from, uint32_t src, double srcScale, uint32_t dst, int depth,
                  double total, float splitShare, int maxDepth) {
  for (int q = 0; q < 4; ++q) {
    const bool real = src != ~0u;
    const double e = real ? from.energy_[src][q] : srcScale / 4.0;
    energy_[dst][q] = float(e);
    if (depth >= maxDepth || !(e > splitShare * total)) continue;
    const uint32_t c = uint32_t(nodes_.size());
    nodes_.emplace_back();
    energy_.emplace_back();
    nodes_[dst].child[q] = c;
    const uint32_t srcChild = real && from.nodes_[src].child[q] ? from.nodes_[src].child[q] : ~0u;
    build(from, srcChild, e, c, depth + 1, total, splitShare, maxDepth);
  }
}

DTree DTree::refined(float splitShare, int maxDepth) const {
  DTree out;
  const double total = energy();
  if (!(total > 0.0)) return out;
  out.build(*this, 0, total, 0, 1, total, splitShare, maxDepth);
  out.rescale();
  return out;
}

void DTree::rescale() {
  for (uint32_t n = 0; n < nodes_.size(); ++n) {
    const double s = sum(n);
    for (int q = 0; q < 4; ++q)
      nodes_[n].scale[q] = s > 0.0 ? float(4.0 * energy_[n][q] / s) : 1.f;
  }
}

}  // namespace paprsek::learning
