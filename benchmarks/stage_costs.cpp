// Benchmark (c) of "Speed against error": what each stage of the path tracer costs, on one
// thread, measured in isolation on the work of one real frame (the rays the tracer traced,
// recorded, and the surface hits they found):
//   camera     sample generator + jitter + primary ray, per camera sample
//   intersect  Scene::intersect (Embree + hit reconstruction), per bounce ray; and raw Embree
//   shadow     Scene::occluded, per shadow ray; and raw Embree
//   shading    BSDF set-up, albedo, sampling and evaluation at a hit, per scattering vertex
//   lights     light pick, light sample, BSDF eval/pdf and MIS weight, per scattering vertex
//   film       adding a sample to its pixel and merging the tile into the film, per sample
// and the full tracer (a one-thread RenderSession) per camera sample. The summary spreads
// each stage over a camera sample and leaves the rest (integrator control flow, session) as
// the difference.
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>

#include "bench_main.h"
#include "bench_scenes.h"
#include "core/rng.h"
#include "film/film.h"
#include "integrator/light_sampling.h"
#include "integrator/light_selection.h"
#include "integrator/path_tracer.h"
#include "lights/light.h"
#include "materials/bsdf.h"
#include "ray_replay.h"
#include "sampling/mis.h"

namespace paprsek::bench {
namespace {

/// A frame's work: its rays, split, and the scattering vertices its bounce rays found.
struct Work {
  FrameRays frame;
  std::vector<Ray> bounce;
  std::vector<float> bounceTfar;
  std::vector<RecordedRay> bounceRaw, shadowRaw;
  std::vector<Hit> hits;  ///< hits on scattering (non-black) materials
  std::vector<vec3> wo;   ///< world direction towards the viewer at each hit
  int width = 0, height = 0;
};

const Work& work(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Work>> cache;
  auto& slot = cache[name];
  if (slot) return *slot;
  const BenchScene& b = benchScene(name);
  auto w = std::make_unique<Work>();
  w->frame = recordFrame(b, 1);
  const CameraDesc cam = b.scene->camera();
  w->width = b.settings.width ? b.settings.width : cam.width;
  w->height = b.settings.height ? b.settings.height : cam.height;
  for (const RecordedRay& r : w->frame.rays) {
    if (r.shadow) {
      w->shadowRaw.push_back(r);
      continue;
    }
    w->bounceRaw.push_back(r);
    w->bounce.push_back(Ray{r.org, r.dir});
    w->bounceTfar.push_back(r.tfar);
    Hit h;
    if (b.scene->intersect(w->bounce.back(), h, r.tfar) &&
        !Bsdf(b.scene->materials()[h.material]).isBlack()) {
      w->hits.push_back(h);
      w->wo.push_back(-r.dir);
    }
  }
  slot = std::move(w);
  return *slot;
}

/// Runs `body` per iteration and reports ns per item of `items` items.
template <typename Body>
void perItem(benchmark::State& state, size_t items, Body&& body) {
  double seconds = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    body();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  state.counters["ns/op"] = seconds / (double(items) * double(state.iterations())) * 1e9;
  state.counters["ops"] = double(items);
}

void camera(benchmark::State& state, const std::string& name) {
  const BenchScene& b = benchScene(name);
  const Work& w = work(name);
  CameraDesc desc = b.scene->camera();
  desc.width = w.width, desc.height = w.height;
  const Camera cam(desc);
  perItem(state, size_t(w.width) * w.height, [&] {
    vec3 sum(0.f);
    for (int y = 0; y < w.height; ++y)
      for (int x = 0; x < w.width; ++x) {
        Pcg32 rng = makeSampleRng(uint32_t(y * w.width + x), 0, b.settings.seed);
        const vec2 j = rng.next2D();
        sum += cam.generateRay(float(x) + j.x, float(y) + j.y).d;
      }
    benchmark::DoNotOptimize(sum);
  });
}

void intersect(benchmark::State& state, const std::string& name) {
  const BenchScene& b = benchScene(name);
  const Work& w = work(name);
  perItem(state, w.bounce.size(), [&] {
    Hit h;
    uint32_t n = 0;
    for (size_t i = 0; i < w.bounce.size(); ++i)
      n += b.scene->intersect(w.bounce[i], h, w.bounceTfar[i]);
    benchmark::DoNotOptimize(n);
  });
}

void raw(benchmark::State& state, const std::string& name, bool shadow) {
  const BenchScene& b = benchScene(name);
  const Work& w = work(name);
  const auto& rays = shadow ? w.shadowRaw : w.bounceRaw;
  perItem(state, rays.size(), [&] { replayRaw(b.scene->embreeScene(), rays, 1); });
}

void shadow(benchmark::State& state, const std::string& name) {
  const BenchScene& b = benchScene(name);
  const Work& w = work(name);
  perItem(state, w.shadowRaw.size(), [&] {
    uint32_t n = 0;
    for (const RecordedRay& r : w.shadowRaw)
      n += std::isinf(r.tfar) ? b.scene->occludedToInfinity(r.org, r.dir)
                              : b.scene->occluded(r.org, r.org + r.dir);
    benchmark::DoNotOptimize(n);
  });
}

void shading(benchmark::State& state, const std::string& name) {
  const BenchScene& b = benchScene(name);
  const Work& w = work(name);
  perItem(state, w.hits.size(), [&] {
    Pcg32 rng;
    vec3 sum(0.f);
    for (size_t i = 0; i < w.hits.size(); ++i) {
      const Hit& h = w.hits[i];
      const Bsdf bsdf(b.scene->materials()[h.material]);
      vec3 ng = h.ng, ns = h.ns;
      if (glm::dot(ng, w.wo[i]) < 0.f) ng = -ng, ns = -ns;
      const Frame frame(ns);
      const vec3 wo = frame.toLocal(w.wo[i]);
      sum += bsdf.albedo(wo);
      if (const auto s = bsdf.sample(wo, rng.next2D()))
        sum += s->weight + glm::normalize(frame.toWorld(s->wi));
    }
    benchmark::DoNotOptimize(sum);
  });
}

void lights(benchmark::State& state, const std::string& name) {
  const BenchScene& b = benchScene(name);
  const Work& w = work(name);
  const Scene& scene = *b.scene;
  perItem(state, w.hits.size(), [&] {
    Pcg32 rng;
    float sum = 0.f;
    const LightSelector selector(scene, b.settings);
    const LightPicker picker = selector.picker(true);
    if (!selector.anySampled()) return;
    for (size_t i = 0; i < w.hits.size(); ++i) {
      const Hit& h = w.hits[i];
      const Bsdf bsdf(scene.materials()[h.material]);
      const Frame frame(glm::dot(h.ng, w.wo[i]) < 0.f ? -h.ns : h.ns);
      const vec3 wo = frame.toLocal(w.wo[i]);
      const vec3 ng = glm::dot(h.ng, w.wo[i]) < 0.f ? -h.ng : h.ng;
      const LightPick pk = picker.all() ? LightPick{Emitter{selector.sampledLights()[0]}, 1.f}
                                        : picker.pick(rng.next1D(), h.p, ng);
      if (!(pk.pmf > 0.f)) continue;
      const float pick = pk.pmf;
      const LightSample ls = sampleEmitter(scene, pk.emitter, h.p, rng.next2D());
      if (!(ls.pdf > 0.f)) continue;
      const vec3 wi = frame.toLocal(ls.wi);
      const vec3 f = bsdf.eval(wo, wi);
      sum += f.x + misWeight(pick * ls.pdf, bsdf.pdf(wo, wi), b.settings.heuristic);
    }
    benchmark::DoNotOptimize(sum);
  });
}

void film(benchmark::State& state, const std::string& name) {
  const Work& w = work(name);
  Film f(w.width, w.height);
  PathSample s;
  s.L = vec3(0.5f, 0.25f, 0.125f);
  s.parts[3] = s.L;
  TileBuffer buf;
  perItem(state, size_t(w.width) * w.height, [&] {
    for (int t = 0; t < f.tileCount(); ++t) {
      buf.reset(f.tile(t));
      for (int y = buf.rect.y0; y < buf.rect.y1; ++y)
        for (int x = buf.rect.x0; x < buf.rect.x1; ++x) buf.at(x, y).add(s);
      f.merge(t, buf, [] { return true; });
    }
  });
}

void tracer(benchmark::State& state, const std::string& name) {
  const BenchScene& b = benchScene(name);
  const Work& w = work(name);
  double seconds = 0;
  for (auto _ : state) {
    const double s = renderFrame(b, 1, 1).stats.seconds;
    state.SetIterationTime(s);
    seconds += s;
  }
  const double samples = double(w.width) * w.height;
  state.counters["ns/op"] = seconds / (samples * double(state.iterations())) * 1e9;
  state.counters["ops"] = samples;
}

const char* const kStages[] = {"camera", "intersect",     "embree-intersect",
                               "shadow", "embree-shadow", "shading",
                               "lights", "film",          "tracer"};

}  // namespace
}  // namespace paprsek::bench

