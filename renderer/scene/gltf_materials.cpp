// The glTF loader's images, textures and materials (gltf_reader.h lists its files): images
// decoded from their buffer views or taken from the image hook, samplers' wrap modes and
// filters, texture references with KHR_texture_transform, and the metallic-roughness materials
// with KHR_materials_emissive_strength, _transmission, _ior and _specular; the spec's default
// material for primitives without one.
#include <filesystem>

#include "io/io_error.h"
#include "scene/gltf_reader.h"

namespace paprsek::gltf_detail {

namespace fs = std::filesystem;

namespace {

TextureWrap wrap(int code) {
  return code == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE     ? TextureWrap::ClampToEdge
         : code == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? TextureWrap::MirroredRepeat
                                                         : TextureWrap::Repeat;
}

}  // namespace

void GltfReader::readImages() {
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

void GltfReader::readTextures() {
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

TextureRef GltfReader::textureRef(int index, int texCoord, const tinygltf::ExtensionMap& ext,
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

void GltfReader::readMaterials() {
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

TextureRef GltfReader::extTextureRef(const Value& v, const std::string& path) {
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

uint32_t GltfReader::defaultMaterial() {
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

}  // namespace paprsek::gltf_detail
