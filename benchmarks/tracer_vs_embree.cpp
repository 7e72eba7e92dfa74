// Benchmarks (a) and (b) of "Speed against error": the full path tracer's rays/s (a
// RenderSession render, timed by the session's clock) against raw Embree rtcIntersect1 /
// rtcOccluded1 on the very rays that tracer traces (recorded, then replayed on the same
// Embree scene), each with 1 and 2 threads, in one run. Prints tracer / Embree per scene and
// the 2-thread / 1-thread scaling of both. Counter "cores": process CPU seconds per wall
// second during the benchmark (below the thread count when the machine is shared); the last
// column is the ratio of rays per CPU-second, which other processes on the machine disturb
// less (but which hides time spent waiting).
#include <cstdio>
#include <map>
#include <memory>

#include "bench_main.h"
#include "bench_scenes.h"
#include "ray_replay.h"

namespace paprsek::bench {
namespace {

constexpr int kSpp = 2;

const FrameRays& frameRays(const std::string& scene) {
  static std::map<std::string, std::unique_ptr<FrameRays>> cache;
  auto& slot = cache[scene];
  if (!slot) slot = std::make_unique<FrameRays>(recordFrame(benchScene(scene), kSpp));
  return *slot;
}

void tracer(benchmark::State& state, const std::string& name, int threads) {
  const BenchScene& b = benchScene(name);
  uint64_t rays = 0;
  double seconds = 0, cpu = 0;
  for (auto _ : state) {
    const FrameRender f = renderFrame(b, kSpp, threads);
    state.SetIterationTime(f.stats.seconds);
    rays += f.stats.rays;
    seconds += f.stats.seconds;
    cpu += f.cpuSeconds;
  }
  state.counters["Mrays/s"] = double(rays) / seconds * 1e-6;
  state.counters["Mrays/cpu-s"] = double(rays) / cpu * 1e-6;
  state.counters["cores"] = cpu / seconds;
  state.counters["rays"] = double(rays) / double(state.iterations());
}

void embree(benchmark::State& state, const std::string& name, int threads) {
  const BenchScene& b = benchScene(name);
  const FrameRays& f = frameRays(name);
  // The recording must be the tracer's rays: same count as the session traces.
  const uint64_t sessionRays = renderFrame(b, kSpp, threads).stats.rays;
  if (sessionRays != f.rays.size()) {
    state.SkipWithError("recorded rays differ from the session's");
    return;
  }
  uint64_t rays = 0, hits = 0;
  double seconds = 0, cpu0 = processCpuSeconds();
  for (auto _ : state) {
    const double s = replayRaw(b.scene->embreeScene(), f.rays, threads, &hits);
    state.SetIterationTime(s);
    rays += f.rays.size();
    seconds += s;
  }
  const double cpu = processCpuSeconds() - cpu0;
  state.counters["Mrays/s"] = double(rays) / seconds * 1e-6;
  state.counters["Mrays/cpu-s"] = double(rays) / cpu * 1e-6;
  state.counters["cores"] = cpu / seconds;
  state.counters["rays"] = double(f.rays.size());
  state.counters["shadow"] = double(f.shadowRays) / double(f.rays.size());
  state.counters["hit"] = double(hits) / double(f.rays.size());
}

std::string benchName(const char* kind, const std::string& scene, int threads) {
  return std::string(kind) + "/" + scene + "/threads:" + std::to_string(threads);
}

}  // namespace
}  // namespace paprsek::bench

int main(int argc, char** argv) {
  using namespace paprsek::bench;
  std::vector<std::string> scenes;
  return benchMain(
      argc, argv,
      [&](const std::vector<std::string>& s) {
        scenes = s;
        for (const std::string& scene : scenes)
          for (int threads : {1, 2}) {
            benchmark::RegisterBenchmark(benchName("tracer", scene, threads).c_str(), tracer, scene,
                                         threads)
                ->UseManualTime()
                ->Unit(benchmark::kMillisecond);
            benchmark::RegisterBenchmark(benchName("embree", scene, threads).c_str(), embree, scene,
                                         threads)
                ->UseManualTime()
                ->Unit(benchmark::kMillisecond);
          }
      },
      [&](const Results& r) {
        std::printf("\n%-12s %7s %15s %15s %14s %8s %8s %17s\n", "scene", "threads",
                    "tracer Mrays/s", "Embree Mrays/s", "tracer/Embree", "cores", "cores",
                    "per CPU-second");
        for (const std::string& scene : scenes)
          for (int threads : {1, 2}) {
            const std::string tn = benchName("tracer", scene, threads);
            const std::string en = benchName("embree", scene, threads);
            const double t = r.get(tn, "Mrays/s"), e = r.get(en, "Mrays/s");
            const double tc = r.get(tn, "Mrays/cpu-s"), ec = r.get(en, "Mrays/cpu-s");
            if (t > 0 && e > 0)
              std::printf("%-12s %7d %15.2f %15.2f %13.1f%% %8.2f %8.2f %16.1f%%\n", scene.c_str(),
                          threads, t, e, 100 * t / e, r.get(tn, "cores"), r.get(en, "cores"),
                          ec > 0 ? 100 * tc / ec : 0.0);
          }
        std::printf(
            "\n2 threads / 1 thread: wall-clock rays/s, and (cpu) rays per CPU-second x 2,\n"
            "the scaling with two free cores if no time is lost waiting\n");
        std::printf("%-12s %14s %14s %14s %14s\n", "scene", "tracer", "tracer (cpu)", "Embree",
                    "Embree (cpu)");
        for (const std::string& scene : scenes) {
          const auto ratio = [&](const char* kind, const char* counter, double k) {
            const double one = r.get(benchName(kind, scene, 1), counter);
            return one > 0 ? k * r.get(benchName(kind, scene, 2), counter) / one : 0.0;
          };
          std::printf("%-12s %13.2fx %13.2fx %13.2fx %13.2fx\n", scene.c_str(),
                      ratio("tracer", "Mrays/s", 1), ratio("tracer", "Mrays/cpu-s", 2),
                      ratio("embree", "Mrays/s", 1), ratio("embree", "Mrays/cpu-s", 2));
        }
      });
}
