#include "session/tile_render.h"

namespace paprsek {

bool renderTile(const PathTracer& tracer, const Camera& camera, int firstSample, int spp,
                const Sampler& sampler, TileBuffer& buf, TileCounts& counts,
                const std::function<bool()>& stale, const TileLearning& learning) {
  constexpr int kBlock = 4;
  static_assert(kBlock * kBlock == PathTracer::kBlockLanes);
  const TileRect& r = buf.rect;
  const bool learned = learnsInIterations(tracer.settings());
  Ray rays[PathTracer::kBlockLanes];
  PathSampler smp[PathTracer::kBlockLanes];
  PathSample out[PathTracer::kBlockLanes];
  PixelAccum* acc[PathTracer::kBlockLanes];
  glm::uvec2 pixel[PathTracer::kBlockLanes];
  vec2 corner[PathTracer::kBlockLanes];
  for (int by = r.y0; by < r.y1; by += kBlock) {
    for (int bx = r.x0; bx < r.x1; bx += kBlock) {
      int n = 0;
      for (int y = by; y < std::min(by + kBlock, r.y1); ++y)
        for (int x = bx; x < std::min(bx + kBlock, r.x1); ++x, ++n) {
          pixel[n] = glm::uvec2(uint32_t(x), uint32_t(y));
          corner[n] = vec2(float(x), float(y));
          acc[n] = &buf.at(x, y);
        }
      for (int s = firstSample; s < firstSample + spp; ++s) {
        for (int i = 0; i < n; ++i) {
          smp[i] = sampler.start(pixel[i].x, pixel[i].y, uint32_t(s));
          const vec2 j = smp[i].get2D(dims::kCamera);
          rays[i] = camera.generateRay(corner[i].x + j.x, corner[i].y + j.y);
        }
        if (learned) {
          LearnedPath lp[PathTracer::kBlockLanes];
          for (int i = 0; i < n; ++i) {
            lp[i].state = learning.state;
            lp[i].training = learning.training;
            lp[i].guide = learning.guide;
            lp[i].guideTraining = learning.guideTraining;
            if (learning.state)
              lp[i].pixelEstimate = learning.state->pixel(int(pixel[i].x), int(pixel[i].y));
          }
          tracer.LiLearnedBlock(rays, smp, lp, n, out);
        } else {
          tracer.LiBlock(rays, smp, n, out);
        }
        for (int i = 0; i < n; ++i) {
          counts.rays += out[i].rays;
          counts.capped += out[i].capped;
          if (acc[i]->add(out[i]))
            ++counts.samples;
          else
            ++counts.invalid;
        }
      }
    }
    if (stale()) return false;
  }
  return true;
}

}  // namespace paprsek
