// The glTF loader's interface (gltf_loader.h) and the frame of its reader: which extensions
// are read, the reader's order of work, and the public functions that check, parse, load and
// append a glTF scene. The parts the reader is made of are listed in gltf_reader.h.
#include "scene/gltf_loader.h"

#include <cctype>
#include <filesystem>
#include <fstream>

#include "scene/gltf_reader.h"

namespace paprsek {
namespace gltf_detail {
namespace {

// The extensions whose content we read (or, KHR_mesh_quantization, whose only effect is to
// allow more accessor component types, which readAccessor accepts anyway).
const std::set<std::string> kSupportedExtensions = {
    "KHR_lights_punctual",        "KHR_materials_emissive_strength", "KHR_materials_ior",
    "KHR_materials_specular",     "KHR_materials_transmission",      "KHR_mesh_quantization",
    "KHR_texture_transform",
};

}  // namespace

GltfReader::GltfReader(const tinygltf::Model& model, std::string file, const GltfOptions& options,
                       HookContext& hooks, uint64_t fileBytes)
    : g_(model), file_(std::move(file)), opt_(options), hooks_(hooks) {
  uint64_t total = fileBytes;
  for (const tinygltf::Buffer& b : g_.buffers) total += b.data.size();
  maxZeroElements_ = kFreeZeroElements + total;
}

SceneDesc GltfReader::read() {
  out_.source = file_;
  readExtensionLists();
  readImages();
  readTextures();
  readMaterials();
  readScene();
  return std::move(out_);
}

void GltfReader::unsupportedExtension(const std::string& name, const std::string& path) {
  if (kSupportedExtensions.count(name)) return;
  warnOnce("extension " + name, path, "extension '" + name + "' is not supported: ignored");
}

// -- extensions --

void GltfReader::readExtensionLists() {
  for (const std::string& e : g_.extensionsRequired)
    if (!kSupportedExtensions.count(e))
      warnOnce("extension " + e, "extensionsRequired",
               "required extension '" + e +
                   "' is not supported: rendering without it (the result may be wrong)");
  for (const std::string& e : g_.extensionsUsed) unsupportedExtension(e, "extensionsUsed");
}

}  // namespace gltf_detail

namespace fs = std::filesystem;
using gltf_detail::checkGlb;
using gltf_detail::checkJsonDepth;
using gltf_detail::isGlb;
using gltf_detail::kMaxFileBytes;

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

  gltf_detail::HookContext hooks;
  hooks.baseDir = baseDir;
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(gltf_detail::loadImage, &hooks);
    loader.SetFsCallbacks({gltf_detail::fileExists, gltf_detail::expandPath,
                            gltf_detail::readWholeFile, gltf_detail::writeWholeFile, &hooks});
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
  SceneDesc desc = gltf_detail::GltfReader(model, source, options, hooks, bytes.size()).read();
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
