#include "scene/scene_loader.h"

#include <tiny_obj_loader.h>

#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "io/atomic_file.h"
#include "io/io_error.h"
#include "io/rgb_image.h"
#include "scene/gltf_loader.h"
#include "scene/json_parse.h"
#include "scene/scene_error.h"

namespace paprsek {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

const char* typeName(const json& j) { return j.type_name(); }

// Scene coordinates (after re-centring) are rounded to float and multiplied in pairs by the
// intersectors, so their magnitude must stay well below sqrt(FLT_MAX) ~ 1.8e19.
constexpr double kMaxCoordinate = 1e18;

/// " (did you mean 'x'?)" for the candidate within two edits of `word`, else "".
template <typename Names>
std::string didYouMean(const std::string& word, const Names& candidates) {
  std::string best;
  size_t bestD = 3;
  for (const auto& c : candidates) {
    const size_t d = editDistance(word, c);
    if (d < bestD) bestD = d, best = c;
  }
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

/// Reads values out of the JSON tree, checking types, ranges and unknown keys; every failure
/// throws a SceneError with the field's path.
class Reader {
 public:
  Reader(std::string file, std::string baseDir)
      : file_(std::move(file)), baseDir_(std::move(baseDir)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& problem) const {
    throw SceneError(file_, path, problem);
  }
  const std::string& file() const { return file_; }

  static std::string key(const std::string& path, const std::string& k) {
    return path.empty() ? k : path + "." + k;
  }
  static std::string index(const std::string& path, size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

  void expectObject(const json& j, const std::string& path) const {
    if (!j.is_object()) fail(path, std::string("expected an object, found ") + typeName(j));
  }
  void expectArray(const json& j, const std::string& path) const {
    if (!j.is_array()) fail(path, std::string("expected an array, found ") + typeName(j));
  }

  void checkKeys(const json& obj, const std::string& path,
                 std::initializer_list<const char*> allowed) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || it.key() == a;
      if (ok) continue;
      std::string list;
      for (const char* a : allowed) (list += list.empty() ? "" : ", ") += a;
      fail(key(path, it.key()),
           "unknown key" + didYouMean(it.key(), allowed) + "; allowed here: " + list);
    }
  }

  const json& require(const json& obj, const std::string& path, const char* k) const {
    const auto it = obj.find(k);
    if (it == obj.end()) fail(key(path, k), "missing");
    return *it;
  }
  const json* optional(const json& obj, const char* k) const {
    const auto it = obj.find(k);
    return it == obj.end() ? nullptr : &*it;
  }

  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, std::string("expected a number, found ") + typeName(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "must be finite");
    return v;
  }
  double number(const json& j, const std::string& path, double lo, double hi,
                const char* what = nullptr) const {
    const double v = number(j, path);
    if (v < lo || v > hi) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%.9g is out of range [%.9g, %.9g]", v, lo, hi);
      fail(path, what ? std::string(what) + ": " + buf : buf);
    }
    return v;
  }
  int integer(const json& j, const std::string& path, long long lo, long long hi) const {
    if (!j.is_number_integer())
      fail(path, std::string("expected an integer, found ") +
                     (j.is_number() ? "a fractional number" : typeName(j)));
    const long long v = j.is_number_unsigned()
                            ? (long long)std::min<uint64_t>(j.get<uint64_t>(), uint64_t(INT64_MAX))
                            : j.get<long long>();
    if (v < lo || v > hi)
      fail(path, std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
    return int(v);
  }
  std::string string(const json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, std::string("expected a string, found ") + typeName(j));
    return j.get<std::string>();
  }
  bool boolean(const json& j, const std::string& path) const {
    if (!j.is_boolean()) fail(path, std::string("expected true or false, found ") + typeName(j));
    return j.get<bool>();
  }
  dvec3 vec3d(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3)
      fail(path, std::string("expected an array of 3 numbers, found ") +
                     (j.is_array() ? "an array of " + std::to_string(j.size()) : typeName(j)));
    return dvec3(number(j[0], index(path, 0)), number(j[1], index(path, 1)),
                 number(j[2], index(path, 2)));
  }
  /// A point or direction: every coordinate within +-kMaxCoordinate.
  dvec3 position(const json& j, const std::string& path) const {
    const dvec3 v = vec3d(j, path);
    for (int c = 0; c < 3; ++c)
      if (std::abs(v[c]) > kMaxCoordinate) fail(index(path, c), tooLarge(v[c]));
    return v;
  }
  static std::string tooLarge(double v) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "%.9g is too large: coordinates must be within +-1e18 (products of two "
                  "coordinates must fit in single precision)",
                  v);
    return buf;
  }
  /// An RGB colour with every component in [lo, hi].
  vec3 color(const json& j, const std::string& path, double lo, double hi) const {
    const dvec3 v = vec3d(j, path);
    for (int c = 0; c < 3; ++c)
      if (v[c] < lo || v[c] > hi) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "%.9g is out of range [%.9g, %.9g]", v[c], lo, hi);
        fail(index(path, c), buf);
      }
    return vec3(v);
  }
  std::string resolve(const std::string& rel) const {
    const fs::path p(rel);
    return (p.is_absolute() || baseDir_.empty() ? p : fs::path(baseDir_) / p).string();
  }

 private:
  std::string file_, baseDir_;
};

