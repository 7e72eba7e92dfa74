// RenderSettings: every user-switchable choice of the renderer in one aggregate. The command
// line, the scene file's "render" defaults, the viewer's panels and the snapshot metadata all
// read and write this struct (through the name tables below), so the four can never disagree.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace paprsek {

/// How direct light is estimated at each path vertex (lecture §4-8). All three are one
/// estimator: `bsdf` and `light` force the MIS weights to 1 or 0.
enum class DirectTechnique : uint8_t { Mis, Bsdf, Light };
inline constexpr std::array kDirectTechniqueNames = {"mis", "bsdf", "light"};

/// MIS weighting heuristic (Veach 1997): balance (the lecture's) or power with exponent 2.
enum class MisHeuristic : uint8_t { Balance, Power };
inline constexpr std::array kMisHeuristicNames = {"balance", "power"};

/// Which lights get a shadow ray at a vertex (lecture §9). The picking strategies pick among
/// emitters: each triangle of an emissive mesh, each sphere, point light and the environment.
///  all       a shadow ray to every light (a mesh is one light);
///  uniform   one emitter picked uniformly;
///  power     one emitter picked proportionally to emitted power;
///  heuristic all lights until the path has made a non-glossy bounce, one power-picked after;
///  tree      one emitter picked by walking the light tree (lights/light_tree.h) by an
///            importance bound of power, distance and orientation from the shading point; the
///            environment with a probability of its own, its share of the power;
///  auto      `tree` where the scene has more than kAutoTreeMinEmitters emitters at a finite
///            distance or any glossy surface (where the tree weighs by the BSDF's lobe),
///            `power` otherwise (integrator/light_selection.h: resolveLightSelection).
enum class LightSelection : uint8_t { All, Uniform, Power, Heuristic, Tree, Auto };
inline constexpr std::array kLightSelectionNames = {"all", "uniform", "power", "heuristic", "tree",
                                                    "auto"};
inline constexpr uint32_t kAutoTreeMinEmitters = 8;

/// How paths end (lecture §1, §3).
///  max-depth     a fixed number of bounces only (biased: longer paths are cut);
///  threshold     stop when the largest throughput component falls under `threshold` (biased);
///  rr-albedo     Russian roulette surviving with the surface reflectance rho (unbiased);
///  rr-ratio      sample wi first, survive with min(1, f cos / p) (unbiased);
///  rr-throughput survive with min(1, max throughput component) from `rrStartDepth` (unbiased).
///  adrrs         learned roulette and splitting that keeps the expected contribution of a path
///                near its pixel's value (Vorba and Krivanek 2016) (unbiased);
///  ears          learned roulette and splitting by the factor that maximises efficiency
///                (Rath et al. 2022) (unbiased).
/// The learned two (learning/rrs_cache.h) decide at every vertex from the first, before its
/// light sample: a factor n below 1 ends the path with probability 1 - n, above 1 the vertex
/// is estimated floor(n + u) times, each weighted 1 / n; `rrStartDepth` applies only to the
/// first iteration, which has learned nothing yet and uses rr-albedo.
/// The unbiased ones still stop at `maxDepth` as a safety cap; capped paths are counted.
enum class Survival : uint8_t { MaxDepth, Threshold, RrAlbedo, RrRatio, RrThroughput, Adrrs, Ears };
inline constexpr std::array kSurvivalNames = {"max-depth",     "threshold", "rr-albedo", "rr-ratio",
                                              "rr-throughput", "adrrs",     "ears"};

/// How the environment (constant background or map) is sampled (lecture §10).
enum class EnvSampling : uint8_t { Mis, Bsdf, Map };
inline constexpr std::array kEnvSamplingNames = {"mis", "bsdf", "map"};

/// Where the integrator's numbers come from (see sampling/sampler.h).
///  independent  a PCG32 stream per (pixel, sample index, seed), as the lecture asks;
///  sobol        Owen-scrambled Sobol' points, randomised per pixel (pixels independent);
///  zsobol       the same points with the pixels in a scrambled Morton order, so the error of
///               neighbouring pixels is spread as blue noise (Ahmed and Wronski 2020);
///  correlated   one sequence for every pixel (lecture section 1: same error, looks worse).
enum class SamplerType : uint8_t { Independent, Sobol, ZSobol, Correlated };
inline constexpr std::array kSamplerNames = {"independent", "sobol", "zsobol", "correlated"};

