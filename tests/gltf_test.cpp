// The glTF importer: files built here (nlohmann JSON, buffers as base64 data: URIs or .bin
// files, .glb containers) load into the SceneDesc the spec describes; every class of bad input
// gives a SceneError naming the file and the JSON path or accessor; and every glTF of Debian's
// assimp-testmodels either loads or is refused with a SceneError.
// (The bad input: gltf_bad_test.cpp.)
#include "gltf_builder.h"

namespace paprsek {
namespace {

using namespace gltf_test;

TEST(Gltf, TriangleWithTrsNode) {
  // Translate (1, 2, 3), rotate 90 degrees about Z, scale 2.
  const double h = std::sqrt(0.5);
  const Gltf g = triangle({{"name", "tri"},
                           {"translation", {1, 2, 3}},
                           {"rotation", {0, 0, h, h}},
                           {"scale", {2, 2, 2}}});
  for (const std::string& bytes : {g.text(), g.glb()}) {
    const SceneDesc d = load(bytes);
    ASSERT_EQ(d.meshes.size(), 1u);
    ASSERT_EQ(d.instances.size(), 1u);
    const MeshDesc& m = d.meshes[0];
    EXPECT_TRUE(m.instanced);
    ASSERT_EQ(m.positions.size(), 3u);
    EXPECT_EQ(m.positions[1], dvec3(1, 0, 0));
    ASSERT_EQ(m.triangles.size(), 1u);
    EXPECT_EQ(m.triangles[0], glm::uvec3(0, 1, 2));
    EXPECT_TRUE(m.normals.empty());  // none given: flat shading
    EXPECT_EQ(d.instances[0].name, "tri");
    // (1, 0, 0) -> scaled (2, 0, 0) -> rotated (0, 2, 0) -> translated (1, 4, 3).
    expectNear(apply(d.instances[0].toWorld, m.positions[1]), dvec3(1, 4, 3));
    // The spec's default material was appended.
    ASSERT_EQ(d.materials.size(), 1u);
    EXPECT_EQ(d.materials[m.material].type, MaterialType::MetallicRoughness);
    EXPECT_EQ(d.materials[0].metallic, 1.f);
    EXPECT_EQ(d.materials[0].roughness, 1.f);
    EXPECT_EQ(d.materials[0].baseColor, vec3(1.f));
  }
}

TEST(Gltf, MatrixNodeAndHierarchy) {
  Gltf g = triangle();
  // A parent with a column-major matrix translating by (10, 0, 0) and scaling y by 3.
  g.node({{"matrix", {1, 0, 0, 0, 0, 3, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1}}, {"children", {0}}});
  g.scene({1});
  const SceneDesc d = load(g.text());
  ASSERT_EQ(d.instances.size(), 1u);
  expectNear(apply(d.instances[0].toWorld, dvec3(0, 1, 0)), dvec3(10, 3, 0));
}

TEST(Gltf, MeshUsedByTwoNodesIsBuiltOnce) {
  Gltf g = triangle();
  g.node({{"mesh", 0}, {"translation", {5, 0, 0}}, {"name", "second"}});
  g.scene({0, 1});
  const SceneDesc d = load(g.text());
  EXPECT_EQ(d.meshes.size(), 1u);
  ASSERT_EQ(d.instances.size(), 2u);
  EXPECT_EQ(d.instances[0].mesh, 0u);
  EXPECT_EQ(d.instances[1].mesh, 0u);
  EXPECT_EQ(d.instances[1].name, "second");
  expectNear(apply(d.instances[1].toWorld, dvec3(0)), dvec3(5, 0, 0));
}

TEST(Gltf, StripsAndFans) {
  Gltf g;
  const int pos = g.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0, 1, 2, 0}, "VEC3");
  // A strip of 6 vertices: 4 triangles; with a repeated index (a degenerate joint) 2 are lost.
  const int strip = g.indices(std::vector<uint8_t>{0, 1, 2, 3, 4, 5});
  const int stripDeg = g.indices(std::vector<uint8_t>{0, 1, 2, 2, 3, 4, 5});
  g.mesh({{"POSITION", pos}}, strip, 5);
  g.mesh({{"POSITION", pos}}, stripDeg, 5);
  g.mesh({{"POSITION", pos}}, -1, 6);  // a fan of 6 vertices: 4 triangles
  for (int i = 0; i < 3; ++i) g.node({{"mesh", i}});
  g.scene({0, 1, 2});
  const SceneDesc d = load(g.text());
  ASSERT_EQ(d.meshes.size(), 3u);
  ASSERT_EQ(d.meshes[0].triangles.size(), 4u);
  // The spec's order: odd triangles swap to keep the winding.
  EXPECT_EQ(d.meshes[0].triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(d.meshes[0].triangles[1], glm::uvec3(2, 1, 3));
  EXPECT_EQ(d.meshes[1].triangles.size(), 3u);  // 5 triangles, 2 with a repeated index
  ASSERT_EQ(d.meshes[2].triangles.size(), 4u);
  EXPECT_EQ(d.meshes[2].triangles[0], glm::uvec3(1, 2, 0));
}

TEST(Gltf, NonIndexedTrianglesAndPointsWarnOnce) {
  Gltf g;
  const int pos = g.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1}, "VEC3");
  g.mesh({{"POSITION", pos}});
  g.mesh({{"POSITION", pos}}, -1, 0);  // POINTS
  g.mesh({{"POSITION", pos}}, -1, 1);  // LINES
  for (int i = 0; i < 3; ++i) g.node({{"mesh", i}});
  g.scene({0, 1, 2});
  const SceneDesc d = load(g.text());
  ASSERT_EQ(d.meshes.size(), 1u);
  EXPECT_EQ(d.meshes[0].triangles.size(), 2u);
  EXPECT_EQ(countWarnings(d, "points and lines"), 1);
}

