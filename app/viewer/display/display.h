// The display: the current view image as a floating-point texture, turned into display colours
// by the display shader (shaders/display.frag) at the image's own resolution into an 8-bit
// offscreen buffer, which each frame then scales into its rectangle of the window. The shader
// runs only when the image or the display parameters change (software OpenGL pays per
// fragment), and the PNG of a snapshot is that same buffer: exactly what the screen shows,
// without the panels. Uploads happen only when the app hands over a new image. Needs a current
// GL context.
#pragma once

#include <vector>

#include "viewer/ui/views.h"

namespace paprsek::viewer {

struct DisplayParams {
  float exposure = 0.f;  ///< stops
  bool filmic = false;
  float logLo = 1e-3f, logHi = 1.f;  ///< false-colour range
  bool operator==(const DisplayParams&) const = default;
};

class Display {
 public:
  Display();  ///< compiles the shaders; throws std::runtime_error with the GLSL log
  ~Display();
  Display(const Display&) = delete;
  Display& operator=(const Display&) = delete;

  void upload(const ViewImage& image);
  bool hasImage() const { return width_ > 0; }
  int width() const { return width_; }
  int height() const { return height_; }
  Encoding encoding() const { return encoding_; }

  /// Draws into the framebuffer rectangle (x, y, w, h), origin bottom-left (GL convention).
  void draw(int x, int y, int w, int h, const DisplayParams& p);
  /// The image as displayed, 8-bit sRGB RGB at the image's size, top row first.
  std::vector<unsigned char> renderRgb8(const DisplayParams& p);
  /// The current framebuffer (w x h pixels), 8-bit RGB, top row first.
  static std::vector<unsigned char> readFramebuffer(int w, int h);

 private:
  /// Runs the display shader into the cache at cw x ch pixels (the image's size, or the size
  /// it is drawn at when that is smaller: a 2048 x 2048 film shown in 700 x 700 pixels costs
  /// the software rasteriser 700 x 700 shader runs per new image, not 4 million).
  void updateCache(const DisplayParams& p, int cw, int ch);

  unsigned program_ = 0, vao_ = 0, texture_ = 0;
  unsigned cacheFbo_ = 0, cacheTexture_ = 0;  ///< the shader's output
  int cacheWidth_ = 0, cacheHeight_ = 0;
  bool cacheValid_ = false;
  DisplayParams cacheParams_;
  int width_ = 0, height_ = 0;
  Encoding encoding_ = Encoding::Radiance;
  int uEncoding_ = -1, uExposure_ = -1, uFilmic_ = -1, uLogRange_ = -1;
};

}  // namespace paprsek::viewer