int main(int argc, char** argv) {
  using namespace paprsek::bench;
  std::vector<std::string> scenes;
  return benchMain(
      argc, argv,
      [&](const std::vector<std::string>& s) {
        scenes = s;
        for (const std::string& sc : scenes) {
          const auto reg = [&](const char* stage, auto fn) {
            return benchmark::RegisterBenchmark((std::string(stage) + "/" + sc).c_str(), fn, sc)
                ->Unit(benchmark::kMillisecond);
          };
          reg("camera", camera);
          reg("intersect", intersect);
          reg("embree-intersect",
              [](benchmark::State& st, const std::string& n) { raw(st, n, false); });
          reg("shadow", shadow);
          reg("embree-shadow",
              [](benchmark::State& st, const std::string& n) { raw(st, n, true); });
          reg("shading", shading);
          reg("lights", lights);
          reg("film", film);
          reg("tracer", tracer)->UseManualTime();
        }
      },
      [&](const Results& r) {
        for (const std::string& sc : scenes) {
          const auto ns = [&](const char* st) {
            return r.get(std::string(st) + "/" + sc, "ns/op");
          };
          const auto ops = [&](const char* st) { return r.get(std::string(st) + "/" + sc, "ops"); };
          const double samples = ops("camera");
          if (!(samples > 0) || !(ns("tracer") > 0)) continue;
          const double total = ns("tracer");
          std::printf("\n%s: one thread, per camera sample (%.0f samples; tracer %.0f ns/sample)\n",
                      sc.c_str(), samples, total);
          std::printf("%-28s %10s %12s %12s %8s\n", "stage", "ns/op", "ops/sample", "ns/sample",
                      "share");
          double sum = 0;
          const auto row = [&](const char* label, const char* st, bool count) {
            const double per = ns(st) * ops(st) / samples;
            if (count) sum += per;
            std::printf("%-28s %10.1f %12.3f %12.1f %7.1f%%\n", label, ns(st), ops(st) / samples,
                        per, 100 * per / total);
          };
          row("camera", "camera", true);
          row("intersect (Scene)", "intersect", true);
          row("  of which raw Embree", "embree-intersect", false);
          row("shadow rays (Scene)", "shadow", true);
          row("  of which raw Embree", "embree-shadow", false);
          row("shading", "shading", true);
          row("light sampling", "lights", true);
          row("film", "film", true);
          std::printf("%-28s %10s %12s %12.1f %7.1f%%\n", "rest (integrator, session)", "", "",
                      total - sum, 100 * (total - sum) / total);
        }
      });
}
