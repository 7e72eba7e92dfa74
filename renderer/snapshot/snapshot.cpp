#include "snapshot/snapshot.h"

#include "integrator/light_selection.h"

#include <cstdio>
#include <filesystem>

#include "io/io_error.h"
#include "scene/scene_fingerprint.h"
#include "snapshot/sample_ranges.h"

namespace paprsek {
namespace {

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string fmt(const dvec3& v) { return fmt(v.x) + " " + fmt(v.y) + " " + fmt(v.z); }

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
      {"paprsek.cpu_seconds", fmt(stats.cpuSeconds)},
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
  // What `--lights auto` chose for this scene.
  if (settings.lights == LightSelection::Auto)
    m.emplace_back("paprsek.lights_resolved", name(resolveLightSelection(scene, settings.lights)));
  // A learned survival's cache, as the render ended (learning/rrs_cache.h).
  if (settings.guiding != Guiding::Off) {
    m.emplace_back("paprsek.guide_nodes", std::to_string(stats.guideNodes));
    m.emplace_back("paprsek.guide_bytes", std::to_string(stats.guideBytes));
  }
  if (learnsInIterations(settings))
    m.emplace_back("paprsek.learned_iterations", std::to_string(stats.learnedIterations));
  if (isLearned(settings.survival)) {
    m.emplace_back("paprsek.learned_nodes", std::to_string(stats.learnedNodes));
    m.emplace_back("paprsek.learned_bytes", std::to_string(stats.learnedBytes));
  }
  return m;
}

namespace {

/// The layers of a snapshot in file order, each with its pixels (nullptr for spp).
struct SnapshotLayerRef {
  ExrLayerSpec spec;
  const std::vector<vec3>* rgb;
};
std::vector<SnapshotLayerRef> layerRefs(const FilmSnapshot& s) {
  std::vector<SnapshotLayerRef> out;
  out.push_back({{"", 3}, &s.mean});
  if (!s.variance.empty()) out.push_back({{"variance", 3}, &s.variance});
  if (!s.meanVariance.empty()) out.push_back({{"mean_variance", 3}, &s.meanVariance});
  out.push_back({{"spp", 1}, nullptr});
  for (int p = 0; p < kPartCount; ++p)
    if (!s.parts[p].empty()) out.push_back({{kPartNames[p], 3}, &s.parts[p]});
  if (!s.albedo.empty()) out.push_back({{"albedo", 3}, &s.albedo});
  if (!s.normal.empty()) out.push_back({{"normal", 3}, &s.normal});
  return out;
}

void copyLayer(const FilmSnapshot& s, const SnapshotLayerRef& ref, float* out) {
  if (!ref.rgb) {
    for (size_t i = 0; i < s.spp.size(); ++i) out[i] = float(s.spp[i]);
    return;
  }
  const std::vector<vec3>& px = *ref.rgb;
  for (size_t i = 0; i < px.size(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = px[i][c];
}

}  // namespace

std::string partialLayerNames(unsigned partial) {
  std::string out;
  const auto add = [&](const char* n) { out += (out.empty() ? "" : " ") + std::string(n); };
  if (partial & kLayerParts)
    for (const char* n : kPartNames) add(n);
  if (partial & kLayerAovs) add("albedo"), add("normal");
  return out;
}

std::vector<ExrLayerSpec> exrLayersOf(const FilmSnapshot& s) {
  std::vector<ExrLayerSpec> out;
  for (const SnapshotLayerRef& r : layerRefs(s)) out.push_back(r.spec);
  return out;
}

ExrImage snapshotToExr(const FilmSnapshot& s, const Metadata& meta) {
  ExrImage img;
  img.width = s.width;
  img.height = s.height;
  img.attributes = meta;
  for (const SnapshotLayerRef& r : layerRefs(s)) {
    ExrLayer l;
    l.name = r.spec.name;
    l.channels = r.spec.channels;
    // Sized by the snapshot's own layer: writeExr refuses one of the wrong size.
    l.data.resize((r.rgb ? r.rgb->size() : s.spp.size()) * size_t(l.channels));
    copyLayer(s, r, l.data.data());
    img.layers.push_back(std::move(l));
  }
  return img;
}

uint64_t writeFilmExr(const std::string& path, int width, int height, const Metadata& meta,
                      const FilmRows& rows,
                      const std::function<void(const FilmSnapshot& band)>& onBand,
                      ExrCompression compression) {
  // Bands of 128 rows: four tile rows of the film, and eight of OpenEXR's 16-row ZIP chunks
  // for its threads to compress at once.
  constexpr int kBand = 128;
  FilmSnapshot first = rows(0, std::min(height, kBand));
  const std::vector<ExrLayerSpec> specs = exrLayersOf(first);
  writeExrBands(
      path, width, height, specs, meta,
      [&](int y0, int y1, std::vector<ExrLayer>& band) {
        FilmSnapshot b = y0 == 0 && first.height == y1 ? std::move(first) : rows(y0, y1);
        const std::vector<SnapshotLayerRef> refs = layerRefs(b);
        const size_t n = size_t(width) * size_t(y1 - y0);
        if (b.width != width || b.height != y1 - y0 || refs.size() != band.size())
          throw IoError(path, "the film changed its size or layers while it was written");
        for (size_t k = 0; k < refs.size(); ++k) {
          if ((refs[k].rgb ? refs[k].rgb->size() : b.spp.size()) != n)
            throw IoError(path, "a band of layer '" + refs[k].spec.name + "' has the wrong size");
          copyLayer(b, refs[k], band[k].data.data());
        }
        if (onBand) onBand(b);
      },
      kBand, compression);
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  return ec ? 0 : uint64_t(size);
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