void readCamera(const Reader& r, const json& j, CameraSpec& cam) {
  const std::string path = "camera";
  r.expectObject(j, path);
  r.checkKeys(j, path, {"eye", "look_at", "up", "vfov", "width", "height"});
  cam.eye = r.position(r.require(j, path, "eye"), "camera.eye");
  cam.lookAt = r.position(r.require(j, path, "look_at"), "camera.look_at");
  if (const json* up = r.optional(j, "up")) cam.up = vec3(r.position(*up, "camera.up"));
  cam.vfovDeg = float(r.number(r.require(j, path, "vfov"), "camera.vfov", 1e-3, 179.0));
  cam.width = r.integer(r.require(j, path, "width"), "camera.width", 1, 16384);
  cam.height = r.integer(r.require(j, path, "height"), "camera.height", 1, 16384);
  const dvec3 fwd = cam.lookAt - cam.eye;
  if (!(glm::length(fwd) > 0.0)) r.fail("camera.look_at", "equals camera.eye");
  const dvec3 up(cam.up);
  if (!(glm::length(up) > 0.0)) r.fail("camera.up", "is the zero vector");
  if (!(glm::length(glm::cross(glm::normalize(fwd), glm::normalize(up))) > 1e-6))
    r.fail("camera.up", "is parallel to the viewing direction");
}

MaterialDesc readMaterial(const Reader& r, const json& j, const std::string& path) {
  r.expectObject(j, path);
  MaterialDesc m;
  m.name = r.string(r.require(j, path, "name"), Reader::key(path, "name"));
  if (m.name.empty()) r.fail(Reader::key(path, "name"), "must not be empty");
  const std::string type = r.string(r.require(j, path, "type"), Reader::key(path, "type"));
  const auto emission = [&] {
    if (const json* e = r.optional(j, "emission"))
      m.emission = r.color(*e, Reader::key(path, "emission"), 0.0, 1e30);
    if (const json* t = r.optional(j, "two_sided"))
      m.twoSidedEmission = r.boolean(*t, Reader::key(path, "two_sided"));
  };
  if (type == "lambert") {
    r.checkKeys(j, path, {"name", "type", "albedo", "emission", "two_sided"});
    m.type = MaterialType::Lambert;
    m.albedo = r.color(r.require(j, path, "albedo"), Reader::key(path, "albedo"), 0.0, 1.0);
    emission();
  } else if (type == "emitter") {
    r.checkKeys(j, path, {"name", "type", "emission", "two_sided"});
    m.type = MaterialType::Lambert;  // black: emitters do not reflect
    r.require(j, path, "emission");
    emission();
  } else if (type == "ggx") {
    r.checkKeys(j, path, {"name", "type", "specular", "alpha", "emission", "two_sided"});
    m.type = MaterialType::Ggx;
    m.specular = r.color(r.require(j, path, "specular"), Reader::key(path, "specular"), 0.0, 1.0);
    m.alpha = float(r.number(r.require(j, path, "alpha"), Reader::key(path, "alpha"), 1e-4, 1.0));
    emission();
  } else if (type == "mirror") {
    r.checkKeys(j, path, {"name", "type", "specular", "emission", "two_sided"});
    m.type = MaterialType::Mirror;
    m.specular = r.color(r.require(j, path, "specular"), Reader::key(path, "specular"), 0.0, 1.0);
    emission();
  } else {
    r.fail(Reader::key(path, "type"),
           "'" + type + "' is not a material type (lambert, emitter, ggx, mirror)");
  }
  return m;
}

