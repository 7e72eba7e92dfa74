// Scene::build: the description checked and turned into render-ready meshes (placed, or
// instanced), materials, textures and lights. Embree's side is scene_embree.cpp, the shading
// of a hit (textures, normal maps) scene_shading.cpp.
#include "scene/scene.h"

#include <chrono>
#include <limits>

#include "sampling/warp.h"
#include "scene/scene_error.h"

namespace paprsek {
namespace {

// Light powers feed the selection distribution: keep them finite in float (a huge emitter over
// a huge area would overflow), so its cumulative sums stay well defined.
float finitePower(double p) { return float(std::min(p, 1e30)); }

std::string where(const std::string& field, const std::string& name) {
  if (!field.empty()) return field;
  return "'" + name + "'";
}

dvec3 transformPoint(const glm::dmat4& m, const dvec3& p) { return dvec3(m * glm::dvec4(p, 1.0)); }

bool finiteMatrix(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

// The corners of a box, mapped by m: a box around the image of the box.
void transformedBounds(const glm::dmat4& m, const dvec3& lo, const dvec3& hi, dvec3& outLo,
                       dvec3& outHi) {
  for (int k = 0; k < 8; ++k) {
    const dvec3 c((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
    const dvec3 p = transformPoint(m, c);
    outLo = glm::min(outLo, p);
    outHi = glm::max(outHi, p);
  }
}

// A light's colour: finite and non-negative, else a SceneError naming `field`.
void requireNonNegative(const std::string& source, const std::string& field, const vec3& v) {
  if (!isFinite(v) || v.x < 0.f || v.y < 0.f || v.z < 0.f)
    throw SceneError(source, field, "must be finite and non-negative");
}

vec3 unitOrZero(const vec3& n) {
  const float len = glm::length(n);
  return len > 0.f && std::isfinite(len) ? n / len : vec3(0.f);
}

// Checks that the optional attribute `values` has no entry or one per vertex.
template <typename T>
void checkAttribute(const std::string& source, const MeshDesc& md, const std::vector<T>& values,
                    const char* name) {
  if (!values.empty() && values.size() != md.positions.size())
    throw SceneError(source, where(md.field, md.name) + "." + name,
                     std::to_string(values.size()) + " values for " +
                         std::to_string(md.positions.size()) + " vertices");
}

// The mean of an emissive texture's rgb over triangle t of mesh m: stratified points, about one
// per texel the triangle covers (at least 4, at most 256).
vec3 meanEmissionScale(const Light& l, const TriangleMesh& m, uint32_t t) {
  const glm::uvec3 tri = m.triangles[t];
  const int set = l.emissionRef.texCoord;
  const std::vector<vec2>& uv = set == 0 ? m.uv0 : m.uv1;
  if (uv.empty()) return vec3(l.emissionTexture.sample(l.emissionRef.transform(vec2(0.f)), true));
  const vec2 a = l.emissionRef.transform(uv[tri.x]), b = l.emissionRef.transform(uv[tri.y]),
             c = l.emissionRef.transform(uv[tri.z]);
  const vec2 e1 = b - a, e2 = c - a;
  const double texels = 0.5 * std::abs(double(e1.x) * e2.y - double(e1.y) * e2.x) *
                        l.emissionTexture.width() * l.emissionTexture.height();
  const int k = std::clamp(int(std::ceil(std::sqrt(std::isfinite(texels) ? texels : 256.0))), 2, 16);
  dvec3 sum(0.0);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      const vec2 bc = squareToUniformTriangle(vec2((float(i) + 0.5f) / float(k),
                                                   (float(j) + 0.5f) / float(k)));
      const vec2 p = (1.f - bc.x - bc.y) * a + bc.x * b + bc.y * c;
      sum += dvec3(vec3(l.emissionTexture.sample(p, true)));
    }
  return vec3(sum / double(k * k));
}

}  // namespace

std::shared_ptr<const Scene> Scene::build(const SceneDesc& desc) { return build(desc, nullptr); }

std::shared_ptr<const Scene> Scene::build(SceneDesc&& desc) { return build(desc, &desc); }

std::shared_ptr<const Scene> Scene::build(const SceneDesc& desc, SceneDesc* consumed) {
  std::shared_ptr<Scene> s(new Scene());
  s->source_ = desc.source;
  s->materials_ = desc.materials;
  s->renderDefaults_ = desc.renderDefaults;
  s->warnings_ = desc.warnings;
  if (s->materials_.empty()) throw SceneError(desc.source, "materials", "no materials");

  // Images and textures: every reference checked once here, so lookups need no checks.
  // A description given away hands its texels over (a large glTF's textures exist once).
  if (consumed)
    s->images_ = std::move(consumed->images);
  else
    s->images_ = desc.images;
  for (size_t i = 0; i < s->images_.size(); ++i)
    if (!s->images_[i].valid())
      throw SceneError(desc.source, "images[" + std::to_string(i) + "]",
                       "image '" + s->images_[i].name + "' has no valid texels");
  for (size_t i = 0; i < desc.textures.size(); ++i) {
    const TextureDesc& t = desc.textures[i];
    if (t.image >= s->images_.size())
      throw SceneError(desc.source, "textures[" + std::to_string(i) + "].source",
                       "no such image");
    s->textures_.emplace_back(s->images_[t.image], t);
  }
  for (size_t i = 0; i < s->materials_.size(); ++i) {
    const MaterialDesc& m = s->materials_[i];
    const std::string path = "materials[" + std::to_string(i) + "] ('" + m.name + "')";
    for (const auto& [ref, name] :
         {std::pair{&m.baseColorTexture, "baseColorTexture"},
          {&m.metallicRoughnessTexture, "metallicRoughnessTexture"},
          {&m.normalTexture, "normalTexture"}, {&m.emissiveTexture, "emissiveTexture"},
          {&m.transmissionTexture, "transmissionTexture"}}) {
      if (ref->texture >= int32_t(s->textures_.size()) || ref->texture < -1)
        throw SceneError(desc.source, path + "." + name, "no such texture");
      if (ref->texCoord > 1)
        throw SceneError(desc.source, path + "." + name + ".texCoord",
                         "only TEXCOORD_0 and TEXCOORD_1 are read");
    }
    if (m.type == MaterialType::MetallicRoughness && !(m.ior >= 1.f && m.ior < 1e3f))
      throw SceneError(desc.source, path + ".ior", "must be at least 1 and finite");
  }

  // Where each instanced mesh is placed.
  std::vector<std::vector<const InstanceDesc*>> placements(desc.meshes.size());
  for (size_t i = 0; i < desc.instances.size(); ++i) {
    const InstanceDesc& in = desc.instances[i];
    const std::string field = "instances[" + std::to_string(i) + "] ('" + in.name + "')";
    if (in.mesh >= desc.meshes.size()) throw SceneError(desc.source, field, "no such mesh");
    if (!desc.meshes[in.mesh].instanced)
      throw SceneError(desc.source, field,
                       "places mesh '" + desc.meshes[in.mesh].name + "', which is not instanced");
    if (!finiteMatrix(in.toWorld)) throw SceneError(desc.source, field, "transform is not finite");
    const double det = glm::determinant(glm::dmat3(in.toWorld));
    if (!(std::abs(det) > 0.0) || !std::isfinite(det))
      throw SceneError(desc.source, field, "transform is singular (it flattens the mesh)");
    placements[in.mesh].push_back(&in);
  }

  // Bounds of all geometry in double; their centre becomes the local origin. An instanced
  // mesh adds the image of its own box.
  dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  for (size_t mi = 0; mi < desc.meshes.size(); ++mi) {
    const MeshDesc& m = desc.meshes[mi];
    dvec3 mlo(std::numeric_limits<double>::infinity()), mhi(-mlo);
    for (size_t i = 0; i < m.positions.size(); ++i) {
      const dvec3& p = m.positions[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw SceneError(desc.source, where(m.field, m.name) + ".positions",
                         "vertex " + std::to_string(i) + " is not finite (NaN or Inf)");
      mlo = glm::min(mlo, p), mhi = glm::max(mhi, p);
    }
    if (m.positions.empty()) continue;
    if (!m.instanced) {
      lo = glm::min(lo, mlo), hi = glm::max(hi, mhi);
      continue;
    }
    for (const InstanceDesc* in : placements[mi]) transformedBounds(in->toWorld, mlo, mhi, lo, hi);
  }
  for (const SphereDesc& sp : desc.spheres)
    lo = glm::min(lo, sp.center - sp.radius), hi = glm::max(hi, sp.center + sp.radius);
  for (const PointLightDesc& pl : desc.pointLights)
    lo = glm::min(lo, pl.position), hi = glm::max(hi, pl.position);
  if (!(lo.x <= hi.x)) lo = hi = dvec3(0.0);
  for (int c = 0; c < 3; ++c)
    if (!(std::abs(lo[c]) < 1e18 && std::abs(hi[c]) < 1e18))
      throw SceneError(desc.source, "", "the geometry reaches beyond +-1e18 (after transforms)");
  s->origin_ = 0.5 * (lo + hi);
  s->boundsMin_ = vec3(lo - s->origin_);
  s->boundsMax_ = vec3(hi - s->origin_);
  const auto local = [&](const dvec3& p) { return vec3(p - s->origin_); };

  s->buildMeshes(desc, placements, consumed);

  for (const SphereDesc& sd : desc.spheres) {
    if (sd.material >= s->materials_.size())
      throw SceneError(desc.source, where(sd.field, sd.name) + ".material", "no such material");
    if (!(sd.radius > 0.0) || !std::isfinite(sd.radius))
      throw SceneError(desc.source, where(sd.field, sd.name) + ".radius",
                       "radius must be positive and finite");
    Sphere sp;
    sp.name = sd.name;
    sp.material = sd.material;
    sp.center = local(sd.center);
    sp.radius = float(sd.radius);
    if (!(sp.radius > 0.f))
      throw SceneError(desc.source, where(sd.field, sd.name) + ".radius",
                       "radius underflows single precision");
    s->spheres_.push_back(sp);
  }

  for (size_t i = 0; i < desc.pointLights.size(); ++i) {
    const PointLightDesc& pd = desc.pointLights[i];
    const std::string field = "lights[" + std::to_string(i) + "] ('" + pd.name + "')";
    requireNonNegative(desc.source, field + ".intensity", pd.intensity);
    Light l;
    l.type = LightType::Point;
    l.position = local(pd.position);
    l.intensity = pd.intensity;
    double solidAngle = 4.0 * M_PI;  // the integral of the falloff over the sphere
    if (pd.spot) {
      const float inner = pd.innerConeAngle, outer = pd.outerConeAngle;
      if (!(inner >= 0.f && inner < outer && outer <= 0.5f * kPi + 1e-6f))
        throw SceneError(desc.source, field + ".spot",
                         "cone angles must satisfy 0 <= inner < outer <= pi/2");
      l.direction = unitOrZero(pd.direction);
      if (isBlack(l.direction))
        throw SceneError(desc.source, field + ".direction", "is not a direction");
      const double cosO = std::cos(double(outer)), cosI = std::cos(double(inner));
      const double w = std::max(0.001, cosI - cosO);
      l.spotScale = float(1.0 / w);
      l.spotOffset = float(-cosO / w);
      // 2 pi times the integral over cos of saturate((cos - cos_o) / w)^2.
      const double ramp = cosO + w <= 1.0 ? w / 3.0 + (1.0 - cosO - w)
                                          : std::pow(1.0 - cosO, 3.0) / (3.0 * w * w);
      solidAngle = 2.0 * M_PI * ramp;
    }
    l.power = finitePower(solidAngle * luminance(pd.intensity));
    s->lights_.push_back(l);
  }

  // Camera in local coordinates.
  s->camera_.eye = local(desc.camera.eye);
  s->camera_.lookAt = local(desc.camera.lookAt);
  s->camera_.up = desc.camera.up;
  s->camera_.vfovDeg = desc.camera.vfovDeg;
  s->camera_.width = desc.camera.width;
  s->camera_.height = desc.camera.height;
  // The loader checked the view in double; the camera works in float local coordinates.
  const vec3 view = s->camera_.lookAt - s->camera_.eye;
  if (!(glm::length(view) > 0.f) || !isFinite(view))
    throw SceneError(desc.source, "camera.look_at",
                     "is too close to camera.eye for single precision");
  if (!(glm::length(glm::cross(glm::normalize(view), glm::normalize(s->camera_.up))) > 1e-6f))
    throw SceneError(desc.source, "camera.up", "is parallel to the viewing direction");

  // The environment: the map (if any) plus the constant background, as one light.
  if (desc.environment || !isBlack(desc.background)) {
    if (desc.environment) {
      std::vector<vec3> texels = desc.environment->texels;
      for (vec3& t : texels) t += desc.background;
      s->env_ = std::make_unique<EnvironmentMap>(desc.environment->width, desc.environment->height,
                                                 std::move(texels), desc.environment->rotationDeg);
    } else {
      s->env_ = std::make_unique<EnvironmentMap>(1, 1, std::vector<vec3>{desc.background}, 0.f);
    }
  }

  s->buildMaterials();
  s->buildLights(desc);
  s->buildEmbree();
  return s;
}

void Scene::buildMeshes(const SceneDesc& desc,
                        const std::vector<std::vector<const InstanceDesc*>>& placements,
                        SceneDesc* consumed) {
  for (size_t mi = 0; mi < desc.meshes.size(); ++mi) {
    const MeshDesc& md = desc.meshes[mi];
    // A description given away releases each mesh once it is placed: a large file's geometry
    // then exists about once, not twice, while the BVH is built.
    struct Release {
      MeshDesc* m;
      ~Release() {
        if (m) *m = MeshDesc{};
      }
    } release{consumed ? &consumed->meshes[mi] : nullptr};
    if (md.material >= materials_.size())
      throw SceneError(desc.source, where(md.field, md.name) + ".material", "no such material");
    checkAttribute(desc.source, md, md.normals, "normals");
    checkAttribute(desc.source, md, md.uv0, "uv0");
    checkAttribute(desc.source, md, md.uv1, "uv1");
    checkAttribute(desc.source, md, md.tangents, "tangents");
    checkAttribute(desc.source, md, md.colors, "colors");
    for (const glm::uvec3& t : md.triangles)
      if (t.x >= md.positions.size() || t.y >= md.positions.size() || t.z >= md.positions.size())
        throw SceneError(desc.source, where(md.field, md.name) + ".triangles",
                         "vertex index out of range");
    const bool emissive = materials_[md.material].isEmissive();
    if (!md.instanced) {
      placeMesh(desc, md, nullptr);
    } else if (placements[mi].empty()) {
      continue;  // a mesh no node uses
    } else if (emissive || placements[mi].size() == 1) {
      // Every triangle of an emitter is an emitter with world-space bounds of its own: copied
      // per placement, as is a mesh placed once (no instance to pay for).
      for (const InstanceDesc* in : placements[mi]) placeMesh(desc, md, in);
    } else {
      const uint32_t mesh = placeMesh(desc, md, nullptr, true);
      if (mesh == Hit::kNoMesh) continue;
      for (const InstanceDesc* in : placements[mi]) {
        MeshInstance inst;
        inst.name = in->name;
        inst.mesh = mesh;
        const glm::dmat3 lin(in->toWorld);
        inst.linear = glm::mat3(lin);
        inst.translation = vec3(dvec3(in->toWorld[3]) - origin_);
        inst.normalMatrix = glm::mat3(glm::transpose(glm::inverse(lin)));
        float scale = 0.f;
        for (int r = 0; r < 3; ++r)
          scale = std::max(scale, std::abs(inst.linear[0][r]) + std::abs(inst.linear[1][r]) +
                                      std::abs(inst.linear[2][r]));
        inst.errorScale = scale;
        instances_.push_back(std::move(inst));
      }
    }
  }
}

uint32_t Scene::placeMesh(const SceneDesc& desc, const MeshDesc& md, const InstanceDesc* in,
                          bool asInstanced) {
  TriangleMesh m;
  m.name = in ? md.name + " (" + in->name + ")" : md.name;
  m.material = md.material;
  m.instanced = asInstanced;
  const glm::dmat4 toWorld = in ? in->toWorld : glm::dmat4(1.0);
  const glm::dmat3 lin(toWorld);
  const bool flip = in && glm::determinant(lin) < 0.0;
  // The points the triangles are tested in, in double: world coordinates, or the mesh's own.
  std::vector<dvec3> world;
  const std::vector<dvec3>* pts = &md.positions;
  if (in) {
    world.reserve(md.positions.size());
    for (const dvec3& p : md.positions) world.push_back(transformPoint(toWorld, p));
    pts = &world;
  }
  // One element of slack: Embree reads the vertex and index arrays in place (shared buffers)
  // with 16-byte loads, so the last 12-byte element must be followed by 4 readable bytes.
  m.positions.reserve(pts->size() + 1);
  for (const dvec3& p : *pts) m.positions.push_back(asInstanced ? vec3(p) : vec3(p - origin_));

  size_t skipped = 0;
  m.triangles.reserve(md.triangles.size() + 1);
  for (glm::uvec3 t : md.triangles) {
    // Degenerate in double or after rounding to float: either way it cannot be hit or sampled.
    const dvec3 cd = glm::cross((*pts)[t.y] - (*pts)[t.x], (*pts)[t.z] - (*pts)[t.x]);
    const vec3 cf =
        glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
    if (!(glm::length(cd) > 0.0) || !(glm::length(cf) > 0.f)) {
      ++skipped;
      continue;
    }
    // A mirroring transform turns the winding: the front face stays the front face.
    if (flip) std::swap(t.y, t.z);
    m.triangles.push_back(t);
  }
  if (skipped)
    warnings_.push_back(desc.source + ": " + where(md.field, m.name) + ": skipped " +
                        std::to_string(skipped) + " degenerate triangle(s)");
  if (m.triangles.empty()) {
    if (materials_[m.material].isEmissive())
      throw SceneError(desc.source, where(md.field, m.name),
                       "emitter has zero area (no non-degenerate triangles)");
    warnings_.push_back(desc.source + ": " + where(md.field, m.name) +
                        ": mesh has no usable triangles, ignored");
    return Hit::kNoMesh;
  }
  if (!md.normals.empty()) {
    const glm::dmat3 nm = glm::transpose(glm::inverse(lin));
    m.normals.reserve(md.normals.size());
    for (const vec3& n : md.normals)
      m.normals.push_back(unitOrZero(in ? vec3(nm * dvec3(n)) : n));
  }
  if (!md.tangents.empty()) {
    const float sign = flip ? -1.f : 1.f;
    m.tangents.reserve(md.tangents.size());
    for (const glm::vec4& t : md.tangents) {
      const vec3 d = unitOrZero(in ? vec3(lin * dvec3(vec3(t))) : vec3(t));
      m.tangents.emplace_back(d, (t.w < 0.f ? -1.f : 1.f) * sign);
    }
  }
  m.uv0 = md.uv0;
  m.uv1 = md.uv1;
  m.colors = md.colors;
  meshes_.push_back(std::move(m));
  return uint32_t(meshes_.size() - 1);
}

void Scene::buildMaterials() {
  materialBsdf_.reserve(materials_.size());
  needsShading_.reserve(materials_.size());
  for (const MaterialDesc& m : materials_) {
    materialBsdf_.push_back(BsdfParams::of(m, true));
    // Textures, or a refraction whose index depends on the side the ray arrives from.
    needsShading_.push_back(m.textured() || (m.type == MaterialType::MetallicRoughness &&
                                              m.transmission > 0.f));
  }
}

void Scene::buildLights(const SceneDesc& desc) {
  for (size_t mi = 0; mi < meshes_.size(); ++mi) {
    TriangleMesh& m = meshes_[mi];
    const MaterialDesc& mat = materials_[m.material];
    if (!mat.isEmissive()) continue;
    Light l;
    l.type = LightType::Mesh;
    l.shape = uint32_t(mi);
    l.emission = mat.emission;
    l.twoSided = mat.twoSidedEmission;
    if (mat.hasEmissionTexture()) {
      l.textured = true;
      l.emissionTexture = textures_[mat.emissiveTexture.texture];
      l.emissionRef = mat.emissiveTexture;
    }
    std::vector<double> areas;
    areas.reserve(m.triangles.size());
    l.normals.reserve(m.triangles.size());
    double total = 0.0, lumTotal = 0.0;
    for (uint32_t ti = 0; ti < m.triangles.size(); ++ti) {
      const glm::uvec3 t = m.triangles[ti];
      const vec3 &p0 = m.positions[t.x], &p1 = m.positions[t.y], &p2 = m.positions[t.z];
      l.normals.push_back(glm::normalize(glm::cross(p1 - p0, p2 - p0)));
      const double a = 0.5 * glm::length(glm::cross(dvec3(m.positions[t.y] - m.positions[t.x]),
                                                    dvec3(m.positions[t.z] - m.positions[t.x])));
      areas.push_back(a);
      total += a;
      if (l.textured) {
        const float lum = luminance(l.emission * meanEmissionScale(l, m, ti));
        l.triangleLuminance.push_back(lum);
        lumTotal += a * lum;
      }
    }
    l.triangles = Distribution1D(areas);
    l.triangleAreas.assign(areas.begin(), areas.end());
    l.area = float(total);
    // Bounding sphere: centre of the vertices' box, radius to the farthest vertex (rounded up).
    dvec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::uvec3& t : m.triangles)
      for (const uint32_t v : {t.x, t.y, t.z}) {
        lo = glm::min(lo, dvec3(m.positions[v]));
        hi = glm::max(hi, dvec3(m.positions[v]));
      }
    if (!m.triangles.empty()) {
      l.boundCenter = vec3(0.5 * (lo + hi));  // the radius is measured from the float centre
      double r = 0.0;
      for (const glm::uvec3& t : m.triangles)
        for (const uint32_t v : {t.x, t.y, t.z})
          r = std::max(r, glm::length(dvec3(m.positions[v]) - dvec3(l.boundCenter)));
      l.boundRadius = float(r * (1.0 + 1e-5));
    }
    const double sides = l.twoSided ? 2.0 : 1.0;
    l.power = finitePower(l.textured ? M_PI * lumTotal * sides
                                     : M_PI * l.area * luminance(l.emission) * sides);
    m.light = int32_t(lights_.size());
    lights_.push_back(std::move(l));
  }
  for (size_t si = 0; si < spheres_.size(); ++si) {
    Sphere& sp = spheres_[si];
    const MaterialDesc& mat = materials_[sp.material];
    if (!mat.isEmissive()) continue;
    Light l;
    l.type = LightType::Sphere;
    l.shape = uint32_t(si);
    l.emission = mat.emission;
    l.twoSided = mat.twoSidedEmission;
    l.area = 4.f * kPi * sp.radius * sp.radius;
    l.power = finitePower(M_PI * l.area * luminance(l.emission) * (l.twoSided ? 2.0 : 1.0));
    sp.light = int32_t(lights_.size());
    lights_.push_back(std::move(l));
  }
  // Infinitely distant lights last: the directional ones, then the environment. Their power
  // is the flux through the disk of the bounding sphere (pi R^2 x irradiance, or x the
  // integral of L over the sphere).
  const double r = std::max(double(boundingRadius()), 1e-6);
  for (size_t i = 0; i < desc.directionalLights.size(); ++i) {
    const DirectionalLightDesc& dd = desc.directionalLights[i];
    const std::string field = "directional_lights[" + std::to_string(i) + "] ('" + dd.name + "')";
    requireNonNegative(desc.source, field + ".irradiance", dd.irradiance);
    Light l;
    l.type = LightType::Directional;
    l.direction = unitOrZero(dd.direction);
    if (isBlack(l.direction))
      throw SceneError(desc.source, field + ".direction", "is not a direction");
    l.intensity = dd.irradiance;
    l.power = finitePower(M_PI * r * r * luminance(dd.irradiance));
    if (isBlack(dd.irradiance)) continue;
    lights_.push_back(std::move(l));
  }
  if (env_ && env_->integratedLuminance() > 0.0) {
    Light l;
    l.type = LightType::Environment;
    l.power = finitePower(M_PI * r * r * env_->integratedLuminance());
    envLight_ = int32_t(lights_.size());
    lights_.push_back(std::move(l));
  }
  buildEmitters();
}

void Scene::buildEmitters() {
  // One selection entry per triangle of a mesh light, per other light; and the light tree
  // over all of them at a finite distance (lights() holds the infinitely distant ones last).
  std::vector<LightBounds> bounds;
  firstInfiniteEmitter_ = ~0u;
  for (uint32_t li = 0; li < lights_.size(); ++li) {
    const Light& l = lights_[li];
    emitterBase_.push_back(uint32_t(emitters_.size()));
    if (l.isInfinite() && firstInfiniteEmitter_ == ~0u)
      firstInfiniteEmitter_ = uint32_t(emitters_.size());
    const double sides = l.twoSided ? 2.0 : 1.0;
    switch (l.type) {
      case LightType::Mesh: {
        const TriangleMesh& m = meshes_[l.shape];
        const float lum = luminance(l.emission);
        for (uint32_t ti = 0; ti < m.triangles.size(); ++ti) {
          emitters_.push_back({li, ti});
          // A textured emitter's importance: its emission averaged over the triangle.
          const float power = finitePower(M_PI * l.triangleAreas[ti] *
                                          (l.textured ? l.triangleLuminance[ti] : lum) * sides);
          emitterPowers_.push_back(power);
          const glm::uvec3 t = m.triangles[ti];
          const vec3 &p0 = m.positions[t.x], &p1 = m.positions[t.y], &p2 = m.positions[t.z];
          LightBounds b;
          b.lo = glm::min(p0, glm::min(p1, p2));
          b.hi = glm::max(p0, glm::max(p1, p2));
          b.power = power;
          b.twoSided = l.twoSided;
          if (isFinite(l.normals[ti])) b.axis = l.normals[ti], b.cosTheta0 = 1.f;
          bounds.push_back(b);
        }
        break;
      }
      case LightType::Sphere: {
        const Sphere& sp = spheres_[l.shape];
        emitters_.push_back({li, kWholeLight});
        emitterPowers_.push_back(l.power);
        LightBounds b;
        b.lo = sp.center - vec3(sp.radius);
        b.hi = sp.center + vec3(sp.radius);
        b.power = l.power;
        bounds.push_back(b);
        break;
      }
      case LightType::Point: {
        emitters_.push_back({li, kWholeLight});
        emitterPowers_.push_back(l.power);
        LightBounds b;
        b.lo = b.hi = l.position;
        b.power = l.power;
        // A spot shines within its outer cone, at most pi/2 from its axis: as a one-sided
        // emitter of that normal (the tree's bound allows pi/2 around the normal cone).
        if (!isBlack(l.direction)) b.axis = l.direction, b.cosTheta0 = 1.f;
        bounds.push_back(b);
        break;
      }
      case LightType::Directional:
      case LightType::Environment:
        emitters_.push_back({li, kWholeLight});
        emitterPowers_.push_back(l.power);
        break;
    }
  }
  if (firstInfiniteEmitter_ == ~0u) firstInfiniteEmitter_ = uint32_t(emitters_.size());
  const auto t0 = std::chrono::steady_clock::now();
  lightTree_ = LightTree(bounds);
  lightTreeSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

size_t Scene::triangleCount() const {
  size_t n = 0;
  for (const TriangleMesh& m : meshes_)
    if (!m.instanced) n += m.triangles.size();
  for (const MeshInstance& in : instances_) n += meshes_[in.mesh].triangles.size();
  return n;
}

size_t Scene::textureBytes() const {
  size_t n = 0;
  for (const Image& im : images_) n += im.bytes();
  return n;
}

}  // namespace paprsek
