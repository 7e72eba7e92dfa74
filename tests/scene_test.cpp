// The scene format's bad input: every class of mistake gives a SceneError that names the file,
// the field's JSON path and a recognisable problem; nothing crashes. Also: the embedded default
// scene and every asset load, and relative OBJ paths resolve against the scene's folder.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "scene/scene.h"
#include "scene/scene_error.h"
#include "scene/scene_loader.h"
#include "temp_dir.h"
#include "test_util.h"

namespace paprsek {
namespace {

using json = nlohmann::json;
constexpr const char* kFile = "bad.json";

/// A small valid scene: a grey quad, an emissive sphere and a one-triangle mesh.
json validScene() {
  return json::parse(R"({
    "camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 1, 0], "vfov": 40,
               "width": 16, "height": 12},
    "background": [0.1, 0.1, 0.1],
    "materials": [
      {"name": "white", "type": "lambert", "albedo": [0.5, 0.5, 0.5]},
      {"name": "light", "type": "emitter", "emission": [4, 4, 4]},
      {"name": "gloss", "type": "ggx", "specular": [0.9, 0.9, 0.9], "alpha": 0.2}
    ],
    "shapes": [
      {"type": "quad", "material": "white",
       "vertices": [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]},
      {"type": "sphere", "material": "light", "center": [0, 0, 2], "radius": 0.25},
      {"type": "mesh", "material": "gloss",
       "vertices": [[0, 0, 1], [1, 0, 1], [0, 1, 1]], "triangles": [[0, 1, 2]]}
    ],
    "lights": [{"type": "point", "position": [0, 3, 3], "intensity": [1, 1, 1]}],
    "render": {"spp": 4, "max-depth": 8}
  })");
}

/// Parses `text` (and builds it when `build`) and returns the SceneError it must throw.
SceneError errorOf(const std::string& text, const std::string& baseDir = "", bool build = true) {
  try {
    const SceneDesc desc = parseScene(text, kFile, baseDir);
    if (build) Scene::build(desc);
  } catch (const SceneError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a SceneError: " << e.what();
    return SceneError("", "", "");
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return SceneError("", "", "");
}

/// Asserts that the scene fails at `field` with a problem containing `problem`.
void expectTextError(const std::string& text, const std::string& field,
                     const std::string& problem) {
  const SceneError e = errorOf(text);
  EXPECT_EQ(e.file(), kFile);
  EXPECT_EQ(e.field(), field) << e.what();
  EXPECT_NE(e.problem().find(problem), std::string::npos)
      << "problem '" << e.problem() << "' does not mention '" << problem << "'";
  // The message a user sees carries all three.
  const std::string what = e.what();
  EXPECT_NE(what.find(kFile), std::string::npos) << what;
  if (!field.empty()) {
    EXPECT_NE(what.find(field), std::string::npos) << what;
  }
}
void expectError(const json& scene, const std::string& field, const std::string& problem) {
  expectTextError(scene.dump(2), field, problem);
}

TEST(SceneFormat, ValidSceneLoadsAndBuilds) {
  const SceneDesc desc = parseScene(validScene().dump(), kFile, "");
  EXPECT_EQ(desc.materials.size(), 3u);
  EXPECT_EQ(desc.meshes.size(), 2u);  // the quad and the mesh
  EXPECT_EQ(desc.spheres.size(), 1u);
  EXPECT_EQ(desc.pointLights.size(), 1u);
  ASSERT_EQ(desc.renderDefaults.size(), 2u);
  EXPECT_EQ(desc.camera.width, 16);
  EXPECT_EQ(desc.camera.height, 12);
  const auto scene = Scene::build(desc);
  EXPECT_EQ(scene->triangleCount(), 3u);
  EXPECT_EQ(scene->lights().size(), 3u);  // the sphere, the point light and the background
  EXPECT_TRUE(scene->warnings().empty());
}

// ---- malformed JSON ----------------------------------------------------------------------

TEST(SceneFormat, MalformedJsonNamesLineAndColumn) {
  // The value after "type": is missing on line 3; the parser stops at the '}', column 39.
  const std::string text =
      "{\n"
      "  \"camera\": {\"eye\": [0, 0, 5], \"vfov\": 40},\n"
      "  \"materials\": [{\"name\": \"a\", \"type\": },\n"
      "  \"shapes\": []\n"
      "}\n";
  const SceneError e = errorOf(text);
  EXPECT_EQ(e.file(), kFile);
  EXPECT_EQ(e.field(), "");
  EXPECT_NE(e.problem().find("malformed JSON at line 3, column 39"), std::string::npos)
      << e.problem();
}

TEST(SceneFormat, TruncatedJsonIsMalformed) {
  const std::string full = validScene().dump(2);
  const std::string text = full.substr(0, full.size() / 2);
  size_t lines = 1;
  for (char c : text) lines += c == '\n';
  const SceneError e = errorOf(text);
  EXPECT_NE(e.problem().find("malformed JSON at line " + std::to_string(lines)), std::string::npos)
      << e.problem();
}

TEST(SceneFormat, EmptyAndNonObjectFiles) {
  EXPECT_NE(errorOf("").problem().find("malformed JSON"), std::string::npos);
  expectTextError("[1, 2, 3]", "(top level)", "expected an object, found array");
  expectTextError("null", "(top level)", "expected an object, found null");
}

TEST(SceneFormat, KeysGivenTwiceAreAnError) {
  // JSON parsers usually keep the last value silently; a scene file should not.
  std::string text = validScene().dump();
  const std::string from = "\"alpha\":0.2";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "\"alpha\":0.2,\"alpha\":0.3");
  expectTextError(text, "materials[2].alpha", "twice");
  expectTextError(R"({"camera": {}, "camera": {}})", "camera", "twice");
}

