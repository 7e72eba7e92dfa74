// Snapshots: a film snapshot written as one multi-layer OpenEXR (mean RGB; sample variance,
// sample count, contribution parts, albedo and normal layers) carrying every RenderSettings
// field, the camera, the scene and the statistics as header attributes, plus an sRGB PNG.
// Reading one back gives the layers and the metadata (for references, compare and merge).
#pragma once

#include <functional>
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
/// fingerprint and the sample ranges rendered (snapshot/sample_ranges.h).
Metadata renderMetadata(const Scene& scene, const RenderSettings& settings,
                        const CameraDesc& camera, const SessionStats& stats);

ExrImage snapshotToExr(const FilmSnapshot& snap, const Metadata& meta);

/// The EXR layer names of FilmSnapshot::partialLayers, space-separated ("" for none): the
/// value of the `paprsek.partial_layers` attribute of a snapshot whose optional layers were
/// enabled after its accumulation began (they hold fewer samples than its spp layer says;
/// merge leaves them out).
std::string partialLayerNames(unsigned partialLayers);

/// The EXR layers of a snapshot (or of a band of one), in file order: the mean, variance,
/// mean_variance, spp, the parts, albedo, normal; those the snapshot holds.
std::vector<ExrLayerSpec> exrLayersOf(const FilmSnapshot& snap);

/// Rows [y0, y1) of a film (Film::snapshot or RenderSession::snapshotRows with a row range).
using FilmRows = std::function<FilmSnapshot(int y0, int y1)>;

/// Writes a film of width x height pixels as snapshotToExr would, band by band, without a
/// copy of the whole film: `rows` gives each band, `onBand` (optional) sees it after it was
/// taken (e.g. to stream the PNG from the same pass). Atomic (see writeExrBands).
/// Returns the bytes written. Throws IoError.
uint64_t writeFilmExr(const std::string& path, int width, int height, const Metadata& meta,
                      const FilmRows& rows,
                      const std::function<void(const FilmSnapshot& band)>& onBand = {},
                      ExrCompression compression = ExrCompression::Zip);
/// The mean (and the layers present) of an EXR; missing layers stay empty.
FilmSnapshot exrToSnapshot(const ExrImage& img);

/// Parses the settings back out of metadata (fields that are absent keep their defaults).
RenderSettings settingsFromMetadata(const Metadata& meta, std::string* problem = nullptr);

const char* programVersion();

}  // namespace paprsek
