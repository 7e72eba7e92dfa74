#include "viewer/input/keymap.h"

#include <array>
#include <cctype>

namespace paprsek::viewer {
namespace {

constexpr KeyChord key(Key k) { return {k, false, false}; }
constexpr KeyChord shift(Key k) { return {k, true, false}; }
constexpr KeyChord ctrl(Key k) { return {k, false, true}; }

constexpr std::array kBindings = {
    KeyBinding{key('E'), Action::ExposureUp, "exposure +0.5 stop"},
    KeyBinding{shift('E'), Action::ExposureDown, "exposure -0.5 stop"},
    KeyBinding{key('0'), Action::ResetExposure, "exposure 0"},
    KeyBinding{key(' '), Action::TogglePause, "pause / resume rendering"},
    KeyBinding{key('1'), Action::DirectMis, "direct light: MIS"},
    KeyBinding{key('2'), Action::DirectBsdf, "direct light: BSDF sampling only"},
    KeyBinding{key('3'), Action::DirectLight, "direct light: light sampling only"},
    KeyBinding{key('B'), Action::ToggleAb, "A/B split at equal time on / off"},
    KeyBinding{shift('B'), Action::SwapAb, "A/B: swap the settings of A and B"},
    KeyBinding{key('V'), Action::NextView, "next view"},
    KeyBinding{shift('V'), Action::PreviousView, "previous view"},
    KeyBinding{key('T'), Action::ToggleFilmic, "filmic tone curve on / off"},
    KeyBinding{key('R'), Action::ResetCamera, "reset the camera"},
    KeyBinding{key('F'), Action::FrameScene, "frame the scene"},
    KeyBinding{key('S'), Action::Snapshot, "snapshot: EXR + PNG into the snapshots folder"},
    KeyBinding{key('I'), Action::ToggleInspector, "pixel inspector on / off"},
    KeyBinding{key(kKeyTab), Action::TogglePanel, "side panel on / off"},
    KeyBinding{key('H'), Action::ToggleHelp, "this help"},
    KeyBinding{key(kKeyF1), Action::ToggleHelp, "this help"},
    KeyBinding{key(kKeyEscape), Action::CloseOverlay, "close the help"},
    KeyBinding{key('Q'), Action::Quit, "quit"},
    KeyBinding{ctrl('Q'), Action::Quit, "quit"},
};

constexpr std::array kMouse = {
    MouseBinding{"left drag", "orbit around the target"},
    MouseBinding{"left drag on the divider", "A/B: move the split"},
    MouseBinding{"middle / right drag", "pan"},
    MouseBinding{"wheel", "dolly towards / away from the target"},
    MouseBinding{"hover", "pixel inspector (value, standard error, spp)"},
    MouseBinding{"drop a file", ".json, .gltf, .glb open the scene, .exr loads a reference"},
};

struct Named {
  Key key;
  const char* name;
};
constexpr std::array kNames = {Named{' ', "Space"}, Named{kKeyEscape, "Esc"},
                               Named{kKeyEscape, "Escape"}, Named{kKeyF1, "F1"},
                               Named{kKeyTab, "Tab"}};

bool equalsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

}  // namespace

std::span<const KeyBinding> keyBindings() { return kBindings; }
std::span<const MouseBinding> mouseBindings() { return kMouse; }

std::optional<Action> actionFor(const KeyChord& chord) {
  for (const KeyBinding& b : kBindings)
    if (b.chord == chord) return b.action;
  return std::nullopt;
}

std::string chordLabel(const KeyChord& c) {
  std::string out;
  if (c.ctrl) out += "Ctrl+";
  if (c.shift) out += "Shift+";
  for (const Named& n : kNames)
    if (n.key == c.key) return out + n.name;
  return out + char(c.key);
}

std::optional<KeyChord> parseChord(std::string_view text) {
  KeyChord c;
  for (;;) {
    const size_t plus = text.find('+');
    if (plus == std::string_view::npos || plus + 1 == text.size()) break;
    const std::string_view mod = text.substr(0, plus);
    if (equalsNoCase(mod, "shift"))
      c.shift = true;
    else if (equalsNoCase(mod, "ctrl"))
      c.ctrl = true;
    else
      return std::nullopt;
    text.remove_prefix(plus + 1);
  }
  for (const Named& n : kNames)
    if (equalsNoCase(text, n.name)) {
      c.key = n.key;
      return c;
    }
  if (text.size() != 1 || !std::isprint(static_cast<unsigned char>(text[0]))) return std::nullopt;
  c.key = std::toupper(static_cast<unsigned char>(text[0]));
  return c;
}

}  // namespace paprsek::viewer