TEST(SceneFormat, NanIsNotJson) {
  std::string text = validScene().dump();
  const std::string from = "[0.5,0.5,0.5]";
  text.replace(text.find(from), from.size(), "[NaN,0.5,0.5]");
  EXPECT_NE(errorOf(text).problem().find("malformed JSON"), std::string::npos);
}

// ---- keys and types ----------------------------------------------------------------------

TEST(SceneFormat, UnknownKeysSuggestTheIntendedOne) {
  json s = validScene();
  s["materials"][0]["albdo"] = s["materials"][0]["albedo"];
  s["materials"][0].erase("albedo");
  expectError(s, "materials[0].albdo", "did you mean 'albedo'");

  s = validScene();
  s["shapse"] = json::array();
  expectError(s, "shapse", "did you mean 'shapes'");

  s = validScene();
  s["camera"]["lookat"] = {0, 0, 0};
  expectError(s, "camera.lookat", "did you mean 'look_at'");

  s = validScene();
  s["shapes"][1]["radious"] = 1;
  expectError(s, "shapes[1].radious", "did you mean 'radius'");

  s = validScene();
  s["lights"][0]["color"] = {1, 1, 1};
  expectError(s, "lights[0].color", "unknown key");
}

TEST(SceneFormat, WrongTypesNameTheFoundType) {
  json s = validScene();
  s["materials"][0]["albedo"] = "red";
  expectError(s, "materials[0].albedo", "expected an array of 3 numbers, found string");

  s = validScene();
  s["materials"][0]["albedo"] = {0.5, 0.5};
  expectError(s, "materials[0].albedo", "found an array of 2");

  s = validScene();
  s["camera"]["vfov"] = "40";
  expectError(s, "camera.vfov", "expected a number, found string");

  s = validScene();
  s["camera"]["width"] = 16.5;
  expectError(s, "camera.width", "expected an integer");

  s = validScene();
  s["materials"][1]["two_sided"] = "yes";
  expectError(s, "materials[1].two_sided", "expected true or false");

  s = validScene();
  s["shapes"] = json::object();
  expectError(s, "shapes", "expected an array, found object");

  s = validScene();
  s["shapes"][2]["vertices"][1][1] = "1";
  expectError(s, "shapes[2].vertices[1][1]", "expected a number, found string");

  s = validScene();
  s["shapes"][2]["triangles"][0] = 7;
  expectError(s, "shapes[2].triangles[0]", "expected an array of 3 vertex indices");

  s = validScene();
  s["shapes"][2]["triangles"][0][1] = 1.5;
  expectError(s, "shapes[2].triangles[0][1]", "expected an integer, found a fractional number");

  s = validScene();
  s["materials"][0]["name"] = 3;
  expectError(s, "materials[0].name", "expected a string, found number");

  s = validScene();
  s["shapes"][0] = "quad";
  expectError(s, "shapes[0]", "expected an object, found string");
}

