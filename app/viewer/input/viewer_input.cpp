// The viewer's input: window events and script commands take the same paths (orbit(), press()
// ...), so a scripted test exercises what a user does.
#include <filesystem>

#include "viewer/viewer_app.h"

namespace paprsek::viewer {

void ViewerApp::handleEvents() {
  for (const InputEvent& e : screen_->window().takeEvents()) {
    feedback_.redraw(3);  // ImGui settles hover and focus over a few frames
    switch (e.type) {
      case InputEvent::Type::Key:
        if (!e.captured) press(e.chord);
        break;
      case InputEvent::Type::MouseDown: {
        const Rect r = imageRect();
        const bool over = e.position.x >= r.x && e.position.x < r.x + r.w && e.position.y >= r.y &&
                          e.position.y < r.y + r.h;
        if (!e.captured && over && dragButton_ < 0) {
          dragButton_ = e.button;
          lastCursor_ = e.position;
          // A left press on the A/B divider drags the divider, not the camera.
          draggingDivider_ = e.button == 0 && ab_.onDivider(e.position.x, r);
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
          abSplit(dividerFraction(e.position.x, r.x, r.w));
        } else if (dragButton_ >= 0) {
          const vec2 d = e.position - lastCursor_;
          lastCursor_ = e.position;
          if (dragButton_ == 0)
            orbit(d.x, d.y);
          else
            pan(d.x, d.y);
        }
        break;
      case InputEvent::Type::Scroll:
        if (!e.captured) dolly(e.scroll);
        break;
      case InputEvent::Type::Drop:
        drop(e.paths);
        break;
      case InputEvent::Type::Refresh:
        break;
    }
  }
}

void ViewerApp::orbit(float dx, float dy) {
  orbit_.orbit(dx, dy);
  restart_.setCamera(orbit_.desc());
  feedback_.redraw(1);
}

void ViewerApp::pan(float dx, float dy) {
  const Rect r = imageRect();
  orbit_.pan(dx, dy, r.h > 0 ? r.h : float(restart_.camera().height));
  restart_.setCamera(orbit_.desc());
  feedback_.redraw(1);
}

void ViewerApp::dolly(float steps) {
  orbit_.dolly(steps);
  restart_.setCamera(orbit_.desc());
  feedback_.redraw(1);
}

void ViewerApp::press(const KeyChord& chord) {
  if (const auto a = actionFor(chord)) apply(*a);
  feedback_.redraw(2);
}

void ViewerApp::apply(Action a) {
  RenderSettings s = restart_.settings();
  switch (a) {
    case Action::ExposureUp:
      screen_->params().exposure += 0.5f;
      break;
    case Action::ExposureDown:
      screen_->params().exposure -= 0.5f;
      break;
    case Action::ResetExposure:
      screen_->params().exposure = 0.f;
      break;
    case Action::TogglePause:
      userPaused_ = !userPaused_;
      pausedByTarget_ = false;
      applyPause();
      break;
    case Action::DirectMis:
      s.direct = DirectTechnique::Mis;
      break;
    case Action::DirectBsdf:
      s.direct = DirectTechnique::Bsdf;
      break;
    case Action::DirectLight:
      s.direct = DirectTechnique::Light;
      break;
    case Action::ToggleAb:
      ab(!ab_.on());
      break;
    case Action::SwapAb:
      swapAb();
      return;  // swapAb changes both sides' settings itself
    case Action::NextView:
      changeView(cycleView(view_, 1, !reference_.empty()));
      break;
    case Action::PreviousView:
      changeView(cycleView(view_, -1, !reference_.empty()));
      break;
    case Action::ToggleFilmic:
      screen_->params().filmic = !screen_->params().filmic;
      break;
    case Action::ResetCamera:
      orbit_.reset();
      restart_.setCamera(orbit_.desc());
      break;
    case Action::FrameScene:
      if (scene_.scene) orbit_.frame(scene_.scene->boundsMin(), scene_.scene->boundsMax());
      restart_.setCamera(orbit_.desc());
      break;
    case Action::Snapshot:
      snapshot();
      break;
    case Action::ToggleHelp:
      showHelp_ = !showHelp_;
      break;
    case Action::ToggleInspector:
      showInspector_ = !showInspector_;
      break;
    case Action::TogglePanel:
      screen_->togglePanel();
      break;
    case Action::CloseOverlay:
      showHelp_ = false;
      break;
    case Action::Quit:
      quit(0);
      break;
  }
  if (!(s == restart_.settings())) changeSettings(s);
}

void ViewerApp::drop(const std::vector<std::string>& paths) {
  for (const std::string& p : paths) {
    std::string ext = std::filesystem::path(p).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".exr")
      loadReference(p);
    else if (ext == ".json" || ext == ".gltf" || ext == ".glb")
      open(p);
    else
      setStatus(p + ": drop a scene (.json, .gltf, .glb) or a reference (.exr)", true);
  }
}

}  // namespace paprsek::viewer
