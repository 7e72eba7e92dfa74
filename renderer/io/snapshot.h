// Snapshots: a film snapshot written as one multi-layer OpenEXR (mean RGB; sample variance,
// sample count, contribution parts, albedo and normal layers) carrying every RenderSettings
// field, the camera, the scene and the statistics as header attributes, plus an sRGB PNG.
// Reading one back gives the layers and the metadata (for references, compare and merge).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "film/film.h"
#include "core/settings.h"
#include "io/exr.h"
#include "scene/scene.h"
#include "session/render_session.h"

namespace paprsek {

using Metadata = std::vector<std::pair<std::string, std::string>>;

/// Header attributes describing a render: version, scene, camera (world coordinates),
/// every setting (`paprsek.setting.<key>`), spp, seconds, sample and ray counts, the scene's
/// fingerprint and the sample ranges rendered (io/sample_ranges.h).
Metadata renderMetadata(const Scene& scene, const RenderSettings& settings,
                        const CameraDesc& camera, const SessionStats& stats);

ExrImage snapshotToExr(const FilmSnapshot& snap, const Metadata& meta);
/// The mean (and the layers present) of an EXR; missing layers stay empty.
FilmSnapshot exrToSnapshot(const ExrImage& img);

/// Parses the settings back out of metadata (fields that are absent keep their defaults).
RenderSettings settingsFromMetadata(const Metadata& meta, std::string* problem = nullptr);

const char* programVersion();

}  // namespace paprsek
