#include "io/png.h"

#include <png.h>

#include <csetjmp>
#include <cmath>
#include <optional>

#include "io/atomic_file.h"
#include "io/io_error.h"

namespace paprsek {

float linearToSrgb(float v) {
  if (!(v > 0.f)) return 0.f;
  if (v >= 1.f) return 1.f;
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
}

namespace {

unsigned char srgb8(float v, float scale) {
  v *= scale;
  return static_cast<unsigned char>(std::lround(255.f * linearToSrgb(std::isfinite(v) ? v : 0.f)));
}

}  // namespace

std::vector<unsigned char> toSrgb8(const std::vector<vec3>& linear, float exposure) {
  const float scale = std::exp2(exposure);
  std::vector<unsigned char> out(linear.size() * 3);
  for (size_t i = 0; i < linear.size(); ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = srgb8(linear[i][c], scale);
  return out;
}

// libpng reports errors by longjmp to the setjmp of the call in progress: every member that
// calls into libpng sets one, and holds no object with a destructor across the call. Write
// errors of the file are kept and turned into png_error (outside any catch block).
struct PngStream::Impl {
  AtomicFile file;
  int width, height, rowsDone = 0;
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::optional<IoError> fileError;
  char message[256] = "";
  std::vector<unsigned char> row;

  Impl(const std::string& path, int w, int h) : file(path), width(w), height(h) {}

  static void onError(png_structp png, png_const_charp msg) {
    Impl* self = static_cast<Impl*>(png_get_error_ptr(png));
    std::snprintf(self->message, sizeof self->message, "%s", msg);
    std::longjmp(png_jmpbuf(png), 1);
  }
  static void onWarning(png_structp, png_const_charp) {}
  static void onWrite(png_structp png, png_bytep data, png_size_t size) {
    Impl* self = static_cast<Impl*>(png_get_io_ptr(png));
    bool failed = false;
    try {
      self->file.write(reinterpret_cast<const char*>(data), size);
    } catch (const IoError& e) {
      self->fileError = e;
      failed = true;
    }
    if (failed) png_error(png, "write failed");
  }
  static void onFlush(png_structp) {}

  [[noreturn]] void fail() {
    if (fileError) throw *fileError;
    throw IoError(file.path(), std::string("PNG encoding failed: ") + message);
  }
};

PngStream::PngStream(const std::string& path, int width, int height) {
  if (width <= 0 || height <= 0) throw IoError(path, "image has no pixels");
  if (width > (1 << 24) || height > (1 << 24)) throw IoError(path, "image too large for a PNG");
  impl_ = std::make_unique<Impl>(path, width, height);
  Impl& m = *impl_;
  m.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &m, Impl::onError, Impl::onWarning);
  if (!m.png) throw IoError(path, "cannot start the PNG encoder");
  m.info = png_create_info_struct(m.png);
  if (!m.info) throw IoError(path, "cannot start the PNG encoder");
  if (setjmp(png_jmpbuf(m.png))) m.fail();
  png_set_write_fn(m.png, &m, Impl::onWrite, Impl::onFlush);
  png_set_IHDR(m.png, m.info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(m.png, 1);
  png_set_filter(m.png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_write_info(m.png, m.info);
}

PngStream::~PngStream() {
  if (impl_ && impl_->png) png_destroy_write_struct(&impl_->png, &impl_->info);
}

void PngStream::writeRows(const unsigned char* rgb, int rows) {
  Impl& m = *impl_;
  if (rows < 0 || m.rowsDone + rows > m.height)
    throw IoError(m.file.path(), "more rows than the image has");
  if (setjmp(png_jmpbuf(m.png))) m.fail();
  for (int y = 0; y < rows; ++y)
    png_write_row(m.png, const_cast<png_bytep>(rgb + size_t(y) * size_t(m.width) * 3));
  m.rowsDone += rows;
}

void PngStream::writeLinearRows(const vec3* linear, int rows, float exposure) {
  Impl& m = *impl_;
  const float scale = std::exp2(exposure);
  m.row.resize(size_t(m.width) * 3);
  for (int y = 0; y < rows; ++y) {
    const vec3* src = linear + size_t(y) * size_t(m.width);
    for (int x = 0; x < m.width; ++x)
      for (int c = 0; c < 3; ++c) m.row[3 * size_t(x) + c] = srgb8(src[x][c], scale);
    writeRows(m.row.data(), 1);
  }
}

void PngStream::commit() {
  Impl& m = *impl_;
  if (m.rowsDone != m.height)
    throw IoError(m.file.path(), "PNG has " + std::to_string(m.rowsDone) + " of " +
                                     std::to_string(m.height) + " rows");
  if (setjmp(png_jmpbuf(m.png))) m.fail();
  png_write_end(m.png, nullptr);
  m.file.commit();
}

void writePngRgb8(const std::string& path, int width, int height,
                  const std::vector<unsigned char>& rgb) {
  if (width <= 0 || height <= 0 || rgb.size() != size_t(width) * height * 3)
    throw IoError(path, "image has no pixels or the wrong size");
  PngStream png(path, width, height);
  png.writeRows(rgb.data(), height);
  png.commit();
}

void writePng(const std::string& path, int width, int height, const std::vector<vec3>& linear,
              float exposure) {
  if (width <= 0 || height <= 0 || linear.size() != size_t(width) * height)
    throw IoError(path, "image has no pixels or the wrong size");
  PngStream png(path, width, height);
  png.writeLinearRows(linear.data(), height, exposure);
  png.commit();
}

}  // namespace paprsek
