// The glTF importer on bad input: every class of it gives a SceneError naming the file and the
// JSON path or accessor, never a crash (the files are built as in gltf_test.cpp).
#include "gltf_builder.h"

namespace paprsek {
namespace {

using namespace gltf_test;

TEST(GltfBad, IndexOutOfRange) {
  Gltf g = triangle();
  const int idx = g.indices(std::vector<uint16_t>{0, 1, 3});
  g.j["meshes"][0]["primitives"][0]["indices"] = idx;
  expectError(g.text(), "meshes[0].primitives[0].indices", "index 3 is out of range");
}

TEST(GltfBad, BufferShorterThanItsViews) {
  Gltf g = triangle();
  g.j["bufferViews"][0]["byteLength"] = 400;
  expectError(g.text(), "bufferViews[0]", "lie beyond");
}

TEST(GltfBad, AccessorBeyondItsView) {
  Gltf g = triangle();
  g.j["accessors"][0]["count"] = 4;
  expectError(g.text(), "accessors[0]", "meshes[0].primitives[0].attributes.POSITION");
  g.j["accessors"][0]["count"] = 3;
  g.j["accessors"][0]["byteOffset"] = 8;
  expectError(g.text(), "accessors[0]", "bufferViews[0] holds 36");
}

TEST(GltfBad, AbsurdCounts) {
  Gltf g = triangle();
  g.j["accessors"][0]["count"] = uint64_t(1) << 40;
  expectError(g.text(), "accessors[0].count", "more than 2^31");
  g.j["accessors"][0]["count"] = uint64_t(1) << 30;
  g.j["accessors"][0].erase("bufferView");
  expectError(g.text(), "accessors[0].count", "without a bufferView");
}

TEST(GltfBad, MissingBinAndImage) {
  test::TempDir dir;
  const Gltf g = triangle();
  const std::string path = dir.write("t.gltf", g.textWithBin("gone.bin"));
  try {
    loadGltfFile(path);
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    const std::string w = e.what();
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(w.find("gone.bin"), std::string::npos) << w;
    EXPECT_NE(w.find("does not exist"), std::string::npos) << w;
  }
  Gltf gi = triangle();
  gi.j["images"] = {{{"uri", "missing.png"}}};
  const std::string p2 = dir.write("i.gltf", gi.text());
  try {
    loadGltfFile(p2);
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    const std::string w = e.what();
    EXPECT_EQ(e.field(), "images[0]") << w;
    EXPECT_NE(w.find("missing.png"), std::string::npos) << w;
  }
  // An undecodable image.
  gi.j["images"] = {{{"uri", "data:image/png;base64," + base64("not a png at all")}}};
  expectError(gi.text(), "images[0]", "cannot decode");
}

TEST(GltfBad, NodeCycleAndTwoParents) {
  Gltf g = triangle();
  g.node({{"children", {2}}});
  g.node({{"children", {1}}});
  expectError(g.text(), "nodes[", "cycle");
  Gltf t = triangle();
  t.node({{"children", {0}}});
  t.node({{"children", {0}}});
  t.scene({1, 2});
  expectError(t.text(), "nodes[2].children[0]", "two parents");
  Gltf s = triangle();
  s.j["nodes"][0]["children"] = {0};
  expectError(s.text(), "nodes[0].children[0]", "its own child");
}

TEST(GltfBad, NonFinitePositions) {
  for (const float bad : {NAN, INFINITY}) {
    Gltf g;
    const int pos = g.floats({0, 0, 0, 1, bad, 0, 0, 1, 0}, "VEC3");
    g.mesh({{"POSITION", pos}});
    g.node({{"mesh", 0}});
    g.scene({0});
    expectError(g.text(), "meshes[0].primitives[0].attributes.POSITION",
                "accessors[0] element 1 is not finite");
  }
}

TEST(GltfBad, WrongJsonTypes) {
  Gltf g = triangle();
  g.j["accessors"][0]["count"] = "three";
  const SceneError e = errorOf(g.text());
  EXPECT_EQ(e.file(), kFile);
  EXPECT_NE(std::string(e.what()).find("count"), std::string::npos) << e.what();
  Gltf v = triangle();
  v.j["accessors"][0]["type"] = "VEC2";
  expectError(v.text(), "accessors[0].type", "VEC2 where VEC3 is needed");
  Gltf m = triangle();
  m.j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1}}}}}};
  expectError(m.text(), "baseColorFactor", "must be 4");  // tinygltf's own message
  Gltf s = triangle();
  s.j["scene"] = 3;
  expectError(s.text(), "scene", "scene 3 does not exist");
  expectError("[1, 2, 3]", "", "");
  expectError("{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"mesh\": 0}], \"scenes\": [{\"nodes\": [0]}]}",
              "nodes[0].mesh", "not an index into meshes");
}

TEST(GltfBad, DeepNesting) {
  const std::string deep = "{\"asset\": {\"version\": \"2.0\"}, \"extras\": " +
                           std::string(100000, '[') + std::string(100000, ']') + "}";
  expectError(deep, "", "nested deeper than 64");
  Gltf g = triangle();
  g.j["extras"] = json::parse(std::string(200, '[') + std::string(200, ']'));
  std::string glb = g.glb();
  expectError(glb, "", "nested deeper");
}

TEST(GltfBad, TruncatedGlbAndLyingChunks) {
  const std::string glb = triangle().glb();
  for (size_t cut : {size_t(12), size_t(19), glb.size() / 2, glb.size() - 4})
    expectError(glb.substr(0, cut), "", "GLB");
  std::string lie = glb;
  const uint32_t huge = 0x7ffffff0;
  std::memcpy(&lie[12], &huge, 4);  // the JSON chunk's length
  expectError(lie, "", "runs past the end");
  lie = glb;
  std::memcpy(&lie[8], &huge, 4);  // the header's total length
  expectError(lie, "", "is not the file's size");
  // The BIN chunk's length larger than the file.
  lie = glb;
  const uint32_t jsonLen = *reinterpret_cast<const uint32_t*>(&glb[12]);
  std::memcpy(&lie[20 + jsonLen], &huge, 4);
  expectError(lie, "", "chunk 1");
  // A BIN chunk shorter than the buffer's byteLength says.
  Gltf g = triangle();
  json d = g.j;
  (void)d;
  std::string shortBin = g.glb();
  const uint32_t jl = *reinterpret_cast<const uint32_t*>(&shortBin[12]);
  const uint32_t binLen = *reinterpret_cast<const uint32_t*>(&shortBin[20 + jl]);
  const uint32_t less = binLen - 4;
  std::memcpy(&shortBin[20 + jl], &less, 4);
  shortBin.resize(shortBin.size() - 4);
  const uint32_t total = uint32_t(shortBin.size());
  std::memcpy(&shortBin[8], &total, 4);
  const SceneError e = errorOf(shortBin);
  EXPECT_EQ(e.file(), kFile) << e.what();
}

// ---- the JSON format's gltf shape ----

}  // namespace
}  // namespace paprsek