TEST(SceneFormat, MissingRequiredFields) {
  const auto without = [](const json& s, const std::string& pointer) {
    json copy = s;
    const json::json_pointer p(pointer);
    copy[p.parent_pointer()].erase(p.back());
    return copy;
  };
  const json s = validScene();
  expectError(without(s, "/camera"), "camera", "missing");
  expectError(without(s, "/camera/eye"), "camera.eye", "missing");
  expectError(without(s, "/camera/vfov"), "camera.vfov", "missing");
  expectError(without(s, "/camera/height"), "camera.height", "missing");
  expectError(without(s, "/materials"), "materials", "missing");
  expectError(without(s, "/shapes"), "shapes", "missing");
  expectError(without(s, "/materials/0/albedo"), "materials[0].albedo", "missing");
  expectError(without(s, "/materials/0/type"), "materials[0].type", "missing");
  expectError(without(s, "/materials/1/emission"), "materials[1].emission", "missing");
  expectError(without(s, "/materials/2/alpha"), "materials[2].alpha", "missing");
  expectError(without(s, "/shapes/0/material"), "shapes[0].material", "missing");
  expectError(without(s, "/shapes/1/radius"), "shapes[1].radius", "missing");
  expectError(without(s, "/shapes/2/triangles"), "shapes[2].triangles", "missing");
  expectError(without(s, "/lights/0/intensity"), "lights[0].intensity", "missing");
}

TEST(SceneFormat, UnknownTypeNames) {
  json s = validScene();
  s["materials"][0]["type"] = "lambertian";
  expectError(s, "materials[0].type", "'lambertian' is not a material type");
  s = validScene();
  s["shapes"][0]["type"] = "triangle";
  expectError(s, "shapes[0].type", "'triangle' is not a shape type");
  s = validScene();
  s["lights"][0]["type"] = "spot";
  expectError(s, "lights[0].type", "'spot' is not a light type");
}

// ---- values ------------------------------------------------------------------------------

TEST(SceneFormat, OverflowingNumbersAreNotFinite) {
  // 1e999 is valid JSON syntax but overflows a double to infinity.
  std::string text = validScene().dump();
  const std::string from = "\"radius\":0.25";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "\"radius\":1e999");
  expectTextError(text, "shapes[1].radius", "finite");

  text = validScene().dump();
  const std::string eye = "\"eye\":[0,0,5]";
  ASSERT_NE(text.find(eye), std::string::npos);
  text.replace(text.find(eye), eye.size(), "\"eye\":[0,-1e999,5]");
  expectTextError(text, "camera.eye[1]", "finite");
}

TEST(SceneFormat, ValuesOutOfRange) {
  json s = validScene();
  s["materials"][0]["albedo"][1] = 1.5;
  expectError(s, "materials[0].albedo[1]", "out of range [0, 1]");
  s = validScene();
  s["materials"][0]["albedo"][2] = -0.1;
  expectError(s, "materials[0].albedo[2]", "out of range");
  s = validScene();
  s["materials"][1]["emission"][0] = -1;
  expectError(s, "materials[1].emission[0]", "out of range");
  s = validScene();
  s["materials"][2]["alpha"] = 0;
  expectError(s, "materials[2].alpha", "out of range");
  s = validScene();
  s["materials"][2]["alpha"] = 1.5;
  expectError(s, "materials[2].alpha", "out of range");
  s = validScene();
  s["materials"][2]["specular"][0] = 2;
  expectError(s, "materials[2].specular[0]", "out of range");
  s = validScene();
  s["background"][0] = -0.5;
  expectError(s, "background[0]", "out of range");
  s = validScene();
  s["lights"][0]["intensity"][2] = -3;
  expectError(s, "lights[0].intensity[2]", "out of range");
}

