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
  }
  h.u(scene.spheres().size());
  for (const Sphere& s : scene.spheres()) h.u(s.material), h.v3(s.center), h.f(s.radius);
  h.u(scene.lights().size());
  for (const Light& l : scene.lights())
    h.u(uint64_t(l.type)), h.v3(l.position), h.v3(l.intensity), h.v3(l.emission);
  return h.value();
}

std::string fingerprintHex(uint64_t fingerprint) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fingerprint));
  return buf;
}

}  // namespace paprsek
