// The presets' reference cache without a display: its folder, the reference's settings and the
// file name that says what the image depends on (viewer/reference_cache.h).
#include "viewer/presets/reference_cache.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace paprsek::viewer {
namespace {

namespace fs = std::filesystem;

TEST(ReferenceCache, FolderFromPaprsekCacheThenXdgThenHome) {
  EXPECT_EQ(referenceCacheFolder("/c/p", "/x", "/h"), "/c/p");
  EXPECT_EQ(referenceCacheFolder("", "/x", "/h"), "/x/paprsek");
  EXPECT_EQ(referenceCacheFolder(nullptr, "/x", "/h"), "/x/paprsek");
  EXPECT_EQ(referenceCacheFolder(nullptr, "", "/h"), "/h/.cache/paprsek");
  EXPECT_EQ(referenceCacheFolder(nullptr, nullptr, nullptr), "");
}

TEST(ReferenceCache, PrepareCreatesTheFolderOrNamesTheProblem) {
  const fs::path root = fs::path(PAPRSEK_TEST_OUTPUT) / "reference-cache";
  fs::remove_all(root);
  fs::create_directories(root);
  EXPECT_EQ(prepareCacheFolder((root / "a" / "b").string()), "");
  EXPECT_TRUE(fs::is_directory(root / "a" / "b"));
  { std::ofstream(root / "file") << "x"; }
  const std::string err = prepareCacheFolder((root / "file" / "c").string());
  EXPECT_NE(err.find("reference cache " + (root / "file" / "c").string() + ": cannot create"),
            std::string::npos)
      << err;
  EXPECT_NE(prepareCacheFolder(""), "");
}

TEST(ReferenceCache, SppFromTheEnvironment) {
  std::string problem;
  EXPECT_EQ(presetReferenceSpp(nullptr, &problem), kPresetReferenceSpp);
  EXPECT_EQ(presetReferenceSpp("16", &problem), 16);
  EXPECT_EQ(presetReferenceSpp("0", &problem), 0);
  EXPECT_EQ(problem, "");
  EXPECT_EQ(presetReferenceSpp("many", &problem), kPresetReferenceSpp);
  EXPECT_NE(problem.find("PAPRSEK_PRESET_REF_SPP: 'many'"), std::string::npos) << problem;
}

TEST(ReferenceCache, ReferenceSettingsAreUnbiasedAndIndependentOfTheSides) {
  RenderSettings defaults;
  defaults.survival = Survival::MaxDepth;  // a biased scene default is not used
  defaults.direct = DirectTechnique::Bsdf;
  const Preset& sec1 = *findPreset("sec1-survival");  // A: a fixed depth of 2
  const RenderSettings s = presetReferenceSettings(sec1, defaults, 32, 24, 64);
  EXPECT_EQ(s.survival, Survival::RrAlbedo);
  EXPECT_EQ(s.maxDepth, defaults.maxDepth);
  EXPECT_EQ(s.sampler, SamplerType::Sobol);
  // The light tree by the BSDF's lobe, whatever the scene's default: the same image, less noise.
  EXPECT_EQ(s.lights, LightSelection::Tree);
  EXPECT_EQ(s.treeImportance, TreeImportance::Bsdf);
  EXPECT_EQ(s.seed, kPresetReferenceSeed);
  EXPECT_EQ(s.spp, 64);
  EXPECT_EQ(s.width, 32);
  EXPECT_EQ(s.height, 24);
  EXPECT_EQ(s.timeLimit, 0.0);
  // Both sides of figure 2 are direct light only: so is its reference.
  EXPECT_EQ(presetReferenceSettings(*findPreset("fig2-bsdf-light"), {}, 32, 24, 64).maxDepth, 1);
}

TEST(ReferenceCache, TheHashFollowsWhatDeterminesTheImage) {
  const CameraDesc cam;
  const RenderSettings defaults;
  auto key = [&](const char* preset, const std::string& bytes, const CameraDesc& c, int w) {
    const RenderSettings s = presetReferenceSettings(*findPreset(preset), defaults, w, 24, 64);
    return referenceHash(bytes, 7, c, s);
  };
  const uint64_t h = key("samplers-sobol", "{scene}", cam, 32);
  // Every preset of the scene shares it, whatever its techniques (and the reference's spp).
  EXPECT_EQ(key("fig4-layers", "{scene}", cam, 32), h);
  EXPECT_EQ(key("sec1-survival", "{scene}", cam, 32), h);
  EXPECT_EQ(
      referenceHash("{scene}", 7, cam,
                    presetReferenceSettings(*findPreset("samplers-sobol"), defaults, 32, 24, 4096)),
      h);
  EXPECT_NE(key("samplers-sobol", "{scene }", cam, 32), h);  // the scene file's bytes
  EXPECT_NE(key("samplers-sobol", "{scene}", cam, 33), h);   // the resolution
  CameraDesc moved = cam;
  moved.eye.x += 0.01f;
  EXPECT_NE(key("samplers-sobol", "{scene}", moved, 32), h);  // the camera
  EXPECT_NE(key("fig2-bsdf-light", "{scene}", cam, 32), h);   // direct light only
  EXPECT_NE(
      referenceHash("{scene}", 8, cam,
                    presetReferenceSettings(*findPreset("samplers-sobol"), defaults, 32, 24, 64)),
      h);  // the scene's fingerprint
}

TEST(ReferenceCache, FileNameHasTheSceneResolutionAndHash) {
  EXPECT_EQ(referenceFileName("veach-mis", 768, 512, 0x0123456789abcdefull),
            "veach-mis-768x512-0123456789abcdef.exr");
  EXPECT_EQ(referenceFileName("a b/c", 1, 2, 0), "a_b_c-1x2-0000000000000000.exr");
}

}  // namespace
}  // namespace paprsek::viewer
