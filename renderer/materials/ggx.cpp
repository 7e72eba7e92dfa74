#include "materials/ggx.h"

#include <array>

#include "core/trig.h"

namespace paprsek::ggx {

vec3 sampleVisibleNormal(const vec3& wo, float alpha, vec2 u) {
  // Stretch the view vector to the hemisphere configuration.
  const vec3 vh = glm::normalize(vec3(alpha * wo.x, alpha * wo.y, wo.z));
  const float lensq = vh.x * vh.x + vh.y * vh.y;
  const vec3 t1 = lensq > 0.f ? vec3(-vh.y, vh.x, 0.f) / std::sqrt(lensq) : vec3(1.f, 0.f, 0.f);
  const vec3 t2 = glm::cross(vh, t1);
  // Uniform point on the disk, warped onto the projected visible half-disk.
  const float r = std::sqrt(u.x);
  const SinCos phi = sinCosTurns(u.y);
  const float p1 = r * phi.c;
  float p2 = r * phi.s;
  const float s = 0.5f * (1.f + vh.z);
  p2 = (1.f - s) * safeSqrt(1.f - p1 * p1) + s * p2;
  const vec3 nh = p1 * t1 + p2 * t2 + safeSqrt(1.f - p1 * p1 - p2 * p2) * vh;
  // Unstretch.
  return glm::normalize(vec3(alpha * nh.x, alpha * nh.y, std::max(1e-20f, nh.z)));
}

namespace {

constexpr int kN = 32;
// alpha axis: sqrt(alpha) in [0, 1]; cos axis: cos in [0, 1].
struct AlbedoTable {
  std::array<float, kN * kN> e{};
  AlbedoTable() {
    // E = expectation of G1(wi) under visible-normal sampling (the sample weight f cos / p with
    // C = 1). 16 x 16 stratified samples per cell: deterministic and smooth enough for a
    // survival probability, which only needs to be positive, not exact.
    constexpr int kS = 16;
    for (int ia = 0; ia < kN; ++ia) {
      const float sa = float(ia) / float(kN - 1);
      const float alpha = std::max(1e-4f, sa * sa);
      for (int ic = 0; ic < kN; ++ic) {
        const float c = std::max(1e-3f, float(ic) / float(kN - 1));
        const vec3 wo(std::sqrt(1.f - c * c), 0.f, c);
        double sum = 0.0;
        for (int i = 0; i < kS; ++i)
          for (int j = 0; j < kS; ++j) {
            const vec2 u((i + 0.5f) / kS, (j + 0.5f) / kS);
            const vec3 h = sampleVisibleNormal(wo, alpha, u);
            const vec3 wi = 2.f * glm::dot(wo, h) * h - wo;
            if (wi.z > 0.f) sum += G1(wi, alpha);
          }
        e[ia * kN + ic] = float(sum / (kS * kS));
      }
    }
  }
};

}  // namespace

float albedo(float alpha, float cosThetaO) {
  static const AlbedoTable table;
  const float fa = std::clamp(std::sqrt(std::max(alpha, 0.f)), 0.f, 1.f) * (kN - 1);
  const float fc = std::clamp(cosThetaO, 0.f, 1.f) * (kN - 1);
  const int ia = std::min(int(fa), kN - 2), ic = std::min(int(fc), kN - 2);
  const float ta = fa - ia, tc = fc - ic;
  const auto at = [&](int a, int c) { return table.e[a * kN + c]; };
  return (1 - ta) * ((1 - tc) * at(ia, ic) + tc * at(ia, ic + 1)) +
         ta * ((1 - tc) * at(ia + 1, ic) + tc * at(ia + 1, ic + 1));
}

}  // namespace paprsek::ggx