/// How a point on an emitting triangle is sampled (integrator/light_sampling.h).
///  area         uniformly by area, converted to solid angle;
///  solid-angle  uniformly in the solid angle the triangle subtends (Arvo 1995), where that
///               can be computed well, by area elsewhere;
///  auto         solid angle where the emitter is large against its distance, area elsewhere.
enum class LightSampling : uint8_t { Area, SolidAngle, Auto };
inline constexpr std::array kLightSamplingNames = {"area", "solid-angle", "auto"};

/// What `--lights tree` weighs a node's power, distance and emission cone by at the receiver
/// (lights/light_tree.h).
///  bsdf    the BSDF's lobe: a Lambertian point the cosine to the node, a GGX point a bound of
///          its D over the node's directions (its light comes from near the mirror direction);
///  cosine  the cosine to the node alone, at every point (Conty Estevez and Kulla 2018).
enum class TreeImportance : uint8_t { Bsdf, Cosine };
inline constexpr std::array kTreeImportanceNames = {"bsdf", "cosine"};

/// Path guiding (learning/guide_cache.h): directions at each non-delta vertex drawn from the
/// BSDF or from a distribution of the incident light learned per region of the scene.
///  off      BSDF sampling alone;
///  sd-tree  one-sample MIS between the BSDF and a learned directional quadtree per cell of
///           an adaptive octree (Mueller, Gross and Novak 2017), `guideProbability` of the
///           directions from the guide once it has learned.
enum class Guiding : uint8_t { Off, SdTree };
inline constexpr std::array kGuidingNames = {"off", "sd-tree"};

/// How guiding splits the directions between the BSDF and the guide:
///  learned  per spatial leaf, the share whose estimates would have had the least second
///           moment in the last iteration (learning/guide_cache.h), `guideProbability` the
///           guide's share until a leaf has learned its own;
///  fixed    `guideProbability` everywhere.
enum class GuideMix : uint8_t { Learned, Fixed };
inline constexpr std::array kGuideMixNames = {"learned", "fixed"};

/// The bundle of settings a render starts from (`--estimator`; explicit settings refine it):
///  best     the commands' defaults, each chosen by measurement at equal time on every
///           committed scene (docs/measurements/defaults.md): Owen-scrambled Sobol' samples,
///           roulette from the third vertex, the power heuristic, `--lights auto`, the light
///           tree weighing by the BSDF's lobe;
///  lecture  the lecture's estimator: independent samples, roulette by albedo from the first
///           vertex, the balance heuristic, one light picked by power, triangles sampled by
///           area (RenderSettings{}'s values, as the tests use).
/// Both keep MIS direct light, environment MIS and area light sampling (measured: neither
/// solid angle nor `auto` pays on the committed scenes at equal time).
enum class Estimator : uint8_t { Best, Lecture };
inline constexpr std::array kEstimatorNames = {"best", "lecture"};

struct RenderSettings {
  /// Which bundle the other fields started from (a label: the fields are what renders).
  Estimator estimator = Estimator::Lecture;
  DirectTechnique direct = DirectTechnique::Mis;
  MisHeuristic heuristic = MisHeuristic::Balance;
  LightSelection lights = LightSelection::Power;
  Survival survival = Survival::RrAlbedo;
  EnvSampling envSampling = EnvSampling::Mis;
  SamplerType sampler = SamplerType::Independent;
  LightSampling lightSampling = LightSampling::Area;
  /// The commands' default is `bsdf` (app/cli/args.h); RenderSettings{} keeps `cosine`, the
  /// estimator of snapshots written before the setting existed (their metadata lacks it).
  TreeImportance treeImportance = TreeImportance::Cosine;
  Guiding guiding = Guiding::Off;
  float guideProbability = 0.5f;  ///< share of the directions drawn from the guide
  GuideMix guideMix = GuideMix::Learned;
  int maxDepth = 64;        ///< scattering vertices per path; the whole path for `max-depth`
  int rrStartDepth = 1;     ///< first vertex (1 = first hit) at which roulette may end a path
  float threshold = 0.01f;  ///< throughput cut-off of the `threshold` strategy
  int width = 0;            ///< 0: the scene camera's resolution
  int height = 0;
  uint64_t seed = 0;
  /// Index of the first sample per pixel. A render of samples [firstSample, firstSample + spp)
  /// is independent of any other sample range with the same seed, so jobs that render
  /// disjoint ranges merge into exactly the render of their union (see film/snapshot_merge.h).
  int firstSample = 0;
  /// zsobol: the samples per pixel its blue-noise pattern is laid out for (rounded up to a
  /// power of two; 0: the spp target, or 1024 without one). A setting of its own so that the
  /// jobs of one reference, which render parts of the count, lay out the same pattern.
  int samplerSpp = 0;
  int spp = 64;            ///< target samples per pixel (0: until stopped or `timeLimit`)
  double timeLimit = 0.0;  ///< seconds, 0: none
  int threads = 0;         ///< worker threads, 0: all cores