TEST(Gltf, EveryComponentTypeAndNormalizedUvs) {
  Gltf g;
  // Positions as signed shorts (KHR_mesh_quantization), not normalized: the values as given.
  const int pos = g.accessor(g.view(std::vector<int16_t>{0, 0, 0, 0, 300, 0, 0, 0, 0, -7, 0, 0}),
                             kShort, 3, "VEC3", 2);  // offset 2 skips the first short
  // UVs: unsigned bytes normalized, unsigned shorts normalized, signed bytes normalized.
  const int uv0 =
      g.accessor(g.view(std::vector<uint8_t>{0, 255, 51, 102, 255, 0, 0, 0}), kUByte, 3, "VEC2",
                 0, true);
  const int uv1 = g.accessor(g.view(std::vector<uint16_t>{65535, 0, 0, 65535, 13107, 13107}),
                             kUShort, 3, "VEC2", 0, true);
  const int col = g.accessor(g.view(std::vector<int8_t>{127, -127, -128, 0, 0, 64, 1, 2, 3}),
                             kByte, 3, "VEC3", 0, true);
  const int idx = g.indices(std::vector<uint32_t>{0, 1, 2});
  g.mesh({{"POSITION", pos}, {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}, {"COLOR_0", col}}, idx);
  g.node({{"mesh", 0}});
  g.scene({0});
  const SceneDesc d = load(g.text());
  const MeshDesc& m = d.meshes[0];
  EXPECT_EQ(m.positions[1], dvec3(300, 0, 0));
  EXPECT_EQ(m.positions[2], dvec3(0, 0, -7));
  EXPECT_FLOAT_EQ(m.uv0[0].y, 1.f);
  EXPECT_FLOAT_EQ(m.uv0[1].x, 0.2f);
  EXPECT_FLOAT_EQ(m.uv0[1].y, 0.4f);
  EXPECT_FLOAT_EQ(m.uv1[0].x, 1.f);
  EXPECT_FLOAT_EQ(m.uv1[2].y, 0.2f);
  EXPECT_FLOAT_EQ(m.colors[0].x, 1.f);
  EXPECT_FLOAT_EQ(m.colors[0].y, -1.f);
  EXPECT_FLOAT_EQ(m.colors[0].z, -1.f);  // -128 / 127 clamps to -1
  EXPECT_FLOAT_EQ(m.colors[0].w, 1.f);   // VEC3 colours are opaque
  EXPECT_FLOAT_EQ(m.colors[1].z, 64.f / 127.f);
}

