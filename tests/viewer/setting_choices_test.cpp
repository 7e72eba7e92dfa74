// The settings panel is generated from describe(): every field with named values must have a
// choice list (so it gets a combo box), and every listed name must be accepted by setField.
#include <gtest/gtest.h>

#include "viewer/ui/setting_choices.h"

namespace paprsek::viewer {
namespace {

TEST(SettingChoices, EveryNamedFieldHasItsChoices) {
  RenderSettings s;
  for (const SettingField& f : describe(s)) {
    RenderSettings probe;
    const bool named =
        setField(probe, f.key, "no-such-value").find("is not one of") != std::string::npos;
    const auto choices = settingChoices(f.key);
    EXPECT_EQ(named, !choices.empty()) << f.key;
    for (const char* c : choices) EXPECT_EQ(setField(probe, f.key, c), "") << f.key << " " << c;
    bool currentListed = choices.empty();
    for (const char* c : choices) currentListed = currentListed || f.value == c;
    EXPECT_TRUE(currentListed) << f.key;
  }
}

TEST(SettingChoices, ParametersMatterOnlyForTheirStrategy) {
  RenderSettings s;
  s.survival = Survival::RrAlbedo;
  EXPECT_FALSE(settingMatters(s, "threshold"));
  EXPECT_TRUE(settingMatters(s, "rr-start"));
  s.survival = Survival::Threshold;
  EXPECT_TRUE(settingMatters(s, "threshold"));
  EXPECT_FALSE(settingMatters(s, "sampler-spp"));
  s.sampler = SamplerType::ZSobol;
  EXPECT_TRUE(settingMatters(s, "sampler-spp"));
  EXPECT_FALSE(settingMatters(s, "rr-start"));
  s.direct = DirectTechnique::Bsdf;
  EXPECT_FALSE(settingMatters(s, "heuristic"));
  EXPECT_TRUE(settingMatters(s, "max-depth"));
}

TEST(SettingChoices, DisplayValuesAreShortAndExact) {
  RenderSettings s;
  s.threshold = 0.01f;
  s.timeLimit = 2.5;
  for (const SettingField& f : describe(s)) {
    const std::string shown = settingDisplayValue(s, f);
    RenderSettings probe = s;
    EXPECT_EQ(setField(probe, f.key, shown), "") << f.key;
    EXPECT_TRUE(probe == s) << f.key << ": '" << shown << "' sets another value";
    if (f.key == "threshold") {
      EXPECT_EQ(shown, "0.01");
    } else if (f.key == "time") {
      EXPECT_EQ(shown, "2.5");
    } else if (f.key == "seed") {
      EXPECT_EQ(shown, f.value);
    }
  }
}

}  // namespace
}  // namespace paprsek::viewer