TEST(SceneFormat, CoordinatesBeyondSinglePrecision) {
  json s = validScene();
  s["shapes"][2]["vertices"][1][0] = 1e300;
  expectError(s, "shapes[2].vertices[1][0]", "too large");
  s = validScene();
  s["shapes"][1]["center"][2] = -1e20;
  expectError(s, "shapes[1].center[2]", "too large");
  s = validScene();
  s["shapes"][1]["radius"] = 1e19;
  expectError(s, "shapes[1].radius", "too large");
  s = validScene();
  s["camera"]["eye"][0] = 1e30;
  expectError(s, "camera.eye[0]", "too large");
  // Large but allowed: a scene far from the origin still loads (it is re-centred).
  s = validScene();
  for (auto& v : s["shapes"][0]["vertices"]) v[0] = v[0].get<double>() + 1e9;
  EXPECT_NO_THROW(Scene::build(parseScene(s.dump(), kFile, "")));
}

TEST(SceneFormat, DuplicateMaterialNames) {
  json s = validScene();
  s["materials"][2]["name"] = "white";
  expectError(s, "materials[2].name", "duplicate material name 'white'");
  s = validScene();
  s["materials"][0]["name"] = "";
  expectError(s, "materials[0].name", "must not be empty");
}

TEST(SceneFormat, UnknownMaterialReference) {
  json s = validScene();
  s["shapes"][0]["material"] = "whte";
  expectError(s, "shapes[0].material", "no material named 'whte'");
}

// ---- geometry ----------------------------------------------------------------------------

TEST(SceneFormat, TriangleIndexOutOfRange) {
  json s = validScene();
  s["shapes"][2]["triangles"][0][2] = 3;
  expectError(s, "shapes[2].triangles[0][2]", "3 is out of range [0, 2]");
  s = validScene();
  s["shapes"][2]["triangles"][0][0] = -1;
  expectError(s, "shapes[2].triangles[0][0]", "out of range");
  s = validScene();
  s["shapes"][2]["vertices"] = json::array();
  expectError(s, "shapes[2].vertices", "is empty");
}

TEST(SceneFormat, QuadNeedsFourVerticesAndNormalsMatchVertices) {
  json s = validScene();
  s["shapes"][0]["vertices"].erase(3);
  expectError(s, "shapes[0].vertices", "exactly 4 vertices");
  s = validScene();
  s["shapes"][2]["normals"] = {{0, 0, 1}, {0, 0, 1}};
  expectError(s, "shapes[2].normals", "2 entries for 3 vertices");
}

TEST(SceneFormat, DegenerateTrianglesAreSkippedWithAWarning) {
  json s = validScene();
  // A repeated vertex and three collinear vertices: two degenerate triangles beside a good one.
  s["shapes"][2]["vertices"] = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {2, 0, 1}};
  s["shapes"][2]["triangles"] = {{0, 1, 2}, {0, 0, 1}, {0, 1, 3}};
  s["shapes"][2]["name"] = "wedge";
  const auto scene = Scene::build(parseScene(s.dump(), kFile, ""));
  ASSERT_EQ(scene->warnings().size(), 1u);
  const std::string& w = scene->warnings()[0];
  EXPECT_NE(w.find(kFile), std::string::npos) << w;
  EXPECT_NE(w.find("shapes[2]"), std::string::npos) << w;
  EXPECT_NE(w.find("skipped 2 degenerate triangle"), std::string::npos) << w;
  EXPECT_EQ(scene->triangleCount(), 3u);  // two of the quad and the good one

  // The scene still renders, to finite values.
  RenderSettings rs;
  rs.spp = 2;
  rs.threads = 1;
  const FilmSnapshot snap = test::render(scene, rs);
  ASSERT_FALSE(snap.empty());
  double sum = 0;
  for (const vec3& m : snap.mean) {
    ASSERT_TRUE(isFinite(m));
    sum += m.x + m.y + m.z;
  }
  EXPECT_GT(sum, 0.0);
  EXPECT_EQ(snap.invalidSamples, 0u);
}

