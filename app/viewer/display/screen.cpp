#include "viewer/display/screen.h"

#include <glad/gl.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "io/png.h"

namespace paprsek::viewer {

Screen::Screen(const std::string& title, int width, int height, Feedback& feedback)
    : feedback_(feedback),
      window_(std::make_unique<Window>(title, width, height)),
      display_(std::make_unique<Display>()) {}

Rect Screen::imageRect(int width, int height) const {
  const glm::ivec2 ws = window_->size();
  const float areaW = float(ws.x) - (showPanel_ ? kPanelWidth : 0.f), areaH = float(ws.y);
  const int iw = display_->hasImage() ? display_->width() : width;
  const int ih = display_->hasImage() ? display_->height() : height;
  if (areaW <= 1 || areaH <= 1 || iw <= 0 || ih <= 0) return {};
  const float scale = std::min(areaW / float(iw), areaH / float(ih));
  Rect r;
  r.w = float(iw) * scale;
  r.h = float(ih) * scale;
  r.x = 0.5f * (areaW - r.w);
  r.y = 0.5f * (areaH - r.h);
  return r;
}

void Screen::beginFrame() {
  frameStart_ = nowSeconds();
  window_->beginFrame();
}

void Screen::endFrame(const Rect& r, double now) {
  const glm::ivec2 fb = window_->framebufferSize();
  const glm::ivec2 ws = window_->size();
  glViewport(0, 0, fb.x, fb.y);
  glClearColor(0.08f, 0.08f, 0.09f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT);
  const float sx = float(fb.x) / float(std::max(ws.x, 1)),
              sy = float(fb.y) / float(std::max(ws.y, 1));
  display_->draw(int(std::lround(r.x * sx)), int(std::lround(float(fb.y) - (r.y + r.h) * sy)),
                 int(std::lround(r.w * sx)), int(std::lround(r.h * sy)), params_);
  glViewport(0, 0, fb.x, fb.y);
  window_->endFrame();
  takeScreenshots();
  window_->swap();
  ++frames_;
  feedback_.pacer().drew(now);
  lastFrameMs_ = (nowSeconds() - frameStart_) * 1e3;
  frameMs_.push_back(lastFrameMs_);
}

std::string Screen::frameFields() const {
  std::vector<double> ms = frameMs_;
  std::sort(ms.begin(), ms.end());
  double mean = 0;
  for (double m : ms) mean += m;
  mean = ms.empty() ? 0 : mean / double(ms.size());
  const double p95 = ms.empty() ? 0 : ms[size_t(0.95 * double(ms.size() - 1))];
  return " frames=" + std::to_string(frames_) + " frame_ms_mean=" + fmt("%.2f", mean) +
         " frame_ms_median=" + fmt("%.2f", ms.empty() ? 0.0 : ms[ms.size() / 2]) +
         " frame_ms_p95=" + fmt("%.2f", p95) +
         " frame_ms_max=" + fmt("%.2f", ms.empty() ? 0.0 : ms.back());
}

void Screen::screenshot(const std::string& path) {
  screenshots_.push_back({path});
  feedback_.redraw(3);
}

void Screen::takeScreenshots() {
  std::vector<std::string> due;
  for (PendingScreenshot& s : screenshots_)
    if (--s.frames <= 0) due.push_back(s.path);
  if (due.empty()) {
    if (!screenshots_.empty()) feedback_.redraw(1);
    return;
  }
  std::erase_if(screenshots_, [](const PendingScreenshot& s) { return s.frames <= 0; });
  const glm::ivec2 fb = window_->framebufferSize();
  const std::vector<unsigned char> px = Display::readFramebuffer(fb.x, fb.y);
  for (const std::string& path : due) {
    try {
      const auto parent = std::filesystem::path(path).parent_path();
      if (!parent.empty()) std::filesystem::create_directories(parent);
      writePngRgb8(path, fb.x, fb.y, px);
      feedback_.log("screenshot path=" + path + " size=" + std::to_string(fb.x) + "x" +
                    std::to_string(fb.y));
    } catch (const std::exception& e) {
      feedback_.status(e.what(), true);
      feedback_.log("screenshot-error what=\"" + std::string(e.what()) + "\"");
    }
  }
}

}  // namespace paprsek::viewer
