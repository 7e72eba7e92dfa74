#include "scene/gltf_loader.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <map>
#include <optional>
#include <set>

#include "io/image_decode.h"
#include "io/io_error.h"
#include "scene/scene_error.h"

namespace paprsek {
namespace {

namespace fs = std::filesystem;
using tinygltf::Value;

// Limits on what a file may state. The JSON of a .gltf (or a .glb's JSON chunk) is parsed by
// nlohmann::json inside tinygltf, which recurses once per nesting level: the depth is checked
// first, without recursion. Files (the .gltf/.glb, its .bin buffers and images) above the size
// cap are refused before they are read; tinygltf takes lengths as 32-bit integers anyway.
constexpr int kMaxJsonDepth = 64;
constexpr uint64_t kMaxFileBytes = uint64_t(1) << 30;
// Accessors count vertices and indices addressed by uint32_t, and the byte arithmetic below
// (offset + stride * count) stays far from overflow under this bound.
constexpr uint64_t kMaxCount = uint64_t(1) << 31;
// An accessor without a buffer view is zeros (plus its sparse substitutions): the file holds
// none of its bytes, so its count is bounded by the file's size instead (a million elements
// free, then one per byte of file), lest a 200-byte file ask for gigabytes.
constexpr uint64_t kFreeZeroElements = uint64_t(1) << 20;
// Same bound as the JSON format's (scene_loader.cpp): products of two coordinates in float.
constexpr double kMaxCoordinate = 1e18;
// KHR_lights_punctual gives candela (point, spot) and lux (directional): photometric units.
// Divided by 683 lm/W they become radiometric W/sr and W/m^2, the rule of Blender's importer;
// see readLight.
constexpr double kLumensPerWatt = 683.0;

// The extensions whose content we read (or, KHR_mesh_quantization, whose only effect is to
// allow more accessor component types, which readAccessor accepts anyway).
const std::set<std::string> kSupportedExtensions = {
    "KHR_lights_punctual",        "KHR_materials_emissive_strength", "KHR_materials_ior",
    "KHR_materials_specular",     "KHR_materials_transmission",      "KHR_mesh_quantization",
    "KHR_texture_transform",
};

std::string idx(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}
std::string key(const std::string& path, const std::string& k) {
  return path.empty() ? k : path + "." + k;
}

// ---- before tinygltf sees the bytes ----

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

void checkJsonDepth(const std::string& source, const char* text, size_t size) {
  if (jsonDepth(text, size, kMaxJsonDepth) > kMaxJsonDepth)
    throw SceneError(source, "",
                     "JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                         " levels (glTF needs fewer than 10)");
}

uint32_t le32(const std::string& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);  // GLB is little-endian, as is every target we build
  return v;
}

/// Checks a .glb's header and chunk table (the spec's "Binary glTF layout") and the JSON
/// chunk's depth, so tinygltf only ever sees a consistent file.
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

/// What the hooks share with the loader: the folder external files are read from, the files
/// that could not be read, and the images decoded by our decoders (tinygltf's stb_image is
/// never used), by image index.
struct HookContext {
  std::string baseDir;
  std::vector<std::string> unreadable;  ///< "path: reason"
  std::vector<std::optional<DecodedImage>> images;
  std::vector<std::string> imageErrors;  ///< by image index; empty: none
  void setError(size_t i, const std::string& e) {
    if (imageErrors.size() <= i) imageErrors.resize(i + 1);
    imageErrors[i] = e;
  }
};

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

// ---- accessors ----

int componentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
  }
}
const char* typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "an unknown type";
  }
}
/// Bytes of one component of the types the spec allows (INT and DOUBLE are not among them).
int componentBytes(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

/// One component at `p`, as the spec converts it: normalized integers to [0, 1] or [-1, 1]
/// (signed: max(c / (2^(n-1) - 1), -1)), other integers as they are.
double component(const uint8_t* p, int componentType, bool normalized) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

/// An accessor's elements, converted to double: `comps` per element, `count` elements.
struct Elements {
  std::vector<double> v;
  int comps = 0;
  size_t count = 0;
  double at(size_t i, int c) const { return v[i * size_t(comps) + size_t(c)]; }
};

// ---- tangents ----

/// Per-vertex tangents for a normal map, following MikkTSpace's rules as far as they apply
/// without splitting vertices (M. Mikkelsen, "Simulation of wrinkled surfaces revisited",
/// MSc thesis, University of Copenhagen, 2008): each triangle's tangent dp/du and bitangent
/// from dp/dv, projected into the tangent plane of the corner's normal, normalized and
/// accumulated per vertex weighted by the corner's angle; then orthogonalized against the
/// normal (Gram-Schmidt), with the bitangent's side as the sign in w. The bitangent points
/// "up" in the image, -dp/dv (glTF's v grows downwards and normal maps have +Y up), so that
/// bitangent = w cross(n, t) as glTF defines it. A vertex whose triangles have degenerate UVs
/// gets an arbitrary tangent perpendicular to its normal. Mirrored UV islands sharing a vertex
/// are not split (MikkTSpace would): such a vertex gets the majority's handedness.
std::vector<glm::vec4> generateTangents(const MeshDesc& m, const std::vector<vec2>& uv) {
  const size_t n = m.positions.size();
  std::vector<dvec3> tsum(n, dvec3(0.0)), bsum(n, dvec3(0.0));
  for (const glm::uvec3& t : m.triangles) {
    const dvec3 p[3] = {m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]};
    const glm::dvec2 w[3] = {glm::dvec2(uv[t[0]]), glm::dvec2(uv[t[1]]), glm::dvec2(uv[t[2]])};
    const dvec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const glm::dvec2 d1 = w[1] - w[0], d2 = w[2] - w[0];
    const double det = d1.x * d2.y - d2.x * d1.y;
    if (!(std::abs(det) > 1e-20) || !std::isfinite(det)) continue;
    const dvec3 dpdu = (e1 * d2.y - e2 * d1.y) / det;
    const dvec3 dpdv = (e2 * d1.x - e1 * d2.x) / det;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = t[k];
      const dvec3 a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      const double la = glm::length(a), lb = glm::length(b);
      if (!(la > 0.0 && lb > 0.0)) continue;
      const double angle = std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0));
      const dvec3 nv(m.normals[v]);
      dvec3 tt = dpdu - nv * glm::dot(nv, dpdu);
      dvec3 bb = -dpdv - nv * glm::dot(nv, -dpdv);
      const double lt = glm::length(tt), lbb = glm::length(bb);
      if (lt > 0.0 && std::isfinite(lt)) tsum[v] += angle * tt / lt;
      if (lbb > 0.0 && std::isfinite(lbb)) bsum[v] += angle * bb / lbb;
    }
  }
  std::vector<glm::vec4> out(n);
  for (size_t v = 0; v < n; ++v) {
    const dvec3 nv(m.normals[v]);
    dvec3 t = tsum[v] - nv * glm::dot(nv, tsum[v]);
    double lt = glm::length(t);
    if (!(lt > 1e-12)) {
      // Any unit vector perpendicular to n: cross with the axis least aligned with it.
      const dvec3 axis = std::abs(nv.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
      t = glm::cross(axis, nv);
      lt = glm::length(t);
    }
    t /= lt;
    const double sign = glm::dot(glm::cross(nv, t), bsum[v]) < 0.0 ? -1.0 : 1.0;
    out[v] = glm::vec4(vec3(t), float(sign));
  }
  return out;
}

// ---- the model to a SceneDesc ----

