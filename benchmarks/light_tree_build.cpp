// The light tree's build time and memory for 10,000 and 1,000,000 emitters, and the cost of a
// pick: synthetic emitters (small triangles in a 100 m box, random normals, powers over five
// orders of magnitude; every tenth a sphere-like emitter with a full cone), built as
// Scene::buildEmitters builds the tree. The pick by the AVX2 bounds (the default where the
// processor has AVX2) and by SSE alone (as on processors without): the same picks bit for bit,
// so the ratio of their times in one run is what AVX2 saves. `ggx` 1: the shading points are
// GGX receivers (alpha 0.1, wo random above the normal; both variants draw wo, so the ratio is
// what the lobe's importance costs). `--smoke`: 1,000 emitters, once.
#include <chrono>
#include <cstdio>

#include "bench_main.h"
#include "bench_scenes.h"
#include "core/rng.h"
#include "lights/light_tree.h"
#include "sampling/warp.h"

namespace paprsek::bench {
namespace {

std::vector<LightBounds> emitters(size_t n) {
  Pcg32 rng(2018, 15);
  std::vector<LightBounds> out(n);
  for (size_t i = 0; i < n; ++i) {
    LightBounds& b = out[i];
    const vec3 c = 100.f * vec3(rng.next1D(), rng.next1D(), rng.next1D());
    const float size = 0.01f + 0.1f * rng.next1D();
    b.lo = c - vec3(size), b.hi = c + vec3(size);
    b.power = std::pow(10.f, 5.f * rng.next1D());
    if (i % 10 == 0) continue;  // full cone (a sphere)
    b.axis = squareToUniformSphere(rng.next2D());
    b.cosTheta0 = 1.f;
  }
  return out;
}

void build(benchmark::State& state) {
  const size_t n = smokeMode() ? 1000 : size_t(state.range(0));
  const std::vector<LightBounds> e = emitters(n);
  size_t bytes = 0;
  int depth = 0;
  for (auto _ : state) {
    const LightTree t(e);
    bytes = t.memoryBytes();
    depth = t.depth();
    benchmark::DoNotOptimize(t.nodeCount());
  }
  state.counters["emitters"] = double(n);
  state.counters["MB"] = double(bytes) / (1024.0 * 1024.0);
  state.counters["bytes/emitter"] = double(bytes) / double(n);
  state.counters["depth"] = depth;
}

void pick(benchmark::State& state) {
  const size_t n = smokeMode() ? 1000 : size_t(state.range(0));
  const LightTree t(emitters(n), uint32_t(state.range(3)));
  // simd: at most that path (0 SSE, 1 AVX2, 2 AVX-512); the label names the one used.
  const LightTree::Simd had = LightTree::simd();
  const LightTree::Simd simd = LightTree::useSimd(LightTree::Simd(state.range(1)));
  const bool ggx = state.range(2) != 0;
  state.SetLabel(std::string(LightTree::simdName(simd)) + (ggx ? " ggx" : " cosine") +
                 " flat " + std::to_string(state.range(3)));
  Pcg32 rng(7, 7);
  float sum = 0.f;
  for (auto _ : state) {
    const vec3 p = 100.f * vec3(rng.next1D(), rng.next1D(), rng.next1D());
    const vec3 nrm = squareToUniformSphere(rng.next2D());
    vec3 wo = squareToUniformSphere(rng.next2D());
    if (glm::dot(wo, nrm) < 0.f) wo = -wo;
    const ReceiverLobe lobe = ggx ? ReceiverLobe::ggx(wo, nrm, 0.1f) : ReceiverLobe{};
    const LightTree::Pick pk = t.sample(rng.next1D(), p, nrm, lobe);
    sum += pk.pmf + t.pmf(pk.id, p, nrm, lobe);
  }
  benchmark::DoNotOptimize(sum);
  LightTree::useSimd(had);
}

}  // namespace
}  // namespace paprsek::bench

int main(int argc, char** argv) {
  using namespace paprsek::bench;
  return benchMain(
      argc, argv,
      [](const std::vector<std::string>&) {
        benchmark::RegisterBenchmark("light-tree-build", build)
            ->Arg(10000)
            ->Arg(1000000)
            ->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark("light-tree-pick+pmf", pick)
            ->ArgNames({"emitters", "simd", "ggx", "flat"})
            ->Args({10000, 2, 0, 0})
            ->Args({10000, 2, 0, 32})
            ->Args({10000, 2, 0, 64})
            ->Args({10000, 2, 0, 128})
            ->Args({10000, 2, 0, 256})
            ->Args({10000, 2, 1, 0})
            ->Args({10000, 2, 1, paprsek::LightTree::kFlatCount})
            ->Args({10000, 1, 0, paprsek::LightTree::kFlatCount})
            ->Args({10000, 1, 1, paprsek::LightTree::kFlatCount})
            ->Args({10000, 0, 0, paprsek::LightTree::kFlatCount})
            ->Args({10000, 0, 1, paprsek::LightTree::kFlatCount})
            ->Args({100, 2, 0, 0})
            ->Args({100, 2, 0, paprsek::LightTree::kFlatCount})
            ->Args({100, 1, 0, paprsek::LightTree::kFlatCount})
            ->Args({1000000, 2, 0, paprsek::LightTree::kFlatCount})
            ->Args({1000000, 2, 1, paprsek::LightTree::kFlatCount})
            ->Args({1000000, 1, 0, paprsek::LightTree::kFlatCount})
            ->Args({1000000, 0, 0, paprsek::LightTree::kFlatCount});
      },
      [](const Results&) {});
}