  bool operator==(const RenderSettings&) const = default;
  /// True for the settings that change the estimate (everything but spp, time, threads and
  /// first-sample).
  bool sameEstimator(const RenderSettings& o) const;
};

/// Enum <-> name, driven by the name tables above.
template <typename E, size_t N>
const char* enumName(E value, const std::array<const char*, N>& names) {
  return names[static_cast<size_t>(value)];
}
template <typename E, size_t N>
std::optional<E> parseEnum(std::string_view s, const std::array<const char*, N>& names) {
  for (size_t i = 0; i < N; ++i)
    if (s == names[i]) return static_cast<E>(i);
  return std::nullopt;
}
template <size_t N>
std::string joinNames(const std::array<const char*, N>& names, const char* sep = "|") {
  std::string out;
  for (size_t i = 0; i < N; ++i) (out += i ? sep : "") += names[i];
  return out;
}

inline const char* name(DirectTechnique v) { return enumName(v, kDirectTechniqueNames); }
inline const char* name(MisHeuristic v) { return enumName(v, kMisHeuristicNames); }
inline const char* name(LightSelection v) { return enumName(v, kLightSelectionNames); }
inline const char* name(Survival v) { return enumName(v, kSurvivalNames); }
inline const char* name(EnvSampling v) { return enumName(v, kEnvSamplingNames); }
inline const char* name(SamplerType v) { return enumName(v, kSamplerNames); }
inline const char* name(LightSampling v) { return enumName(v, kLightSamplingNames); }
inline const char* name(TreeImportance v) { return enumName(v, kTreeImportanceNames); }
inline const char* name(Estimator v) { return enumName(v, kEstimatorNames); }
inline const char* name(Guiding v) { return enumName(v, kGuidingNames); }
inline const char* name(GuideMix v) { return enumName(v, kGuideMixNames); }

/// Sets the fields of bundle `e` (and s.estimator); the others are left as they are.
/// (setField("estimator", ...) sets the label alone, so fields read back in any order restore
/// a RenderSettings exactly.)
void applyEstimator(RenderSettings& s, Estimator e);
inline bool isBiased(Survival s) { return s == Survival::MaxDepth || s == Survival::Threshold; }
/// Learns from the render in iterations (learning/rrs_cache.h).
inline bool isLearned(Survival s) { return s == Survival::Adrrs || s == Survival::Ears; }
/// A render that learns in iterations: a learned survival, or guiding.
struct RenderSettings;
bool learnsInIterations(const RenderSettings& s);

/// One settings field as text: its key (the command-line flag without "--", the scene file's
/// "render" key and the EXR attribute name), its value, and whether it changes the estimate.
struct SettingField {
  std::string key;
  std::string value;
};
/// Every field in a fixed order, for metadata and display.
std::vector<SettingField> describe(const RenderSettings& s);

/// Sets the field `key` from text. Returns an empty string on success, else the problem
/// (unknown key, or a value that is not allowed), phrased for the user.
std::string setField(RenderSettings& s, std::string_view key, std::string_view value);

/// Checks ranges; returns the problem or an empty string.
std::string validate(const RenderSettings& s);

}  // namespace paprsek
