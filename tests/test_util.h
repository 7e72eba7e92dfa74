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

/// Renders `settings.spp` samples per pixel synchronously and returns the film.
inline FilmSnapshot render(std::shared_ptr<const Scene> scene, RenderSettings settings,
                           const CameraDesc& camera) {
  RenderSession session(std::move(scene), settings, camera);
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
