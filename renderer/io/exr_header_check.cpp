#include "io/exr_header_check.h"

#include <cstdint>
#include <cstring>

#include "io/io_error.h"

namespace paprsek {
namespace {

constexpr uint32_t kMagic = 20000630;  // the first four bytes, little-endian
constexpr uint32_t kMultiPart = 0x1000;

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
  void skip(size_t n) {
    if (n > left()) fail("truncated attribute");
    pos_ += n;
  }
  size_t pos() const { return pos_; }

 private:
  std::string_view b_;
  const std::string& path_;
  size_t pos_ = 0;
};

/// Bytes of the fixed-size attribute types (the file format's "Predefined Attribute Types").
int fixedSize(std::string_view type) {
  static const std::pair<const char*, int> kSizes[] = {
      {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
      {"compression", 1}, {"double", 8},   {"envmap", 1},
      {"float", 4},       {"int", 4},      {"keycode", 28},
      {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
      {"m44f", 64},       {"m44d", 128},   {"rational", 8},
      {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
      {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
      {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};
  for (const auto& [name, size] : kSizes)
    if (type == name) return size;
  return -1;
}

/// Checks one attribute value of `size` bytes at the cursor and moves past it. OpenEXR reads
/// the known types by their own structure, not by the size field, so the two must agree or
/// OpenEXR would read the following attributes from other offsets than checked here.
void checkValue(Cursor& c, const std::string& attr, std::string_view type, uint32_t size) {
  const auto mismatch = [&] {
    c.fail("attribute '" + attr + "' of type " + std::string(type) + " has size " +
           std::to_string(size));
  };
  if (const int fixed = fixedSize(type); fixed >= 0) {
    if (size != uint32_t(fixed)) mismatch();
    c.skip(size);
  } else if (type == "chlist") {
    // Channels: name, then pixel type, pLinear, 3 reserved bytes, x and y sampling.
    const size_t start = c.pos();
    while (!c.name(255, "channel name").empty()) c.skip(16);
    if (c.pos() - start != size) mismatch();
  } else if (type == "preview") {
    const uint64_t w = c.u32("preview width"), h = c.u32("preview height");
    if (8 + 4 * w * h != size) mismatch();
    c.skip(size - 8);
  } else if (type == "stringvector") {
    for (uint32_t read = 0; read < size;) {
      if (size - read < 4) mismatch();
      const uint32_t len = c.u32("string length");
      if (len > size - read - 4) mismatch();
      c.skip(len);
      read += 4 + len;
    }
  } else {
    c.skip(size);  // string, opaque and other types are read by their size
  }
}

}  // namespace

void checkExrHeaders(std::string_view bytes, const std::string& path) {
  Cursor c(bytes, path);
  if (c.u32("magic number") != kMagic) c.fail("wrong magic number");
  const uint32_t version = c.u32("version");
  const size_t maxName = 255;  // what OpenEXR reads, whatever the long-names flag says
  const bool multiPart = version & kMultiPart;
  // One header, or for multi-part files a sequence of headers ended by an empty one.
  for (int part = 0;; ++part) {
    int attributes = 0;
    for (;; ++attributes) {
      const std::string_view name = c.name(maxName, "attribute name");
      if (name.empty()) break;
      const std::string attr(name);
      const std::string_view type =
          c.name(maxName, ("type name of attribute '" + attr + "'").c_str());
      const uint32_t size = c.u32("attribute size");
      if (size > c.left())
        c.fail("attribute '" + attr + "' claims " + std::to_string(size) + " bytes, the file has " +
               std::to_string(c.left()) + " left");
      checkValue(c, attr, type, size);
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
