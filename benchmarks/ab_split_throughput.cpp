// The cost of the viewer's A/B split in render throughput, without a window: one session
// rendering the Cornell box (512 x 512, every core) for a fixed time, against two sessions of
// the same settings under the viewer's AbTimeSlicer (app/viewer/ab/ab_split.h) for the same time.
// Each iteration is one such render; counters: samples per wall-clock second (the two sides'
// samples over their running time) and per worker CPU second, and for the split the two sides'
// rendering times' ratio. Repetitions interleave the two (bench_main.h), medians reported, and
// the summary prints A/B against single. `--smoke`: 64 x 64 for 0.1 s. AB_SIZE=N renders N x N
// instead, AB_SECONDS=S for S seconds (e.g. AB_SIZE=2048 AB_SECONDS=12: the second session's
// start-up, its film's first touch and its preview, weighs less in a longer render).
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <thread>

#include "bench_main.h"
#include "bench_scenes.h"
#include "scene/scene_loader.h"
#include "viewer/ab/ab_split.h"

namespace paprsek::bench {
namespace {

std::shared_ptr<const Scene> cornellBox() {
  static const std::shared_ptr<const Scene> scene =
      Scene::build(parseScene(embeddedDefaultScene(), kEmbeddedSceneName, ""));
  return scene;
}

RenderSettings settings() {
  RenderSettings s;
  s.spp = 0;
  s.threads = 0;  // every core
  s.sampler = SamplerType::Sobol;
  if (smokeMode()) s.width = s.height = 64;
  if (const char* e = std::getenv("AB_SIZE")) s.width = s.height = std::atoi(e);
  return s;
}

double seconds() {
  if (const char* e = std::getenv("AB_SECONDS")) return std::atof(e);
  return smokeMode() ? 0.1 : 3.0;
}

// After the render: a pause, and time for the tiles in flight to merge.
void drain() { std::this_thread::sleep_for(std::chrono::milliseconds(smokeMode() ? 20 : 200)); }

void single(benchmark::State& state) {
  const auto scene = cornellBox();
  double samples = 0, wall = 0, cpu = 0;
  for (auto _ : state) {
    RenderSession a(scene, settings(), scene->camera());
    a.start();
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds()));
    a.setPaused(true);
    drain();
    const SessionStats st = a.stats();
    a.stop();
    samples += double(st.samples);
    wall += st.seconds;
    cpu += st.cpuSeconds;
    state.SetIterationTime(st.seconds);
  }
  state.counters["Msamples/s"] = samples / wall * 1e-6;
  state.counters["Msamples/cpu-s"] = samples / cpu * 1e-6;
}

void split(benchmark::State& state) {
  const auto scene = cornellBox();
  double samples = 0, wall = 0, cpu = 0, ratio = 0, switches = 0;
  int n = 0;
  for (auto _ : state) {
    RenderSession a(scene, settings(), scene->camera()), b(scene, settings(), scene->camera());
    a.setPaused(true);
    b.setPaused(true);
    a.start();
    b.start();
    {
      viewer::AbTimeSlicer slicer(a, b);
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds()));
      switches += double(slicer.switches());
    }  // leaves both paused
    drain();
    const SessionStats sa = a.stats(), sb = b.stats();
    a.stop();
    b.stop();
    samples += double(sa.samples + sb.samples);
    wall += sa.seconds + sb.seconds;
    cpu += sa.cpuSeconds + sb.cpuSeconds;
    ratio += viewer::abSeconds(sa) / viewer::abSeconds(sb);
    ++n;
    state.SetIterationTime(sa.seconds + sb.seconds);
  }
  state.counters["Msamples/s"] = samples / wall * 1e-6;
  state.counters["Msamples/cpu-s"] = samples / cpu * 1e-6;
  state.counters["time A/B"] = ratio / n;
  state.counters["switches/s"] = switches / wall;
}

}  // namespace
}  // namespace paprsek::bench

int main(int argc, char** argv) {
  using namespace paprsek::bench;
  return benchMain(
      argc, argv,
      [](const std::vector<std::string>&) {
        for (auto* b : {benchmark::RegisterBenchmark("single", single),
                        benchmark::RegisterBenchmark("ab-split", split)})
          b->UseManualTime()->Iterations(1)->Unit(benchmark::kSecond);
      },
      [](const Results& r) {
        const double sw = r.get("single", "Msamples/s"), aw = r.get("ab-split", "Msamples/s");
        const double sc = r.get("single", "Msamples/cpu-s"),
                     ac = r.get("ab-split", "Msamples/cpu-s");
        if (sw > 0 && sc > 0)
          std::printf(
              "A/B split against a single render (medians): %.3f of its samples per wall-clock "
              "second, %.3f per worker CPU second; the sides' times %.3f of each other\n",
              aw / sw, ac / sc, r.get("ab-split", "time A/B"));
      });
}
