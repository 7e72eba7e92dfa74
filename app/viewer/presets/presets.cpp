#include "viewer/presets/presets.h"

#include <filesystem>
#include <system_error>

namespace paprsek::viewer {
namespace fs = std::filesystem;

const std::vector<Preset>& presets() {
  static const std::vector<Preset> table = {
      {"fig2-bsdf-light",
       "Figure 2: BSDF vs light sampling (Veach's scene)",
       "veach-mis.json",
       {{"max-depth", "1"}},
       {{"direct", "bsdf"}},
       {{"direct", "light"}},
       "colour",
       "Direct light only, as in the figure. BSDF sampling fails on the rough plates under the "
       "small lights; light sampling fails on the sharp plates under the large lights.",
       "Whole-image relMSE at 64 spp: BSDF 28.1, light 4.08 (MIS 0.195); rough plate under the "
       "smallest light: BSDF 38.9 against light 2.34; sharpest plate under the largest light: "
       "light 113 against BSDF 0.0135.",
       "docs/measurements/veach-mis.md"},
      {"fig2-light-mis",
       "Figure 2: light sampling vs MIS (Veach's scene)",
       "veach-mis.json",
       {{"max-depth", "1"}},
       {{"direct", "light"}},
       {{"direct", "mis"}},
       "colour",
       "Multiple importance sampling (balance heuristic) keeps the better technique's samples "
       "in each region: it is good everywhere both single techniques are bad somewhere.",
       "Whole-image relMSE at 64 spp: light 4.08, MIS 0.195; at equal time (1.1 s) light 4.35, "
       "MIS 0.191. MIS is the best of the three in all 16 plate x light regions at equal spp.",
       "docs/measurements/veach-mis.md"},
      {"fig4-layers",
       "Figure 4: contribution layers (Cornell box)",
       "cornell-box.json",
       {},
       {{"direct", "mis"}},
       {{"direct", "bsdf"}},
       "direct-bsdf",
       "The image is the sum of its layers: emitted, direct light sampled from the lights and "
       "from the BSDF (each MIS-weighted), and indirect. Under MIS the BSDF-sampled layer keeps "
       "only what BSDF sampling does well; alone it carries all direct light, and its noise.",
       "Cornell box 512 x 512, 10 s: relMSE x spp 0.347 for MIS against 30.2 for BSDF sampling "
       "alone (88x worse per sample: the light is small).",
       "docs/performance.md"},
      {"fig5-8-bsdf-map",
       "Figures 5-8: environment map, BRDF vs map sampling (courtyard)",
       "env-courtyard.json",
       {{"max-depth", "1"}},
       {{"env-sampling", "bsdf"}},
       {{"env-sampling", "map"}},
       "colour",
       "Sampling the BRDF suits the sharp glossy sphere; sampling the map by its brightness suits "
       "the diffuse surfaces. Each fails where the other succeeds.",
       "Courtyard, 300 spp, relMSE: diffuse sphere BRDF 0.0395 against map 0.00856; sharp "
       "sphere (alpha 0.02) BRDF 0.0112 against map 1.91; whole image 0.0407 against 0.0771.",
       "docs/measurements/environment.md"},
      {"fig5-8-map-mis",
       "Figures 5-8: environment map, map sampling vs MIS (courtyard)",
       "env-courtyard.json",
       {{"max-depth", "1"}},
       {{"env-sampling", "map"}},
       {{"env-sampling", "mis"}},
       "colour",
       "MIS of map and BRDF sampling is the best technique on every surface, diffuse and glossy.",
       "Courtyard, 300 spp, whole-image relMSE: map 0.0771, MIS 0.00365 (BRDF 0.0407); sharp "
       "sphere: map 1.91, MIS 0.0037.",
       "docs/measurements/environment.md"},
      {"sec1-survival",
       "Section 1: fixed depth vs Russian roulette (Cornell box)",
       "cornell-box.json",
       {},
       {{"survival", "max-depth"}, {"max-depth", "2"}},
       {{"survival", "rr-albedo"}, {"max-depth", "64"}},
       "colour",
       "Cutting every path at a fixed depth is biased: the light of the longer paths is missing "
       "(a darker image) however many samples are taken. Russian roulette ends paths at random "
       "and reweights the survivors: unbiased, at the price of some noise.",
       "The bias of a fixed depth is not measured in docs/measurements. Roulette (rr-albedo) on "
       "the Cornell box 512 x 512, 10 s: relMSE 2.482e-03, efficiency 39.6 1/(relMSE s).",
       "docs/performance.md"},
      {"sec3-roulette",
       "Section 3: survival by albedo vs by f cos / p (Veach's scene)",
       "veach-mis.json",
       {{"direct", "mis"}},
       {{"survival", "rr-albedo"}},
       {{"survival", "rr-ratio"}},
       "colour",
       "Roulette's survival probability can follow the surface's albedo or the sample's weight "
       "f cos / p. On Lambertian surfaces with cosine sampling the two are the same estimator; "
       "they differ on glossy ones.",
       "Veach's scene 768 x 512, 10 s: relMSE rr-albedo 9.792e-02, rr-ratio 1.007e-01; "
       "efficiency 0.991 against 0.975 (a tie within timing noise).",
       "docs/performance.md"},
      {"sec9-light-selection",
       "Section 9: light selection, uniform vs by power (72 lights)",
       "many-lights.json",
       {},
       {{"lights", "uniform"}},
       {{"lights", "power"}},
       "colour",
       "With lights whose powers span orders of magnitude, picking a light in proportion to its "
       "power spends the shadow rays where the light is.",
       "many-lights.json, 10 s each: relMSE uniform 0.013, power 0.00364; efficiency 7.7 against "
       "27.2 (uniform 0.28x of power).",
       "docs/measurements/many-lights.md"},
      {"sec1-correlated",
       "Section 1: independent vs correlated pixels (Cornell box)",
       "cornell-box.json",
       {},
       {{"sampler", "independent"}},
       {{"sampler", "correlated"}},
       "colour",
       "Every pixel drawing the same random numbers trades per-pixel noise for flat patches with "
       "sharp edges: the error is structured, not smaller; in expectation it is the same.",
       "Cornell box, expected relMSE (mean of 256 seeds, 32 x 32, 64 spp) correlated / "
       "independent 0.980 +- 0.036; single 128 x 128 images scatter (1.177 at 64 spp, 0.989 at "
       "1024).",
       "docs/measurements/sampling.md"},
      {"samplers-sobol",
       "Samplers: independent vs Sobol (Cornell box)",
       "cornell-box.json",
       {},
       {{"sampler", "independent"}},
       {{"sampler", "sobol"}},
       "colour",
       "Low-discrepancy (Sobol) samples stratify every dimension of the path: the same estimator "
       "with less error at equal spp.",
       "Cornell box, relMSE sobol / independent: 0.454 at 64 spp, 0.431 at 1024 spp; independent's "
       "error at 1024 spp is reached by sobol at 434 spp.",
       "docs/measurements/sampling.md"},
      {"tree-lobe",
       "Light tree: the cosine vs the BSDF's lobe (Veach's scene)",
       "veach-mis.json",
       {{"lights", "tree"}},
       {{"tree-importance", "cosine"}},
       {{"tree-importance", "bsdf"}},
       "colour",
       "A glossy plate reflects the light near its mirror direction: a tree that weighs its nodes "
       "by the GGX lobe there, not by the cosine, picks the light the plate shows.",
       "Veach's scene 384 x 256, 10 s each (3 rounds): relMSE cosine 4.02e-4, lobe 1.04e-4; "
       "efficiency 246 against 951 (3.9x); 3.5x less error per sample.",
       "docs/measurements/many-lights.md"},
      {"ears-roulette",
       "Learned survival: EARS vs the lecture's roulette (courtyard)",
       "env-courtyard.json",
       {},
       {{"survival", "rr-albedo"}, {"rr-start", "1"}},
       {{"survival", "ears"}},
       "colour",
       "The lecture's roulette survives by albedo from the first hit. EARS learns, per region "
       "and direction, how many continuations a path is worth there for the image's efficiency: "
       "it splits where the light that comes back varies and ends paths early where it does not. "
       "Switch to the learned-factor view to see its choice at the first hit.",
       "Courtyard 160 x 80, 4 s per render, 2 threads: efficiency (1 / (relative variance x CPU "
       "s)) of EARS 1.5x the lecture's roulette (0.81x against 0.53x today's default, "
       "rr-albedo from the third vertex, which stays ahead of both); on the Cornell box EARS is "
       "0.7x the lecture's roulette.",
       "docs/measurements/survival.md"},
      {"guided-caustic",
       "Path guiding: BSDF sampling vs the learned SD-tree (caustic)",
       "caustic.json",
       {{"heuristic", "power"}, {"lights", "auto"}},  // as measured (--estimator best)
       {{"guiding", "off"}},
       {{"guiding", "sd-tree"}, {"guide-mix", "learned"}},
       "colour",
       "The floor beside the glossy ball is lit by the small lamp directly and by the lamp's "
       "light the ball reflects onto it (a caustic): BSDF sampling finds that light only by "
       "chance, and a shadow ray from the floor cannot follow it via the ball. Path guiding "
       "learns from the render's own paths, per region of the scene (an octree) and direction "
       "(a quadtree in each region), where the incident light comes from, and draws a share of "
       "the directions from it; under the learned mix each region also learns that share. The "
       "guide-share view shows the share at the first hit; hover the floor to see the learned "
       "distribution beside the BSDF's.",
       "caustic.json 160 x 120, 10 s per render, 2 threads, commit a2f5a9d, shared machine: "
       "efficiency (1 / (relative variance x CPU s)) of guided rendering 1.16x of unguided; it "
       "renders 0.41x the samples (663 against 1634 spp) with 2.8x less variance per sample "
       "(at 320 x 240, 1.31x over three pairs of seeds). Issue 34's goal (3x on a caustic "
       "scene) is not met; guiding is still being optimised.",
       "docs/measurements/guiding.md"},
  };
  return table;
}

const Preset* findPreset(std::string_view name) {
  for (const Preset& p : presets())
    if (name == p.name) return &p;
  return nullptr;
}

std::string presetNames(const char* separator) {
  std::string out;
  for (const Preset& p : presets()) (out += out.empty() ? "" : separator) += p.name;
  return out;
}

namespace {

std::string applyFields(RenderSettings& s, const std::vector<SettingField>& fields) {
  for (const SettingField& f : fields)
    if (std::string err = setField(s, f.key, f.value); !err.empty()) return f.key + ": " + err;
  return "";
}

}  // namespace

std::string presetSettings(const Preset& p, const RenderSettings& base, RenderSettings& a,
                           RenderSettings& b) {
  const std::string prefix = std::string("preset ") + p.name + ": ";
  RenderSettings both = base;
  // Every preset was measured with the balance heuristic and the power light pick, the
  // defaults before the measured ones (core/settings.h, Estimator::Best): it keeps them, so
  // its claim and figure still describe what it shows. Its own fields come after.
  both.heuristic = MisHeuristic::Balance;
  both.lights = LightSelection::Power;
  if (std::string err = applyFields(both, p.both); !err.empty()) return prefix + err;
  RenderSettings sa = both, sb = both;
  if (std::string err = applyFields(sa, p.a); !err.empty()) return prefix + "A: " + err;
  if (std::string err = applyFields(sb, p.b); !err.empty()) return prefix + "B: " + err;
  if (std::string err = validate(sa); !err.empty()) return prefix + "A: " + err;
  if (std::string err = validate(sb); !err.empty()) return prefix + "B: " + err;
  a = sa;
  b = sb;
  return "";
}

std::vector<std::string> sceneFolders(const std::string& exeDir) {
  std::vector<std::string> out;
  if (!exeDir.empty()) {
    const fs::path exe(exeDir);
    out.push_back((exe.parent_path() / "share" / "paprsek" / "scenes").string());
    for (fs::path p = exe;; p = p.parent_path()) {
      out.push_back((p / "assets" / "scenes").string());
      if (p == p.parent_path() || p.empty()) break;
    }
  }
  out.push_back((fs::path("assets") / "scenes").string());
  return out;
}

std::string findScene(const std::string& file, const std::string& exeDir) {
  std::error_code ec;
  for (const std::string& dir : sceneFolders(exeDir)) {
    const fs::path p = fs::path(dir) / file;
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  return "";
}

std::string executableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

}  // namespace paprsek::viewer
