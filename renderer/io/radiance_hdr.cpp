#include "io/radiance_hdr.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "io/io_error.h"

namespace paprsek {
namespace {

constexpr size_t kMaxPixels = size_t(1) << 27;

class Reader {
 public:
  Reader(std::string_view b, const std::string& path) : b_(b), path_(path) {}
  [[noreturn]] void fail(const std::string& problem) const {
    throw IoError(path_, "cannot read Radiance HDR: " + problem);
  }
  size_t left() const { return b_.size() - pos_; }
  std::string_view line() {
    const size_t end = b_.find('\n', pos_);
    if (end == std::string_view::npos) fail("truncated header");
    std::string_view l = b_.substr(pos_, end - pos_);
    pos_ = end + 1;
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    return l;
  }
  uint8_t byte(int y) {
    if (pos_ >= b_.size()) fail("truncated at scanline " + std::to_string(y));
    return uint8_t(b_[pos_++]);
  }
  const uint8_t* peek(size_t n) const {
    return n <= left() ? reinterpret_cast<const uint8_t*>(b_.data() + pos_) : nullptr;
  }

 private:
  std::string_view b_;
  const std::string& path_;
  size_t pos_ = 0;
};

vec3 rgbeToFloat(const uint8_t* p) {
  if (p[3] == 0) return vec3(0.f);
  const float f = std::ldexp(1.f, int(p[3]) - (128 + 8));
  return vec3(float(p[0]) * f, float(p[1]) * f, float(p[2]) * f);
}

}  // namespace

RgbImage decodeRadianceHdr(std::string_view bytes, const std::string& path) {
  Reader r(bytes, path);
  const std::string_view magic = r.line();
  if (magic != "#?RADIANCE" && magic != "#?RGBE") r.fail("not a Radiance file (no #?RADIANCE)");
  for (;;) {
    const std::string_view l = r.line();
    if (l.empty()) break;
    if (l.rfind("FORMAT=", 0) == 0 && l != "FORMAT=32-bit_rle_rgbe")
      r.fail("unsupported " + std::string(l) + " (only 32-bit_rle_rgbe)");
  }
  const std::string res(r.line());
  long long h = 0, w = 0;
  char tail = 0;
  if (std::sscanf(res.c_str(), "-Y %lld +X %lld%c", &h, &w, &tail) != 2)
    r.fail("unsupported resolution line '" + res + "' (only -Y height +X width)");
  if (w < 1 || h < 1 || size_t(w) * size_t(h) > kMaxPixels)
    r.fail("unsupported size " + std::to_string(w) + " x " + std::to_string(h));
  // Run-length coding needs at least 2 bytes per 128 pixels of each of the 4 components.
  if (double(r.left()) < double(h) * double(w) * 4.0 / 64.0)
    r.fail("claims " + std::to_string(w) + " x " + std::to_string(h) + " pixels, more than " +
           std::to_string(r.left()) + " bytes can hold (truncated?)");

  RgbImage img;
  img.width = int(w);
  img.height = int(h);
  img.pixels.resize(size_t(w) * size_t(h));
  std::vector<uint8_t> line(size_t(w) * 4);
  for (int y = 0; y < img.height; ++y) {
    const uint8_t* p = r.peek(4);
    const bool rle = w >= 8 && w < 32768 && p && p[0] == 2 && p[1] == 2 && !(p[2] & 0x80) &&
                     ((int(p[2]) << 8) | p[3]) == w;
    vec3* out = &img.pixels[size_t(y) * size_t(w)];
    if (!rle) {  // flat RGBE
      for (long long x = 0; x < w; ++x) {
        uint8_t px[4];
        for (uint8_t& c : px) c = r.byte(y);
        out[x] = rgbeToFloat(px);
      }
      continue;
    }
    for (int k = 0; k < 4; ++k) r.byte(y);
    // Each component in turn: runs (count > 128: one value count - 128 times) and literals.
    for (int c = 0; c < 4; ++c) {
      for (long long x = 0; x < w;) {
        int count = r.byte(y);
        const bool run = count > 128;
        if (run) count -= 128;
        if (count == 0 || x + count > w)
          r.fail("corrupt run-length data at scanline " + std::to_string(y));
        if (run) {
          const uint8_t v = r.byte(y);
          for (int i = 0; i < count; ++i) line[size_t(x++) * 4 + c] = v;
        } else {
          for (int i = 0; i < count; ++i) line[size_t(x++) * 4 + c] = r.byte(y);
        }
      }
    }
    for (long long x = 0; x < w; ++x) out[x] = rgbeToFloat(&line[size_t(x) * 4]);
  }
  return img;
}

}  // namespace paprsek
