// The glTF loader's own parts, shared by its files and by nothing else (the loader's interface
// is gltf_loader.h). What each file owns:
//   gltf_file.cpp       the bytes before tinygltf parses them (JSON depth, the GLB layout) and
//                       tinygltf's hooks: size-limited file reads, images decoded by our decoders
//   gltf_accessors.cpp  buffer views and accessors (strides, sparse substitution, normalized
//                       components), every count and offset checked against the file
//   gltf_materials.cpp  images, samplers, textures, texture transforms and the metallic-
//                       roughness materials with their extensions
//   gltf_meshes.cpp     primitives to MeshDescs: attributes, triangles of every mode, normals
//                       repaired, tangents generated for normal maps
//   gltf_nodes.cpp      the node hierarchy, instances, KHR_lights_punctual lights, the camera
//   gltf_loader.cpp     the reader's frame (warnings, extensions) and the public functions:
//                       loading, parsing and appending a glTF scene
// GltfReader turns a parsed tinygltf::Model into a SceneDesc; its members are defined in the
// files above, each under the same section name as here.
#pragma once

#include <tiny_gltf.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <glm/mat4x4.hpp>
#include <initializer_list>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "io/image_decode.h"
#include "scene/gltf_loader.h"
#include "scene/scene_desc.h"
#include "scene/scene_error.h"

namespace paprsek::gltf_detail {

using tinygltf::Value;

// Limits on what a file may state. The JSON of a .gltf (or a .glb's JSON chunk) is parsed by
// nlohmann::json inside tinygltf, which recurses once per nesting level: the depth is checked
// first, without recursion. Files (the .gltf/.glb, its .bin buffers and images) above the size
// cap are refused before they are read; tinygltf takes lengths as 32-bit integers anyway.
constexpr int kMaxJsonDepth = 64;
constexpr uint64_t kMaxFileBytes = uint64_t(1) << 30;
// Accessors count vertices and indices addressed by uint32_t, and the byte arithmetic in
// readAccessor (offset + stride * count) stays far from overflow under this bound.
constexpr uint64_t kMaxCount = uint64_t(1) << 31;
// An accessor without a buffer view is zeros (plus its sparse substitutions): the file holds
// none of its bytes, so its count is bounded by the file's size instead (a million elements
// free, then one per byte of file), lest a 200-byte file ask for gigabytes.
constexpr uint64_t kFreeZeroElements = uint64_t(1) << 20;
// Same bound as the JSON format's (scene_loader.cpp): products of two coordinates in float.
constexpr double kMaxCoordinate = 1e18;
// KHR_lights_punctual gives candela (point, spot) and lux (directional): photometric units.
// Divided by 683 lm/W they become radiometric W/sr and W/m^2, the rule of Blender's importer;
// see GltfReader::readLight.
constexpr double kLumensPerWatt = 683.0;

/// JSON paths for messages: `path[i]` and `path.k`.
inline std::string idx(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}
inline std::string key(const std::string& path, const std::string& k) {
  return path.empty() ? k : path + "." + k;
}

// ---- before tinygltf sees the bytes (gltf_file.cpp) ----

/// Throws unless the JSON text nests at most kMaxJsonDepth levels.
void checkJsonDepth(const std::string& source, const char* text, size_t size);
/// Checks a .glb's header and chunk table (the spec's "Binary glTF layout") and the JSON
/// chunk's depth, so tinygltf only ever sees a consistent file.
void checkGlb(const std::string& bytes, const std::string& source);
bool isGlb(const std::string& bytes);

// ---- tinygltf's hooks: files and images (gltf_file.cpp) ----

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

// tinygltf's FsCallbacks and image loader; `user` is the HookContext.
bool fileExists(const std::string& path, void* user);
std::string expandPath(const std::string& path, void* user);
bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void* user);
bool writeWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                    void*);
bool loadImage(tinygltf::Image* image, int index, std::string*, std::string*, int, int,
               const unsigned char* bytes, int size, void* user);

// ---- accessors (gltf_accessors.cpp) ----

/// An accessor's elements, converted to double: `comps` per element, `count` elements.
struct Elements {
  std::vector<double> v;
  int comps = 0;
  size_t count = 0;
  double at(size_t i, int c) const { return v[i * size_t(comps) + size_t(c)]; }
};

// ---- the model to a SceneDesc ----

class GltfReader {
 public:
  GltfReader(const tinygltf::Model& model, std::string file, const GltfOptions& options,
             HookContext& hooks, uint64_t fileBytes);

  SceneDesc read();

 private:
  // -- messages and extensions (gltf_loader.cpp) --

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
  void unsupportedExtension(const std::string& name, const std::string& path);
  void readExtensionLists();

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

  // -- images, textures, materials (gltf_materials.cpp) --

  void readImages();
  void readTextures();
  TextureRef textureRef(int index, int texCoord, const tinygltf::ExtensionMap& ext,
                        const std::string& path);
  void readMaterials();
  /// A textureInfo inside an extension (tinygltf leaves those as generic Values).
  TextureRef extTextureRef(const Value& v, const std::string& path);
  uint32_t defaultMaterial();

  // -- accessors (gltf_accessors.cpp) --

  /// A view's bytes, checked against its buffer.
  std::pair<const uint8_t*, size_t> viewBytes(int view, const std::string& usePath) const;
  /// Accessor `index`'s elements, everything checked against what the file holds before the
  /// result is allocated. `usePath` is where the file uses it (for messages); `types` the
  /// accessor types allowed there.
  Elements readAccessor(int index, const std::string& usePath, std::initializer_list<int> types);
  /// Every value finite (NaN and Inf are not numbers a renderer can place).
  void checkFinite(const Elements& e, int accessor, const std::string& usePath,
                   double limit = INFINITY) const;

  // -- meshes (gltf_meshes.cpp) --

  /// Builds mesh `mi`'s primitives once (the first node that uses it) and returns the indices
  /// of their MeshDescs.
  const std::vector<uint32_t>& meshPrimitives(int mi);
  bool buildPrimitive(int mi, size_t pi, MeshDesc& m);
  /// Normalizes the shading normals. A zero (or denormal) normal takes the angle-free average
  /// of its triangles' geometric normals; if that is zero too the primitive loses its normals
  /// (flat shading, as for a primitive without them) with a warning.
  void fixNormals(MeshDesc& m, const std::string& path);

  // -- the node hierarchy, lights, the camera (gltf_nodes.cpp) --

  struct CameraNode {
    int node, camera;
    glm::dmat4 world;
  };

  glm::dmat4 localMatrix(const tinygltf::Node& node, const std::string& path) const;
  /// Every node has at most one parent and the parent links have no cycle; found without
  /// recursion, whatever the file's depth.
  std::vector<int> checkHierarchy() const;
  void readScene();
  void readLight(int li, const glm::dmat4& world, const std::string& nodeName,
                 const std::string& usePath);
  void chooseCamera(const std::vector<CameraNode>& all);
  /// No camera: look at the centre of the world bounds from +Z, slightly above, so the
  /// bounding sphere fills the 40-degree view; a square image.
  void frameBounds();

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

}  // namespace paprsek::gltf_detail
