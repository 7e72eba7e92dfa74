// The viewer's keys, as one table: the window translates its key events into Keys, the table
// maps a key (with Shift / Ctrl) to an Action, and the help overlay (H) and docs/viewer.md list the
// same table, so a binding can never be undocumented. The bindings follow tev where tev has
// one (E / Shift+E exposure). GL-free.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace paprsek::viewer {

/// A key: printable keys are their upper-case ASCII character ('A', '1', ' '); the few others
/// have codes above 255.
using Key = int;
inline constexpr Key kKeyEscape = 256, kKeyF1 = 257, kKeyTab = 258;

struct KeyChord {
  Key key = 0;
  bool shift = false;
  bool ctrl = false;
  bool operator==(const KeyChord&) const = default;
};

enum class Action {
  ExposureUp,
  ExposureDown,
  ResetExposure,
  TogglePause,
  DirectMis,
  DirectBsdf,
  DirectLight,
  ToggleAb,
  SwapAb,
  NextView,
  PreviousView,
  ToggleFilmic,
  ResetCamera,
  FrameScene,
  Snapshot,
  ToggleHelp,
  ToggleInspector,
  TogglePanel,
  CloseOverlay,
  Quit,
};

struct KeyBinding {
  KeyChord chord;
  Action action;
  const char* description;
};

/// Every binding, in the order the help overlay lists them.
std::span<const KeyBinding> keyBindings();
/// Mouse bindings for the help overlay: {gesture, what it does}.
struct MouseBinding {
  const char* gesture;
  const char* description;
};
std::span<const MouseBinding> mouseBindings();

std::optional<Action> actionFor(const KeyChord& chord);
/// "Shift+E", "Space", "Ctrl+Q", "1".
std::string chordLabel(const KeyChord& chord);
/// Parses a label as chordLabel() writes it (case-insensitive: "shift+e", "space", "esc").
std::optional<KeyChord> parseChord(std::string_view text);

}  // namespace paprsek::viewer
