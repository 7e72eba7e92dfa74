// The two sides of the tracer-against-Embree ratio, on the very same rays: a frame traced by
// the path tracer (recorded once on one thread, exactly as RenderSession's workers trace it:
// renderTile with the same generators, passes and tile order) and the replay of those rays
// through raw rtcIntersect1 / rtcOccluded1 on the same Embree scene (the tracer traces camera
// rays and their first shadow rays as 16-wide packets; the replay traces every ray alone).
#pragma once

#include <cstdint>
#include <vector>

#include "bench_scenes.h"
#include "scene/ray_recorder.h"
#include "session/render_session.h"

namespace paprsek::bench {

struct FrameRays {
  std::vector<RecordedRay> rays;
  uint64_t samples = 0;
  uint64_t shadowRays = 0;
};

/// Records every ray of `spp` (1 or 2) samples per pixel of the scene's frame.
FrameRays recordFrame(const BenchScene& scene, int spp);

/// Traces `rays` with raw Embree on `threads` threads (contiguous shares); returns the wall
/// seconds. `hits` receives the number of rays that hit (intersect) or were blocked (shadow).
double replayRaw(RTCScene scene, const std::vector<RecordedRay>& rays, int threads,
                 uint64_t* hits = nullptr);

/// A RenderSession render of `spp` samples per pixel: its stats (seconds: the session's clock)
/// and the process CPU seconds from start() to the end of wait() (the film's allocation and
/// release are outside both).
struct FrameRender {
  SessionStats stats;
  double cpuSeconds = 0;
};
FrameRender renderFrame(const BenchScene& scene, int spp, int threads);

/// Process CPU seconds (all threads) so far.
double processCpuSeconds();

}  // namespace paprsek::bench