uint32_t materialRef(const Reader& r, const json& j, const std::string& path,
                     const std::map<std::string, uint32_t>& byName) {
  const std::string field = Reader::key(path, "material");
  const std::string name = r.string(r.require(j, path, "material"), field);
  const auto it = byName.find(name);
  if (it == byName.end()) r.fail(field, "no material named '" + name + "'");
  return it->second;
}

void readInlineMesh(const Reader& r, const json& j, const std::string& path, MeshDesc& m) {
  const json& verts = r.require(j, path, "vertices");
  const std::string vp = Reader::key(path, "vertices");
  r.expectArray(verts, vp);
  for (size_t i = 0; i < verts.size(); ++i)
    m.positions.push_back(r.position(verts[i], Reader::index(vp, i)));
  if (const json* normals = r.optional(j, "normals")) {
    const std::string np = Reader::key(path, "normals");
    r.expectArray(*normals, np);
    if (normals->size() != verts.size())
      r.fail(np, "has " + std::to_string(normals->size()) + " entries for " +
                     std::to_string(verts.size()) + " vertices");
    for (size_t i = 0; i < normals->size(); ++i)
      m.normals.push_back(vec3(r.vec3d((*normals)[i], Reader::index(np, i))));
  }
  const json& tris = r.require(j, path, "triangles");
  const std::string tp = Reader::key(path, "triangles");
  r.expectArray(tris, tp);
  if (m.positions.empty() && !tris.empty()) r.fail(vp, "is empty, but triangles use vertices");
  const long long maxIndex = (long long)m.positions.size() - 1;
  for (size_t i = 0; i < tris.size(); ++i) {
    const std::string ip = Reader::index(tp, i);
    if (!tris[i].is_array() || tris[i].size() != 3)
      r.fail(ip, "expected an array of 3 vertex indices");
    glm::uvec3 t;
    for (int k = 0; k < 3; ++k)
      t[k] = uint32_t(r.integer(tris[i][k], Reader::index(ip, k), 0, maxIndex));
    m.triangles.push_back(t);
  }
}

// Checks what tinyobjloader lets through silently: it reads "nan" and "inf" coordinates as 0,
// drops polygons with an out-of-range vertex index and keeps triangles with one. Faces may
// use an index only once the vertex exists (negative indices count back from the last one).
void checkObjText(const Reader& r, const std::string& text, const std::string& path,
                  const std::string& field) {
  const auto failAt = [&](size_t line, const std::string& problem) {
    r.fail(field, "OBJ '" + path + "' line " + std::to_string(line) + ": " + problem);
  };
  // Count every vertex first: a face may name a vertex defined after it (tinyobjloader
  // resolves positive indices at the end).
  long long vertices = 0;
  struct Face {
    size_t line;
    std::string_view entries;
    long long verticesBefore;
  };
  std::vector<Face> faces;
  size_t line = 1;
  for (size_t pos = 0; pos < text.size(); ++line) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view l(text.data() + pos, end - pos);
    pos = end + 1;
    while (!l.empty() && (l.front() == ' ' || l.front() == '\t')) l.remove_prefix(1);
    if (l.size() < 2 || (l[1] != ' ' && l[1] != '\t')) continue;
    if (l[0] == 'f') faces.push_back({line, l.substr(2), vertices});
    if (l[0] != 'v') continue;
    ++vertices;
    std::string tokens(l.substr(2));
    char* cur = tokens.data();
    for (int k = 0; k < 3; ++k) {
      char* next = nullptr;
      const double v = std::strtod(cur, &next);
      if (next == cur) failAt(line, "vertex has fewer than 3 coordinates");
      if (!std::isfinite(v)) failAt(line, "vertex coordinate is not finite (NaN or Inf)");
      if (std::abs(v) > kMaxCoordinate) failAt(line, Reader::tooLarge(v));
      cur = next;
    }
  }
  for (const Face& f : faces) {
    const std::string tokens(f.entries);
    const char* cur = tokens.c_str();
    for (;;) {
      while (*cur == ' ' || *cur == '\t' || *cur == '\r') ++cur;
      if (!*cur || *cur == '#') break;
      char* next = nullptr;
      const long long idx = std::strtoll(cur, &next, 10);
      if (next == cur) failAt(f.line, "face entry is not a vertex index");
      if (idx == 0 || idx > vertices || idx < -f.verticesBefore)
        failAt(f.line,
               "face vertex index " + std::to_string(idx) + " is out of range (the file has " +
                   std::to_string(vertices) + " vertices" +
                   (idx < 0 ? ", " + std::to_string(f.verticesBefore) + " before it)" : ")"));
      cur = next;
      while (*cur && *cur != ' ' && *cur != '\t' && *cur != '\r') ++cur;  // skip /vt/vn
    }
  }
}

