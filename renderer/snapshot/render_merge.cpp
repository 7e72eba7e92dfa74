#include "snapshot/render_merge.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <map>
#include <set>

#include "film/snapshot_merge.h"
#include "snapshot/snapshot.h"

namespace paprsek {
namespace {

// Statistics that add up over the parts.
const char* const kSummedInt[] = {"paprsek.spp",          "paprsek.samples",
                                  "paprsek.rays",         "paprsek.invalid_samples",
                                  "paprsek.capped_paths", "paprsek.merged_from"};
const char* const kPerJob[] = {"paprsek.seconds",        "paprsek.cpu_seconds",
                               "paprsek.sample_ranges",
                               "paprsek.scene",  // a path: the fingerprint says what it is
                               "paprsek.setting.seed",   "paprsek.setting.first-sample",
                               "paprsek.setting.spp",    "paprsek.setting.time",
                               "paprsek.setting.threads", "paprsek.partial_layers",
                               "paprsek.target_relmse",  "paprsek.estimated_relmse",
                               // a learned survival's cache: each job learned its own
                               "paprsek.learned_iterations", "paprsek.learned_nodes",
                               "paprsek.learned_bytes", "paprsek.guide_nodes",
                               "paprsek.guide_bytes"};

uint64_t attrU64(const RenderFile& f, const std::string& key, uint64_t fallback) {
  const std::string* v = f.image.attribute(key);
  if (!v) return fallback;
  uint64_t out = 0;
  const auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
  if (ec != std::errc() || p != v->data() + v->size())
    throw MergeError(f.path + ": attribute " + key + " = '" + *v + "' is not a count");
  return out;
}

double attrDouble(const RenderFile& f, const std::string& key) {
  const std::string* v = f.image.attribute(key);
  return v ? std::strtod(v->c_str(), nullptr) : 0.0;
}

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::map<std::string, std::string> identity(const ExrImage& img) {
  std::map<std::string, std::string> m;
  for (const auto& [k, v] : img.attributes)
    if (k.rfind("paprsek.", 0) == 0 && !isPerJobAttribute(k)) m[k] = v;
  return m;
}

void checkSameRender(const RenderFile& a, const RenderFile& b) {
  if (a.image.width != b.image.width || a.image.height != b.image.height)
    throw MergeError(b.path + " is " + std::to_string(b.image.width) + " x " +
                     std::to_string(b.image.height) + " but " + a.path + " is " +
                     std::to_string(a.image.width) + " x " + std::to_string(a.image.height));
  const auto ia = identity(a.image), ib = identity(b.image);
  for (const auto& [k, v] : ia) {
    const auto it = ib.find(k);
    if (it == ib.end())
      throw MergeError(b.path + " has no attribute " + k + " (" + a.path + " has '" + v +
                       "'): not renders of the same scene and settings");
    if (it->second != v) {
      const std::string what = k == "paprsek.scene_fingerprint"     ? "different scenes"
                               : k == "paprsek.version"             ? "different program versions"
                               : k.rfind("paprsek.camera.", 0) == 0 ? "different cameras"
                                                                    : "different settings";
      throw MergeError(what + ": " + k + " is '" + v + "' in " + a.path + " but '" + it->second +
                       "' in " + b.path);
    }
  }
  for (const auto& [k, v] : ib)
    if (!ia.count(k))
      throw MergeError(a.path + " has no attribute " + k + " (" + b.path + " has '" + v +
                       "'): not renders of the same scene and settings");
}

// Independently scrambled replicates: every input one sample range of its own seed, all of the
// same length, at least two. Then the spread of their means estimates the variance of the
// merged mean whatever the sampler (under sobol the pooled per-sample variance does not):
// sum_k (m_k - m)^2 / (K (K - 1)) per pixel and channel. Returns K, or 0 (no estimate).
int addReplicateVariance(const std::vector<std::vector<SampleRange>>& each,
                         const std::vector<FilmSnapshot>& snaps, FilmSnapshot& merged) {
  const size_t K = snaps.size();
  if (K < 2) return 0;
  std::set<uint64_t> seeds;
  for (const auto& r : each) {
    if (r.size() != 1 || r[0].count != each[0][0].count) return 0;
    seeds.insert(r[0].seed);
  }
  if (seeds.size() != K) return 0;
  const size_t n = merged.mean.size();
  merged.meanVariance.assign(n, vec3(0.f));
  for (size_t i = 0; i < n; ++i) {
    dvec3 sum(0.0), sum2(0.0);
    for (const FilmSnapshot& s : snaps) {
      const dvec3 m(s.mean[i]);
      sum += m;
      sum2 += m * m;
    }
    const dvec3 mean = sum / double(K);
    const dvec3 ss = glm::max(sum2 - double(K) * mean * mean, dvec3(0.0));
    merged.meanVariance[i] = vec3(ss / (double(K) * double(K - 1)));
  }
  return int(K);
}

std::string describeRange(const SampleRange& r) {
  return "seed " + std::to_string(r.seed) + ", samples " + std::to_string(r.first) + ".." +
         std::to_string(r.end() - 1);
}

}  // namespace

bool isPerJobAttribute(const std::string& key) {
  for (const char* k : kSummedInt)
    if (key == k) return true;
  for (const char* k : kPerJob)
    if (key == k) return true;
  return false;
}

std::vector<SampleRange> sampleRangesOf(const RenderFile& f) {
  if (const std::string* v = f.image.attribute("paprsek.sample_ranges")) {
    auto r = parseSampleRanges(*v);
    if (!r)
      throw MergeError(f.path + ": attribute paprsek.sample_ranges = '" + *v +
                       "' is not a list of seed:first+count");
    return normalizeSampleRanges(*r);
  }
  if (!f.image.attribute("paprsek.spp"))
    throw MergeError(f.path + ": no paprsek.spp attribute: not a paprsek render");
  return normalizeSampleRanges(
      {{attrU64(f, "paprsek.setting.seed", 0), attrU64(f, "paprsek.setting.first-sample", 0),
        attrU64(f, "paprsek.spp", 0)}});
}

MergedRender mergeRenders(const std::vector<RenderFile>& in) {
  if (in.empty()) throw MergeError("nothing to merge");
  MergedRender out;
  std::vector<SampleRange> ranges;
  std::vector<std::vector<SampleRange>> each;
  std::set<std::string> scenePaths;
  for (const RenderFile& f : in) {
    if (!f.image.layer("spp"))
      throw MergeError(f.path + ": no spp layer (per-pixel sample counts): not a paprsek render");
    if (&f != &in[0]) checkSameRender(in[0], f);
    each.push_back(sampleRangesOf(f));
    if (const std::string* p = f.image.attribute("paprsek.scene")) scenePaths.insert(*p);
  }
  for (size_t i = 0; i < in.size(); ++i)
    for (size_t j = i + 1; j < in.size(); ++j)
      if (auto o = findOverlap(each[i], each[j]))
        throw MergeError("not independent: " + in[i].path + " (" + describeRange(o->first) +
                         ") and " + in[j].path + " (" + describeRange(o->second) +
                         ") share samples; render the parts with different --seed or "
                         "--first-sample");
  for (const auto& e : each) ranges.insert(ranges.end(), e.begin(), e.end());
  ranges = normalizeSampleRanges(ranges);
  if (scenePaths.size() > 1)
    out.warnings.push_back("the parts were loaded from different scene paths (same content)");

  // Layers that are not in every input, or hold fewer samples than the image in one (enabled
  // part-way, paprsek.partial_layers), are left out, and the merge says so.
  std::set<std::string> partial, everywhere, somewhere;
  for (const RenderFile& f : in) {
    std::set<std::string> names;
    for (const ExrLayer& l : f.image.layers) names.insert(l.name), somewhere.insert(l.name);
    if (&f == &in[0])
      everywhere = names;
    else
      for (auto it = everywhere.begin(); it != everywhere.end();)
        it = names.count(*it) ? std::next(it) : everywhere.erase(it);
    if (const std::string* p = f.image.attribute("paprsek.partial_layers")) {
      size_t a = 0;
      while (a < p->size()) {
        const size_t b = std::min(p->find(' ', a), p->size());
        if (b > a) partial.insert(p->substr(a, b - a));
        a = b + 1;
      }
    }
  }
  for (const std::string& l : somewhere)
    if (!everywhere.count(l) && l != "mean_variance")
      out.warnings.push_back("layer '" + l + "' is not in every input: left out of the merge");
  for (const std::string& l : partial)
    if (everywhere.count(l))
      out.warnings.push_back("layer '" + l +
                             "' holds fewer samples than its image in an input "
                             "(paprsek.partial_layers): left out of the merge");
  std::vector<FilmSnapshot> snaps;
  snaps.reserve(in.size());
  for (const RenderFile& f : in) {
    FilmSnapshot s = exrToSnapshot(f.image);
    for (int p = 0; p < kPartCount; ++p)
      if (partial.count(kPartNames[p])) s.parts[p].clear();
    if (partial.count("albedo")) s.albedo.clear();
    if (partial.count("normal")) s.normal.clear();
    snaps.push_back(std::move(s));
  }
  std::vector<const FilmSnapshot*> ptrs;
  for (const FilmSnapshot& s : snaps) ptrs.push_back(&s);
  FilmSnapshot merged = mergeSnapshots(ptrs);
  const int replicates = addReplicateVariance(each, snaps, merged);

  Metadata meta;
  for (const auto& kv : in[0].image.attributes)
    if (kv.first != "paprsek.partial_layers") meta.push_back(kv);
  const auto set = [&](const std::string& key, const std::string& value) {
    for (auto& [k, v] : meta)
      if (k == key) return void(v = value);
    meta.emplace_back(key, value);
  };
  for (const char* key : kSummedInt) {
    uint64_t total = 0;
    const uint64_t fallback = std::string(key) == "paprsek.merged_from" ? 1 : 0;
    for (const RenderFile& f : in) total += attrU64(f, key, fallback);
    set(key, std::to_string(total));
    if (std::string(key) == "paprsek.spp") set("paprsek.setting.spp", std::to_string(total));
  }
  double seconds = 0;
  for (const RenderFile& f : in) seconds += attrDouble(f, "paprsek.seconds");
  set("paprsek.seconds", fmt(seconds));
  double cpu = 0;
  for (const RenderFile& f : in) cpu += attrDouble(f, "paprsek.cpu_seconds");
  set("paprsek.cpu_seconds", fmt(cpu));
  set("paprsek.sample_ranges", formatSampleRanges(ranges));
  set("paprsek.setting.seed", std::to_string(ranges.front().seed));
  set("paprsek.setting.first-sample", std::to_string(ranges.front().first));
  if (replicates) set("paprsek.replicates", std::to_string(replicates));
  out.image = snapshotToExr(merged, meta);
  return out;
}

}  // namespace paprsek
