#include "viewer/display/window.h"

// clang-format off
#include <glad/gl.h>  // before GLFW, which must not include a GL header itself
#include <GLFW/glfw3.h>
// clang-format on

#include <atomic>
#include <cstdlib>
#include <optional>
#include <utility>

#include "backends/imgui_impl_glfw.h"
#include "backends/imgui_impl_opengl3.h"
#include "imgui.h"

namespace paprsek::viewer {
namespace {

std::string g_lastError;
std::atomic<bool> g_open{false};

void onError(int, const char* description) { g_lastError = description ? description : "?"; }

std::optional<Key> translateKey(int key) {
  if ((key >= GLFW_KEY_A && key <= GLFW_KEY_Z) || (key >= GLFW_KEY_0 && key <= GLFW_KEY_9) ||
      key == GLFW_KEY_SPACE)
    return Key(key);  // GLFW's printable key codes are their upper-case ASCII characters
  switch (key) {
    case GLFW_KEY_ESCAPE:
      return kKeyEscape;
    case GLFW_KEY_F1:
      return kKeyF1;
    case GLFW_KEY_TAB:
      return kKeyTab;
    default:
      return std::nullopt;
  }
}

Window* self(GLFWwindow* w) { return static_cast<Window*>(glfwGetWindowUserPointer(w)); }

}  // namespace

// GLFW callbacks, installed before ImGui's (which then call these after their own bookkeeping).
struct WindowCallbacks {
  static void push(GLFWwindow* w, InputEvent e) { self(w)->events_.push_back(std::move(e)); }
  static vec2 cursorOf(GLFWwindow* w) {
    double x, y;
    glfwGetCursorPos(w, &x, &y);
    return vec2(float(x), float(y));
  }
  static void key(GLFWwindow* w, int key, int, int action, int mods) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
    const auto k = translateKey(key);
    if (!k) return;
    InputEvent e;
    e.type = InputEvent::Type::Key;
    e.chord = {*k, (mods & GLFW_MOD_SHIFT) != 0, (mods & GLFW_MOD_CONTROL) != 0};
    e.captured = ImGui::GetIO().WantCaptureKeyboard;
    push(w, std::move(e));
  }
  static void button(GLFWwindow* w, int button, int action, int) {
    InputEvent e;
    e.type = action == GLFW_PRESS ? InputEvent::Type::MouseDown : InputEvent::Type::MouseUp;
    e.button = button == GLFW_MOUSE_BUTTON_LEFT ? 0 : button == GLFW_MOUSE_BUTTON_RIGHT ? 1 : 2;
    e.position = cursorOf(w);
    e.captured = ImGui::GetIO().WantCaptureMouse;
    push(w, std::move(e));
  }
  static void cursor(GLFWwindow* w, double x, double y) {
    InputEvent e;
    e.type = InputEvent::Type::MouseMove;
    e.position = vec2(float(x), float(y));
    e.captured = ImGui::GetIO().WantCaptureMouse;
    push(w, std::move(e));
  }
  static void scroll(GLFWwindow* w, double, double dy) {
    InputEvent e;
    e.type = InputEvent::Type::Scroll;
    e.scroll = float(dy);
    e.position = cursorOf(w);
    e.captured = ImGui::GetIO().WantCaptureMouse;
    push(w, std::move(e));
  }
  static void drop(GLFWwindow* w, int count, const char** paths) {
    InputEvent e;
    e.type = InputEvent::Type::Drop;
    for (int i = 0; i < count; ++i) e.paths.emplace_back(paths[i]);
    push(w, std::move(e));
  }
  static void refresh(GLFWwindow* w) { push(w, InputEvent{}); }
  static void resized(GLFWwindow* w, int, int) { push(w, InputEvent{}); }
};

Window::Window(const std::string& title, int width, int height) {
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((!display || !*display) && (!wayland || !*wayland))
    throw NoDisplayError("no display (DISPLAY is not set)");
  glfwSetErrorCallback(onError);
  if (!glfwInit()) throw NoDisplayError("cannot open the display: " + g_lastError);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window_) {
    const std::string why = g_lastError;
    glfwTerminate();
    throw NoDisplayError("cannot create an OpenGL 3.3 core window: " + why);
  }
  glfwMakeContextCurrent(window_);
  if (!gladLoadGL(glfwGetProcAddress)) {
    glfwDestroyWindow(window_);
    glfwTerminate();
    throw NoDisplayError("cannot load the OpenGL 3.3 functions");
  }
  glfwSwapInterval(0);  // the app paces its frames itself
  glfwSetWindowUserPointer(window_, this);
  glfwSetKeyCallback(window_, WindowCallbacks::key);
  glfwSetMouseButtonCallback(window_, WindowCallbacks::button);
  glfwSetCursorPosCallback(window_, WindowCallbacks::cursor);
  glfwSetScrollCallback(window_, WindowCallbacks::scroll);
  glfwSetDropCallback(window_, WindowCallbacks::drop);
  glfwSetWindowRefreshCallback(window_, WindowCallbacks::refresh);
  glfwSetFramebufferSizeCallback(window_, WindowCallbacks::resized);

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini in the user's folder
  ImGui::StyleColorsDark();
  ImGui::GetStyle().WindowRounding = 0.f;
  ImGui_ImplGlfw_InitForOpenGL(window_, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  g_open = true;
}

Window::~Window() {
  g_open = false;
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window_);
  glfwTerminate();
}

bool Window::shouldClose() const { return glfwWindowShouldClose(window_); }
void Window::setTitle(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }

void Window::waitEvents(double timeout) {
  if (timeout < 0)
    glfwWaitEvents();
  else if (timeout == 0)
    glfwPollEvents();
  else
    glfwWaitEventsTimeout(timeout);
}

void Window::wake() {
  if (g_open) glfwPostEmptyEvent();
}

std::vector<InputEvent> Window::takeEvents() { return std::exchange(events_, {}); }

glm::ivec2 Window::size() const {
  int w, h;
  glfwGetWindowSize(window_, &w, &h);
  return {w, h};
}

glm::ivec2 Window::framebufferSize() const {
  int w, h;
  glfwGetFramebufferSize(window_, &w, &h);
  return {w, h};
}

vec2 Window::cursor() const { return WindowCallbacks::cursorOf(window_); }

void Window::beginFrame() {
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
}

void Window::endFrame() {
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

void Window::swap() { glfwSwapBuffers(window_); }

std::string Window::glRenderer() const {
  const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(r ? r : "?") + " (OpenGL " + (v ? v : "?") + ")";
}

}  // namespace paprsek::viewer