void readObj(const Reader& r, const std::string& file, const std::string& field, MeshDesc& m) {
  const std::string path = r.resolve(file);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) r.fail(field, "OBJ file '" + path + "' does not exist");
  std::string text;
  try {
    text = readFile(path);
  } catch (const IoError& e) {
    r.fail(field, e.what());
  }
  checkObjText(r, text, path, field);
  tinyobj::ObjReaderConfig cfg;
  cfg.triangulate = true;
  cfg.vertex_color = false;
  cfg.mtl_search_path = "";  // materials come from the scene file
  tinyobj::ObjReader obj;
  if (!obj.ParseFromString(text, "", cfg))
    r.fail(field, "cannot read OBJ '" + path + "': " + obj.Error());
  const tinyobj::attrib_t& a = obj.GetAttrib();
  if (a.vertices.size() % 3 != 0) r.fail(field, "OBJ '" + path + "' has malformed vertices");
  const size_t nv = a.vertices.size() / 3;
  for (size_t i = 0; i < nv; ++i) {
    const dvec3 p(a.vertices[3 * i], a.vertices[3 * i + 1], a.vertices[3 * i + 2]);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      r.fail(field,
             "OBJ '" + path + "': vertex " + std::to_string(i + 1) + " is not finite (NaN or Inf)");
    m.positions.push_back(p);
  }
  // Shading normals only if every corner has one; they are re-indexed per vertex position
  // (a corner's normal wins), which keeps flat OBJ meshes flat.
  bool allNormals = !a.normals.empty();
  for (const auto& shape : obj.GetShapes())
    for (const auto& idx : shape.mesh.indices) allNormals = allNormals && idx.normal_index >= 0;
  if (allNormals) m.normals.assign(nv, vec3(0.f));
  for (const auto& shape : obj.GetShapes()) {
    const auto& idx = shape.mesh.indices;
    for (size_t f = 0; f + 2 < idx.size(); f += 3) {
      glm::uvec3 t;
      for (int k = 0; k < 3; ++k) {
        const int vi = idx[f + k].vertex_index;
        if (vi < 0 || size_t(vi) >= nv)
          r.fail(field,
                 "OBJ '" + path + "': face index out of range in shape '" + shape.name + "'");
        t[k] = uint32_t(vi);
        if (allNormals) {
          const int ni = idx[f + k].normal_index;
          if (ni < 0 || 3 * size_t(ni) + 2 >= a.normals.size())
            r.fail(field, "OBJ '" + path + "': normal index out of range");
          const vec3 n(a.normals[3 * ni], a.normals[3 * ni + 1], a.normals[3 * ni + 2]);
          if (!isFinite(n)) r.fail(field, "OBJ '" + path + "': a normal is not finite");
          m.normals[vi] = n;
        }
      }
      m.triangles.push_back(t);
    }
  }
  if (m.triangles.empty()) r.fail(field, "OBJ '" + path + "' has no faces");
}

