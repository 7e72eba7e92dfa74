// The key table: the keys are bound, no chord is bound twice, labels round-trip.
#include <gtest/gtest.h>

#include "viewer/input/keymap.h"

namespace paprsek::viewer {
namespace {

TEST(Keymap, TheDocumentedKeysAreBound) {
  EXPECT_EQ(actionFor({'E', false, false}), Action::ExposureUp);
  EXPECT_EQ(actionFor({'E', true, false}), Action::ExposureDown);
  EXPECT_EQ(actionFor({' ', false, false}), Action::TogglePause);
  EXPECT_EQ(actionFor({'1', false, false}), Action::DirectMis);
  EXPECT_EQ(actionFor({'2', false, false}), Action::DirectBsdf);
  EXPECT_EQ(actionFor({'3', false, false}), Action::DirectLight);
  EXPECT_EQ(actionFor({'H', false, false}), Action::ToggleHelp);
  EXPECT_EQ(actionFor({'S', false, false}), Action::Snapshot);
  EXPECT_EQ(actionFor({'R', false, false}), Action::ResetCamera);
  EXPECT_EQ(actionFor({'F', false, false}), Action::FrameScene);
  EXPECT_EQ(actionFor({'B', false, false}), Action::ToggleAb);
  EXPECT_EQ(actionFor({'B', true, false}), Action::SwapAb);
  EXPECT_FALSE(actionFor({'S', false, true})) << "Ctrl+S is not bound";
}

TEST(Keymap, NoChordIsBoundTwice) {
  const auto b = keyBindings();
  for (size_t i = 0; i < b.size(); ++i)
    for (size_t j = i + 1; j < b.size(); ++j)
      EXPECT_FALSE(b[i].chord == b[j].chord) << chordLabel(b[i].chord);
}

TEST(Keymap, LabelsRoundTrip) {
  for (const KeyBinding& b : keyBindings()) {
    const auto parsed = parseChord(chordLabel(b.chord));
    ASSERT_TRUE(parsed) << chordLabel(b.chord);
    EXPECT_EQ(*parsed, b.chord) << chordLabel(b.chord);
  }
  EXPECT_EQ(parseChord("shift+e"), (KeyChord{'E', true, false}));
  EXPECT_EQ(parseChord("space"), (KeyChord{' ', false, false}));
  EXPECT_EQ(parseChord("ESC"), (KeyChord{kKeyEscape, false, false}));
  EXPECT_FALSE(parseChord("alt+e"));
  EXPECT_FALSE(parseChord("ee"));
  EXPECT_FALSE(parseChord(""));
}

}  // namespace
}  // namespace paprsek::viewer
