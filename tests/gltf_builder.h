// What the glTF importer's tests share: files built in code (nlohmann JSON, buffers as base64
// data: URIs, .glb containers), PNG and JPEG bytes, and loading them (gltf_test.cpp,
// gltf_bad_test.cpp).
#pragma once

#include <gtest/gtest.h>
#include <jpeglib.h>
#include <png.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/image_decode.h"
#include "io/io_error.h"
#include "scene/gltf_loader.h"
#include "scene/scene_error.h"
#include "scene/scene_loader.h"
#include "temp_dir.h"

namespace paprsek::gltf_test {

using json = nlohmann::json;
namespace fs = std::filesystem;
inline constexpr const char* kFile = "test.gltf";
inline constexpr int kFloat = 5126, kUByte = 5121, kUShort = 5123, kUInt = 5125, kByte = 5120,
              kShort = 5122;

inline std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = uint8_t(in[i]) << 16 | uint8_t(in[i + 1]) << 8 | uint8_t(in[i + 2]);
    for (int k = 3; k >= 0; --k) out += t[(v >> (6 * k)) & 63];
  }
  if (i + 1 == in.size()) {
    const uint32_t v = uint8_t(in[i]) << 16;
    out += t[v >> 18], out += t[(v >> 12) & 63], out += "==";
  } else if (i + 2 == in.size()) {
    const uint32_t v = uint8_t(in[i]) << 16 | uint8_t(in[i + 1]) << 8;
    out += t[v >> 18], out += t[(v >> 12) & 63], out += t[(v >> 6) & 63], out += '=';
  }
  return out;
}

/// A glTF document under construction: one buffer (`bin`) and the JSON.
struct Gltf {
  json j = {{"asset", {{"version", "2.0"}}}};
  std::string bin;

  template <typename T>
  int view(const std::vector<T>& data, int stride = 0) {
    while (bin.size() % 4) bin += '\0';
    const size_t off = bin.size();
    bin.append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(T));
    json v = {{"buffer", 0}, {"byteOffset", off}, {"byteLength", data.size() * sizeof(T)}};
    if (stride) v["byteStride"] = stride;
    j["bufferViews"].push_back(v);
    return int(j["bufferViews"].size()) - 1;
  }
  int accessor(int view, int componentType, size_t count, const char* type, size_t offset = 0,
               bool normalized = false) {
    json a = {{"componentType", componentType}, {"count", count}, {"type", type}};
    if (view >= 0) a["bufferView"] = view;
    if (offset) a["byteOffset"] = offset;
    if (normalized) a["normalized"] = true;
    j["accessors"].push_back(a);
    return int(j["accessors"].size()) - 1;
  }
  int floats(const std::vector<float>& v, const char* type) {
    const int comps = type[3] == '2' ? 2 : type[3] == '3' ? 3 : type[3] == '4' ? 4 : 1;
    return accessor(view(v), kFloat, v.size() / comps, type);
  }
  template <typename T>
  int indices(const std::vector<T>& v) {
    return accessor(view(v), sizeof(T) == 1 ? kUByte : sizeof(T) == 2 ? kUShort : kUInt, v.size(),
                    "SCALAR");
  }
  /// A mesh of one primitive; returns the mesh index.
  int mesh(json attributes, int indices = -1, int mode = -1, int material = -1) {
    json p = {{"attributes", attributes}};
    if (indices >= 0) p["indices"] = indices;
    if (mode >= 0) p["mode"] = mode;
    if (material >= 0) p["material"] = material;
    j["meshes"].push_back({{"primitives", {p}}});
    return int(j["meshes"].size()) - 1;
  }
  int node(json n) {
    j["nodes"].push_back(n);
    return int(j["nodes"].size()) - 1;
  }
  void scene(std::vector<int> roots) { j["scenes"] = {{{"nodes", roots}}}, j["scene"] = 0; }

  /// The .gltf with the buffer embedded as a data: URI.
  std::string text() const {
    json d = j;
    if (!bin.empty())
      d["buffers"] = {{{"byteLength", bin.size()},
                       {"uri", "data:application/octet-stream;base64," + base64(bin)}}};
    return d.dump();
  }
  /// The .gltf naming an external `binName`.
  std::string textWithBin(const std::string& binName) const {
    json d = j;
    d["buffers"] = {{{"byteLength", bin.size()}, {"uri", binName}}};
    return d.dump();
  }
  std::string glb() const {
    json d = j;
    if (!bin.empty()) d["buffers"] = {{{"byteLength", bin.size()}}};
    std::string js = d.dump();
    while (js.size() % 4) js += ' ';
    std::string b = bin;
    while (b.size() % 4) b += '\0';
    std::string out = "glTF";
    const auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    u32(2);
    u32(uint32_t(12 + 8 + js.size() + (b.empty() ? 0 : 8 + b.size())));
    u32(uint32_t(js.size()));
    u32(0x4E4F534A);
    out += js;
    if (!b.empty()) {
      u32(uint32_t(b.size()));
      u32(0x004E4942);
      out += b;
    }
    return out;
  }
};