class GltfReader {
 public:
  GltfReader(const tinygltf::Model& model, std::string file, const GltfOptions& options,
             HookContext& hooks, uint64_t fileBytes)
      : g_(model), file_(std::move(file)), opt_(options), hooks_(hooks) {
    uint64_t total = fileBytes;
    for (const tinygltf::Buffer& b : g_.buffers) total += b.data.size();
    maxZeroElements_ = kFreeZeroElements + total;
  }

  SceneDesc read() {
    out_.source = file_;
    readExtensionLists();
    readImages();
    readTextures();
    readMaterials();
    readScene();
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& problem) const {
    throw SceneError(file_, path, problem);
  }
  void warn(const std::string& path, const std::string& problem) {
    out_.warnings.push_back(file_ + (path.empty() ? "" : ": " + path) + ": " + problem);
  }
  /// A warning given once per file for `topic`.
  void warnOnce(const std::string& topic, const std::string& path, const std::string& problem) {
    if (warned_.insert(topic).second) warn(path, problem);
  }
  void unsupportedExtension(const std::string& name, const std::string& path) {
    if (kSupportedExtensions.count(name)) return;
    warnOnce("extension " + name, path, "extension '" + name + "' is not supported: ignored");
  }

  // -- checked values --

  template <typename T>
  void checkIndex(int i, const std::vector<T>& list, const std::string& path,
                  const char* what) const {
    if (i < 0 || size_t(i) >= list.size())
      fail(path, std::to_string(i) + " is not an index into " + what + " (the file has " +
                     std::to_string(list.size()) + ")");
  }
  double finite(double v, const std::string& path) const {
    if (!std::isfinite(v)) fail(path, "must be finite");
    return v;
  }
  double inRange(double v, const std::string& path, double lo, double hi) const {
    finite(v, path);
    if (v < lo || v > hi) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%.9g is out of range [%.9g, %.9g]", v, lo, hi);
      fail(path, buf);
    }
    return v;
  }
  std::vector<double> numbers(const std::vector<double>& v, size_t n, const std::string& path,
                              double lo, double hi) const {
    if (v.size() != n)
      fail(path, "expected " + std::to_string(n) + " numbers, found " + std::to_string(v.size()));
    for (size_t i = 0; i < n; ++i) inRange(v[i], idx(path, i), lo, hi);
    return v;
  }
  /// A number inside an extension object (tinygltf keeps those as generic Values).
  std::optional<double> extNumber(const Value& obj, const char* k, const std::string& path,
                                  double lo, double hi) const {
    if (!obj.IsObject() || !obj.Has(k)) return std::nullopt;
    const Value& v = obj.Get(k);
    if (!v.IsNumber()) fail(key(path, k), "expected a number");
    return inRange(v.GetNumberAsDouble(), key(path, k), lo, hi);
  }
  std::optional<std::vector<double>> extNumbers(const Value& obj, const char* k, size_t n,
                                                const std::string& path, double lo,
                                                double hi) const {
    if (!obj.IsObject() || !obj.Has(k)) return std::nullopt;
    const Value& v = obj.Get(k);
    const std::string p = key(path, k);
    if (!v.IsArray() || v.ArrayLen() != n)
      fail(p, "expected an array of " + std::to_string(n) + " numbers");
    std::vector<double> r(n);
    for (size_t i = 0; i < n; ++i) {
      const Value& e = v.Get(int(i));
      if (!e.IsNumber()) fail(idx(p, i), "expected a number");
      r[i] = inRange(e.GetNumberAsDouble(), idx(p, i), lo, hi);
    }
    return r;
  }

  // -- extensions, images, textures, materials --

  void readExtensionLists() {
    for (const std::string& e : g_.extensionsRequired)
      if (!kSupportedExtensions.count(e))
        warnOnce("extension " + e, "extensionsRequired",
                 "required extension '" + e +
                     "' is not supported: rendering without it (the result may be wrong)");
    for (const std::string& e : g_.extensionsUsed) unsupportedExtension(e, "extensionsUsed");
  }

  /// A view's bytes, checked against its buffer.
  std::pair<const uint8_t*, size_t> viewBytes(int view, const std::string& usePath) const {
    checkIndex(view, g_.bufferViews, usePath + " bufferView", "bufferViews");
    const tinygltf::BufferView& bv = g_.bufferViews[size_t(view)];
    const std::string vp = idx("bufferViews", size_t(view));
    checkIndex(bv.buffer, g_.buffers, key(vp, "buffer"), "buffers");
    const tinygltf::Buffer& b = g_.buffers[size_t(bv.buffer)];
    if (bv.byteOffset > b.data.size() || bv.byteLength > b.data.size() - bv.byteOffset)
      fail(vp, "bytes " + std::to_string(bv.byteOffset) + " to " +
                   std::to_string(uint64_t(bv.byteOffset) + bv.byteLength) + " lie beyond the " +
                   std::to_string(b.data.size()) + " bytes of buffers[" +
                   std::to_string(bv.buffer) + "]");
    return {b.data.data() + bv.byteOffset, bv.byteLength};
  }

  void readImages() {
    for (size_t i = 0; i < g_.images.size(); ++i) {
      const tinygltf::Image& gi = g_.images[i];
      const std::string path = idx("images", i);
      Image img;
      const bool dataUri = gi.uri.rfind("data:", 0) == 0;
      img.name = gi.uri.empty() || dataUri ? path : gi.uri;
      std::optional<DecodedImage> d;
      if (i < hooks_.imageErrors.size() && !hooks_.imageErrors[i].empty())
        fail(path, "cannot decode " + (gi.uri.empty() || dataUri ? std::string("the image")
                                                                  : "'" + gi.uri + "'") +
                       ": " + hooks_.imageErrors[i]);
      if (gi.bufferView >= 0) {
        const auto [bytes, size] = viewBytes(gi.bufferView, key(path, "bufferView"));
        try {
          d = decodeImage(bytes, size, path);
        } catch (const IoError& e) {
          fail(path, std::string("cannot decode the image: ") + e.what());
        }
      } else if (i < hooks_.images.size() && hooks_.images[i]) {
        d = std::move(hooks_.images[i]);
      } else if (gi.uri.empty()) {
        fail(path, "has neither a uri nor a bufferView");
      } else if (dataUri) {
        fail(path, "cannot decode its data: URI");
      } else if (hooks_.baseDir.empty()) {
        fail(path, "image file '" + gi.uri + "' is not read: external files are refused here");
      } else {
        const std::string p = (fs::path(hooks_.baseDir) / gi.uri).string();
        fail(path, "image file '" + p + "' does not exist or cannot be read");
      }
      img.width = d->width;
      img.height = d->height;
      img.channels = d->channels;
      img.bytesPerChannel = d->bytesPerChannel;
      img.data = std::move(d->data);
      out_.images.push_back(std::move(img));
    }
  }

  static TextureWrap wrap(int code) {
    return code == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE     ? TextureWrap::ClampToEdge
           : code == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? TextureWrap::MirroredRepeat
                                                           : TextureWrap::Repeat;
  }

  void readTextures() {
    textureMap_.assign(g_.textures.size(), -1);
    for (size_t i = 0; i < g_.textures.size(); ++i) {
      const tinygltf::Texture& t = g_.textures[i];
      const std::string path = idx("textures", i);
      for (const auto& [name, v] : t.extensions) unsupportedExtension(name, key(path, "extensions"));
      if (t.source < 0) {
        // Images only through an extension (KHR_texture_basisu, EXT_texture_webp...).
        warn(path, "has no source image that can be read: materials use it untextured");
        continue;
      }
      checkIndex(t.source, g_.images, key(path, "source"), "images");
      TextureDesc td;
      td.image = uint32_t(t.source);
      if (t.sampler >= 0) {
        checkIndex(t.sampler, g_.samplers, key(path, "sampler"), "samplers");
        const tinygltf::Sampler& s = g_.samplers[size_t(t.sampler)];
        td.wrapS = wrap(s.wrapS);
        td.wrapT = wrap(s.wrapT);
        td.filter = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST ? TextureFilter::Nearest
                                                                   : TextureFilter::Bilinear;
      }
      textureMap_[i] = int32_t(out_.textures.size());
      out_.textures.push_back(td);
    }
  }

  TextureRef textureRef(int index, int texCoord, const tinygltf::ExtensionMap& ext,
                        const std::string& path) {
    TextureRef r;
    if (index < 0) return r;
    checkIndex(index, g_.textures, key(path, "index"), "textures");
    r.texture = textureMap_[size_t(index)];
    int tc = texCoord;
    for (const auto& [name, v] : ext) {
      const std::string ep = key(key(path, "extensions"), name);
      if (name != "KHR_texture_transform") {
        unsupportedExtension(name, ep);
        continue;
      }
      if (auto o = extNumbers(v, "offset", 2, ep, -1e9, 1e9)) r.offset = vec2((*o)[0], (*o)[1]);
      if (auto s = extNumbers(v, "scale", 2, ep, -1e9, 1e9)) r.scale = vec2((*s)[0], (*s)[1]);
      if (auto a = extNumber(v, "rotation", ep, -1e9, 1e9)) r.rotation = float(*a);
      if (auto c = extNumber(v, "texCoord", ep, 0, 1e9)) tc = int(*c);
    }
    if (tc < 0 || tc > 1) {
      warn(key(path, "texCoord"), "TEXCOORD_" + std::to_string(tc) +
                                      " is not read (only TEXCOORD_0 and _1): TEXCOORD_0 used");
      tc = 0;
    }
    r.texCoord = uint8_t(tc);
    return r;
  }

  void readMaterials() {
    for (size_t i = 0; i < g_.materials.size(); ++i) {
      const tinygltf::Material& gm = g_.materials[i];
      const std::string path = idx("materials", i);
      MaterialDesc m;
      m.name = gm.name.empty() ? path : gm.name;
      m.type = MaterialType::MetallicRoughness;
      const tinygltf::PbrMetallicRoughness& pbr = gm.pbrMetallicRoughness;
      const std::string pp = key(path, "pbrMetallicRoughness");
      const std::vector<double> bc =
          numbers(pbr.baseColorFactor, 4, key(pp, "baseColorFactor"), 0.0, 1.0);
      m.baseColor = vec3(bc[0], bc[1], bc[2]);
      m.baseAlpha = float(bc[3]);
      m.metallic = float(inRange(pbr.metallicFactor, key(pp, "metallicFactor"), 0.0, 1.0));
      m.roughness = float(inRange(pbr.roughnessFactor, key(pp, "roughnessFactor"), 0.0, 1.0));
      m.baseColorTexture = textureRef(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                                      pbr.baseColorTexture.extensions,
                                      key(pp, "baseColorTexture"));
      m.metallicRoughnessTexture = textureRef(
          pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord,
          pbr.metallicRoughnessTexture.extensions, key(pp, "metallicRoughnessTexture"));
      m.normalTexture = textureRef(gm.normalTexture.index, gm.normalTexture.texCoord,
                                   gm.normalTexture.extensions, key(path, "normalTexture"));
      m.normalScale =
          float(inRange(gm.normalTexture.scale, key(path, "normalTexture.scale"), -1e6, 1e6));
      m.emissiveTexture = textureRef(gm.emissiveTexture.index, gm.emissiveTexture.texCoord,
                                     gm.emissiveTexture.extensions, key(path, "emissiveTexture"));
      // occlusionTexture is not read: it approximates the ambient light a rasterizer cannot
      // trace; a path tracer computes that occlusion itself.
      const std::vector<double> ef =
          numbers(gm.emissiveFactor, 3, key(path, "emissiveFactor"), 0.0, 1.0);
      double strength = 1.0;
      const std::string xp = key(path, "extensions");
      for (const auto& [name, v] : gm.extensions) {
        const std::string ep = key(xp, name);
        if (name == "KHR_materials_emissive_strength") {
          strength = extNumber(v, "emissiveStrength", ep, 0.0, 1e30).value_or(1.0);
        } else if (name == "KHR_materials_transmission") {
          m.transmission = float(extNumber(v, "transmissionFactor", ep, 0.0, 1.0).value_or(0.0));
          if (v.IsObject() && v.Has("transmissionTexture"))
            m.transmissionTexture = extTextureRef(v.Get("transmissionTexture"),
                                                  key(ep, "transmissionTexture"));
        } else if (name == "KHR_materials_ior") {
          double ior = extNumber(v, "ior", ep, 0.0, 1e6).value_or(1.5);
          if (ior < 1.0) {
            // The extension allows 0 (meaning "infinitely dense"); a refractive index below
            // 1 has no place in the dielectric model, so both become 1.
            warn(key(ep, "ior"), "an index of refraction below 1 is clamped to 1");
            ior = 1.0;
          }
          m.ior = float(ior);
        } else if (name == "KHR_materials_specular") {
          m.specularFactor = float(extNumber(v, "specularFactor", ep, 0.0, 1.0).value_or(1.0));
          if (auto c = extNumbers(v, "specularColorFactor", 3, ep, 0.0, 1e6))
            m.specularColor = vec3((*c)[0], (*c)[1], (*c)[2]);
          for (const char* t : {"specularTexture", "specularColorTexture"})
            if (v.IsObject() && v.Has(t))
              warnOnce(std::string("specular texture"), key(ep, t),
                       "KHR_materials_specular's textures are not read: its factors are used");
        } else {
          unsupportedExtension(name, ep);
        }
      }
      m.emission = vec3(float(ef[0] * strength), float(ef[1] * strength), float(ef[2] * strength));
      m.twoSidedEmission = gm.doubleSided;
      if (gm.alphaMode == "OPAQUE" || gm.alphaMode.empty())
        m.alphaMode = AlphaMode::Opaque;
      else if (gm.alphaMode == "MASK")
        m.alphaMode = AlphaMode::Mask;
      else if (gm.alphaMode == "BLEND")
        m.alphaMode = AlphaMode::Blend;
      else
        fail(key(path, "alphaMode"), "'" + gm.alphaMode + "' is not OPAQUE, MASK or BLEND");
      m.alphaCutoff = float(inRange(gm.alphaCutoff, key(path, "alphaCutoff"), 0.0, 1e6));
      out_.materials.push_back(std::move(m));
    }
  }

  /// A textureInfo inside an extension (tinygltf leaves those as generic Values).
  TextureRef extTextureRef(const Value& v, const std::string& path) {
    if (!v.IsObject()) fail(path, "expected an object");
    if (!v.Has("index") || !v.Get("index").IsInt()) fail(key(path, "index"), "expected an integer");
    int tc = 0;
    if (v.Has("texCoord")) {
      if (!v.Get("texCoord").IsInt()) fail(key(path, "texCoord"), "expected an integer");
      tc = v.Get("texCoord").GetNumberAsInt();
    }
    tinygltf::ExtensionMap ext;
    if (v.Has("extensions") && v.Get("extensions").IsObject())
      for (const std::string& k : v.Get("extensions").Keys()) ext[k] = v.Get("extensions").Get(k);
    return textureRef(v.Get("index").GetNumberAsInt(), tc, ext, path);
  }

  uint32_t defaultMaterial() {
    if (defaultMaterial_ < 0) {
      // The spec's default material: white, fully metallic, fully rough.
      MaterialDesc m;
      m.name = "(glTF default material)";
      m.type = MaterialType::MetallicRoughness;
      defaultMaterial_ = int(out_.materials.size());
      out_.materials.push_back(std::move(m));
    }
    return uint32_t(defaultMaterial_);
  }

  // -- accessors --

  /// Accessor `index`'s elements, everything checked against what the file holds before the
  /// result is allocated. `usePath` is where the file uses it (for messages); `types` the
  /// accessor types allowed there.
  Elements readAccessor(int index, const std::string& usePath, std::initializer_list<int> types) {
    checkIndex(index, g_.accessors, usePath, "accessors");
    const tinygltf::Accessor& a = g_.accessors[size_t(index)];
    const std::string ap = idx("accessors", size_t(index));
    const std::string use = "(used as " + usePath + ") ";
    const auto failA = [&](const std::string& field, const std::string& problem) {
      fail(field, use + problem);
    };
    bool typeOk = false;
    std::string allowed;
    for (int t : types) {
      typeOk = typeOk || a.type == t;
      (allowed += allowed.empty() ? "" : " or ") += typeName(t);
    }
    if (!typeOk) failA(key(ap, "type"), std::string(typeName(a.type)) + " where " + allowed +
                                           " is needed");
    const int cb = componentBytes(a.componentType);
    if (cb == 0)
      failA(key(ap, "componentType"),
            std::to_string(a.componentType) + " is not a component type glTF allows");
    if (a.normalized && (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                         a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
      failA(key(ap, "normalized"), "is only allowed for byte and short components");
    Elements e;
    e.comps = componentCount(a.type);
    const size_t elemBytes = size_t(cb) * size_t(e.comps);
    if (a.count < 1) failA(key(ap, "count"), "must be at least 1");
    if (a.count > kMaxCount)
      failA(key(ap, "count"), std::to_string(a.count) + " is more than 2^31 elements");
    e.count = a.count;
    const uint8_t* data = nullptr;
    size_t stride = elemBytes;
    if (a.bufferView >= 0) {
      const auto [bytes, size] = viewBytes(a.bufferView, key(ap, "bufferView"));
      const tinygltf::BufferView& bv = g_.bufferViews[size_t(a.bufferView)];
      if (bv.byteStride != 0) {
        if (bv.byteStride < elemBytes || bv.byteStride > 252)
          fail(key(idx("bufferViews", size_t(a.bufferView)), "byteStride"),
               use + std::to_string(bv.byteStride) + " is not in [" + std::to_string(elemBytes) +
                   ", 252] for " + ap + "'s elements of " + std::to_string(elemBytes) + " bytes");
        stride = bv.byteStride;
      }
      const uint64_t need = uint64_t(stride) * (a.count - 1) + elemBytes;
      if (a.byteOffset > size || need > size - a.byteOffset)
        failA(ap, std::to_string(a.count) + " elements of " + std::to_string(elemBytes) +
                      " bytes (stride " + std::to_string(stride) + ") from offset " +
                      std::to_string(a.byteOffset) + " need " +
                      std::to_string(uint64_t(std::min<size_t>(a.byteOffset, kMaxFileBytes * 4)) +
                                     need) +
                      " bytes, but bufferViews[" + std::to_string(a.bufferView) + "] holds " +
                      std::to_string(size));
      data = bytes + a.byteOffset;
    } else if (a.count > maxZeroElements_) {
      failA(key(ap, "count"), std::to_string(a.count) +
                                  " elements without a bufferView: more than the file's size "
                                  "allows (" +
                                  std::to_string(maxZeroElements_) + ")");
    }
    // Sparse substitution: checked fully before anything is allocated.
    const uint8_t* sparseIdx = nullptr;
    const uint8_t* sparseVal = nullptr;
    size_t sparseCount = 0;
    int sparseType = 0;
    if (a.sparse.isSparse) {
      const std::string sp = key(ap, "sparse");
      if (a.sparse.count < 1 || uint64_t(a.sparse.count) > a.count)
        failA(key(sp, "count"), std::to_string(a.sparse.count) + " is not in [1, " +
                                    std::to_string(a.count) + "]");
      sparseCount = size_t(a.sparse.count);
      sparseType = a.sparse.indices.componentType;
      const int ib = componentBytes(sparseType);
      if (ib == 0 || sparseType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
          sparseType == TINYGLTF_COMPONENT_TYPE_BYTE || sparseType == TINYGLTF_COMPONENT_TYPE_SHORT)
        failA(key(sp, "indices.componentType"),
              std::to_string(sparseType) + " is not UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
      const auto region = [&](int view, int offset, size_t bytesEach, const std::string& p) {
        const auto [bytes, size] = viewBytes(view, key(p, "bufferView"));
        const uint64_t need = uint64_t(bytesEach) * sparseCount;
        if (offset < 0 || size_t(offset) > size || need > size - size_t(offset))
          failA(p, std::to_string(sparseCount) + " elements of " + std::to_string(bytesEach) +
                       " bytes from offset " + std::to_string(offset) + " lie beyond bufferViews[" +
                       std::to_string(view) + "] (" + std::to_string(size) + " bytes)");
        return bytes + offset;
      };
      sparseIdx = region(a.sparse.indices.bufferView, a.sparse.indices.byteOffset, size_t(ib),
                         key(sp, "indices"));
      sparseVal = region(a.sparse.values.bufferView, a.sparse.values.byteOffset, elemBytes,
                         key(sp, "values"));
    }
    e.v.assign(e.count * size_t(e.comps), 0.0);
    if (data)
      for (size_t i = 0; i < e.count; ++i)
        for (int c = 0; c < e.comps; ++c)
          e.v[i * e.comps + c] =
              component(data + i * stride + size_t(c) * cb, a.componentType, a.normalized);
    for (size_t s = 0; s < sparseCount; ++s) {
      const double target = component(sparseIdx + s * componentBytes(sparseType), sparseType, false);
      if (!(target < double(e.count)))
        failA(key(ap, "sparse.indices"), "index " + std::to_string(uint64_t(target)) +
                                             " (entry " + std::to_string(s) +
                                             ") is not below the count " + std::to_string(e.count));
      for (int c = 0; c < e.comps; ++c)
        e.v[size_t(target) * e.comps + c] =
            component(sparseVal + s * elemBytes + size_t(c) * cb, a.componentType, a.normalized);
    }
    return e;
  }

  /// Every value finite (NaN and Inf are not numbers a renderer can place).
  void checkFinite(const Elements& e, int accessor, const std::string& usePath,
                   double limit = INFINITY) const {
    for (size_t i = 0; i < e.v.size(); ++i) {
      if (!std::isfinite(e.v[i]))
        fail(usePath, "accessors[" + std::to_string(accessor) + "] element " +
                          std::to_string(i / e.comps) + " is not finite (NaN or Inf)");
      if (std::abs(e.v[i]) > limit)
        fail(usePath, "accessors[" + std::to_string(accessor) + "] element " +
                          std::to_string(i / e.comps) +
                          " is too large: coordinates must be within +-1e18");
    }
  }

  // -- meshes --

  /// Builds mesh `mi`'s primitives once (the first node that uses it) and returns the indices
  /// of their MeshDescs.
  const std::vector<uint32_t>& meshPrimitives(int mi) {
    auto it = builtMeshes_.find(mi);
    if (it != builtMeshes_.end()) return it->second;
    std::vector<uint32_t> built;
    const tinygltf::Mesh& gm = g_.meshes[size_t(mi)];
    for (size_t p = 0; p < gm.primitives.size(); ++p) {
      MeshDesc m;
      if (buildPrimitive(mi, p, m)) {
        built.push_back(uint32_t(out_.meshes.size()));
        out_.meshes.push_back(std::move(m));
      }
    }
    return builtMeshes_.emplace(mi, std::move(built)).first->second;
  }

  bool buildPrimitive(int mi, size_t pi, MeshDesc& m) {
    const tinygltf::Mesh& gm = g_.meshes[size_t(mi)];
    const tinygltf::Primitive& prim = gm.primitives[pi];
    const std::string path = idx(key(idx("meshes", size_t(mi)), "primitives"), pi);
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) {
      warnOnce("points and lines", key(path, "mode"),
               "points and lines are not rendered (a path tracer needs surfaces): skipped");
      return false;
    }
    if (mode > TINYGLTF_MODE_TRIANGLE_FAN)
      fail(key(path, "mode"), std::to_string(mode) + " is not a primitive mode (0 to 6)");
    if (!prim.targets.empty())
      warnOnce("morph targets", key(path, "targets"),
               "morph targets are not applied (the base shape is rendered)");
    const std::string attrPath = key(path, "attributes");
    const auto attr = [&](const char* name) -> int {
      const auto a = prim.attributes.find(name);
      return a == prim.attributes.end() ? -1 : a->second;
    };
    const int posA = attr("POSITION");
    if (posA < 0) {
      warn(path, "has no POSITION attribute: skipped");
      return false;
    }
    m.name = (gm.name.empty() ? idx("meshes", size_t(mi)) : gm.name) +
             (gm.primitives.size() > 1 ? "/" + std::to_string(pi) : "");
    m.field = path;
    m.instanced = true;
    {
      const std::string up = key(attrPath, "POSITION");
      const Elements e = readAccessor(posA, up, {TINYGLTF_TYPE_VEC3});
      checkFinite(e, posA, up, kMaxCoordinate);
      m.positions.resize(e.count);
      for (size_t i = 0; i < e.count; ++i) m.positions[i] = dvec3(e.at(i, 0), e.at(i, 1), e.at(i, 2));
    }
    const size_t n = m.positions.size();
    const auto sameCount = [&](const Elements& e, const std::string& up, int a) {
      if (e.count != n)
        fail(up, "accessors[" + std::to_string(a) + "] has " + std::to_string(e.count) +
                     " elements for " + std::to_string(n) + " positions");
    };
    if (int a = attr("NORMAL"); a >= 0) {
      const std::string up = key(attrPath, "NORMAL");
      const Elements e = readAccessor(a, up, {TINYGLTF_TYPE_VEC3});
      checkFinite(e, a, up);
      sameCount(e, up, a);
      m.normals.resize(n);
      for (size_t i = 0; i < n; ++i) m.normals[i] = vec3(e.at(i, 0), e.at(i, 1), e.at(i, 2));
    }
    std::vector<vec2>* uvs[2] = {&m.uv0, &m.uv1};
    for (int s = 0; s < 2; ++s) {
      const std::string name = "TEXCOORD_" + std::to_string(s);
      if (int a = attr(name.c_str()); a >= 0) {
        const std::string up = key(attrPath, name);
        const Elements e = readAccessor(a, up, {TINYGLTF_TYPE_VEC2});
        checkFinite(e, a, up);
        sameCount(e, up, a);
        uvs[s]->resize(n);
        for (size_t i = 0; i < n; ++i) (*uvs[s])[i] = vec2(e.at(i, 0), e.at(i, 1));
      }
    }
    if (int a = attr("COLOR_0"); a >= 0) {
      const std::string up = key(attrPath, "COLOR_0");
      const Elements e = readAccessor(a, up, {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4});
      checkFinite(e, a, up);
      sameCount(e, up, a);
      m.colors.resize(n);
      for (size_t i = 0; i < n; ++i)
        m.colors[i] = glm::vec4(e.at(i, 0), e.at(i, 1), e.at(i, 2), e.comps == 4 ? e.at(i, 3) : 1.0);
    }
    if (int a = attr("TANGENT"); a >= 0) {
      const std::string up = key(attrPath, "TANGENT");
      const Elements e = readAccessor(a, up, {TINYGLTF_TYPE_VEC4});
      checkFinite(e, a, up);
      sameCount(e, up, a);
      m.tangents.resize(n);
      for (size_t i = 0; i < n; ++i) {
        vec3 t(e.at(i, 0), e.at(i, 1), e.at(i, 2));
        const float l = glm::length(t);
        t = l > 0.f ? t / l : vec3(1.f, 0.f, 0.f);
        m.tangents[i] = glm::vec4(t, e.at(i, 3) < 0.0 ? -1.f : 1.f);
      }
    }
    for (const auto& [name, a] : prim.attributes)
      if (name.rfind("TEXCOORD_", 0) == 0 && name != "TEXCOORD_0" && name != "TEXCOORD_1")
        warnOnce("texcoord sets", key(attrPath, name),
                 "only TEXCOORD_0 and TEXCOORD_1 are read");
      else if (name.rfind("JOINTS_", 0) == 0)
        warnOnce("skins", key(attrPath, name), "skins are not applied (the bind pose is rendered)");

    // Triangles.
    std::vector<uint32_t> order;
    if (prim.indices >= 0) {
      const std::string ip = key(path, "indices");
      const Elements e = readAccessor(prim.indices, ip, {TINYGLTF_TYPE_SCALAR});
      const int ct = g_.accessors[size_t(prim.indices)].componentType;
      if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
          ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        fail(ip, "accessors[" + std::to_string(prim.indices) +
                     "]: indices must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
      order.resize(e.count);
      for (size_t i = 0; i < e.count; ++i) {
        const double v = e.v[i];
        if (!(v < double(n)))
          fail(ip, "accessors[" + std::to_string(prim.indices) + "] element " + std::to_string(i) +
                       ": index " + std::to_string(uint64_t(v)) + " is out of range (" +
                       std::to_string(n) + " vertices)");
        order[i] = uint32_t(v);
      }
    } else {
      order.resize(n);
      for (size_t i = 0; i < n; ++i) order[i] = uint32_t(i);
    }
    const auto add = [&](uint32_t a, uint32_t b, uint32_t c, bool skipDegenerate) {
      if (skipDegenerate && (a == b || b == c || a == c)) return;
      m.triangles.push_back(glm::uvec3(a, b, c));
    };
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (order.size() % 3 != 0)
        warn(path, std::to_string(order.size()) + " vertices is not a whole number of triangles: "
                       "the last " + std::to_string(order.size() % 3) + " ignored");
      m.triangles.reserve(order.size() / 3);
      for (size_t i = 0; i + 2 < order.size(); i += 3) add(order[i], order[i + 1], order[i + 2], false);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      // The spec's order keeps every triangle's winding: odd ones swap their first two.
      for (size_t i = 0; i + 2 < order.size(); ++i)
        add(order[i + (i % 2)], order[i + 1 - (i % 2)], order[i + 2], true);
    } else {
      for (size_t i = 1; i + 1 < order.size(); ++i) add(order[i], order[i + 1], order[0], true);
    }

    // Material, normals, tangents.
    if (prim.material >= 0) {
      checkIndex(prim.material, g_.materials, key(path, "material"), "materials");
      m.material = uint32_t(prim.material);
    } else {
      m.material = defaultMaterial();
    }
    fixNormals(m, path);
    const MaterialDesc& mat = out_.materials[m.material];
    if (mat.normalTexture.valid() && m.tangents.empty() && !m.normals.empty()) {
      const std::vector<vec2>& uv = mat.normalTexture.texCoord == 0 ? m.uv0 : m.uv1;
      if (!uv.empty()) m.tangents = generateTangents(m, uv);
    }
    return true;
  }

  /// Normalizes the shading normals. A zero (or denormal) normal takes the angle-free average
  /// of its triangles' geometric normals; if that is zero too the primitive loses its normals
  /// (flat shading, as for a primitive without them) with a warning.
  void fixNormals(MeshDesc& m, const std::string& path) {
    if (m.normals.empty()) return;
    std::vector<char> bad(m.normals.size(), 0);
    bool anyBad = false;
    for (size_t i = 0; i < m.normals.size(); ++i) {
      const float l = glm::length(m.normals[i]);
      if (l > 1e-20f && std::isfinite(l))
        m.normals[i] /= l;
      else
        bad[i] = 1, anyBad = true;
    }
    if (!anyBad) return;
    std::vector<dvec3> sum(m.normals.size(), dvec3(0.0));
    std::vector<char> used(m.normals.size(), 0);
    for (const glm::uvec3& t : m.triangles) {
      const dvec3 fn = glm::cross(m.positions[t[1]] - m.positions[t[0]],
                                  m.positions[t[2]] - m.positions[t[0]]);
      for (int k = 0; k < 3; ++k) {
        used[t[k]] = 1;
        if (bad[t[k]]) sum[t[k]] += fn;
      }
    }
    size_t replaced = 0;
    for (size_t i = 0; i < m.normals.size(); ++i) {
      if (!bad[i]) continue;
      const double l = glm::length(sum[i]);
      if (!(l > 0.0) || !std::isfinite(l)) {
        // A vertex of no triangle needs no normal; one of only degenerate triangles is lost.
        if (used[i]) {
          m.normals.clear();
          warn(key(path, "attributes.NORMAL"),
               "zero-length normals on degenerate triangles: the primitive is shaded flat");
          return;
        }
        m.normals[i] = vec3(0.f, 0.f, 1.f);
        continue;
      }
      m.normals[i] = vec3(sum[i] / l);
      ++replaced;
    }
    if (replaced)
      warn(key(path, "attributes.NORMAL"),
           std::to_string(replaced) + " zero-length normal(s) replaced by the face normal");
  }

  // -- the node hierarchy --

  glm::dmat4 localMatrix(const tinygltf::Node& node, const std::string& path) const {
    if (!node.matrix.empty()) {
      const std::vector<double> v = numbers(node.matrix, 16, key(path, "matrix"), -1e300, 1e300);
      return glm::make_mat4(v.data());  // column-major, as glTF stores it
    }
    glm::dmat4 t(1.0);
    if (!node.translation.empty()) {
      const auto v = numbers(node.translation, 3, key(path, "translation"), -1e300, 1e300);
      t = glm::translate(glm::dmat4(1.0), dvec3(v[0], v[1], v[2]));
    }
    if (!node.rotation.empty()) {
      const auto v = numbers(node.rotation, 4, key(path, "rotation"), -1e300, 1e300);
      glm::dquat q(v[3], v[0], v[1], v[2]);  // glTF stores x, y, z, w
      const double l = glm::length(q);
      if (!(l > 0.0) || !std::isfinite(l))
        fail(key(path, "rotation"), "is not a rotation (a zero quaternion)");
      t = t * glm::mat4_cast(q / l);
    }
    if (!node.scale.empty()) {
      const auto v = numbers(node.scale, 3, key(path, "scale"), -1e300, 1e300);
      t = glm::scale(t, dvec3(v[0], v[1], v[2]));
    }
    return t;
  }

  /// Every node has at most one parent and the parent links have no cycle; found without
  /// recursion, whatever the file's depth.
  std::vector<int> checkHierarchy() const {
    const size_t n = g_.nodes.size();
    std::vector<int> parent(n, -1);
    for (size_t i = 0; i < n; ++i) {
      const std::string cp = key(idx("nodes", i), "children");
      for (size_t k = 0; k < g_.nodes[i].children.size(); ++k) {
        const int c = g_.nodes[i].children[k];
        checkIndex(c, g_.nodes, idx(cp, k), "nodes");
        if (size_t(c) == i) fail(idx(cp, k), "nodes[" + std::to_string(i) + "] is its own child");
        if (parent[size_t(c)] >= 0)
          fail(idx(cp, k), "nodes[" + std::to_string(c) + "] has two parents: nodes[" +
                               std::to_string(parent[size_t(c)]) + "] and nodes[" +
                               std::to_string(i) + "]");
        parent[size_t(c)] = int(i);
      }
    }
    // Follow each node's parents: reaching a node of the walk in progress is a cycle.
    std::vector<uint8_t> state(n, 0);  // 0 unseen, 1 on the current walk, 2 done
    for (size_t i = 0; i < n; ++i) {
      int v = int(i);
      while (v >= 0 && state[size_t(v)] == 0) {
        state[size_t(v)] = 1;
        v = parent[size_t(v)];
      }
      if (v >= 0 && state[size_t(v)] == 1)
        fail(key(idx("nodes", size_t(v)), "children"),
             "the node hierarchy has a cycle through nodes[" + std::to_string(v) + "]");
      for (int w = int(i); w >= 0 && state[size_t(w)] == 1; w = parent[size_t(w)])
        state[size_t(w)] = 2;
    }
    return parent;
  }

  struct CameraNode {
    int node, camera;
    glm::dmat4 world;
  };

  void readScene() {
    const std::vector<int> parent = checkHierarchy();
    int si = opt_.scene >= 0 ? opt_.scene : std::max(g_.defaultScene, 0);
    if (g_.scenes.empty()) {
      if (opt_.scene >= 0) fail("scenes", "the file has no scenes, so no scene " +
                                              std::to_string(opt_.scene));
      warn("scenes", "the file has no scene: nothing to render");
      frameBounds();
      return;
    }
    if (size_t(si) >= g_.scenes.size())
      fail(opt_.scene >= 0 ? "scenes" : "scene",
           "scene " + std::to_string(si) + " does not exist (the file has " +
               std::to_string(g_.scenes.size()) + ")");
    const tinygltf::Scene& scene = g_.scenes[size_t(si)];
    const std::string sp = key(idx("scenes", size_t(si)), "nodes");
    std::vector<CameraNode> cameras;
    std::vector<char> seen(g_.nodes.size(), 0);
    // Depth-first, pre-order, children in their order: a stack of (node, parent's world).
    std::vector<std::pair<int, glm::dmat4>> stack;
    for (size_t k = scene.nodes.size(); k-- > 0;) {
      const int r = scene.nodes[k];
      checkIndex(r, g_.nodes, idx(sp, k), "nodes");
      if (parent[size_t(r)] >= 0)
        fail(idx(sp, k), "nodes[" + std::to_string(r) + "] is a scene root but a child of nodes[" +
                             std::to_string(parent[size_t(r)]) + "]");
      if (seen[size_t(r)]) fail(idx(sp, k), "nodes[" + std::to_string(r) + "] is listed twice");
      seen[size_t(r)] = 1;
      stack.emplace_back(r, glm::dmat4(1.0));
    }
    while (!stack.empty()) {
      const auto [ni, parentWorld] = stack.back();
      stack.pop_back();
      const tinygltf::Node& node = g_.nodes[size_t(ni)];
      const std::string np = idx("nodes", size_t(ni));
      const glm::dmat4 world = parentWorld * localMatrix(node, np);
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
          if (!std::isfinite(world[c][r]))
            fail(np, "its world matrix (the product of its ancestors') is not finite");
      const std::string name = node.name.empty() ? np : node.name;
      if (node.mesh >= 0) {
        checkIndex(node.mesh, g_.meshes, key(np, "mesh"), "meshes");
        if (node.skin >= 0)
          warnOnce("skins", key(np, "skin"), "skins are not applied (the bind pose is rendered)");
        for (uint32_t mesh : meshPrimitives(node.mesh))
          out_.instances.push_back(InstanceDesc{mesh, world, name});
      }
      if (node.camera >= 0) {
        checkIndex(node.camera, g_.cameras, key(np, "camera"), "cameras");
        cameras.push_back({ni, node.camera, world});
      }
      for (const auto& [ext, v] : node.extensions) {
        if (ext != "KHR_lights_punctual") {
          unsupportedExtension(ext, key(np, "extensions"));
          continue;
        }
        const std::string lp = key(key(np, "extensions"), ext);
        if (!v.IsObject() || !v.Has("light") || !v.Get("light").IsInt())
          fail(key(lp, "light"), "expected the index of a light");
        readLight(v.Get("light").GetNumberAsInt(), world, name, key(lp, "light"));
      }
      for (size_t k = node.children.size(); k-- > 0;)
        stack.emplace_back(node.children[k], world);
    }
    chooseCamera(cameras);
  }

  // KHR_lights_punctual states candela (lm/sr) for point and spot lights and lux (lm/m^2) for
  // directional ones. Blender 3.4's importer (add-on 3.4.50, io_scene_gltf2/blender/imp/
  // gltf2_blender_light.py, read for this: convert_lighting_mode 'SPEC', "Standard", the
  // default) sets a point or spot light's energy to intensity / PBR_WATTS_TO_LUMENS * 4 pi
  // watts (PBR_WATTS_TO_LUMENS = 683) and a sun's strength to lux / 683 W/m^2, the colour
  // separately. A Blender point light of P watts radiates P / (4 pi) W/sr, so the two meet at
  // I = colour * cd / 683 W/sr. (A Blender spot's watts are also counted over the full sphere,
  // so no cone factor enters.)
  void readLight(int li, const glm::dmat4& world, const std::string& nodeName,
                 const std::string& usePath) {
    checkIndex(li, g_.lights, usePath, "the KHR_lights_punctual lights");
    const tinygltf::Light& l = g_.lights[size_t(li)];
    const std::string lp = idx("extensions.KHR_lights_punctual.lights", size_t(li));
    std::vector<double> color = {1.0, 1.0, 1.0};
    if (!l.color.empty()) color = numbers(l.color, 3, key(lp, "color"), 0.0, 1e30);
    const double intensity = inRange(l.intensity, key(lp, "intensity"), 0.0, 1e30);
    const vec3 radiometric = vec3(float(color[0] * intensity / kLumensPerWatt),
                                  float(color[1] * intensity / kLumensPerWatt),
                                  float(color[2] * intensity / kLumensPerWatt));
    if (l.range > 0.0)
      warnOnce("light range", key(lp, "range"),
               "a light's range is ignored (the light falls off with the square of the distance "
               "everywhere, as in Cycles)");
    const std::string name = l.name.empty() ? nodeName : l.name;
    const dvec3 axis = dvec3(world * glm::dvec4(0.0, 0.0, -1.0, 0.0));
    const auto direction = [&]() {
      const double len = glm::length(axis);
      if (!(len > 0.0)) fail(usePath, "the node's world matrix collapses the light's direction");
      return vec3(axis / len);
    };
    if (l.type == "point" || l.type == "spot") {
      PointLightDesc p;
      p.name = name;
      p.position = dvec3(world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
      p.intensity = radiometric;
      if (l.type == "spot") {
        p.spot = true;
        p.direction = direction();
        const double inner = inRange(l.spot.innerConeAngle, key(lp, "spot.innerConeAngle"), 0.0,
                                     M_PI / 2);
        const double outer = inRange(l.spot.outerConeAngle, key(lp, "spot.outerConeAngle"), 0.0,
                                     M_PI / 2);
        if (!(inner < outer))
          fail(key(lp, "spot"), "innerConeAngle must be smaller than outerConeAngle");
        if (!(outer > 0.0)) fail(key(lp, "spot.outerConeAngle"), "must be greater than 0");
        p.innerConeAngle = float(inner);
        p.outerConeAngle = float(outer);
      }
      out_.pointLights.push_back(p);
    } else if (l.type == "directional") {
      DirectionalLightDesc d;
      d.name = name;
      d.direction = direction();
      d.irradiance = radiometric;
      out_.directionalLights.push_back(d);
    } else {
      fail(key(lp, "type"), "'" + l.type + "' is not a light type (point, spot, directional)");
    }
  }

  // -- the camera --

  void chooseCamera(const std::vector<CameraNode>& all) {
    std::vector<CameraNode> cams;
    for (const CameraNode& c : all) {
      const tinygltf::Camera& cam = g_.cameras[size_t(c.camera)];
      if (cam.type == "perspective")
        cams.push_back(c);
      else
        warnOnce("orthographic", idx("cameras", size_t(c.camera)),
                 "'" + cam.type + "' cameras are not supported: skipped");
    }
    const auto nodeName = [&](const CameraNode& c) {
      return g_.nodes[size_t(c.node)].name;
    };
    const CameraNode* chosen = nullptr;
    if (!opt_.camera.empty()) {
      for (const CameraNode& c : cams)
        if (!chosen && nodeName(c) == opt_.camera) chosen = &c;
      for (const CameraNode& c : cams)
        if (!chosen && g_.cameras[size_t(c.camera)].name == opt_.camera) chosen = &c;
      if (!chosen && opt_.camera.find_first_not_of("0123456789") == std::string::npos &&
          opt_.camera.size() < 10) {
        const size_t k = std::stoul(opt_.camera);
        if (k < cams.size()) chosen = &cams[k];
      }
      if (!chosen) {
        std::string list;
        for (size_t k = 0; k < cams.size(); ++k) {
          const CameraNode& c = cams[k];
          const std::string cn = g_.cameras[size_t(c.camera)].name;
          list += (k ? ", " : "") + std::to_string(k) + ": '" + nodeName(cams[k]) + "'" +
                  (cn.empty() ? "" : " (camera '" + cn + "')");
        }
        fail("cameras", "no camera '" + opt_.camera + "'; the scene's cameras: " +
                            (list.empty() ? "none" : list));
      }
    } else if (!cams.empty()) {
      chosen = &cams[0];
    }
    if (!chosen) {
      frameBounds();
      return;
    }
    const tinygltf::PerspectiveCamera& pc = g_.cameras[size_t(chosen->camera)].perspective;
    const std::string cp = idx("cameras", size_t(chosen->camera));
    const double yfov = inRange(pc.yfov, key(cp, "perspective.yfov"), 1e-5, 3.124);
    CameraSpec& cam = out_.camera;
    cam.eye = dvec3(chosen->world * glm::dvec4(0, 0, 0, 1));
    const dvec3 fwd(chosen->world * glm::dvec4(0, 0, -1, 0));
    const dvec3 up(chosen->world * glm::dvec4(0, 1, 0, 0));
    const std::string np = idx("nodes", size_t(chosen->node));
    if (!(glm::length(fwd) > 0.0) || !(glm::length(up) > 0.0) ||
        !(glm::length(glm::cross(glm::normalize(fwd), glm::normalize(up))) > 1e-6))
      fail(np, "the camera node's world matrix is degenerate (no view direction)");
    cam.lookAt = cam.eye + glm::normalize(fwd);
    cam.up = vec3(glm::normalize(up));
    cam.vfovDeg = float(yfov * 180.0 / M_PI);
    const int size = std::clamp(opt_.imageSize, 1, 16384);
    cam.width = cam.height = size;
    if (pc.aspectRatio > 0.0) {
      const double a = inRange(pc.aspectRatio, key(cp, "perspective.aspectRatio"), 1e-4, 1e4);
      if (a >= 1.0)
        cam.height = std::max(1, int(std::lround(size / a)));
      else
        cam.width = std::max(1, int(std::lround(size * a)));
    }
  }

  /// No camera: look at the centre of the world bounds from +Z, slightly above, so the
  /// bounding sphere fills the 40-degree view; a square image.
  void frameBounds() {
    dvec3 lo(INFINITY), hi(-INFINITY);
    std::map<uint32_t, std::pair<dvec3, dvec3>> local;
    for (const InstanceDesc& inst : out_.instances) {
      auto it = local.find(inst.mesh);
      if (it == local.end()) {
        dvec3 a(INFINITY), b(-INFINITY);
        for (const dvec3& p : out_.meshes[inst.mesh].positions) a = glm::min(a, p), b = glm::max(b, p);
        it = local.emplace(inst.mesh, std::make_pair(a, b)).first;
      }
      const auto& [a, b] = it->second;
      if (!(a.x <= b.x)) continue;
      for (int c = 0; c < 8; ++c) {
        const dvec3 corner(c & 1 ? b.x : a.x, c & 2 ? b.y : a.y, c & 4 ? b.z : a.z);
        const dvec3 w(inst.toWorld * glm::dvec4(corner, 1.0));
        lo = glm::min(lo, w), hi = glm::max(hi, w);
      }
    }
    CameraSpec& cam = out_.camera;
    cam.vfovDeg = 40.f;
    cam.up = vec3(0.f, 1.f, 0.f);
    cam.width = cam.height = std::clamp(opt_.imageSize, 1, 16384);
    dvec3 centre(0.0);
    double radius = 1.0;
    if (lo.x <= hi.x && std::isfinite(glm::length(hi - lo))) {
      centre = 0.5 * (lo + hi);
      radius = 0.5 * glm::length(hi - lo);
      if (!(radius > 0.0)) radius = 1.0;
    }
    const dvec3 dir = glm::normalize(dvec3(0.0, 0.25, 1.0));
    const double distance = radius / std::sin(0.5 * 40.0 * M_PI / 180.0);
    cam.lookAt = centre;
    cam.eye = centre + dir * distance;
  }

  const tinygltf::Model& g_;
  std::string file_;
  const GltfOptions& opt_;
  HookContext& hooks_;
  uint64_t maxZeroElements_ = 0;
  SceneDesc out_;
  std::set<std::string> warned_;
  std::vector<int32_t> textureMap_;
  std::map<int, std::vector<uint32_t>> builtMeshes_;
  int defaultMaterial_ = -1;
};

}  // namespace

bool isGltfPath(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".gltf" || ext == ".glb";
}

SceneDesc parseGltf(const std::string& bytes, const std::string& source,
                    const std::string& baseDir, const GltfOptions& options) {
  if (bytes.size() > kMaxFileBytes) throw SceneError(source, "", "larger than 1 GiB");
  const bool binary = isGlb(bytes);
  if (binary)
    checkGlb(bytes, source);
  else
    checkJsonDepth(source, bytes.data(), bytes.size());

  HookContext hooks;
  hooks.baseDir = baseDir;
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(loadImage, &hooks);
    loader.SetFsCallbacks({fileExists, expandPath, readWholeFile, writeWholeFile, &hooks});
    loader.SetPreserveImageChannels(true);
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data,
                                              unsigned(bytes.size()), baseDir)
                : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                             unsigned(bytes.size()), baseDir);
  } catch (const std::exception& e) {
    throw SceneError(source, "", std::string("cannot parse the glTF: ") + e.what());
  } catch (...) {
    throw SceneError(source, "", "cannot parse the glTF");
  }
  const auto trim = [](std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    for (char& c : s)
      if (c == '\n') c = ';';
    return s;
  };
  if (!ok || !err.empty()) {
    std::string problem = trim(err.empty() ? "tinygltf could not read it" : err);
    if (!hooks.unreadable.empty()) problem += " (file " + hooks.unreadable.front() + ")";
    // Compressed geometry is the usual cause of an unreadable accessor: say so.
    for (const char* ext : {"KHR_draco_mesh_compression", "EXT_meshopt_compression"})
      if (bytes.find(std::string("\"") + ext + "\"") != std::string::npos)
        problem += std::string(" (the file uses ") + ext +
                   ", compressed geometry that paprsek does not decode)";
    throw SceneError(source, "", problem);
  }
  SceneDesc desc = GltfReader(model, source, options, hooks, bytes.size()).read();
  // tinygltf's warnings that our own do not cover (a missing image is an error, below).
  if (!warn.empty() && warn.find("Failed to load external") == std::string::npos &&
      warn.find("File not found") == std::string::npos)
    desc.warnings.push_back(source + ": " + trim(warn));
  return desc;
}