// A `gltf` shape's placement: "matrix" (16 numbers, column-major as in glTF), or any of
// "translate" [x, y, z], "rotate" [x, y, z] (Euler angles in degrees, applied about X first,
// then Y, then Z, all about the fixed world axes) and "scale" (a number or [x, y, z]), composed
// as translate * rotate * scale.
glm::dmat4 readTransform(const Reader& r, const json& j, const std::string& path) {
  r.expectObject(j, path);
  if (const json* m = r.optional(j, "matrix")) {
    r.checkKeys(j, path, {"matrix"});
    const std::string mp = Reader::key(path, "matrix");
    if (!m->is_array() || m->size() != 16) r.fail(mp, "expected an array of 16 numbers");
    double v[16];
    for (size_t i = 0; i < 16; ++i) v[i] = r.number((*m)[i], Reader::index(mp, i), -1e18, 1e18);
    const glm::dmat4 t = glm::make_mat4(v);
    const double det = glm::determinant(glm::dmat3(t));
    if (!(std::abs(det) > 1e-30) || !std::isfinite(det)) r.fail(mp, "is not invertible");
    return t;
  }
  r.checkKeys(j, path, {"matrix", "translate", "rotate", "scale"});
  glm::dmat4 t(1.0);
  if (const json* tr = r.optional(j, "translate"))
    t = glm::translate(t, r.position(*tr, Reader::key(path, "translate")));
  if (const json* rot = r.optional(j, "rotate")) {
    const dvec3 deg = r.vec3d(*rot, Reader::key(path, "rotate"));
    for (int c = 0; c < 3; ++c)
      if (std::abs(deg[c]) > 1e6) r.fail(Reader::index(Reader::key(path, "rotate"), c), "too large");
    const dvec3 rad = glm::radians(deg);
    // X first, then Y, then Z: the rightmost factor acts first.
    t = glm::rotate(t, rad.z, dvec3(0, 0, 1));
    t = glm::rotate(t, rad.y, dvec3(0, 1, 0));
    t = glm::rotate(t, rad.x, dvec3(1, 0, 0));
  }
  if (const json* sc = r.optional(j, "scale")) {
    const std::string sp = Reader::key(path, "scale");
    const dvec3 s = sc->is_number() ? dvec3(r.number(*sc, sp)) : r.vec3d(*sc, sp);
    for (int c = 0; c < 3; ++c)
      if (!(std::abs(s[c]) > 1e-12 && std::abs(s[c]) < 1e12))
        r.fail(sc->is_number() ? sp : Reader::index(sp, c),
               "must be non-zero and within +-1e12");
    t = glm::scale(t, s);
  }
  return t;
}

void readGltfShape(const Reader& r, const json& j, const std::string& path, SceneDesc& scene) {
  r.checkKeys(j, path, {"type", "name", "file", "transform"});
  const std::string fp = Reader::key(path, "file");
  const std::string file = r.resolve(r.string(r.require(j, path, "file"), fp));
  glm::dmat4 transform(1.0);
  if (const json* t = r.optional(j, "transform"))
    transform = readTransform(r, *t, Reader::key(path, "transform"));
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) r.fail(fp, "glTF file '" + file + "' does not exist");
  SceneDesc gltf;
  try {
    gltf = loadGltfFile(file);
  } catch (const SceneError& e) {
    r.fail(fp, e.what());
  }
  appendGltf(scene, std::move(gltf), transform);
}

