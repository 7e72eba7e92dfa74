// The viewer's window: GLFW with an OpenGL 3.3 core context, the GL loader (glad) and Dear
// ImGui's GLFW + OpenGL 3 backends. Input arrives as queued events that the app reads once per
// loop, each marked with whether ImGui wanted it (typing in a field, clicking a panel).
// Only the UI thread calls into a Window, except wake().
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "core/math.h"
#include "viewer/input/keymap.h"

struct GLFWwindow;

namespace paprsek::viewer {

/// There is no display to open a window on (or no OpenGL 3.3): the message says why.
class NoDisplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct InputEvent {
  enum class Type { Key, MouseDown, MouseUp, MouseMove, Scroll, Drop, Refresh };
  Type type = Type::Refresh;
  KeyChord chord;                  ///< Key
  int button = 0;                  ///< MouseDown / MouseUp: 0 left, 1 right, 2 middle
  vec2 position{0.f};              ///< cursor, window coordinates (y down)
  float scroll = 0.f;              ///< Scroll: wheel steps, positive away from the user
  std::vector<std::string> paths;  ///< Drop
  bool captured = false;           ///< ImGui wanted this event
};

class Window {
 public:
  /// Throws NoDisplayError.
  Window(const std::string& title, int width, int height);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  bool shouldClose() const;
  void setTitle(const std::string& title);
  /// Blocks until an event arrives or `timeoutSeconds` passed (< 0: no timeout; 0: poll).
  void waitEvents(double timeoutSeconds);
  /// Wakes waitEvents() from any thread (a no-op when no window is open).
  static void wake();
  std::vector<InputEvent> takeEvents();

  glm::ivec2 size() const;             ///< window coordinates
  glm::ivec2 framebufferSize() const;  ///< pixels
  vec2 cursor() const;

  void beginFrame();  ///< starts an ImGui frame
  void endFrame();    ///< renders ImGui into the back buffer (no swap)
  void swap();
  std::string glRenderer() const;

 private:
  friend struct WindowCallbacks;
  GLFWwindow* window_ = nullptr;
  std::vector<InputEvent> events_;
};

}  // namespace paprsek::viewer