TEST(Gltf, InterleavedByteStride) {
  Gltf g;
  // position xyz, normal xyz per vertex: 24-byte stride; the normal accessor at offset 12.
  const std::vector<float> v = {0, 0, 0, 0, 0, 2, 1, 0, 0, 0, 0, 2, 0, 1, 0, 0, 0, 2};
  const int view = g.view(v, 24);
  const int pos = g.accessor(view, kFloat, 3, "VEC3");
  const int nor = g.accessor(view, kFloat, 3, "VEC3", 12);
  g.mesh({{"POSITION", pos}, {"NORMAL", nor}});
  g.node({{"mesh", 0}});
  g.scene({0});
  const SceneDesc d = load(g.text());
  const MeshDesc& m = d.meshes[0];
  EXPECT_EQ(m.positions[2], dvec3(0, 1, 0));
  ASSERT_EQ(m.normals.size(), 3u);
  EXPECT_EQ(m.normals[1], vec3(0, 0, 1));  // normalized
}

TEST(Gltf, SparseAccessorsWithAndWithoutBufferView) {
  Gltf g;
  const int base = g.view(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0});
  const int sidx = g.view(std::vector<uint16_t>{2, 0});
  const int sval = g.view(std::vector<float>{5, 5, 5});
  const int pos = g.accessor(base, kFloat, 3, "VEC3");
  g.j["accessors"][pos]["sparse"] = {{"count", 1},
                                     {"indices", {{"bufferView", sidx}, {"componentType", kUShort}}},
                                     {"values", {{"bufferView", sval}}}};
  // No bufferView: zeros, one element substituted.
  const int zero = g.accessor(-1, kFloat, 3, "VEC3");
  g.j["accessors"][zero]["sparse"] = {{"count", 1},
                                      {"indices", {{"bufferView", sidx}, {"componentType", kUShort}}},
                                      {"values", {{"bufferView", sval}}}};
  g.mesh({{"POSITION", pos}});
  g.mesh({{"POSITION", zero}});
  g.node({{"mesh", 0}});
  g.node({{"mesh", 1}});
  g.scene({0, 1});
  const SceneDesc d = load(g.text());
  EXPECT_EQ(d.meshes[0].positions[1], dvec3(1, 0, 0));
  EXPECT_EQ(d.meshes[0].positions[2], dvec3(5, 5, 5));
  EXPECT_EQ(d.meshes[1].positions[0], dvec3(0));
  EXPECT_EQ(d.meshes[1].positions[2], dvec3(5, 5, 5));
}

TEST(Gltf, ExternalBinFile) {
  test::TempDir dir;
  const Gltf g = triangle();
  dir.write("t.bin", g.bin);
  const std::string path = dir.write("t.gltf", g.textWithBin("t.bin"));
  const SceneDesc d = loadGltfFile(path);
  EXPECT_EQ(d.source, path);
  EXPECT_EQ(d.meshes.size(), 1u);
  // In memory without a base folder, external files are refused.
  expectError(g.textWithBin("t.bin"), "t.bin", "external files are not read");
}

// An absolute URI names its file by itself (tinygltf joins it onto the file's folder).
TEST(Gltf, AbsoluteUriIsReadAsItIs) {
  test::TempDir dir, other;
  const Gltf g = triangle();
  const std::string bin = other.write("abs.bin", g.bin);
  ASSERT_EQ(bin[0], '/');
  const std::string path = dir.write("t.gltf", g.textWithBin(bin));
  EXPECT_EQ(loadGltfFile(path).meshes.size(), 1u);
}

// ---- materials, textures, images ----

