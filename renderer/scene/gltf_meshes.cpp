// The glTF loader's meshes (gltf_reader.h lists its files): each primitive of a mesh becomes a
// MeshDesc, built once however many nodes use the mesh: its attributes (positions, normals, two
// texture coordinate sets, colours, tangents) read through the accessors, its triangles from
// any of the triangle modes, zero-length normals repaired, and tangents generated where a
// normal map needs them and the file gives none.
#include <algorithm>
#include <cmath>

#include "scene/gltf_reader.h"

namespace paprsek::gltf_detail {

namespace {

/// Per-vertex tangents for a normal map, following MikkTSpace's rules as far as they apply
/// without splitting vertices (M. Mikkelsen, "Simulation of wrinkled surfaces revisited",
/// MSc thesis, University of Copenhagen, 2008): each triangle's tangent dp/du and bitangent
/// from dp/dv, projected into the tangent plane of the corner's normal, normalized and
/// accumulated per vertex weighted by the corner's angle; then orthogonalized against the
/// normal (Gram-Schmidt), with the bitangent's side as the sign in w. The bitangent points
/// "up" in the image, -dp/dv (glTF's v grows downwards and normal maps have +Y up), so that
/// bitangent = w cross(n, t) as glTF defines it. A vertex whose triangles have degenerate UVs
/// gets an arbitrary tangent perpendicular to its normal. Mirrored UV islands sharing a vertex
/// are not split (MikkTSpace would): such a vertex gets the majority's handedness.
std::vector<glm::vec4> generateTangents(const MeshDesc& m, const std::vector<vec2>& uv) {
  const size_t n = m.positions.size();
  std::vector<dvec3> tsum(n, dvec3(0.0)), bsum(n, dvec3(0.0));
  for (const glm::uvec3& t : m.triangles) {
    const dvec3 p[3] = {m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]};
    const glm::dvec2 w[3] = {glm::dvec2(uv[t[0]]), glm::dvec2(uv[t[1]]), glm::dvec2(uv[t[2]])};
    const dvec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const glm::dvec2 d1 = w[1] - w[0], d2 = w[2] - w[0];
    const double det = d1.x * d2.y - d2.x * d1.y;
    if (!(std::abs(det) > 1e-20) || !std::isfinite(det)) continue;
    const dvec3 dpdu = (e1 * d2.y - e2 * d1.y) / det;
    const dvec3 dpdv = (e2 * d1.x - e1 * d2.x) / det;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = t[k];
      const dvec3 a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      const double la = glm::length(a), lb = glm::length(b);
      if (!(la > 0.0 && lb > 0.0)) continue;
      const double angle = std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0));
      const dvec3 nv(m.normals[v]);
      dvec3 tt = dpdu - nv * glm::dot(nv, dpdu);
      dvec3 bb = -dpdv - nv * glm::dot(nv, -dpdv);
      const double lt = glm::length(tt), lbb = glm::length(bb);
      if (lt > 0.0 && std::isfinite(lt)) tsum[v] += angle * tt / lt;
      if (lbb > 0.0 && std::isfinite(lbb)) bsum[v] += angle * bb / lbb;
    }
  }
  std::vector<glm::vec4> out(n);
  for (size_t v = 0; v < n; ++v) {
    const dvec3 nv(m.normals[v]);
    dvec3 t = tsum[v] - nv * glm::dot(nv, tsum[v]);
    double lt = glm::length(t);
    if (!(lt > 1e-12)) {
      // Any unit vector perpendicular to n: cross with the axis least aligned with it.
      const dvec3 axis = std::abs(nv.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
      t = glm::cross(axis, nv);
      lt = glm::length(t);
    }
    t /= lt;
    const double sign = glm::dot(glm::cross(nv, t), bsum[v]) < 0.0 ? -1.0 : 1.0;
    out[v] = glm::vec4(vec3(t), float(sign));
  }
  return out;
}

}  // namespace

const std::vector<uint32_t>& GltfReader::meshPrimitives(int mi) {
  auto it = builtMeshes_.find(mi);
  if (it != builtMeshes_.end()) return it->second;
  std::vector<uint32_t> built;
  const tinygltf::Mesh& gm = g_.meshes[size_t(mi)];
  for (size_t p = 0; p < gm.primitives.size(); ++p) {
    MeshDesc m;
    if (buildPrimitive(mi, p, m)) {
      built.push_back(uint32_t(out_.meshes.size()));
      out_.meshes.push_back(std::move(m));
    }
  }
  return builtMeshes_.emplace(mi, std::move(built)).first->second;
}

