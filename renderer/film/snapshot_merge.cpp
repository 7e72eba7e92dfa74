#include "film/snapshot_merge.h"

namespace paprsek {
namespace {

bool allHave(const std::vector<const FilmSnapshot*>& in,
             const std::vector<vec3>& (*layer)(const FilmSnapshot&)) {
  for (const FilmSnapshot* s : in)
    if (layer(*s).size() != s->mean.size()) return false;
  return true;
}

/// Count-weighted mean of one layer at pixel i.
vec3 weightedMean(const std::vector<const FilmSnapshot*>& in, size_t i, double total,
                  const std::vector<vec3>& (*layer)(const FilmSnapshot&)) {
  dvec3 sum(0.0);
  for (const FilmSnapshot* s : in) sum += double(s->spp[i]) * dvec3(layer(*s)[i]);
  return total > 0 ? vec3(sum / total) : vec3(0.f);
}

}  // namespace

FilmSnapshot mergeSnapshots(const std::vector<const FilmSnapshot*>& in) {
  FilmSnapshot out;
  if (in.empty()) return out;
  out.width = in[0]->width;
  out.height = in[0]->height;
  const size_t n = in[0]->mean.size();
  using Layer = const std::vector<vec3>& (*)(const FilmSnapshot&);
  const Layer variance = [](const FilmSnapshot& s) -> const std::vector<vec3>& {
    return s.variance;
  };
  const Layer albedo = [](const FilmSnapshot& s) -> const std::vector<vec3>& { return s.albedo; };
  const Layer normal = [](const FilmSnapshot& s) -> const std::vector<vec3>& { return s.normal; };
  const bool hasVariance = allHave(in, variance);
  const bool hasAlbedo = allHave(in, albedo), hasNormal = allHave(in, normal);
  bool hasParts[kPartCount];
  for (int p = 0; p < kPartCount; ++p) {
    hasParts[p] = true;
    for (const FilmSnapshot* s : in) hasParts[p] = hasParts[p] && s->parts[p].size() == n;
  }

  out.mean.resize(n);
  out.spp.resize(n);
  if (hasVariance) out.variance.resize(n);
  if (hasAlbedo) out.albedo.resize(n);
  if (hasNormal) out.normal.resize(n);
  for (int p = 0; p < kPartCount; ++p)
    if (hasParts[p]) out.parts[p].resize(n);

  for (size_t i = 0; i < n; ++i) {
    double total = 0;
    dvec3 sum(0.0);
    for (const FilmSnapshot* s : in) {
      total += s->spp[i];
      sum += double(s->spp[i]) * dvec3(s->mean[i]);
    }
    const dvec3 mean = total > 0 ? sum / total : dvec3(0.0);
    out.mean[i] = vec3(mean);
    out.spp[i] = uint32_t(total);
    if (hasVariance) {
      dvec3 m2(0.0);  // sum of squared deviations from the merged mean
      for (const FilmSnapshot* s : in) {
        const double k = s->spp[i];
        if (k == 0) continue;
        const dvec3 d = dvec3(s->mean[i]) - mean;
        m2 += (k > 1 ? (k - 1) * dvec3(s->variance[i]) : dvec3(0.0)) + k * d * d;
      }
      out.variance[i] = total > 1 ? vec3(glm::max(dvec3(0.0), m2 / (total - 1))) : vec3(0.f);
    }
    for (int p = 0; p < kPartCount; ++p) {
      if (!hasParts[p]) continue;
      dvec3 ps(0.0);
      for (const FilmSnapshot* s : in) ps += double(s->spp[i]) * dvec3(s->parts[p][i]);
      out.parts[p][i] = total > 0 ? vec3(ps / total) : vec3(0.f);
    }
    if (hasAlbedo) out.albedo[i] = weightedMean(in, i, total, albedo);
    if (hasNormal) out.normal[i] = weightedMean(in, i, total, normal);
  }
  for (const FilmSnapshot* s : in) {
    out.invalidSamples += s->invalidSamples;
    out.totalSamples += s->totalSamples;
  }
  return out;
}

}  // namespace paprsek
