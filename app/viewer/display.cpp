#include "viewer/display.h"

#include <glad/gl.h>

#include <stdexcept>
#include <string>

#include "viewer/colormap.h"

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
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);  // pixels stay pixels
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, 0);
}

Display::~Display() {
  glDeleteTextures(1, &texture_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(program_);
}

void Display::upload(const ViewImage& img) {
  if (img.pixels.size() != size_t(img.width) * img.height || img.pixels.empty()) return;
  glBindTexture(GL_TEXTURE_2D, texture_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  if (img.width != width_ || img.height != height_)
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, img.width, img.height, 0, GL_RGB, GL_FLOAT,
                 img.pixels.data());
  else
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, img.width, img.height, GL_RGB, GL_FLOAT,
                    img.pixels.data());
  glBindTexture(GL_TEXTURE_2D, 0);
  width_ = img.width;
  height_ = img.height;
  encoding_ = img.encoding;
}

void Display::draw(int x, int y, int w, int h, const DisplayParams& p) const {
  if (!hasImage()) return;
  glViewport(x, y, w, h);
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
}

std::vector<unsigned char> Display::renderRgb8(const DisplayParams& p) const {
  if (!hasImage()) return {};
  GLint previous = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &previous);
  GLuint fbo = 0, colour = 0;
  glGenFramebuffers(1, &fbo);
  glGenTextures(1, &colour);
  glBindTexture(GL_TEXTURE_2D, colour);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width_, height_, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour, 0);
  std::vector<unsigned char> px;
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE) {
    draw(0, 0, width_, height_, p);
    px = readFramebuffer(width_, height_);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, GLuint(previous));
  glDeleteFramebuffers(1, &fbo);
  glDeleteTextures(1, &colour);
  return px;
}

std::vector<unsigned char> Display::readFramebuffer(int w, int h) {
  std::vector<unsigned char> px(size_t(w) * h * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, px.data());
  return flipRows(std::move(px), w, h);
}

}  // namespace paprsek::viewer
