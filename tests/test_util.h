// Helpers shared by the tests: scene construction in code, synchronous renders, region means
// with their standard errors.
#pragma once

#include <memory>
#include <string>

#include "film/film.h"
#include "scene/scene.h"
#include "scene/scene_desc.h"
#include "scene/scene_loader.h"
#include "session/render_session.h"

namespace paprsek::test {

/// Renders `settings.spp` samples per pixel synchronously and returns the film, with the
/// optional layers `layers` (every layer unless told).
inline FilmSnapshot render(std::shared_ptr<const Scene> scene, RenderSettings settings,
                           const CameraDesc& camera, unsigned layers = kOptionalLayers) {
  RenderSession session(std::move(scene), settings, camera);
  session.enableLayers(layers);
  session.start();
  session.wait();
  session.stop();
  return session.snapshot();
}
inline FilmSnapshot render(std::shared_ptr<const Scene> scene, const RenderSettings& settings) {
  const CameraDesc cam = scene->camera();
  return render(std::move(scene), settings, cam);
}

inline std::shared_ptr<const Scene> loadAsset(const std::string& relative) {
  return Scene::build(loadSceneFile(std::string(PAPRSEK_SOURCE_DIR) + "/" + relative));
}

/// Mean of a channel-averaged image region and its standard error, from the per-pixel sample
/// variance (pixels are independent, so variances of pixel means add).
struct RegionEstimate {
  double mean = 0, standardError = 0;
  int pixels = 0;
};
inline RegionEstimate regionMean(const FilmSnapshot& s, int x0, int y0, int x1, int y1,
                                 int channel = -1) {
  RegionEstimate r;
  double var = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const size_t i = size_t(y) * s.width + x;
      const vec3 m = s.mean[i], v = s.variance[i];
      const double n = std::max(1u, s.spp[i]);
      if (channel < 0) {
        r.mean += (m.x + m.y + m.z) / 3.0;
        // Variance of the channel average, bounded by assuming full correlation between channels.
        const double sd = (std::sqrt(v.x) + std::sqrt(v.y) + std::sqrt(v.z)) / 3.0;
        var += sd * sd / n;
      } else {
        r.mean += m[channel];
        var += v[channel] / n;
      }
      ++r.pixels;
    }
  r.mean /= r.pixels;
  r.standardError = std::sqrt(var) / r.pixels;
  return r;
}

/// The commands' default settings with survival `sv` (2 threads).
inline RenderSettings learnedSettings(Survival sv, int w, int h, int spp, uint64_t seed) {
  RenderSettings s;
  applyEstimator(s, Estimator::Best);
  s.survival = sv;
  s.width = w, s.height = h, s.spp = spp, s.seed = seed;
  s.threads = 2;
  return s;
}

/// A scene with no geometry yet: one camera at `eye` looking at `lookAt`.
inline SceneDesc emptyScene(dvec3 eye, dvec3 lookAt, int w, int h, float vfov = 40.f) {
  SceneDesc d;
  d.source = "<test>";
  d.camera.eye = eye;
  d.camera.lookAt = lookAt;
  d.camera.width = w;
  d.camera.height = h;
  d.camera.vfovDeg = vfov;
  return d;
}

inline uint32_t addMaterial(SceneDesc& d, MaterialDesc m) {
  d.materials.push_back(std::move(m));
  return uint32_t(d.materials.size() - 1);
}
inline MaterialDesc lambert(vec3 albedo, vec3 emission = vec3(0.f), bool twoSided = false) {
  MaterialDesc m;
  m.name = "m";
  m.type = MaterialType::Lambert;
  m.albedo = albedo;
  m.emission = emission;
  m.twoSidedEmission = twoSided;
  return m;
}

}  // namespace paprsek::test

namespace paprsek::test {

/// Compares two independent renders region by region: z = (a - b) / sqrt(se_a^2 + se_b^2) of
/// each channel's region mean. Returns the largest |z| and fills `report` with the worst.
/// Only rows [rowBegin, rowEnd) are compared when given.
inline double maxRegionZ(const FilmSnapshot& a, const FilmSnapshot& b, int nx, int ny,
                         std::string* report = nullptr, int rowBegin = 0, int rowEnd = -1) {
  double worst = 0;
  if (rowEnd < 0) rowEnd = a.height;
  const int rows = rowEnd - rowBegin;
  for (int ry = 0; ry < ny; ++ry)
    for (int rx = 0; rx < nx; ++rx) {
      const int x0 = rx * a.width / nx, x1 = (rx + 1) * a.width / nx;
      const int y0 = rowBegin + ry * rows / ny, y1 = rowBegin + (ry + 1) * rows / ny;
      for (int c = 0; c < 3; ++c) {
        const RegionEstimate ea = regionMean(a, x0, y0, x1, y1, c);
        const RegionEstimate eb = regionMean(b, x0, y0, x1, y1, c);
        const double se =
            std::sqrt(ea.standardError * ea.standardError + eb.standardError * eb.standardError);
        if (se == 0) {
          if (ea.mean != eb.mean) worst = INFINITY;
          continue;
        }
        const double z = std::abs(ea.mean - eb.mean) / se;
        if (z > worst) {
          worst = z;
          if (report) {
            char buf[200];
            std::snprintf(buf, sizeof buf,
                          "region (%d,%d) channel %d: %.6g vs %.6g (se %.3g, %.3g)", rx, ry, c,
                          ea.mean, eb.mean, ea.standardError, eb.standardError);
            *report = buf;
          }
        }
      }
    }
  return worst;
}

}  // namespace paprsek::test
