// The viewer's views: what the display shows of the film, and how. Each view turns a film
// snapshot (and the reference, for the comparison views) into one image plus the way the
// display shader must draw it (exposure and tone curve, a log-scale false colour, or a signed
// difference). GL-free: the shader (shaders/display.frag) only maps these values to colours.
#pragma once

#include <array>
#include <optional>
#include <string_view>
#include <vector>

#include "core/settings.h"
#include "film/film.h"

namespace paprsek::viewer {

enum class View {
  Colour,           ///< the mean
  RelStdError,      ///< relative standard error of the mean (false colour, log scale)
  DirectLight,      ///< light-sampled direct light at the first hit (MIS-weighted)
  DirectBsdf,       ///< BSDF-sampled direct light at the first hit (MIS-weighted)
  Indirect,         ///< light that bounced more than once
  Emitted,          ///< emitters seen directly
  Albedo,           ///< first-hit reflectance
  Normal,           ///< first-hit shading normal, mapped n * 0.5 + 0.5
  Reference,        ///< the reference image
  Difference,       ///< image - reference, signed
  RelSquaredError,  ///< tev's relative squared error (false colour, log scale)
  /// A learned survival's factor at the first hit (false colour, log scale: roulette below 1,
  /// splitting above); RrsState::firstHitFactor
  LearnedFactor,
  /// `--guiding`: the guide's share of the directions at the first hit (false colour, 0..1);
  /// RenderSession::guideShareImage
  GuideShare,
};
inline constexpr int kViewCount = 13;

/// What the standard errors shown (relative-standard-error view, pixel inspector) estimate
/// under `sampler`: null for independent samples (exact in expectation), else a caution.
const char* standardErrorCaveat(SamplerType sampler);
inline constexpr std::array kViewNames = {
    "colour", "rel-std-error", "direct-light", "direct-bsdf", "indirect",          "emitted",
    "albedo", "normal",        "reference",    "difference",  "rel-squared-error",
    "learned-factor", "guide-share",
};
inline constexpr std::array kViewLabels = {
    "Colour",
    "Relative standard error",
    "Direct: light-sampled",
    "Direct: BSDF-sampled",
    "Indirect",
    "Emitted (seen directly)",
    "Albedo",
    "Normal",
    "Reference",
    "Difference (image - ref)",
    "Relative squared error",
    "Learned survival factor (first hit)",
    "Guide's share of the directions (first hit)",
};

std::optional<View> parseView(std::string_view name);
/// Views that compare with a reference.
bool needsReference(View v);
/// The film layers (SnapshotLayer bits) a view needs.
unsigned layersFor(View v);
/// The next (or previous) view, skipping the comparison views when there is no reference, and
/// the learned-factor and guide-share views (chosen from the list).
View cycleView(View v, int step, bool haveReference);
/// Whether the view list offers `v`: the guide-share view only while a side guides.
bool listedView(View v, bool guiding);

/// How the display shader draws a view image.
enum class Encoding {
  Radiance,   ///< linear RGB: exposure, optional filmic curve, sRGB
  Direct,     ///< already in [0, 1] (normals): sRGB only
  LogScalar,  ///< one value per pixel (in .r), false colour on a log10 scale; NaN: no data
  Signed,     ///< signed RGB, shown as a diverging map of its channel mean (exposure applies)
  Fraction,   ///< one value per pixel (in .r) in [0, 1], false colour on a linear scale; NaN: no data
};
/// The shader's `uEncoding` values (keep in sync with shaders/display.frag).
inline constexpr int encodingIndex(Encoding e) { return static_cast<int>(e); }

struct ViewImage {
  int width = 0, height = 0;
  Encoding encoding = Encoding::Radiance;
  std::vector<vec3> pixels;
};

/// What the learning's views show, one value per pixel (each may be null): a learned
/// survival's first-hit factors (RrsState::firstHitFactor) and the guide's share at the first
/// vertex (RenderSession::guideShareImage).
struct LearnedImages {
  const std::vector<float>* factor = nullptr;
  const std::vector<float>* guideShare = nullptr;
};

/// The image of `view` for a snapshot; `reference` (may be null) is the reference's mean, the
/// snapshot's size; `learned` the learning's images. Missing data (no reference, layer or
/// learned image absent, or not of the snapshot's size) gives an empty image.
ViewImage makeViewImage(View view, const FilmSnapshot& snap, const std::vector<vec3>* reference,
                        const LearnedImages& learned = {});
/// The same into `out`, reusing its memory (no fresh pages per refetch of a large film); false
/// (and `out` empty) for missing data.
bool makeViewImage(View view, const FilmSnapshot& snap, const std::vector<vec3>* reference,
                   ViewImage& out, const LearnedImages& learned = {});
/// A learning view's image where its data is missing (the side does not learn, or has not
/// learned yet, or shows a preview): the film's size, every pixel NaN (no data, grey) in the
/// view's encoding, so that an A/B split of a side that learns beside one that does not shows
/// both sides (composeSplit needs one encoding). False (and `out` empty) for the other views
/// and an empty film.
bool makeNoDataImage(View view, const FilmSnapshot& snap, ViewImage& out);
/// The false-colour range a view opens with (log scale), if it has one of its own.
std::optional<std::pair<float, float>> defaultLogRange(View v);

/// Relative standard error of one pixel's mean: sqrt(mean over channels of
/// (variance / n) / (mean^2 + 0.01)). Its square estimates the pixel's expected tev relative
/// squared error against the exact value (the mean standing in for the reference), so its image
/// predicts relMSE without a reference. NaN when n < 2 (no variance estimate).
float relativeStandardError(const vec3& mean, const vec3& variance, uint32_t n);

/// Nearest-neighbour upscale of a preview film (one pixel per block x block) to the full
/// resolution, for display: only the mean (the preview has one sample, so no variance).
FilmSnapshot expandPreview(const FilmSnapshot& preview, int block, int width, int height);

}  // namespace paprsek::viewer