TEST(SceneFormat, MeshOfOnlyDegenerateTrianglesIsIgnored) {
  json s = validScene();
  s["shapes"][2]["vertices"] = {{0, 0, 1}, {1, 0, 1}, {2, 0, 1}};
  const auto scene = Scene::build(parseScene(s.dump(), kFile, ""));
  EXPECT_EQ(scene->triangleCount(), 2u);
  ASSERT_EQ(scene->warnings().size(), 2u);
  EXPECT_NE(scene->warnings()[1].find("no usable triangles"), std::string::npos);
}

TEST(SceneFormat, ZeroRadiusSpheres) {
  json s = validScene();
  s["shapes"][1]["radius"] = 0;
  expectError(s, "shapes[1].radius", "greater than zero");
  s["shapes"][1]["radius"] = -2;
  expectError(s, "shapes[1].radius", "greater than zero");
  // Positive in double but zero in the float the renderer uses.
  s["shapes"][1]["radius"] = 1e-300;
  expectError(s, "shapes[1].radius", "single precision");
}

TEST(SceneFormat, ZeroAreaEmitters) {
  // An emissive mesh whose every triangle is degenerate cannot emit: an error, not a warning.
  json s = validScene();
  s["shapes"][2]["material"] = "light";
  s["shapes"][2]["vertices"] = {{0, 0, 1}, {1, 0, 1}, {2, 0, 1}};
  expectError(s, "shapes[2]", "zero area");
  // A quad light collapsed to a line.
  s = validScene();
  s["shapes"][0]["material"] = "light";
  s["shapes"][0]["vertices"] = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  expectError(s, "shapes[0]", "zero area");
}

// ---- camera ------------------------------------------------------------------------------

TEST(SceneFormat, BadCameras) {
  json s = validScene();
  s["camera"]["look_at"] = s["camera"]["eye"];
  expectError(s, "camera.look_at", "equals camera.eye");
  s = validScene();
  s["camera"]["up"] = {0, 0, -2};  // along the view direction (0, 0, -1)
  expectError(s, "camera.up", "parallel to the viewing direction");
  s = validScene();
  s["camera"]["up"] = {0, 0, 0};
  expectError(s, "camera.up", "zero vector");
  for (double vfov : {0.0, -10.0, 180.0, 400.0}) {
    s = validScene();
    s["camera"]["vfov"] = vfov;
    expectError(s, "camera.vfov", "out of range");
  }
  for (long long w : {0ll, -4ll, 16385ll, 100000000000ll}) {
    s = validScene();
    s["camera"]["width"] = w;
    expectError(s, "camera.width", "out of range [1, 16384]");
  }
  // Distinct in double, equal in the renderer's float.
  s = validScene();
  s["camera"]["look_at"] = {0, 0, 5 - 1e-12};
  expectError(s, "camera.look_at", "too close to camera.eye");
  s = validScene();
  s["camera"]["height"] = 1u << 31;
  expectError(s, "camera.height", "out of range");
}

// ---- render defaults ---------------------------------------------------------------------

TEST(SceneFormat, BadRenderDefaults) {
  json s = validScene();
  s["render"]["dierct"] = "mis";
  expectError(s, "render.dierct", "unknown setting");
  expectError(s, "render.dierct", "did you mean 'direct'");
  s = validScene();
  s["render"]["direct"] = "nee";
  expectError(s, "render.direct", "'nee' is not one of mis, bsdf, light");
  s = validScene();
  s["render"]["survival"] = "roulette";
  expectError(s, "render.survival", "is not one of");
  s = validScene();
  s["render"]["spp"] = -1;
  expectError(s, "render.spp", "out of range");
  s = validScene();
  s["render"]["width"] = 1 << 20;
  expectError(s, "render.width", "out of range");
  s = validScene();
  s["render"]["spp"] = true;
  expectError(s, "render.spp", "expected a string or a number");
  s = validScene();
  s["render"] = json::array();
  expectError(s, "render", "expected an object");
}

