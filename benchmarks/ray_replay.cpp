#include "ray_replay.h"

#include <pmmintrin.h>
#include <sys/resource.h>
#include <xmmintrin.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "core/rng.h"
#include "film/film.h"
#include "integrator/path_tracer.h"
#include "session/tile_render.h"

namespace paprsek::bench {

FrameRays recordFrame(const BenchScene& b, int spp) {
  if (spp < 1 || spp > 2) throw std::invalid_argument("recordFrame: spp must be 1 or 2");
  CameraDesc desc = b.scene->camera();
  if (b.settings.width) desc.width = b.settings.width;
  if (b.settings.height) desc.height = b.settings.height;
  const Camera cam(desc);
  const Film layout(desc.width, desc.height);  // the session's tiles
  const PathTracer tracer(*b.scene, b.settings);
  const Sampler sampler = Sampler::forSettings(b.settings, desc.width, desc.height);
  FrameRays out;
  RayRecorder rec;
  rec.rays.reserve(size_t(desc.width) * desc.height * spp * 6);
  RayRecorder* previous = setThreadRayRecorder(&rec);
  TileBuffer buf;
  TileCounts counts;
  for (int s = 0; s < spp; ++s) {  // passes 0 and 1 of a session have one sample each
    for (int t = 0; t < layout.tileCount(); ++t) {
      buf.reset(layout.tile(t));
      renderTile(tracer, cam, b.settings.firstSample + s, 1, sampler, buf, counts,
                 [] { return false; });
    }
  }
  out.samples = counts.samples + counts.invalid;
  setThreadRayRecorder(previous);
  out.rays = std::move(rec.rays);
  for (const RecordedRay& r : out.rays) out.shadowRays += r.shadow;
  return out;
}

double replayRaw(RTCScene scene, const std::vector<RecordedRay>& rays, int threads,
                 uint64_t* hits) {
  std::atomic<uint64_t> hitCount{0};
  const auto work = [&](size_t begin, size_t end) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    uint64_t n = 0;
    for (size_t i = begin; i < end; ++i) {
      const RecordedRay& r = rays[i];
      if (r.shadow) {
        RTCRay ray;
        ray.org_x = r.org.x, ray.org_y = r.org.y, ray.org_z = r.org.z;
        ray.dir_x = r.dir.x, ray.dir_y = r.dir.y, ray.dir_z = r.dir.z;
        ray.tnear = 0.f;
        ray.tfar = r.tfar;
        ray.mask = 0xffffffffu;
        ray.time = 0.f;
        ray.flags = 0;
        rtcOccluded1(scene, &ctx, &ray);
        n += ray.tfar < 0.f;
      } else {
        RTCRayHit rh;
        rh.ray.org_x = r.org.x, rh.ray.org_y = r.org.y, rh.ray.org_z = r.org.z;
        rh.ray.dir_x = r.dir.x, rh.ray.dir_y = r.dir.y, rh.ray.dir_z = r.dir.z;
        rh.ray.tnear = 0.f;
        rh.ray.tfar = r.tfar;
        rh.ray.mask = 0xffffffffu;
        rh.ray.time = 0.f;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &ctx, &rh);
        n += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
      }
    }
    hitCount += n;
  };
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back(work, rays.size() * t / threads, rays.size() * (t + 1) / threads);
  for (std::thread& t : pool) t.join();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (hits) *hits = hitCount;
  return s;
}

FrameRender renderFrame(const BenchScene& b, int spp, int threads) {
  RenderSettings s = b.settings;
  s.spp = spp;
  s.timeLimit = 0;
  s.threads = threads;
  RenderSession session(b.scene, s, b.scene->camera());
  FrameRender out;
  const double cpu0 = processCpuSeconds();
  session.start();
  session.wait();
  out.cpuSeconds = processCpuSeconds() - cpu0;
  session.stop();
  out.stats = session.stats();
  return out;
}

double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace paprsek::bench