void readShape(const Reader& r, const json& j, const std::string& path,
               const std::map<std::string, uint32_t>& materials, SceneDesc& scene) {
  r.expectObject(j, path);
  const std::string type = r.string(r.require(j, path, "type"), Reader::key(path, "type"));
  if (type == "gltf") {
    readGltfShape(r, j, path, scene);
    return;
  }
  std::string name = path;
  if (const json* n = r.optional(j, "name")) name = r.string(*n, Reader::key(path, "name"));
  if (type == "sphere") {
    r.checkKeys(j, path, {"type", "name", "material", "center", "radius"});
    SphereDesc s;
    s.name = name;
    s.field = path;
    s.material = materialRef(r, j, path, materials);
    s.center = r.position(r.require(j, path, "center"), Reader::key(path, "center"));
    s.radius = r.number(r.require(j, path, "radius"), Reader::key(path, "radius"));
    if (s.radius > kMaxCoordinate) r.fail(Reader::key(path, "radius"), Reader::tooLarge(s.radius));
    if (!(s.radius > 0.0)) r.fail(Reader::key(path, "radius"), "must be greater than zero");
    scene.spheres.push_back(s);
    return;
  }
  MeshDesc m;
  m.name = name;
  m.field = path;
  if (type == "mesh") {
    r.checkKeys(j, path, {"type", "name", "material", "vertices", "normals", "triangles"});
    m.material = materialRef(r, j, path, materials);
    readInlineMesh(r, j, path, m);
  } else if (type == "quad") {
    r.checkKeys(j, path, {"type", "name", "material", "vertices"});
    m.material = materialRef(r, j, path, materials);
    const json& v = r.require(j, path, "vertices");
    const std::string vp = Reader::key(path, "vertices");
    if (!v.is_array() || v.size() != 4) r.fail(vp, "a quad needs exactly 4 vertices");
    for (size_t i = 0; i < 4; ++i) m.positions.push_back(r.position(v[i], Reader::index(vp, i)));
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
  } else if (type == "obj") {
    r.checkKeys(j, path, {"type", "name", "material", "file"});
    m.material = materialRef(r, j, path, materials);
    const std::string fp = Reader::key(path, "file");
    readObj(r, r.string(r.require(j, path, "file"), fp), fp, m);
  } else {
    r.fail(Reader::key(path, "type"),
           "'" + type + "' is not a shape type (mesh, quad, obj, sphere, gltf)");
  }
  scene.meshes.push_back(std::move(m));
}

void readEnvironment(const Reader& r, const json& j, SceneDesc& scene) {
  const std::string path = "environment";
  r.expectObject(j, path);
  r.checkKeys(j, path, {"file", "scale", "rotation"});
  EnvironmentDesc env;
  const std::string fileField = Reader::key(path, "file");
  env.file = r.resolve(r.string(r.require(j, path, "file"), fileField));
  float scale = 1.f;
  if (const json* s = r.optional(j, "scale"))
    scale = float(r.number(*s, Reader::key(path, "scale"), 0.0, 1e30));
  if (const json* rot = r.optional(j, "rotation"))
    env.rotationDeg = float(r.number(*rot, Reader::key(path, "rotation"), -1e6, 1e6));
  std::error_code ec;
  if (!fs::is_regular_file(env.file, ec))
    r.fail(fileField, "image '" + env.file + "' does not exist");
  RgbImage img;
  try {
    img = loadRgbImage(env.file);
  } catch (const IoError& e) {
    r.fail(fileField, e.what());
  }
  EnvironmentDesc loaded = environmentFromImage(std::move(img), env.file, scale, r.file(),
                                                fileField, scene.warnings);
  loaded.rotationDeg = env.rotationDeg;
  scene.environment = std::move(loaded);
}

}  // namespace

EnvironmentDesc environmentFromImage(RgbImage img, const std::string& imageName, float scale,
                                     const std::string& source, const std::string& field,
                                     std::vector<std::string>& warnings) {
  if (img.width < 1 || img.height < 1 || size_t(img.width) * img.height > (size_t(1) << 27))
    throw SceneError(source, field, "image '" + imageName + "' has an unsupported size");
  size_t negative = 0;
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    vec3& t = img.pixels[i];
    if (!isFinite(t))
      throw SceneError(source, field,
                       "image '" + imageName + "': texel (" + std::to_string(i % img.width) +
                           ", " + std::to_string(i / img.width) + ") is NaN or infinite");
    if (t.x < 0.f || t.y < 0.f || t.z < 0.f) ++negative;
    t = glm::max(t, vec3(0.f)) * scale;
  }
  if (negative)
    warnings.push_back(source + ": " + field + ": " + std::to_string(negative) +
                       " negative texel(s) in '" + imageName + "' clamped to zero");
  EnvironmentDesc env;
  env.file = imageName;
  env.width = img.width;
  env.height = img.height;
  env.texels = std::move(img.pixels);
  return env;
}