TEST(SceneFormat, RenderDefaultsKeepTheirValues) {
  json s = validScene();
  s["render"] = {{"direct", "light"}, {"threshold", 0.25}, {"spp", 16}};
  const SceneDesc d = parseScene(s.dump(), kFile, "");
  RenderSettings rs;
  for (const SettingField& f : d.renderDefaults) ASSERT_EQ(setField(rs, f.key, f.value), "");
  EXPECT_EQ(rs.direct, DirectTechnique::Light);
  EXPECT_FLOAT_EQ(rs.threshold, 0.25f);
  EXPECT_EQ(rs.spp, 16);
}

// ---- files -------------------------------------------------------------------------------

TEST(SceneFiles, MissingSceneFile) {
  test::TempDir dir;
  const std::string path = dir.file("nowhere/scene.json");
  try {
    loadSceneFile(path);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(e.problem().find("does not exist"), std::string::npos) << e.problem();
  }
  try {
    loadSceneFile(dir.path().string());
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), dir.path().string());
    EXPECT_NE(e.problem().find("folder"), std::string::npos) << e.problem();
  }
}

TEST(SceneFiles, ErrorsOfALoadedFileNameThatFile) {
  test::TempDir dir;
  json s = validScene();
  s["camera"]["vfov"] = 0;
  const std::string path = dir.write("scene.json", s.dump(2));
  try {
    loadSceneFile(path);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.field(), "camera.vfov");
  }
}

/// The valid scene with its mesh replaced by an OBJ file.
json objScene(const std::string& file) {
  json s = validScene();
  s["shapes"][2] = {{"type", "obj"}, {"material", "gloss"}, {"file", file}};
  return s;
}

TEST(SceneFiles, MissingObjFile) {
  test::TempDir dir;
  const SceneError e = errorOf(objScene("meshes/absent.obj").dump(), dir.path().string());
  EXPECT_EQ(e.field(), "shapes[2].file");
  EXPECT_NE(e.problem().find("does not exist"), std::string::npos) << e.problem();
  // The message shows where it looked.
  EXPECT_NE(e.problem().find((dir.path() / "meshes/absent.obj").string()), std::string::npos)
      << e.problem();
}

TEST(SceneFiles, ObjWithNonFiniteVertex) {
  for (const char* bad : {"nan", "inf", "-inf", "1e999"}) {
    test::TempDir dir;
    // Leading blanks on the bad line: tinyobjloader skips them, so must the check.
    dir.write("m.obj", std::string("v 0 0 0\nv 1 0 0\n  v 0 ") + bad + " 0\nf 1 2 3\n");
    const SceneError e = errorOf(objScene("m.obj").dump(), dir.path().string());
    EXPECT_EQ(e.field(), "shapes[2].file") << bad;
    EXPECT_NE(e.problem().find("line 3"), std::string::npos) << e.problem();
    EXPECT_NE(e.problem().find("not finite"), std::string::npos) << e.problem();
  }
}

TEST(SceneFiles, ObjFaceIndexOutOfRange) {
  // Triangles, quads and larger polygons; positive and (relative) negative indices; zero.
  for (const char* face : {"f 1 2 9", "f 1 2 3 9", "f 1 2 3 4 9", "f -9 1 2", "f 0 1 2"}) {
    test::TempDir dir;
    dir.write("m.obj", std::string("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n") + face + "\n");
    const SceneError e = errorOf(objScene("m.obj").dump(), dir.path().string());
    EXPECT_EQ(e.field(), "shapes[2].file") << face;
    EXPECT_NE(e.problem().find("index"), std::string::npos) << face << ": " << e.problem();
  }
}