bool GltfReader::buildPrimitive(int mi, size_t pi, MeshDesc& m) {
  const tinygltf::Mesh& gm = g_.meshes[size_t(mi)];
  const tinygltf::Primitive& prim = gm.primitives[pi];
  const std::string path = idx(key(idx("meshes", size_t(mi)), "primitives"), pi);
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) {
    warnOnce("points and lines", key(path, "mode"),
             "points and lines are not rendered (a path tracer needs surfaces): skipped");
    return false;
  }
  if (mode > TINYGLTF_MODE_TRIANGLE_FAN)
    fail(key(path, "mode"), std::to_string(mode) + " is not a primitive mode (0 to 6)");
  if (!prim.targets.empty())
    warnOnce("morph targets", key(path, "targets"),
             "morph targets are not applied (the base shape is rendered)");
  const std::string attrPath = key(path, "attributes");
  const auto attr = [&](const char* name) -> int {
    const auto a = prim.attributes.find(name);
    return a == prim.attributes.end() ? -1 : a->second;
  };
  const int posA = attr("POSITION");
  if (posA < 0) {
    warn(path, "has no POSITION attribute: skipped");
    return false;
  }
  m.name = (gm.name.empty() ? idx("meshes", size_t(mi)) : gm.name) +
           (gm.primitives.size() > 1 ? "/" + std::to_string(pi) : "");
  m.field = path;
  m.instanced = true;
  {
    const std::string up = key(attrPath, "POSITION");
    const Elements e = readAccessor(posA, up, {TINYGLTF_TYPE_VEC3});
    checkFinite(e, posA, up, kMaxCoordinate);
    m.positions.resize(e.count);
    for (size_t i = 0; i < e.count; ++i) m.positions[i] = dvec3(e.at(i, 0), e.at(i, 1), e.at(i, 2));
  }
  const size_t n = m.positions.size();
  const auto sameCount = [&](const Elements& e, const std::string& up, int a) {
    if (e.count != n)
      fail(up, "accessors[" + std::to_string(a) + "] has " + std::to_string(e.count) +
                   " elements for " + std::to_string(n) + " positions");
  };
  if (int a = attr("NORMAL"); a >= 0) {
    const std::string up = key(attrPath, "NORMAL");
    const Elements e = readAccessor(a, up, {TINYGLTF_TYPE_VEC3});
    checkFinite(e, a, up);
    sameCount(e, up, a);
    m.normals.resize(n);
    for (size_t i = 0; i < n; ++i) m.normals[i] = vec3(e.at(i, 0), e.at(i, 1), e.at(i, 2));
  }
  std::vector<vec2>* uvs[2] = {&m.uv0, &m.uv1};
  for (int s = 0; s < 2; ++s) {
    const std::string name = "TEXCOORD_" + std::to_string(s);
    if (int a = attr(name.c_str()); a >= 0) {
      const std::string up = key(attrPath, name);
      const Elements e = readAccessor(a, up, {TINYGLTF_TYPE_VEC2});
      checkFinite(e, a, up);
      sameCount(e, up, a);
      uvs[s]->resize(n);
      for (size_t i = 0; i < n; ++i) (*uvs[s])[i] = vec2(e.at(i, 0), e.at(i, 1));
    }
  }
  if (int a = attr("COLOR_0"); a >= 0) {
    const std::string up = key(attrPath, "COLOR_0");
    const Elements e = readAccessor(a, up, {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4});
    checkFinite(e, a, up);
    sameCount(e, up, a);
    m.colors.resize(n);
    for (size_t i = 0; i < n; ++i)
      m.colors[i] = glm::vec4(e.at(i, 0), e.at(i, 1), e.at(i, 2), e.comps == 4 ? e.at(i, 3) : 1.0);
  }
  if (int a = attr("TANGENT"); a >= 0) {
    const std::string up = key(attrPath, "TANGENT");
    const Elements e = readAccessor(a, up, {TINYGLTF_TYPE_VEC4});
    checkFinite(e, a, up);
    sameCount(e, up, a);
    m.tangents.resize(n);
    for (size_t i = 0; i < n; ++i) {
      vec3 t(e.at(i, 0), e.at(i, 1), e.at(i, 2));
      const float l = glm::length(t);
      t = l > 0.f ? t / l : vec3(1.f, 0.f, 0.f);
      m.tangents[i] = glm::vec4(t, e.at(i, 3) < 0.0 ? -1.f : 1.f);
    }
  }
  for (const auto& [name, a] : prim.attributes)
    if (name.rfind("TEXCOORD_", 0) == 0 && name != "TEXCOORD_0" && name != "TEXCOORD_1")
      warnOnce("texcoord sets", key(attrPath, name),
               "only TEXCOORD_0 and TEXCOORD_1 are read");
    else if (name.rfind("JOINTS_", 0) == 0)
      warnOnce("skins", key(attrPath, name), "skins are not applied (the bind pose is rendered)");

  // Triangles.
  std::vector<uint32_t> order;
  if (prim.indices >= 0) {
    const std::string ip = key(path, "indices");
    const Elements e = readAccessor(prim.indices, ip, {TINYGLTF_TYPE_SCALAR});
    const int ct = g_.accessors[size_t(prim.indices)].componentType;
    if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(ip, "accessors[" + std::to_string(prim.indices) +
                   "]: indices must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
    order.resize(e.count);
    for (size_t i = 0; i < e.count; ++i) {
      const double v = e.v[i];
      if (!(v < double(n)))
        fail(ip, "accessors[" + std::to_string(prim.indices) + "] element " + std::to_string(i) +
                     ": index " + std::to_string(uint64_t(v)) + " is out of range (" +
                     std::to_string(n) + " vertices)");
      order[i] = uint32_t(v);
    }
  } else {
    order.resize(n);
    for (size_t i = 0; i < n; ++i) order[i] = uint32_t(i);
  }
  const auto add = [&](uint32_t a, uint32_t b, uint32_t c, bool skipDegenerate) {
    if (skipDegenerate && (a == b || b == c || a == c)) return;
    m.triangles.push_back(glm::uvec3(a, b, c));
  };
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (order.size() % 3 != 0)
      warn(path, std::to_string(order.size()) + " vertices is not a whole number of triangles: "
                     "the last " + std::to_string(order.size() % 3) + " ignored");
    m.triangles.reserve(order.size() / 3);
    for (size_t i = 0; i + 2 < order.size(); i += 3) add(order[i], order[i + 1], order[i + 2], false);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    // The spec's order keeps every triangle's winding: odd ones swap their first two.
    for (size_t i = 0; i + 2 < order.size(); ++i)
      add(order[i + (i % 2)], order[i + 1 - (i % 2)], order[i + 2], true);
  } else {
    for (size_t i = 1; i + 1 < order.size(); ++i) add(order[i], order[i + 1], order[0], true);
  }

  // Material, normals, tangents.
  if (prim.material >= 0) {
    checkIndex(prim.material, g_.materials, key(path, "material"), "materials");
    m.material = uint32_t(prim.material);
  } else {
    m.material = defaultMaterial();
  }
  fixNormals(m, path);
  const MaterialDesc& mat = out_.materials[m.material];
  if (mat.normalTexture.valid() && m.tangents.empty() && !m.normals.empty()) {
    const std::vector<vec2>& uv = mat.normalTexture.texCoord == 0 ? m.uv0 : m.uv1;
    if (!uv.empty()) m.tangents = generateTangents(m, uv);
  }
  return true;
}

