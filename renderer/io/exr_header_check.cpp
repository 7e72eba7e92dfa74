#include "io/exr_header_check.h"

#include <cstdint>
#include <cstring>

#include "io/io_error.h"

namespace paprsek {
namespace {

constexpr uint32_t kMagic = 20000630;  // the first four bytes, little-endian
constexpr uint32_t kLongNames = 0x400, kMultiPart = 0x1000;

class Cursor {
 public:
  Cursor(std::string_view bytes, const std::string& path) : b_(bytes), path_(path) {}
  size_t left() const { return b_.size() - pos_; }
  [[noreturn]] void fail(const std::string& problem) const {
    throw IoError(path_, "not a valid OpenEXR file: " + problem);
  }
  uint32_t u32(const char* what) {
    if (left() < 4) fail(std::string("truncated ") + what);
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t(uint8_t(b_[pos_ + i])) << (8 * i);
    pos_ += 4;
    return v;
  }
  /// A NUL-terminated name of at most `maxLen` characters ("" ends an attribute list).
  std::string_view name(size_t maxLen, const char* what) {
    const size_t end = b_.find('\0', pos_);
    if (end == std::string_view::npos) fail(std::string("truncated ") + what);
    if (end - pos_ > maxLen) fail(std::string(what) + " longer than " + std::to_string(maxLen));
    const std::string_view n = b_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return n;
  }
  void skip(uint32_t n) { pos_ += n; }

 private:
  std::string_view b_;
  const std::string& path_;
  size_t pos_ = 0;
};

}  // namespace

void checkExrHeaders(std::string_view bytes, const std::string& path) {
  Cursor c(bytes, path);
  if (c.u32("magic number") != kMagic) c.fail("wrong magic number");
  const uint32_t version = c.u32("version");
  const size_t maxName = version & kLongNames ? 255 : 31;
  const bool multiPart = version & kMultiPart;
  // One header, or for multi-part files a sequence of headers ended by an empty one.
  for (int part = 0;; ++part) {
    int attributes = 0;
    for (;; ++attributes) {
      const std::string_view name = c.name(maxName, "attribute name");
      if (name.empty()) break;
      const std::string attr(name);
      c.name(maxName, ("type name of attribute '" + attr + "'").c_str());
      const uint32_t size = c.u32("attribute size");
      if (size > c.left())
        c.fail("attribute '" + attr + "' claims " + std::to_string(size) + " bytes, the file has " +
               std::to_string(c.left()) + " left");
      c.skip(size);
    }
    if (!multiPart) {
      if (attributes == 0) c.fail("empty header");
      return;
    }
    if (attributes == 0) {
      if (part == 0) c.fail("empty header");
      return;  // the empty header that ends a multi-part file's headers
    }
  }
}

}  // namespace paprsek