TEST(SceneFiles, ObjVertexBeyondSinglePrecision) {
  test::TempDir dir;
  dir.write("m.obj", "v 0 0 0\nv 1e25 0 0\nv 0 1 0\nf 1 2 3\n");
  const SceneError e = errorOf(objScene("m.obj").dump(), dir.path().string());
  EXPECT_EQ(e.field(), "shapes[2].file");
  EXPECT_NE(e.problem().find("line 2"), std::string::npos) << e.problem();
  EXPECT_NE(e.problem().find("too large"), std::string::npos) << e.problem();
}

TEST(SceneFiles, ObjWithoutFacesOrWithTooFewCoordinates) {
  test::TempDir dir;
  dir.write("empty.obj", "# nothing\nv 0 0 0\n");
  EXPECT_NE(errorOf(objScene("empty.obj").dump(), dir.path().string()).problem().find("no faces"),
            std::string::npos);
  dir.write("short.obj", "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const SceneError e = errorOf(objScene("short.obj").dump(), dir.path().string());
  EXPECT_NE(e.problem().find("line 1"), std::string::npos) << e.problem();
  EXPECT_NE(e.problem().find("fewer than 3 coordinates"), std::string::npos) << e.problem();
}

TEST(SceneFiles, ObjPolygonsAreTriangulated) {
  test::TempDir dir;
  dir.write("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n");
  const SceneDesc d = parseScene(objScene("quad.obj").dump(), kFile, dir.path().string());
  ASSERT_EQ(d.meshes.size(), 2u);
  EXPECT_EQ(d.meshes[1].positions.size(), 4u);
  EXPECT_EQ(d.meshes[1].triangles.size(), 2u);
  ASSERT_EQ(d.meshes[1].normals.size(), 4u);
  EXPECT_EQ(d.meshes[1].normals[0], vec3(0, 0, 1));
}

TEST(SceneFiles, RelativeObjPathsResolveAgainstTheSceneFolder) {
  // tests/data/scenes/relative-obj.json names "../meshes/triangle.obj"; the working directory
  // (the build folder under ctest) must not matter.
  const std::string path = std::string(PAPRSEK_TEST_DATA) + "/scenes/relative-obj.json";
  const SceneDesc d = loadSceneFile(path);
  ASSERT_EQ(d.meshes.size(), 1u);
  ASSERT_EQ(d.meshes[0].positions.size(), 3u);
  EXPECT_EQ(d.meshes[0].positions[1], dvec3(1, 0, 0));
  const auto scene = Scene::build(d);
  EXPECT_EQ(scene->triangleCount(), 1u);
}

// ---- shipped scenes ----------------------------------------------------------------------

TEST(SceneFiles, EmbeddedDefaultSceneParsesAndBuilds) {
  const SceneDesc d = parseScene(embeddedDefaultScene(), kEmbeddedSceneName, "");
  EXPECT_TRUE(d.warnings.empty());
  const auto scene = Scene::build(d);
  EXPECT_GT(scene->triangleCount(), 10u);
  EXPECT_FALSE(scene->lights().empty());
  EXPECT_TRUE(scene->warnings().empty());
  // It is the file in assets/, byte for byte.
  EXPECT_EQ(embeddedDefaultScene(),
            test::readAll(std::string(PAPRSEK_SOURCE_DIR) + "/assets/scenes/cornell-box.json"));
}

TEST(SceneFiles, EveryAssetSceneLoads) {
  int count = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(PAPRSEK_SOURCE_DIR) + "/assets/scenes")) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().filename().string());
    std::shared_ptr<const Scene> scene;
    ASSERT_NO_THROW(scene = Scene::build(loadSceneFile(e.path().string())));
    EXPECT_GT(scene->triangleCount() + scene->spheres().size(), 0u);
    EXPECT_FALSE(scene->lights().empty());
    // The shipped environment maps hold a few slightly negative texels, clamped with a warning.
    for (const std::string& w : scene->warnings())
      EXPECT_NE(w.find("negative texel(s)"), std::string::npos) << w;
    ++count;
  }
  EXPECT_GE(count, 2);
}

}  // namespace
}  // namespace paprsek
