// Shading points of textured and refracting materials: the material's textures read at the
// hit's texture coordinates (glTF 2.0's rules: base colour in sRGB times the factor and the
// vertex colour, roughness in G and metallic in B of the metallic-roughness texture,
// transmission in R, the normal map in the tangent frame of the vertex tangents), and the
// factor an emissive texture gives a mesh light's emission.
#include <cmath>

#include "scene/scene.h"

namespace paprsek {

namespace {

// Tangent and bitangent of triangle t from its positions and texture coordinates, for a mesh
// without vertex tangents: dp/du and -dp/dv (the bitangent points up the image, where glTF's v
// grows downwards and a normal map's +Y is up: the glTF loader's generated tangents and
// Blender's agree). False when the UVs are degenerate.
bool triangleTangents(const TriangleMesh& m, uint32_t t, int set, vec3& T, vec3& B) {
  const std::vector<vec2>& uv = set == 0 ? m.uv0 : m.uv1;
  if (uv.empty()) return false;
  const glm::uvec3 i = m.triangles[t];
  const vec3 e1 = m.positions[i.y] - m.positions[i.x], e2 = m.positions[i.z] - m.positions[i.x];
  const vec2 d1 = uv[i.y] - uv[i.x], d2 = uv[i.z] - uv[i.x];
  const float det = d1.x * d2.y - d1.y * d2.x;
  if (!(std::abs(det) > 1e-20f)) return false;
  const float r = 1.f / det;
  T = (e1 * d2.y - e2 * d1.y) * r;
  B = (e1 * d2.x - e2 * d1.x) * r;  // -dp/dv
  return std::isfinite(glm::dot(T, T)) && std::isfinite(glm::dot(B, B)) &&
         glm::dot(T, T) > 0.f && glm::dot(B, B) > 0.f;
}

}  // namespace

SurfaceShading Scene::shade(const Hit& hit, bool front) const {
  const MaterialDesc& m = materials_[hit.material];
  SurfaceShading s{materialBsdf_[hit.material], hit.ns, vec3(1.f)};
  if (m.type != MaterialType::MetallicRoughness) return s;
  s.bsdf.eta = front ? m.ior : 1.f / m.ior;
  if (hit.mesh == Hit::kNoMesh) return s;  // a sphere has no texture coordinates
  const TriangleMesh& mesh = meshes_[hit.mesh];
  const glm::uvec3 tri = mesh.triangles[hit.primitive];
  const float w = 1.f - hit.u - hit.v;
  const auto uvOf = [&](const TextureRef& r) {
    return r.transform(mesh.uv(hit.primitive, hit.u, hit.v, r.texCoord));
  };

  vec3 base = m.baseColor;
  if (!mesh.colors.empty())
    base *= vec3(w * mesh.colors[tri.x] + hit.u * mesh.colors[tri.y] + hit.v * mesh.colors[tri.z]);
  if (m.baseColorTexture.valid())
    base *= vec3(textures_[m.baseColorTexture.texture].sample(uvOf(m.baseColorTexture), true));
  s.bsdf.baseColor = glm::clamp(base, vec3(0.f), vec3(1.f));
  if (m.metallicRoughnessTexture.valid()) {
    const vec4 t =
        textures_[m.metallicRoughnessTexture.texture].sample(uvOf(m.metallicRoughnessTexture), false);
    s.bsdf.roughness = std::clamp(m.roughness * t.y, 0.f, 1.f);
    s.bsdf.metallic = std::clamp(m.metallic * t.z, 0.f, 1.f);
  }
  if (m.transmissionTexture.valid() && m.transmission > 0.f) {
    const vec4 t =
        textures_[m.transmissionTexture.texture].sample(uvOf(m.transmissionTexture), false);
    s.bsdf.transmission = std::clamp(m.transmission * t.x, 0.f, 1.f);
  }

  if (m.normalTexture.valid() && !mesh.normals.empty()) {
    const MeshInstance* in = hit.instance == Hit::kNoMesh ? nullptr : &instances_[hit.instance];
    // The frame in the mesh's own coordinates: interpolated normal, tangent and bitangent
    // (bitangent = w cross(n, t), glTF's rule), then mapped as the hit was.
    const vec3 N = w * mesh.normals[tri.x] + hit.u * mesh.normals[tri.y] + hit.v * mesh.normals[tri.z];
    vec3 T, B;
    bool ok = false;
    if (!mesh.tangents.empty()) {
      const glm::vec4 t4 =
          w * mesh.tangents[tri.x] + hit.u * mesh.tangents[tri.y] + hit.v * mesh.tangents[tri.z];
      T = vec3(t4);
      B = (t4.w < 0.f ? -1.f : 1.f) * glm::cross(N, T);
      ok = glm::dot(T, T) > 0.f;
    } else {
      ok = triangleTangents(mesh, hit.primitive, m.normalTexture.texCoord, T, B);
    }
    if (ok) {
      vec3 Nw = N, Tw = T, Bw = B;
      if (in) {
        Nw = in->normalMatrix * N;
        Tw = in->linear * T;
        Bw = in->linear * B;
      }
      const vec4 t = textures_[m.normalTexture.texture].sample(uvOf(m.normalTexture), false);
      const vec3 c(vec2(2.f * t.x - 1.f, 2.f * t.y - 1.f) * m.normalScale, 2.f * t.z - 1.f);
      const float lt = glm::length(Tw), lb = glm::length(Bw), ln = glm::length(Nw);
      if (lt > 0.f && lb > 0.f && ln > 0.f) {
        vec3 n = c.x * (Tw / lt) + c.y * (Bw / lb) + c.z * (Nw / ln);
        const float len = glm::length(n);
        if (len > 0.f && std::isfinite(len)) {
          n /= len;
          // Hit::ns lies on the geometric normal's side; keep the mapped normal there too.
          if (glm::dot(n, hit.ng) < 0.f) n = -n;
          s.ns = n;
        }
      }
    }
  }
  return s;
}

vec3 Scene::emissionScale(uint32_t mesh, uint32_t t, float u, float v) const {
  const TriangleMesh& m = meshes_[mesh];
  const MaterialDesc& mat = materials_[m.material];
  if (!mat.hasEmissionTexture()) return vec3(1.f);
  const vec2 uv = mat.emissiveTexture.transform(m.uv(t, u, v, mat.emissiveTexture.texCoord));
  return vec3(textures_[mat.emissiveTexture.texture].sample(uv, true));
}

}  // namespace paprsek
