// Recording the rays a render traces, for benchmarks that replay them on raw Embree
// (benchmarks/tracer_vs_embree.cpp). A thread that installs a recorder gets every ray its
// calls of Scene::intersect and Scene::occluded trace appended to it; other threads are not
// affected. When no recorder is installed the cost is one thread-local load and a branch per
// ray (measured in docs/measurements/performance/tracer-vs-embree.md, "Method").
#pragma once

#include <cstdint>
#include <vector>

#include "core/math.h"

namespace paprsek {

struct RecordedRay {
  vec3 org;
  vec3 dir;     ///< as passed to Embree: unit for intersect, to - from for occluded
  float tfar;   ///< Embree's tfar (tnear is 0)
  bool shadow;  ///< rtcOccluded1 (else rtcIntersect1)
};

struct RayRecorder {
  std::vector<RecordedRay> rays;
};

/// Installs `recorder` for the calling thread (nullptr removes it); returns the previous one.
RayRecorder* setThreadRayRecorder(RayRecorder* recorder);

}  // namespace paprsek