SceneDesc loadGltfFile(const std::string& path, const GltfOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw SceneError(path, "", "file does not exist");
  if (!fs::is_regular_file(path, ec)) throw SceneError(path, "", "is not a regular file");
  const uint64_t size = fs::file_size(path, ec);
  if (ec) throw SceneError(path, "", "cannot read its size: " + ec.message());
  if (size > kMaxFileBytes) throw SceneError(path, "", "larger than 1 GiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, "", "cannot be opened");
  std::string bytes(size_t(size), '\0');
  in.read(bytes.data(), std::streamsize(size));
  if (size_t(in.gcount()) != size) throw SceneError(path, "", "cannot be read");
  std::string dir = fs::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  return parseGltf(bytes, path, dir, options);
}

void appendGltf(SceneDesc& into, SceneDesc gltf, const glm::dmat4& transform) {
  const uint32_t materials = uint32_t(into.materials.size());
  const uint32_t images = uint32_t(into.images.size());
  const int32_t textures = int32_t(into.textures.size());
  const uint32_t meshes = uint32_t(into.meshes.size());
  for (Image& i : gltf.images) into.images.push_back(std::move(i));
  for (TextureDesc t : gltf.textures) {
    t.image += images;
    into.textures.push_back(t);
  }
  for (MaterialDesc m : gltf.materials) {
    for (TextureRef* r : {&m.baseColorTexture, &m.metallicRoughnessTexture, &m.normalTexture,
                          &m.emissiveTexture, &m.transmissionTexture})
      if (r->valid()) r->texture += textures;
    into.materials.push_back(std::move(m));
  }
  for (MeshDesc& m : gltf.meshes) {
    m.material += materials;
    into.meshes.push_back(std::move(m));
  }
  for (InstanceDesc i : gltf.instances) {
    i.mesh += meshes;
    i.toWorld = transform * i.toWorld;
    into.instances.push_back(std::move(i));
  }
  const glm::dmat3 linear(transform);
  for (PointLightDesc p : gltf.pointLights) {
    p.position = dvec3(transform * glm::dvec4(p.position, 1.0));
    const dvec3 d = linear * dvec3(p.direction);
    if (glm::length(d) > 0.0) p.direction = vec3(glm::normalize(d));
    into.pointLights.push_back(p);
  }
  for (DirectionalLightDesc l : gltf.directionalLights) {
    const dvec3 d = linear * dvec3(l.direction);
    if (glm::length(d) > 0.0) l.direction = vec3(glm::normalize(d));
    into.directionalLights.push_back(l);
  }
  for (std::string& w : gltf.warnings) into.warnings.push_back(std::move(w));
}

}  // namespace paprsek