/// One triangle in the z = 0 plane, indexed, on node 0 (whose JSON the caller may extend).
inline Gltf triangle(json node = json::object()) {
  Gltf g;
  const int pos = g.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3");
  const int idx = g.indices(std::vector<uint16_t>{0, 1, 2});
  node["mesh"] = g.mesh({{"POSITION", pos}}, idx);
  g.node(node);
  g.scene({0});
  return g;
}

inline SceneDesc load(const std::string& text, const GltfOptions& o = {}) {
  return parseGltf(text, kFile, "", o);
}

inline SceneError errorOf(const std::string& bytes, const std::string& baseDir = "",
                   const std::string& source = kFile) {
  try {
    parseGltf(bytes, source, baseDir);
  } catch (const SceneError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a SceneError: " << e.what();
    return SceneError("", "", "");
  }
  ADD_FAILURE() << "no error";
  return SceneError("", "", "");
}

/// The error names the file, and `where` (a JSON path or accessor) somewhere in its message.
inline void expectError(const std::string& bytes, const std::string& where, const std::string& problem,
                 const std::string& baseDir = "", const std::string& source = kFile) {
  const SceneError e = errorOf(bytes, baseDir, source);
  const std::string what = e.what();
  EXPECT_EQ(e.file(), source) << what;
  EXPECT_NE(what.find(where), std::string::npos) << what << "\n  should name: " << where;
  EXPECT_NE(what.find(problem), std::string::npos) << what << "\n  should say: " << problem;
}

inline bool hasWarning(const SceneDesc& d, const std::string& text) {
  for (const std::string& w : d.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

inline int countWarnings(const SceneDesc& d, const std::string& text) {
  int n = 0;
  for (const std::string& w : d.warnings) n += w.find(text) != std::string::npos;
  return n;
}

inline dvec3 apply(const glm::dmat4& m, dvec3 p) { return dvec3(m * glm::dvec4(p, 1.0)); }

inline void expectNear(dvec3 a, dvec3 b, double eps = 1e-9) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

// ---- geometry ----


inline std::string pngBytes(int w, int h, int colorType, int bitDepth, const std::vector<uint8_t>& raw) {
  test::TempDir dir;
  const std::string path = dir.file("i.png");
  FILE* f = std::fopen(path.c_str(), "wb");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_set_IHDR(png, info, w, h, bitDepth, colorType, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const size_t row = raw.size() / h;
  for (int y = 0; y < h; ++y) png_write_row(png, const_cast<uint8_t*>(raw.data() + y * row));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
  return test::readAll(path);
}

inline std::string jpegBytes(int w, int h, int comps, const std::vector<uint8_t>& raw) {
  jpeg_compress_struct c;
  jpeg_error_mgr err;
  c.err = jpeg_std_error(&err);
  jpeg_create_compress(&c);
  unsigned char* mem = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&c, &mem, &size);
  c.image_width = w;
  c.image_height = h;
  c.input_components = comps;
  c.in_color_space = comps == 1 ? JCS_GRAYSCALE : JCS_RGB;
  jpeg_set_defaults(&c);
  jpeg_set_quality(&c, 100, TRUE);
  jpeg_start_compress(&c, TRUE);
  for (int y = 0; y < h; ++y) {
    JSAMPROW r = const_cast<uint8_t*>(raw.data() + size_t(y) * w * comps);
    jpeg_write_scanlines(&c, &r, 1);
  }
  jpeg_finish_compress(&c);
  std::string out(reinterpret_cast<char*>(mem), size);
  jpeg_destroy_compress(&c);
  std::free(mem);
  return out;
}


}  // namespace paprsek::gltf_test
