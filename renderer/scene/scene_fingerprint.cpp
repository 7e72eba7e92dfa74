#include "scene/scene_fingerprint.h"

#include <cstdio>
#include <cstring>

#include "scene/scene.h"

namespace paprsek {
namespace {

/// FNV-1a, 64 bit (Fowler, Noll, Vo).
class Hasher {
 public:
  void bytes(const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h_ = (h_ ^ b[i]) * 0x100000001b3ull;
  }
  void f(float v) { bytes(&v, sizeof v); }
  void d(double v) { bytes(&v, sizeof v); }
  void u(uint64_t v) { bytes(&v, sizeof v); }
  void v3(const vec3& v) { f(v.x), f(v.y), f(v.z); }
  void str(const std::string& s) { u(s.size()), bytes(s.data(), s.size()); }
  uint64_t value() const { return h_; }

 private:
  uint64_t h_ = 0xcbf29ce484222325ull;
};

}  // namespace

uint64_t sceneFingerprint(const Scene& scene) {
  Hasher h;
  const dvec3 o = scene.origin();
  h.d(o.x), h.d(o.y), h.d(o.z);
  if (const EnvironmentMap* env = scene.environment()) {
    // Its size, its integral and its radiance on a grid of directions: catches a different
    // image or rotation without access to the texels.
    h.u(uint64_t(env->width())), h.u(uint64_t(env->height()));
    h.d(env->integratedLuminance());
    for (int i = 0; i < 32; ++i)
      for (int j = 0; j < 64; ++j) {
        const float theta = kPi * (float(i) + 0.5f) / 32.f, phi = 2.f * kPi * float(j) / 64.f;
        h.v3(env->eval(vec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                            std::sin(theta) * std::sin(phi))));
      }
  } else {
    h.u(0);
  }
  h.u(scene.materials().size());
  for (const MaterialDesc& m : scene.materials()) {
    h.u(uint64_t(m.type));
    h.v3(m.albedo), h.v3(m.specular), h.f(m.alpha), h.v3(m.emission);
    h.u(m.twoSidedEmission);
    // The glTF material's fields only where they exist: older scenes keep their fingerprints.
    if (m.type == MaterialType::MetallicRoughness) {
      h.v3(m.baseColor), h.f(m.baseAlpha), h.f(m.metallic), h.f(m.roughness);
      h.f(m.transmission), h.f(m.ior), h.f(m.specularFactor), h.v3(m.specularColor);
      h.f(m.normalScale), h.u(uint64_t(m.alphaMode)), h.f(m.alphaCutoff);
      for (const TextureRef* r : {&m.baseColorTexture, &m.metallicRoughnessTexture,
                                  &m.normalTexture, &m.emissiveTexture, &m.transmissionTexture}) {
        h.u(uint64_t(int64_t(r->texture))), h.u(r->texCoord);
        h.f(r->offset.x), h.f(r->offset.y), h.f(r->scale.x), h.f(r->scale.y), h.f(r->rotation);
      }
    }
  }
  if (!scene.images().empty() || !scene.instances().empty()) {
    h.u(scene.images().size());
    for (const Image& im : scene.images()) {
      h.u(uint64_t(im.width)), h.u(uint64_t(im.height)), h.u(uint64_t(im.channels));
      h.u(uint64_t(im.bytesPerChannel));
      h.bytes(im.data.data(), im.data.size());
    }
    h.u(scene.textures().size());
    for (const Texture& t : scene.textures())
      h.u(uint64_t(t.desc().image)), h.u(uint64_t(t.desc().wrapS)), h.u(uint64_t(t.desc().wrapT)),
          h.u(uint64_t(t.desc().filter));
    h.u(scene.instances().size());
    for (const MeshInstance& in : scene.instances()) {
      h.u(in.mesh);
      h.bytes(&in.linear, sizeof in.linear);
      h.v3(in.translation);
    }
  }
  h.u(scene.meshes().size());
  for (const TriangleMesh& m : scene.meshes()) {
    h.u(m.material);
    h.u(m.positions.size());
    h.bytes(m.positions.data(), m.positions.size() * sizeof(vec3));
    h.u(m.normals.size());
    h.bytes(m.normals.data(), m.normals.size() * sizeof(vec3));
    h.u(m.triangles.size());
    h.bytes(m.triangles.data(), m.triangles.size() * sizeof(glm::uvec3));
    if (!m.uv0.empty() || !m.uv1.empty() || !m.tangents.empty() || !m.colors.empty()) {
      h.bytes(m.uv0.data(), m.uv0.size() * sizeof(vec2));
      h.bytes(m.uv1.data(), m.uv1.size() * sizeof(vec2));
      h.bytes(m.tangents.data(), m.tangents.size() * sizeof(glm::vec4));
      h.bytes(m.colors.data(), m.colors.size() * sizeof(glm::vec4));
    }
  }
  h.u(scene.spheres().size());
  for (const Sphere& s : scene.spheres()) h.u(s.material), h.v3(s.center), h.f(s.radius);
  h.u(scene.lights().size());
  for (const Light& l : scene.lights()) {
    h.u(uint64_t(l.type)), h.v3(l.position), h.v3(l.intensity), h.v3(l.emission);
    if (l.direction != vec3(0.f)) h.v3(l.direction), h.f(l.spotScale), h.f(l.spotOffset);
  }
  return h.value();
}

std::string fingerprintHex(uint64_t fingerprint) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fingerprint));
  return buf;
}

}  // namespace paprsek
