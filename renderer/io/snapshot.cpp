#include "io/snapshot.h"

#include <cstdio>

#include "io/sample_ranges.h"
#include "scene/scene_fingerprint.h"

namespace paprsek {
namespace {

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string fmt(const dvec3& v) { return fmt(v.x) + " " + fmt(v.y) + " " + fmt(v.z); }

ExrLayer rgbLayer(const std::string& name, const std::vector<vec3>& px) {
  ExrLayer l;
  l.name = name;
  l.channels = 3;
  l.data.resize(px.size() * 3);
  for (size_t i = 0; i < px.size(); ++i)
    for (int c = 0; c < 3; ++c) l.data[3 * i + c] = px[i][c];
  return l;
}

/// The pixels of a layer; empty when the layer does not have width x height pixels.
std::vector<vec3> rgbPixels(const ExrLayer& l, size_t pixels) {
  if (l.channels < 1 || l.data.size() != pixels * size_t(l.channels)) return {};
  std::vector<vec3> px(pixels);
  for (size_t i = 0; i < px.size(); ++i)
    px[i] = l.channels == 3 ? vec3(l.data[3 * i], l.data[3 * i + 1], l.data[3 * i + 2])
                            : vec3(l.data[i * size_t(l.channels)]);
  return px;
}

}  // namespace

const char* programVersion() { return PAPRSEK_VERSION; }

Metadata renderMetadata(const Scene& scene, const RenderSettings& settings,
                        const CameraDesc& camera, const SessionStats& stats) {
  const dvec3 o = scene.origin();
  Metadata m = {
      {"paprsek.version", programVersion()},
      {"paprsek.scene", scene.source()},
      {"paprsek.camera.eye", fmt(dvec3(camera.eye) + o)},
      {"paprsek.camera.look_at", fmt(dvec3(camera.lookAt) + o)},
      {"paprsek.camera.up", fmt(dvec3(camera.up))},
      {"paprsek.camera.vfov", fmt(camera.vfovDeg)},
      {"paprsek.camera.resolution",
       std::to_string(camera.width) + " " + std::to_string(camera.height)},
      {"paprsek.spp", std::to_string(stats.spp)},
      {"paprsek.seconds", fmt(stats.seconds)},
      {"paprsek.samples", std::to_string(stats.samples)},
      {"paprsek.rays", std::to_string(stats.rays)},
      {"paprsek.invalid_samples", std::to_string(stats.invalidSamples)},
      {"paprsek.capped_paths", std::to_string(stats.cappedPaths)},
      {"paprsek.scene_fingerprint", fingerprintHex(sceneFingerprint(scene))},
      {"paprsek.sample_ranges",
       formatSampleRanges({{settings.seed, uint64_t(settings.firstSample), uint64_t(stats.spp)}})},
  };
  for (const SettingField& f : describe(settings))
    m.emplace_back("paprsek.setting." + f.key, f.value);
  return m;
}

ExrImage snapshotToExr(const FilmSnapshot& s, const Metadata& meta) {
  ExrImage img;
  img.width = s.width;
  img.height = s.height;
  img.attributes = meta;
  img.layers.push_back(rgbLayer("", s.mean));
  if (!s.variance.empty()) img.layers.push_back(rgbLayer("variance", s.variance));
  if (!s.meanVariance.empty()) img.layers.push_back(rgbLayer("mean_variance", s.meanVariance));
  ExrLayer spp;
  spp.name = "spp";
  spp.channels = 1;
  spp.data.assign(s.spp.begin(), s.spp.end());
  img.layers.push_back(std::move(spp));
  for (int p = 0; p < kPartCount; ++p)
    if (!s.parts[p].empty()) img.layers.push_back(rgbLayer(kPartNames[p], s.parts[p]));
  if (!s.albedo.empty()) img.layers.push_back(rgbLayer("albedo", s.albedo));
  if (!s.normal.empty()) img.layers.push_back(rgbLayer("normal", s.normal));
  return img;
}

FilmSnapshot exrToSnapshot(const ExrImage& img) {
  FilmSnapshot s;
  s.width = std::max(0, img.width);
  s.height = std::max(0, img.height);
  const size_t n = size_t(s.width) * size_t(s.height);
  if (const ExrLayer* l = img.layer(""))
    s.mean = rgbPixels(*l, n);
  else if (!img.layers.empty())
    s.mean = rgbPixels(img.layers.front(), n);
  if (const ExrLayer* l = img.layer("variance")) s.variance = rgbPixels(*l, n);
  if (const ExrLayer* l = img.layer("mean_variance")) s.meanVariance = rgbPixels(*l, n);
  if (const ExrLayer* l = img.layer("spp");
      l && l->channels >= 1 && l->data.size() == n * size_t(l->channels)) {
    // Counts from a file may be negative, fractional, NaN or beyond 32 bits: clamp, don't cast
    // out of range (undefined behaviour).
    s.spp.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const float v = l->data[i * size_t(l->channels)];
      s.spp[i] = !(v > 0.f) ? 0u : v >= 4294967295.f ? UINT32_MAX : uint32_t(v);
    }
  }
  for (int p = 0; p < kPartCount; ++p)
    if (const ExrLayer* l = img.layer(kPartNames[p])) s.parts[p] = rgbPixels(*l, n);
  if (const ExrLayer* l = img.layer("albedo")) s.albedo = rgbPixels(*l, n);
  if (const ExrLayer* l = img.layer("normal")) s.normal = rgbPixels(*l, n);
  return s;
}

RenderSettings settingsFromMetadata(const Metadata& meta, std::string* problem) {
  RenderSettings s;
  const std::string prefix = "paprsek.setting.";
  for (const auto& [k, v] : meta) {
    if (k.rfind(prefix, 0) != 0) continue;
    const std::string err = setField(s, k.substr(prefix.size()), v);
    if (!err.empty() && problem) *problem = k + ": " + err;
  }
  return s;
}

}  // namespace paprsek