TEST(Gltf, MaterialFactorsAndExtensions) {
  Gltf g = triangle();
  g.j["meshes"][0]["primitives"][0]["material"] = 0;
  g.j["materials"] = {
      {{"name", "m"},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {0.5, 0.25, 0.125, 0.75}},
         {"metallicFactor", 0.3},
         {"roughnessFactor", 0.6},
         {"baseColorTexture",
          {{"index", 0},
           {"extensions",
            {{"KHR_texture_transform",
              {{"offset", {0.5, 0.25}}, {"scale", {2, 3}}, {"rotation", 0.5}, {"texCoord", 1}}}}}}},
         {"metallicRoughnessTexture", {{"index", 0}, {"texCoord", 2}}}}},
       {"normalTexture", {{"index", 0}, {"scale", 0.8}}},
       {"occlusionTexture", {{"index", 0}}},
       {"emissiveTexture", {{"index", 0}}},
       {"emissiveFactor", {1, 0.5, 0}},
       {"alphaMode", "MASK"},
       {"alphaCutoff", 0.3},
       {"doubleSided", true},
       {"extensions",
        {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}},
         {"KHR_materials_transmission",
          {{"transmissionFactor", 0.9}, {"transmissionTexture", {{"index", 0}}}}},
         {"KHR_materials_ior", {{"ior", 1.33}}},
         {"KHR_materials_specular",
          {{"specularFactor", 0.7},
           {"specularColorFactor", {1, 0.5, 0.25}},
           {"specularTexture", {{"index", 0}}}}},
         {"KHR_materials_sheen", {{"sheenRoughnessFactor", 0.5}}}}}},
      {{"alphaMode", "BLEND"}, {"extensions", {{"KHR_materials_sheen", json::object()}}}}};
  g.j["textures"] = {{{"source", 0}, {"sampler", 0}}};
  g.j["samplers"] = {{{"magFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33648}}};
  g.j["images"] = {{{"uri", "data:image/png;base64," +
                                base64(pngBytes(1, 1, PNG_COLOR_TYPE_RGB, 8, {255, 128, 0}))}}};
  g.j["extensionsUsed"] = {"KHR_materials_sheen", "KHR_texture_transform", "EXT_fancy"};
  const SceneDesc d = load(g.text());
  ASSERT_EQ(d.materials.size(), 2u);
  const MaterialDesc& m = d.materials[0];
  EXPECT_EQ(m.type, MaterialType::MetallicRoughness);
  EXPECT_EQ(m.name, "m");
  EXPECT_EQ(m.baseColor, vec3(0.5f, 0.25f, 0.125f));
  EXPECT_EQ(m.baseAlpha, 0.75f);
  EXPECT_FLOAT_EQ(m.metallic, 0.3f);
  EXPECT_FLOAT_EQ(m.roughness, 0.6f);
  EXPECT_EQ(m.emission, vec3(4.f, 2.f, 0.f));
  EXPECT_TRUE(m.twoSidedEmission);
  EXPECT_EQ(m.alphaMode, AlphaMode::Mask);
  EXPECT_FLOAT_EQ(m.alphaCutoff, 0.3f);
  EXPECT_FLOAT_EQ(m.transmission, 0.9f);
  EXPECT_TRUE(m.transmissionTexture.valid());
  EXPECT_FLOAT_EQ(m.ior, 1.33f);
  EXPECT_FLOAT_EQ(m.specularFactor, 0.7f);
  EXPECT_EQ(m.specularColor, vec3(1.f, 0.5f, 0.25f));
  EXPECT_FLOAT_EQ(m.normalScale, 0.8f);
  EXPECT_EQ(m.baseColorTexture.texture, 0);
  EXPECT_EQ(m.baseColorTexture.texCoord, 1);
  EXPECT_EQ(m.baseColorTexture.offset, vec2(0.5f, 0.25f));
  EXPECT_EQ(m.baseColorTexture.scale, vec2(2.f, 3.f));
  EXPECT_FLOAT_EQ(m.baseColorTexture.rotation, 0.5f);
  EXPECT_EQ(m.metallicRoughnessTexture.texCoord, 0);  // TEXCOORD_2: warned, 0
  EXPECT_TRUE(hasWarning(d, "TEXCOORD_2"));
  EXPECT_TRUE(m.emissiveTexture.valid());
  EXPECT_EQ(d.materials[1].alphaMode, AlphaMode::Blend);
  EXPECT_EQ(d.materials[1].name, "materials[1]");
  // One warning per unknown extension name, naming it; one for the specular textures.
  EXPECT_EQ(countWarnings(d, "'KHR_materials_sheen'"), 1);
  EXPECT_EQ(countWarnings(d, "'EXT_fancy'"), 1);
  EXPECT_FALSE(hasWarning(d, "'KHR_texture_transform'"));
  EXPECT_EQ(countWarnings(d, "KHR_materials_specular's textures"), 1);
  ASSERT_EQ(d.textures.size(), 1u);
  EXPECT_EQ(d.textures[0].filter, TextureFilter::Nearest);
  EXPECT_EQ(d.textures[0].wrapS, TextureWrap::ClampToEdge);
  EXPECT_EQ(d.textures[0].wrapT, TextureWrap::MirroredRepeat);
  ASSERT_EQ(d.images.size(), 1u);
  EXPECT_TRUE(d.images[0].valid());
}

TEST(Gltf, RequiredUnsupportedExtensionWarns) {
  Gltf g = triangle();
  g.j["extensionsRequired"] = {"KHR_draco_mesh_compression", "KHR_mesh_quantization"};
  g.j["extensionsUsed"] = {"KHR_draco_mesh_compression", "KHR_mesh_quantization"};
  const SceneDesc d = load(g.text());
  EXPECT_EQ(countWarnings(d, "KHR_draco_mesh_compression"), 1);
  EXPECT_TRUE(hasWarning(d, "required extension"));
  EXPECT_FALSE(hasWarning(d, "KHR_mesh_quantization"));
}

TEST(Gltf, IorBelowOneIsClampedWithAWarning) {
  Gltf g = triangle();
  g.j["materials"] = {{{"extensions", {{"KHR_materials_ior", {{"ior", 0}}}}}}};
  const SceneDesc d = load(g.text());
  EXPECT_EQ(d.materials[0].ior, 1.f);
  EXPECT_TRUE(hasWarning(d, "materials[0].extensions.KHR_materials_ior.ior"));
}

TEST(Gltf, PngAndJpegImagesDecode) {
  Gltf g = triangle();
  // 16-bit grey + alpha PNG, big-endian in the file: native order in the Image.
  const std::string png16 = pngBytes(2, 1, PNG_COLOR_TYPE_GRAY_ALPHA, 16,
                                     {0x12, 0x34, 0xff, 0xff, 0xab, 0xcd, 0x00, 0x00});
  // 2-bit palette PNG.
  std::string palette;
  {
    test::TempDir dir;
    const std::string path = dir.file("p.png");
    FILE* f = std::fopen(path.c_str(), "wb");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    png_init_io(png, f);
    png_set_IHDR(png, info, 3, 1, 2, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_color pal[3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
    png_set_PLTE(png, info, pal, 3);
    png_write_info(png, info);
    uint8_t row[1] = {0b00011000};  // indices 0, 1, 2
    png_write_row(png, row);
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    palette = test::readAll(path);
  }
  std::vector<uint8_t> rgb(8 * 8 * 3);
  for (size_t i = 0; i < rgb.size(); i += 3) rgb[i] = 200, rgb[i + 1] = 100, rgb[i + 2] = 50;
  const std::string jpg = jpegBytes(8, 8, 3, rgb);
  const std::string grey = jpegBytes(8, 8, 1, std::vector<uint8_t>(64, 77));
  const int view = g.view(std::vector<char>(jpg.begin(), jpg.end()));
  g.j["images"] = {{{"uri", "data:image/png;base64," + base64(png16)}},
                   {{"uri", "data:image/png;base64," + base64(palette)}},
                   {{"bufferView", view}, {"mimeType", "image/jpeg"}},
                   {{"uri", "data:image/jpeg;base64," + base64(grey)}}};
  g.j["textures"] = {{{"source", 0}}, {{"source", 1}}, {{"source", 2}}, {{"source", 3}}};
  for (const std::string& bytes : {g.text(), g.glb()}) {
    const SceneDesc d = load(bytes);
    ASSERT_EQ(d.images.size(), 4u);
    const Image& a = d.images[0];
    EXPECT_EQ(a.width, 2);
    EXPECT_EQ(a.channels, 2);
    EXPECT_EQ(a.bytesPerChannel, 2);
    uint16_t v;
    std::memcpy(&v, a.data.data(), 2);
    EXPECT_EQ(v, 0x1234);
    const Image& p = d.images[1];
    EXPECT_EQ(p.channels, 3);
    EXPECT_EQ(p.width, 3);
    EXPECT_EQ(p.data[4], 255);  // the second texel is green
    const Image& j = d.images[2];
    ASSERT_TRUE(j.valid());
    EXPECT_EQ(j.channels, 3);
    EXPECT_NEAR(j.data[0], 200, 3);
    EXPECT_NEAR(j.data[1], 100, 3);
    EXPECT_EQ(d.images[3].channels, 1);
    EXPECT_NEAR(d.images[3].data[0], 77, 2);
    // Texture lookups: sRGB colours decode to linear, alpha stays linear.
    const Texture t(j, d.textures[2]);
    EXPECT_NEAR(t.sample(vec2(0.5f), true).x, srgbToLinear(200.f / 255.f), 0.01f);
    EXPECT_NEAR(t.sample(vec2(0.5f), false).x, 200.f / 255.f, 0.01f);
    const Texture ta(a, d.textures[0]);
    EXPECT_NEAR(ta.texel(1, 0, true).w, 0.f, 1e-6f);
  }
}

TEST(Gltf, ImageDecodersRefuseLiesAndGarbage) {
  EXPECT_THROW(decodeImage(reinterpret_cast<const uint8_t*>("hello"), 5, "x"), IoError);
  // A PNG header claiming 16384 x 16384 texels in 60 bytes: refused before allocation.
  std::string png = pngBytes(1, 1, PNG_COLOR_TYPE_RGB, 8, {1, 2, 3});
  const uint32_t big = __builtin_bswap32(16384);
  std::memcpy(&png[16], &big, 4);
  std::memcpy(&png[20], &big, 4);
  try {
    decodePng(reinterpret_cast<const uint8_t*>(png.data()), png.size(), "big.png");
    ADD_FAILURE() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("big.png"), std::string::npos) << e.what();
  }
  const std::string jpg = jpegBytes(8, 8, 1, std::vector<uint8_t>(64, 1));
  EXPECT_THROW(decodeJpeg(reinterpret_cast<const uint8_t*>(jpg.data()), 40, "t.jpg"), IoError);
}

// ---- tangents ----

TEST(Gltf, GeneratedTangentsAreOrthogonalWithHandedness) {
  for (const bool mirrored : {false, true}) {
    Gltf g;
    // A unit quad in z = 0 facing +z; UVs with glTF's v down (image top at y = 1), mirrored in
    // u for the second run.
    const int pos = g.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, "VEC3");
    const int nor = g.floats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3");
    const float u0 = mirrored ? 1.f : 0.f, u1 = 1.f - u0;
    const int uv = g.floats({u0, 1, u1, 1, u1, 0, u0, 0}, "VEC2");
    const int idx = g.indices(std::vector<uint8_t>{0, 1, 2, 0, 2, 3});
    g.mesh({{"POSITION", pos}, {"NORMAL", nor}, {"TEXCOORD_0", uv}}, idx, -1, 0);
    g.node({{"mesh", 0}});
    g.scene({0});
    g.j["materials"] = {{{"normalTexture", {{"index", 0}}}}};
    g.j["textures"] = {{{"source", 0}}};
    g.j["images"] = {{{"uri", "data:image/png;base64," +
                                  base64(pngBytes(1, 1, PNG_COLOR_TYPE_RGB, 8, {128, 128, 255}))}}};
    const SceneDesc d = load(g.text());
    const MeshDesc& m = d.meshes[0];
    ASSERT_EQ(m.tangents.size(), 4u);
    for (size_t i = 0; i < 4; ++i) {
      const vec3 t(m.tangents[i]);
      EXPECT_NEAR(glm::length(t), 1.f, 1e-5f);
      EXPECT_NEAR(glm::dot(t, m.normals[i]), 0.f, 1e-5f);
      // dp/du is +x (or -x mirrored); the bitangent w cross(n, t) points up the image, +y.
      EXPECT_NEAR(t.x, mirrored ? -1.f : 1.f, 1e-5f);
      const vec3 b = m.tangents[i].w * glm::cross(m.normals[i], t);
      EXPECT_NEAR(b.y, 1.f, 1e-5f) << "vertex " << i << (mirrored ? " mirrored" : "");
      EXPECT_EQ(m.tangents[i].w, mirrored ? -1.f : 1.f);
    }
  }
}

// ---- lights and cameras ----

TEST(Gltf, PunctualLightUnits) {
  Gltf g = triangle();
  g.j["extensionsUsed"] = {"KHR_lights_punctual"};
  g.j["extensions"]["KHR_lights_punctual"]["lights"] = {
      {{"type", "point"}, {"intensity", 683}, {"color", {1, 0.5, 0}}, {"name", "bulb"}},
      {{"type", "spot"},
       {"intensity", 68.3},
       {"spot", {{"innerConeAngle", 0.1}, {"outerConeAngle", 0.5}}},
       {"range", 10}},
      {{"type", "directional"}, {"intensity", 1366}}};
  const double h = std::sqrt(0.5);
  // The spot points down (-Z rotated -90 degrees about X... i.e. towards -Y), at (0, 5, 0).
  g.node({{"translation", {0, 5, 0}},
          {"rotation", {-h, 0, 0, h}},
          {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  g.node({{"translation", {1, 2, 3}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  g.node({{"rotation", {-h, 0, 0, h}}, {"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}});
  g.scene({0, 1, 2, 3});
  const SceneDesc d = load(g.text());
  ASSERT_EQ(d.pointLights.size(), 2u);
  const PointLightDesc& spot = d.pointLights[0];
  EXPECT_TRUE(spot.spot);
  EXPECT_NEAR(spot.intensity.x, 0.1f, 1e-6f);  // 68.3 cd / 683 = 0.1 W/sr
  EXPECT_NEAR(spot.direction.y, -1.f, 1e-6f);
  expectNear(spot.position, dvec3(0, 5, 0));
  EXPECT_FLOAT_EQ(spot.innerConeAngle, 0.1f);
  EXPECT_FLOAT_EQ(spot.outerConeAngle, 0.5f);
  const PointLightDesc& point = d.pointLights[1];
  EXPECT_FALSE(point.spot);
  EXPECT_EQ(point.name, "bulb");
  EXPECT_NEAR(point.intensity.x, 1.f, 1e-6f);
  EXPECT_NEAR(point.intensity.y, 0.5f, 1e-6f);
  expectNear(point.position, dvec3(1, 2, 3));
  ASSERT_EQ(d.directionalLights.size(), 1u);
  EXPECT_NEAR(d.directionalLights[0].irradiance.z, 2.f, 1e-6f);  // 1366 lx / 683
  EXPECT_NEAR(d.directionalLights[0].direction.y, -1.f, 1e-6f);
  EXPECT_TRUE(hasWarning(d, "range"));
  EXPECT_FALSE(hasWarning(d, "KHR_lights_punctual'"));
}

TEST(Gltf, BadSpotCones) {
  Gltf g = triangle();
  g.j["extensions"]["KHR_lights_punctual"]["lights"] = {
      {{"type", "spot"}, {"spot", {{"innerConeAngle", 0.6}, {"outerConeAngle", 0.5}}}}};
  g.node({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  g.scene({0, 1});
  expectError(g.text(), "extensions.KHR_lights_punctual.lights[0].spot", "innerConeAngle");
}

Gltf withCameras() {
  Gltf g = triangle();
  g.j["cameras"] = {
      {{"type", "perspective"}, {"name", "wide"}, {"perspective", {{"yfov", 1.0}, {"znear", 0.1}, {"aspectRatio", 2.0}}}},
      {{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.1}, {"aspectRatio", 0.5}}}},
      {{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 10}}}}};
  g.node({{"name", "ortho"}, {"camera", 2}});
  g.node({{"name", "first"}, {"camera", 0}, {"translation", {0, 0, 5}}});
  g.node({{"name", "second"}, {"camera", 1}, {"translation", {0, 1, 7}}});
  g.scene({0, 1, 2, 3});
  return g;
}

TEST(Gltf, CameraSelectionAndAspect) {
  const Gltf g = withCameras();
  GltfOptions o;
  o.imageSize = 400;
  SceneDesc d = load(g.text(), o);
  EXPECT_TRUE(hasWarning(d, "orthographic"));
  expectNear(d.camera.eye, dvec3(0, 0, 5));
  expectNear(d.camera.lookAt, dvec3(0, 0, 4));
  EXPECT_NEAR(d.camera.vfovDeg, 57.29578f, 1e-3f);
  EXPECT_EQ(d.camera.width, 400);
  EXPECT_EQ(d.camera.height, 200);
  for (const char* sel : {"second", "1"}) {
    o.camera = sel;
    d = load(g.text(), o);
    expectNear(d.camera.eye, dvec3(0, 1, 7));
    EXPECT_EQ(d.camera.width, 200);
    EXPECT_EQ(d.camera.height, 400);
  }
  o.camera = "wide";  // the camera's own name
  d = load(g.text(), o);
  expectNear(d.camera.eye, dvec3(0, 0, 5));
  o.camera = "nope";
  try {
    load(g.text(), o);
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("'first'"), std::string::npos) << w;
    EXPECT_NE(w.find("'second'"), std::string::npos) << w;
  }
}

TEST(Gltf, NoCameraFramesTheBounds) {
  Gltf g = triangle({{"translation", {10, 0, 0}}});
  GltfOptions o;
  o.imageSize = 64;
  const SceneDesc d = load(g.text(), o);
  expectNear(d.camera.lookAt, dvec3(10.5, 0.5, 0));
  const dvec3 dir = glm::normalize(d.camera.eye - d.camera.lookAt);
  expectNear(dir, glm::normalize(dvec3(0, 0.25, 1)));
  const double r = 0.5 * std::sqrt(2.0);
  EXPECT_NEAR(glm::length(d.camera.eye - d.camera.lookAt), r / std::sin(20.0 * M_PI / 180), 1e-9);
  EXPECT_EQ(d.camera.width, 64);
  EXPECT_EQ(d.camera.height, 64);
  EXPECT_EQ(d.camera.vfovDeg, 40.f);
}

TEST(Gltf, JsonSceneGltfShapeWithTransform) {
  test::TempDir dir;
  Gltf g = triangle({{"translation", {1, 0, 0}}});
  g.j["materials"] = {{{"name", "tri"}}};
  g.j["meshes"][0]["primitives"][0]["material"] = 0;
  g.j["extensions"]["KHR_lights_punctual"]["lights"] = {{{"type", "point"}, {"intensity", 683}}};
  g.node({{"translation", {0, 1, 0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  g.scene({0, 1});
  dir.write("sub/model.glb", g.glb());
  const json scene = {
      {"camera", {{"eye", {0, 0, 5}}, {"look_at", {0, 0, 0}}, {"vfov", 40}, {"width", 8}, {"height", 8}}},
      {"materials", {{{"name", "white"}, {"type", "lambert"}, {"albedo", {0.5, 0.5, 0.5}}}}},
      {"shapes",
       {{{"type", "quad"}, {"material", "white"}, {"vertices", {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}}},
        {{"type", "gltf"},
         {"file", "sub/model.glb"},
         {"transform", {{"translate", {0, 0, -2}}, {"rotate", {0, 90, 0}}, {"scale", 2}}}}}},
      {"lights", {{{"type", "point"}, {"position", {0, 3, 0}}, {"intensity", {1, 1, 1}}}}}};
  const std::string path = dir.write("s.json", scene.dump());
  const SceneDesc d = loadSceneFile(path);
  EXPECT_EQ(d.camera.width, 8);
  ASSERT_EQ(d.materials.size(), 2u);
  EXPECT_EQ(d.materials[1].name, "tri");
  ASSERT_EQ(d.meshes.size(), 2u);
  EXPECT_EQ(d.meshes[1].material, 1u);
  ASSERT_EQ(d.instances.size(), 1u);
  EXPECT_EQ(d.instances[0].mesh, 1u);
  // glTF world (1, 0, 0) -> scaled (2, 0, 0) -> rotated 90 about Y (0, 0, -2) -> (0, 0, -4).
  expectNear(apply(d.instances[0].toWorld, dvec3(0)), dvec3(0, 0, -4), 1e-9);
  ASSERT_EQ(d.pointLights.size(), 2u);
  // The glTF's lights come first: the JSON's "lights" are read after its shapes.
  expectNear(d.pointLights[0].position, dvec3(0, 2, -2), 1e-9);
  // A matrix instead, and bad keys.
  json m = scene;
  m["shapes"][1]["transform"] = {{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 7, 1}}};
  const SceneDesc dm = parseScene(m.dump(), "s.json", dir.path().string());
  expectNear(apply(dm.instances[0].toWorld, dvec3(0)), dvec3(1, 0, 7), 1e-9);
  m["shapes"][1]["transform"] = {{"translate", {0, 0, 0}}, {"spin", 3}};
  try {
    parseScene(m.dump(), "s.json", dir.path().string());
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "shapes[1].transform.spin") << e.what();
  }
  m["shapes"][1] = {{"type", "gltf"}, {"file", "nothere.glb"}};
  try {
    parseScene(m.dump(), "s.json", dir.path().string());
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "shapes[1].file") << e.what();
  }
}

// ---- Debian's assimp-testmodels: every glTF loads or is refused with a SceneError ----

TEST(Gltf, AssimpTestModelsSweep) {
  const std::string root = "/usr/share/assimp/models/glTF2";
  ASSERT_TRUE(fs::is_directory(root))
      << root << " is missing: scripts/install-deps.sh installs assimp-testmodels";
  int loaded = 0, refused = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file() || !isGltfPath(e.path().string())) continue;
    try {
      const SceneDesc d = loadGltfFile(e.path().string());
      ++loaded;
    } catch (const SceneError& err) {
      ++refused;
      std::printf("refused: %s\n", err.what());
    } catch (const std::exception& err) {
      ADD_FAILURE() << e.path() << ": not a SceneError: " << err.what();
    }
  }
  std::printf("assimp glTF2 sweep: %d loaded, %d refused\n", loaded, refused);
  EXPECT_GT(loaded, 0);
}

}  // namespace
}  // namespace paprsek
