#include "viewer/ui/views.h"

#include <cmath>
#include <limits>

#include "learning/rrs_cache.h"
#include "metrics/error_metrics.h"

namespace paprsek::viewer {

std::optional<View> parseView(std::string_view name) {
  for (size_t i = 0; i < kViewNames.size(); ++i)
    if (name == kViewNames[i]) return View(i);
  return std::nullopt;
}

const char* standardErrorCaveat(SamplerType sampler) {
  switch (sampler) {
    case SamplerType::Independent:
      return nullptr;
    case SamplerType::Sobol:
    case SamplerType::ZSobol:
      return "independent-samples estimate: the real error under a low-discrepancy sampler is "
             "usually far lower";
    case SamplerType::Correlated:
      return "per pixel only: correlated pixels share their errors";
  }
  return nullptr;
}

bool needsReference(View v) {
  return v == View::Reference || v == View::Difference || v == View::RelSquaredError;
}

unsigned layersFor(View v) {
  switch (v) {
    case View::RelStdError:
      return kLayerVariance;
    case View::DirectLight:
    case View::DirectBsdf:
    case View::Indirect:
    case View::Emitted:
      return kLayerParts;
    case View::Albedo:
    case View::Normal:
      return kLayerAovs;
    default:
      return 0;
  }
}

View cycleView(View v, int step, bool haveReference) {
  int i = int(v);
  for (int tries = 0; tries < kViewCount; ++tries) {
    i = ((i + step) % kViewCount + kViewCount) % kViewCount;
    // The learning's views are chosen from the list only (they have data under adrrs and
    // ears, or under guiding).
    if (View(i) == View::LearnedFactor || View(i) == View::GuideShare) continue;
    if (haveReference || !needsReference(View(i))) return View(i);
  }
  return v;
}

bool listedView(View v, bool guiding) { return v != View::GuideShare || guiding; }

float relativeStandardError(const vec3& mean, const vec3& variance, uint32_t n) {
  if (n < 2) return std::numeric_limits<float>::quiet_NaN();
  double sum = 0.0;
  for (int c = 0; c < 3; ++c) sum += double(variance[c]) / n / (double(mean[c]) * mean[c] + 0.01);
  return float(std::sqrt(sum / 3.0));
}

namespace {

/// `px` as the view's pixels, into `v` (reusing its memory).
bool radiance(ViewImage& v, const FilmSnapshot& s, const std::vector<vec3>& px,
              Encoding e = Encoding::Radiance) {
  if (px.size() != size_t(s.width) * s.height) return false;
  v.encoding = e;
  v.pixels.assign(px.begin(), px.end());
  return true;
}

int partIndex(View v) {
  switch (v) {
    case View::Emitted:
      return 0;
    case View::DirectLight:
      return 1;
    case View::DirectBsdf:
      return 2;
    default:
      return 3;
  }
}

}  // namespace

std::optional<std::pair<float, float>> defaultLogRange(View v) {
  if (v == View::LearnedFactor) return std::pair{learning::kMinFactor, learning::kMaxFactor};
  return std::nullopt;
}

ViewImage makeViewImage(View view, const FilmSnapshot& s, const std::vector<vec3>* ref,
                        const LearnedImages& learned) {
  ViewImage v;
  makeViewImage(view, s, ref, v, learned);
  return v;
}

bool makeViewImage(View view, const FilmSnapshot& s, const std::vector<vec3>* ref, ViewImage& v,
                   const LearnedImages& learned) {
  const size_t n = size_t(s.width) * s.height;
  v.width = s.width;
  v.height = s.height;
  v.encoding = Encoding::Radiance;
  const bool ok = [&] {
    if (needsReference(view) && (!ref || ref->size() != n || s.mean.size() != n)) return false;
    switch (view) {
      case View::Colour:
        return radiance(v, s, s.mean);
      case View::DirectLight:
      case View::DirectBsdf:
      case View::Indirect:
      case View::Emitted:
        return radiance(v, s, s.parts[partIndex(view)]);
      case View::Albedo:
        return radiance(v, s, s.albedo, Encoding::Direct);
      case View::Normal:
        if (!radiance(v, s, s.normal, Encoding::Direct)) return false;
        for (vec3& p : v.pixels) p = p * 0.5f + 0.5f;
        return true;
      case View::Reference:
        return radiance(v, s, *ref);
      case View::RelStdError:
        if (s.variance.size() != n) return false;
        v.encoding = Encoding::LogScalar;
        v.pixels.resize(n);
        for (size_t i = 0; i < n; ++i)
          v.pixels[i] = vec3(relativeStandardError(s.mean[i], s.variance[i], s.spp[i]));
        return true;
      case View::Difference:
        v.encoding = Encoding::Signed;
        v.pixels.resize(n);
        for (size_t i = 0; i < n; ++i) v.pixels[i] = s.mean[i] - (*ref)[i];
        return true;
      case View::LearnedFactor:
      case View::GuideShare: {
        const std::vector<float>* values =
            view == View::LearnedFactor ? learned.factor : learned.guideShare;
        if (!values || values->size() != n) return false;
        v.encoding = view == View::LearnedFactor ? Encoding::LogScalar : Encoding::Fraction;
        v.pixels.resize(n);
        for (size_t i = 0; i < n; ++i) v.pixels[i] = vec3((*values)[i]);
        return true;
      }
      case View::RelSquaredError: {
        v.encoding = Encoding::LogScalar;
        const std::vector<float> e = relativeSquaredErrorImage(s.mean, *ref);
        v.pixels.resize(n);
        for (size_t i = 0; i < n; ++i) v.pixels[i] = vec3(e[i]);
        return true;
      }
    }
    return false;
  }();
  if (!ok) {
    v.width = v.height = 0;
    v.pixels.clear();
  }
  return ok;
}

bool makeNoDataImage(View view, const FilmSnapshot& s, ViewImage& v) {
  const bool learning = view == View::LearnedFactor || view == View::GuideShare;
  if (!learning || s.width <= 0 || s.height <= 0) {
    v.width = v.height = 0;
    v.pixels.clear();
    return false;
  }
  v.width = s.width;
  v.height = s.height;
  v.encoding = view == View::LearnedFactor ? Encoding::LogScalar : Encoding::Fraction;
  v.pixels.assign(size_t(s.width) * s.height, vec3(std::numeric_limits<float>::quiet_NaN()));
  return true;
}

FilmSnapshot expandPreview(const FilmSnapshot& p, int block, int width, int height) {
  FilmSnapshot s;
  s.width = width;
  s.height = height;
  s.mean.resize(size_t(width) * height);
  s.spp.assign(size_t(width) * height, 0);
  if (p.empty() || block < 1) return s;
  for (int y = 0; y < height; ++y) {
    const int py = std::min(y / block, p.height - 1);
    for (int x = 0; x < width; ++x) {
      const int px = std::min(x / block, p.width - 1);
      s.mean[size_t(y) * width + x] = p.mean[size_t(py) * p.width + px];
    }
  }
  return s;
}

}  // namespace paprsek::viewer
