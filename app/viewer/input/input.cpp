#include "viewer/input/input.h"

#include <cctype>
#include <filesystem>

namespace paprsek::viewer {

void Input::handle(const std::vector<InputEvent>& events, const InputContext& c) {
  const auto imageRect = [&] { return c.screen.imageRect(c.imageSize.x, c.imageSize.y); };
  for (const InputEvent& e : events) {
    c.feedback.redraw(3);  // ImGui settles hover and focus over a few frames
    switch (e.type) {
      case InputEvent::Type::Key:
        if (!e.captured) c.actions.press(e.chord);
        break;
      case InputEvent::Type::MouseDown: {
        const Rect r = imageRect();
        const bool over = e.position.x >= r.x && e.position.x < r.x + r.w && e.position.y >= r.y &&
                          e.position.y < r.y + r.h;
        if (!e.captured && over && dragButton_ < 0) {
          dragButton_ = e.button;
          lastCursor_ = e.position;
          // A left press on the A/B divider drags the divider, not the camera.
          draggingDivider_ = e.button == 0 && c.ab.onDivider(e.position.x, r);
        }
        break;
      }
      case InputEvent::Type::MouseUp:
        if (e.button == dragButton_) {
          dragButton_ = -1;
          draggingDivider_ = false;
        }
        break;
      case InputEvent::Type::MouseMove:
        if (dragButton_ >= 0 && draggingDivider_) {
          const Rect r = imageRect();
          c.actions.abSplit(dividerFraction(e.position.x, r.x, r.w));
        } else if (dragButton_ >= 0) {
          const vec2 d = e.position - lastCursor_;
          lastCursor_ = e.position;
          if (dragButton_ == 0)
            c.actions.orbit(d.x, d.y);
          else
            c.actions.pan(d.x, d.y);
        }
        break;
      case InputEvent::Type::Scroll:
        if (!e.captured) c.actions.dolly(e.scroll);
        break;
      case InputEvent::Type::Drop:
        drop(e.paths, c);
        break;
      case InputEvent::Type::Refresh:
        break;
    }
  }
}

void Input::drop(const std::vector<std::string>& paths, const InputContext& c) {
  for (const std::string& p : paths) {
    std::string ext = std::filesystem::path(p).extension().string();
    for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    if (ext == ".exr")
      c.actions.loadReference(p);
    else if (ext == ".json" || ext == ".gltf" || ext == ".glb")
      c.actions.open(p);
    else
      c.feedback.status(p + ": drop a scene (.json, .gltf, .glb) or a reference (.exr)", true);
  }
}

}  // namespace paprsek::viewer
