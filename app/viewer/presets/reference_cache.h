// The cache of the lecture presets' references (issue 13: "references the presets need are
// rendered on first use and cached"). A preset whose scene has no reference loaded looks for
// one in the cache folder; when it is missing the viewer renders it in the background (a
// session of its own, below the A/B workers) and writes it there atomically. GL-free: the
// folder, the file name and the settings of a reference are unit-tested without a display.
//
// One reference serves every preset of a scene and resolution: every technique a preset
// compares is an unbiased estimator of the same image. What determines that image is hashed
// into the file name: the scene file's bytes, the scene's fingerprint (scene_fingerprint.h),
// the camera, the resolution, the depth both sides share (max-depth set on both sides, as the
// direct-light-only figures do: that is the image both estimate) and the fact that it is
// converged -- not the estimator, sampler, seed or spp it was rendered with.
#pragma once

#include <cstdint>
#include <string>

#include "core/settings.h"
#include "scene/camera.h"
#include "viewer/presets/presets.h"

namespace paprsek::viewer {

/// Samples per pixel of a preset's reference unless PAPRSEK_PRESET_REF_SPP says otherwise.
inline constexpr int kPresetReferenceSpp = 1024;
/// The seed of every preset reference (fixed: a reference is reproducible).
inline constexpr uint64_t kPresetReferenceSeed = 1;

/// The cache folder: `paprsekCache` ($PAPRSEK_CACHE) if set and not empty, else
/// `xdgCacheHome`/paprsek ($XDG_CACHE_HOME), else `home`/.cache/paprsek ($HOME); "" when none
/// is set. Null pointers count as unset.
std::string referenceCacheFolder(const char* paprsekCache, const char* xdgCacheHome,
                                 const char* home);
/// The same from the environment.
std::string referenceCacheFolder();
/// Creates `folder` (and its parents) if missing and checks that it is a writable folder:
/// "" when it is, else the problem naming the folder.
std::string prepareCacheFolder(const std::string& folder);

/// PAPRSEK_PRESET_REF_SPP (a whole number >= 0; 0 renders no preset references) or
/// kPresetReferenceSpp. `problem` gets the message naming the variable for a bad value (the
/// default is used then).
int presetReferenceSpp(const char* value, std::string* problem);

/// The settings a preset's reference is rendered with: the scene's defaults `sceneDefaults`
/// at width x height, unbiased survival (rr-albedo where the scene's default is biased), the
/// max-depth the preset sets on both sides (if any; never a side's own, like section 1's
/// fixed depth), the light tree weighing GGX points by their lobe (unbiased like every
/// selection, and the least error per sample on the scenes measured: 78x `power`'s efficiency
/// on Veach's, docs/measurements/many-lights.md), sobol, kPresetReferenceSeed, `spp` samples,
/// no time limit.
RenderSettings presetReferenceSettings(const Preset& p, const RenderSettings& sceneDefaults,
                                       int width, int height, int spp);

/// The hash of what determines a reference's image (see above); `settings` contributes its
/// resolution and max-depth only.
uint64_t referenceHash(const std::string& sceneBytes, uint64_t sceneFingerprint,
                       const CameraDesc& camera, const RenderSettings& settings);
/// "veach-mis-768x512-0123456789abcdef.exr": the scene name (characters other than letters,
/// digits, '-', '_' and '.' replaced by '_'), the resolution and the hash.
std::string referenceFileName(const std::string& sceneName, int width, int height, uint64_t hash);

}  // namespace paprsek::viewer
