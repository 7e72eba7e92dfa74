#include "viewer/presets/reference_cache.h"

#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace paprsek::viewer {
namespace fs = std::filesystem;
namespace {

bool set(const char* v) { return v && *v; }

// FNV-1a, 64 bits.
void mix(uint64_t& h, const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
}
void mix(uint64_t& h, const std::string& s) {
  const uint64_t n = s.size();
  mix(h, &n, sizeof n);
  mix(h, s.data(), s.size());
}

}  // namespace

std::string referenceCacheFolder(const char* paprsekCache, const char* xdgCacheHome,
                                 const char* home) {
  if (set(paprsekCache)) return paprsekCache;
  if (set(xdgCacheHome)) return (fs::path(xdgCacheHome) / "paprsek").string();
  if (set(home)) return (fs::path(home) / ".cache" / "paprsek").string();
  return "";
}

std::string referenceCacheFolder() {
  return referenceCacheFolder(std::getenv("PAPRSEK_CACHE"), std::getenv("XDG_CACHE_HOME"),
                              std::getenv("HOME"));
}

std::string prepareCacheFolder(const std::string& folder) {
  if (folder.empty()) return "no reference cache folder: set PAPRSEK_CACHE, XDG_CACHE_HOME or HOME";
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return "reference cache " + folder + ": cannot create it (" + ec.message() + ")";
  if (!fs::is_directory(folder, ec)) return "reference cache " + folder + ": not a folder";
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    return "reference cache " + folder + ": not writable (" + std::strerror(errno) + ")";
  return "";
}

int presetReferenceSpp(const char* value, std::string* problem) {
  if (!set(value)) return kPresetReferenceSpp;
  char* end = nullptr;
  errno = 0;
  const long n = std::strtol(value, &end, 10);
  if (*end || errno || n < 0 || n > (1 << 24)) {
    if (problem)
      *problem = std::string("PAPRSEK_PRESET_REF_SPP: '") + value +
                 "' is not a whole number from 0 to 16777216 (using " +
                 std::to_string(kPresetReferenceSpp) + ")";
    return kPresetReferenceSpp;
  }
  return int(n);
}

RenderSettings presetReferenceSettings(const Preset& p, const RenderSettings& sceneDefaults,
                                       int width, int height, int spp) {
  RenderSettings s = sceneDefaults;
  if (isBiased(s.survival)) s.survival = Survival::RrAlbedo;
  for (const SettingField& f : p.both)
    if (f.key == "max-depth") setField(s, f.key, f.value);  // checked by presetSettings
  s.width = width;
  s.height = height;
  s.lights = LightSelection::Tree;
  s.treeImportance = TreeImportance::Bsdf;
  s.sampler = SamplerType::Sobol;
  s.samplerSpp = 0;
  s.seed = kPresetReferenceSeed;
  s.firstSample = 0;
  s.spp = spp;
  s.timeLimit = 0;
  return s;
}

uint64_t referenceHash(const std::string& sceneBytes, uint64_t sceneFingerprint,
                       const CameraDesc& camera, const RenderSettings& settings) {
  uint64_t h = 0xcbf29ce484222325ull;
  mix(h, std::string("paprsek preset reference 1: converged"));
  mix(h, sceneBytes);
  mix(h, &sceneFingerprint, sizeof sceneFingerprint);
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g | %.9g %.9g %.9g | %.9g %.9g %.9g | %.9g",
                double(camera.eye.x), double(camera.eye.y), double(camera.eye.z),
                double(camera.lookAt.x), double(camera.lookAt.y), double(camera.lookAt.z),
                double(camera.up.x), double(camera.up.y), double(camera.up.z),
                double(camera.vfovDeg));
  mix(h, std::string(buf));
  const int w = settings.width ? settings.width : camera.width;
  const int ht = settings.height ? settings.height : camera.height;
  std::snprintf(buf, sizeof buf, "%dx%d max-depth %d", w, ht, settings.maxDepth);
  mix(h, std::string(buf));
  return h;
}

std::string referenceFileName(const std::string& sceneName, int width, int height, uint64_t hash) {
  std::string name = sceneName.empty() ? "scene" : sceneName;
  for (char& c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    if (!ok) c = '_';
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "-%dx%d-%016" PRIx64 ".exr", width, height, hash);
  return name + buf;
}

}  // namespace paprsek::viewer
