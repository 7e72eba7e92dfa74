#include "viewer/display/display.h"

#include <glad/gl.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "viewer/ui/colormap.h"

namespace paprsek::viewer {

extern const char* const kDisplayVertexShader;
extern const char* const kDisplayFragmentShader;

namespace {

unsigned compile(GLenum type, const char* source, const char* name) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    throw std::runtime_error(std::string("shaders/") + name + " does not compile: " + log);
  }
  return s;
}

// Rows of a bottom-up RGB read-back, reversed to top row first.
std::vector<unsigned char> flipRows(std::vector<unsigned char> px, int w, int h) {
  const size_t row = size_t(w) * 3;
  for (int y = 0; y < h / 2; ++y)
    std::swap_ranges(px.begin() + y * row, px.begin() + (y + 1) * row,
                     px.begin() + (h - 1 - y) * row);
  return px;
}

}  // namespace

Display::Display() {
  const GLuint vs = compile(GL_VERTEX_SHADER, kDisplayVertexShader, "display.vert");
  const GLuint fs = compile(GL_FRAGMENT_SHADER, kDisplayFragmentShader, "display.frag");
  program_ = glCreateProgram();
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetProgramInfoLog(program_, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("the display shaders do not link: ") + log);
  }
  uEncoding_ = glGetUniformLocation(program_, "uEncoding");
  uExposure_ = glGetUniformLocation(program_, "uExposure");
  uFilmic_ = glGetUniformLocation(program_, "uFilmic");
  uLogRange_ = glGetUniformLocation(program_, "uLogRange");
  glUseProgram(program_);
  glUniform1i(glGetUniformLocation(program_, "uImage"), 0);
  const auto table = falseColourTable();
  glUniform3fv(glGetUniformLocation(program_, "uColormap"), GLsizei(table.size()), &table[0].x);
  glUseProgram(0);

  glGenVertexArrays(1, &vao_);
  glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);  // read 1:1 by the shader
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, 0);
  glGenFramebuffers(1, &cacheFbo_);
  glGenTextures(1, &cacheTexture_);
  glBindTexture(GL_TEXTURE_2D, cacheTexture_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, 0);
}

Display::~Display() {
  glDeleteFramebuffers(1, &cacheFbo_);
  glDeleteTextures(1, &cacheTexture_);
  glDeleteTextures(1, &texture_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(program_);
}

void Display::upload(const ViewImage& img) {
  if (img.pixels.size() != size_t(img.width) * img.height || img.pixels.empty()) return;
  const bool resized = img.width != width_ || img.height != height_;
  glBindTexture(GL_TEXTURE_2D, texture_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  if (resized)
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, img.width, img.height, 0, GL_RGB, GL_FLOAT,
                 img.pixels.data());
  else
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, img.width, img.height, GL_RGB, GL_FLOAT,
                    img.pixels.data());
  glBindTexture(GL_TEXTURE_2D, 0);
  width_ = img.width;
  height_ = img.height;
  encoding_ = img.encoding;
  cacheValid_ = false;
}

// The display shader, run once per cache pixel into the offscreen buffer. A cache smaller than
// the image samples the float image bilinearly (tone mapping after the filter: the average of
// radiance, not of display values).
void Display::updateCache(const DisplayParams& p, int cw, int ch) {
  if (cacheValid_ && p == cacheParams_ && cw == cacheWidth_ && ch == cacheHeight_) return;
  GLint previous = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &previous);
  if (cw != cacheWidth_ || ch != cacheHeight_) {
    glBindTexture(GL_TEXTURE_2D, cacheTexture_);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, cw, ch, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glBindTexture(GL_TEXTURE_2D, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, cacheFbo_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, cacheTexture_, 0);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("the display's offscreen buffer is incomplete");
    cacheWidth_ = cw;
    cacheHeight_ = ch;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, cacheFbo_);
  glViewport(0, 0, cw, ch);
  const bool shrink = cw < width_ || ch < height_;
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, shrink ? GL_LINEAR : GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, shrink ? GL_LINEAR : GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, 0);
  glDisable(GL_BLEND);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_DEPTH_TEST);
  glUseProgram(program_);
  glUniform1i(uEncoding_, encodingIndex(encoding_));
  glUniform1f(uExposure_, p.exposure);
  glUniform1i(uFilmic_, p.filmic ? 1 : 0);
  glUniform2f(uLogRange_, std::log10(p.logLo), std::log10(p.logHi));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glUseProgram(0);
  glBindFramebuffer(GL_FRAMEBUFFER, GLuint(previous));
  cacheValid_ = true;
  cacheParams_ = p;
}

void Display::draw(int x, int y, int w, int h, const DisplayParams& p) {
  if (!hasImage() || w <= 0 || h <= 0) return;
  // Shrunk: the cache is the drawn size, copied 1:1. Enlarged: the image's size, and pixels
  // stay pixels.
  const int cw = std::min(w, width_), ch = std::min(h, height_);
  updateCache(p, cw, ch);
  GLint target = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &target);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, cacheFbo_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(target));
  glBlitFramebuffer(0, 0, cw, ch, x, y, x + w, y + h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, GLuint(target));
}

std::vector<unsigned char> Display::renderRgb8(const DisplayParams& p) {
  if (!hasImage()) return {};
  updateCache(p, width_, height_);
  GLint previous = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &previous);
  glBindFramebuffer(GL_FRAMEBUFFER, cacheFbo_);
  std::vector<unsigned char> px = readFramebuffer(width_, height_);
  glBindFramebuffer(GL_FRAMEBUFFER, GLuint(previous));
  return px;
}

std::vector<unsigned char> Display::readFramebuffer(int w, int h) {
  std::vector<unsigned char> px(size_t(w) * h * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, px.data());
  return flipRows(std::move(px), w, h);
}

}  // namespace paprsek::viewer
