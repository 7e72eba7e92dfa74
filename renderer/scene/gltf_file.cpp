// The glTF loader's first steps (gltf_reader.h lists its files): what is checked of the bytes
// before tinygltf parses them, so that its recursive JSON parser and its GLB reader only ever
// see a file of bounded depth and a consistent chunk table; and the hooks through which
// tinygltf reads external files (size-limited, from the base folder only) and images (decoded
// by libpng and libjpeg-turbo, never by tinygltf's stb_image).
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "io/io_error.h"
#include "scene/gltf_reader.h"

namespace paprsek::gltf_detail {

namespace fs = std::filesystem;

// ---- before tinygltf sees the bytes ----

namespace {

/// The deepest nesting of arrays and objects in JSON text (strings skipped), counted without
/// recursion; stops as soon as `limit` is exceeded.
int jsonDepth(const char* text, size_t size, int limit) {
  int depth = 0, deepest = 0;
  bool inString = false;
  for (size_t i = 0; i < size; ++i) {
    const char c = text[i];
    if (inString) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        inString = false;
      continue;
    }
    if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) break;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

uint32_t le32(const std::string& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);  // GLB is little-endian, as is every target we build
  return v;
}

}  // namespace

void checkJsonDepth(const std::string& source, const char* text, size_t size) {
  if (jsonDepth(text, size, kMaxJsonDepth) > kMaxJsonDepth)
    throw SceneError(source, "",
                     "JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                         " levels (glTF needs fewer than 10)");
}

void checkGlb(const std::string& bytes, const std::string& source) {
  const auto fail = [&](const std::string& problem) {
    throw SceneError(source, "", "GLB: " + problem);
  };
  if (bytes.size() < 20) fail("the file is shorter than its 12-byte header and a chunk header");
  const uint32_t version = le32(bytes, 4), length = le32(bytes, 8);
  if (version != 2) fail("version " + std::to_string(version) + " (only glTF 2 is read)");
  if (length != bytes.size())
    fail("the header's length " + std::to_string(length) + " is not the file's size " +
         std::to_string(bytes.size()) + " (truncated, or the header lies)");
  size_t at = 12;
  int chunk = 0;
  size_t jsonAt = 0, jsonLength = 0;
  while (at < bytes.size()) {
    if (bytes.size() - at < 8) fail("chunk " + std::to_string(chunk) + ": truncated header");
    const uint32_t clen = le32(bytes, at), ctype = le32(bytes, at + 4);
    if (clen > bytes.size() - at - 8)
      fail("chunk " + std::to_string(chunk) + ": length " + std::to_string(clen) +
           " runs past the end of the file");
    if (clen % 4 != 0)
      fail("chunk " + std::to_string(chunk) + ": length " + std::to_string(clen) +
           " is not a multiple of 4");
    if (chunk == 0) {
      if (ctype != 0x4E4F534Au) fail("the first chunk is not JSON");
      if (clen == 0) fail("the JSON chunk is empty");
      jsonAt = at + 8, jsonLength = clen;
    } else if (chunk == 1 && ctype != 0x004E4942u) {
      fail("the second chunk is not BIN");
    }
    at += 8 + size_t(clen);
    ++chunk;
  }
  if (chunk == 0) fail("no JSON chunk");
  checkJsonDepth(source, bytes.data() + jsonAt, jsonLength);
}

bool isGlb(const std::string& bytes) { return bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0; }

// ---- tinygltf's hooks: files and images ----

bool fileExists(const std::string& path, void* user) {
  auto* ctx = static_cast<HookContext*>(user);
  std::error_code ec;
  if (ctx->baseDir.empty()) {
    ctx->unreadable.push_back("'" + path + "': external files are not read (no base folder)");
    return false;
  }
  if (fs::is_regular_file(path, ec)) return true;
  ctx->unreadable.push_back("'" + path + "': does not exist");
  return false;
}

// tinygltf joins every URI onto the base folder, an absolute one too ("dir//abs/file.bin"):
// such a URI names its file by itself.
std::string expandPath(const std::string& path, void* user) {
  const auto* ctx = static_cast<const HookContext*>(user);
  const std::string& base = ctx->baseDir;
  if (!base.empty() && path.size() > base.size() + 1 && path.compare(0, base.size(), base) == 0) {
    std::string rest = path.substr(base.size());
    if (base.back() != '/' && rest[0] == '/') rest.erase(0, 1);
    if (!rest.empty() && rest[0] == '/') return rest;
  }
  return path;
}

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void* user) {
  auto* ctx = static_cast<HookContext*>(user);
  const auto refuse = [&](const std::string& why) {
    ctx->unreadable.push_back("'" + path + "': " + why);
    if (err) *err += "'" + path + "': " + why + "\n";
    return false;
  };
  if (ctx->baseDir.empty()) return refuse("external files are not read (no base folder)");
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return refuse("does not exist");
  const uint64_t size = fs::file_size(path, ec);
  if (ec) return refuse("cannot read its size");
  if (size > kMaxFileBytes) return refuse("larger than 1 GiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) return refuse("cannot be opened");
  out->resize(size_t(size));
  in.read(reinterpret_cast<char*>(out->data()), std::streamsize(size));
  if (size_t(in.gcount()) != size) return refuse("cannot be read");
  return true;
}

bool writeWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                    void*) {
  if (err) *err += "the glTF loader writes no files\n";
  return false;
}

bool loadImage(tinygltf::Image* image, const int index, std::string*, std::string*, int, int,
               const unsigned char* bytes, int size, void* user) {
  auto* ctx = static_cast<HookContext*>(user);
  if (index < 0) return false;
  // tinygltf 2.7 passes an image's buffer view without checking it against its buffer: such
  // images are decoded by the loader, from the view once it is validated (decodeImages).
  if (image->bufferView >= 0) return true;
  if (ctx->images.size() <= size_t(index)) ctx->images.resize(size_t(index) + 1);
  try {
    DecodedImage d = decodeImage(bytes, size_t(std::max(size, 0)), idx("images", size_t(index)));
    image->width = d.width;
    image->height = d.height;
    image->component = d.channels;
    image->bits = 8 * d.bytesPerChannel;
    ctx->images[size_t(index)] = std::move(d);
  } catch (const IoError& e) {
    ctx->setError(size_t(index), e.what());
  }
  return true;  // the loader reports the error with the image's path
}

}  // namespace paprsek::gltf_detail