SceneDesc parseScene(const std::string& text, const std::string& source,
                     const std::string& baseDir) {
  const json root = parseJson(text, source);

  const Reader r(source, baseDir);
  r.expectObject(root, "(top level)");
  r.checkKeys(root, "",
              {"camera", "background", "environment", "materials", "shapes", "lights", "render"});

  SceneDesc scene;
  scene.source = source;
  readCamera(r, r.require(root, "", "camera"), scene.camera);
  if (const json* bg = r.optional(root, "background"))
    scene.background = r.color(*bg, "background", 0.0, 1e30);
  if (const json* env = r.optional(root, "environment")) readEnvironment(r, *env, scene);

  std::map<std::string, uint32_t> byName;
  const json& mats = r.require(root, "", "materials");
  r.expectArray(mats, "materials");
  for (size_t i = 0; i < mats.size(); ++i) {
    const std::string path = Reader::index("materials", i);
    MaterialDesc m = readMaterial(r, mats[i], path);
    if (!byName.emplace(m.name, uint32_t(scene.materials.size())).second)
      r.fail(Reader::key(path, "name"), "duplicate material name '" + m.name + "'");
    scene.materials.push_back(std::move(m));
  }

  const json& shapes = r.require(root, "", "shapes");
  r.expectArray(shapes, "shapes");
  for (size_t i = 0; i < shapes.size(); ++i)
    readShape(r, shapes[i], Reader::index("shapes", i), byName, scene);

  if (const json* lights = r.optional(root, "lights")) {
    r.expectArray(*lights, "lights");
    for (size_t i = 0; i < lights->size(); ++i) {
      const std::string path = Reader::index("lights", i);
      const json& l = (*lights)[i];
      r.expectObject(l, path);
      const std::string type = r.string(r.require(l, path, "type"), Reader::key(path, "type"));
      if (type != "point")
        r.fail(Reader::key(path, "type"), "'" + type + "' is not a light type (point)");
      r.checkKeys(l, path, {"type", "name", "position", "intensity"});
      PointLightDesc p;
      p.name = path;
      if (const json* n = r.optional(l, "name")) p.name = r.string(*n, Reader::key(path, "name"));
      p.position = r.position(r.require(l, path, "position"), Reader::key(path, "position"));
      p.intensity =
          r.color(r.require(l, path, "intensity"), Reader::key(path, "intensity"), 0.0, 1e30);
      scene.pointLights.push_back(p);
    }
  }

  if (const json* render = r.optional(root, "render")) {
    r.expectObject(*render, "render");
    RenderSettings probe;
    for (auto it = render->begin(); it != render->end(); ++it) {
      const std::string path = Reader::key("render", it.key());
      std::string value;
      if (it->is_string())
        value = it->get<std::string>();
      else if (it->is_number_integer())
        value = it->dump();
      else if (it->is_number())
        value = it->dump();
      else
        r.fail(path, std::string("expected a string or a number, found ") + typeName(*it));
      std::string err = setField(probe, it.key(), value);
      if (!err.empty() && err.rfind("unknown setting", 0) == 0) {
        std::vector<std::string> keys;
        for (const SettingField& f : describe(probe)) keys.push_back(f.key);
        err += didYouMean(it.key(), keys);
      }
      if (!err.empty()) r.fail(path, err);
      scene.renderDefaults.push_back({it.key(), value});
    }
  }
  return scene;
}

SceneDesc loadSceneFile(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw SceneError(path, "", "file does not exist");
  if (fs::is_directory(path, ec)) throw SceneError(path, "", "is a folder, not a scene file");
  std::string text;
  try {
    text = readFile(path);
  } catch (const IoError& e) {
    throw SceneError(path, "", e.what());
  }
  return parseScene(text, path, fs::path(path).parent_path().string());
}

}  // namespace paprsek