void GltfReader::fixNormals(MeshDesc& m, const std::string& path) {
  if (m.normals.empty()) return;
  std::vector<char> bad(m.normals.size(), 0);
  bool anyBad = false;
  for (size_t i = 0; i < m.normals.size(); ++i) {
    const float l = glm::length(m.normals[i]);
    if (l > 1e-20f && std::isfinite(l))
      m.normals[i] /= l;
    else
      bad[i] = 1, anyBad = true;
  }
  if (!anyBad) return;
  std::vector<dvec3> sum(m.normals.size(), dvec3(0.0));
  std::vector<char> used(m.normals.size(), 0);
  for (const glm::uvec3& t : m.triangles) {
    const dvec3 fn = glm::cross(m.positions[t[1]] - m.positions[t[0]],
                                m.positions[t[2]] - m.positions[t[0]]);
    for (int k = 0; k < 3; ++k) {
      used[t[k]] = 1;
      if (bad[t[k]]) sum[t[k]] += fn;
    }
  }
  size_t replaced = 0;
  for (size_t i = 0; i < m.normals.size(); ++i) {
    if (!bad[i]) continue;
    const double l = glm::length(sum[i]);
    if (!(l > 0.0) || !std::isfinite(l)) {
      // A vertex of no triangle needs no normal; one of only degenerate triangles is lost.
      if (used[i]) {
        m.normals.clear();
        warn(key(path, "attributes.NORMAL"),
             "zero-length normals on degenerate triangles: the primitive is shaded flat");
        return;
      }
      m.normals[i] = vec3(0.f, 0.f, 1.f);
      continue;
    }
    m.normals[i] = vec3(sum[i] / l);
    ++replaced;
  }
  if (replaced)
    warn(key(path, "attributes.NORMAL"),
         std::to_string(replaced) + " zero-length normal(s) replaced by the face normal");
}

}  // namespace paprsek::gltf_detail
