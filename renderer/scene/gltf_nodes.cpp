// The glTF loader's scene graph (gltf_reader.h lists its files): the node hierarchy checked
// for shared children and cycles without recursion, walked depth-first from the chosen scene's
// roots into instances with world matrices; KHR_lights_punctual lights converted from
// photometric to radiometric units; and the camera: a perspective camera node chosen by name
// or index, or one framing the scene's bounds.
#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "scene/gltf_reader.h"

namespace paprsek::gltf_detail {

// -- the node hierarchy --

glm::dmat4 GltfReader::localMatrix(const tinygltf::Node& node, const std::string& path) const {
  if (!node.matrix.empty()) {
    const std::vector<double> v = numbers(node.matrix, 16, key(path, "matrix"), -1e300, 1e300);
    return glm::make_mat4(v.data());  // column-major, as glTF stores it
  }
  glm::dmat4 t(1.0);
  if (!node.translation.empty()) {
    const auto v = numbers(node.translation, 3, key(path, "translation"), -1e300, 1e300);
    t = glm::translate(glm::dmat4(1.0), dvec3(v[0], v[1], v[2]));
  }
  if (!node.rotation.empty()) {
    const auto v = numbers(node.rotation, 4, key(path, "rotation"), -1e300, 1e300);
    glm::dquat q(v[3], v[0], v[1], v[2]);  // glTF stores x, y, z, w
    const double l = glm::length(q);
    if (!(l > 0.0) || !std::isfinite(l))
      fail(key(path, "rotation"), "is not a rotation (a zero quaternion)");
    t = t * glm::mat4_cast(q / l);
  }
  if (!node.scale.empty()) {
    const auto v = numbers(node.scale, 3, key(path, "scale"), -1e300, 1e300);
    t = glm::scale(t, dvec3(v[0], v[1], v[2]));
  }
  return t;
}

std::vector<int> GltfReader::checkHierarchy() const {
  const size_t n = g_.nodes.size();
  std::vector<int> parent(n, -1);
  for (size_t i = 0; i < n; ++i) {
    const std::string cp = key(idx("nodes", i), "children");
    for (size_t k = 0; k < g_.nodes[i].children.size(); ++k) {
      const int c = g_.nodes[i].children[k];
      checkIndex(c, g_.nodes, idx(cp, k), "nodes");
      if (size_t(c) == i) fail(idx(cp, k), "nodes[" + std::to_string(i) + "] is its own child");
      if (parent[size_t(c)] >= 0)
        fail(idx(cp, k), "nodes[" + std::to_string(c) + "] has two parents: nodes[" +
                             std::to_string(parent[size_t(c)]) + "] and nodes[" +
                             std::to_string(i) + "]");
      parent[size_t(c)] = int(i);
    }
  }
  // Follow each node's parents: reaching a node of the walk in progress is a cycle.
  std::vector<uint8_t> state(n, 0);  // 0 unseen, 1 on the current walk, 2 done
  for (size_t i = 0; i < n; ++i) {
    int v = int(i);
    while (v >= 0 && state[size_t(v)] == 0) {
      state[size_t(v)] = 1;
      v = parent[size_t(v)];
    }
    if (v >= 0 && state[size_t(v)] == 1)
      fail(key(idx("nodes", size_t(v)), "children"),
           "the node hierarchy has a cycle through nodes[" + std::to_string(v) + "]");
    for (int w = int(i); w >= 0 && state[size_t(w)] == 1; w = parent[size_t(w)])
      state[size_t(w)] = 2;
  }
  return parent;
}

void GltfReader::readScene() {
  const std::vector<int> parent = checkHierarchy();
  int si = opt_.scene >= 0 ? opt_.scene : std::max(g_.defaultScene, 0);
  if (g_.scenes.empty()) {
    if (opt_.scene >= 0) fail("scenes", "the file has no scenes, so no scene " +
                                            std::to_string(opt_.scene));
    warn("scenes", "the file has no scene: nothing to render");
    frameBounds();
    return;
  }
  if (size_t(si) >= g_.scenes.size())
    fail(opt_.scene >= 0 ? "scenes" : "scene",
         "scene " + std::to_string(si) + " does not exist (the file has " +
             std::to_string(g_.scenes.size()) + ")");
  const tinygltf::Scene& scene = g_.scenes[size_t(si)];
  const std::string sp = key(idx("scenes", size_t(si)), "nodes");
  std::vector<CameraNode> cameras;
  std::vector<char> seen(g_.nodes.size(), 0);
  // Depth-first, pre-order, children in their order: a stack of (node, parent's world).
  std::vector<std::pair<int, glm::dmat4>> stack;
  for (size_t k = scene.nodes.size(); k-- > 0;) {
    const int r = scene.nodes[k];
    checkIndex(r, g_.nodes, idx(sp, k), "nodes");
    if (parent[size_t(r)] >= 0)
      fail(idx(sp, k), "nodes[" + std::to_string(r) + "] is a scene root but a child of nodes[" +
                           std::to_string(parent[size_t(r)]) + "]");
    if (seen[size_t(r)]) fail(idx(sp, k), "nodes[" + std::to_string(r) + "] is listed twice");
    seen[size_t(r)] = 1;
    stack.emplace_back(r, glm::dmat4(1.0));
  }
  while (!stack.empty()) {
    const auto [ni, parentWorld] = stack.back();
    stack.pop_back();
    const tinygltf::Node& node = g_.nodes[size_t(ni)];
    const std::string np = idx("nodes", size_t(ni));
    const glm::dmat4 world = parentWorld * localMatrix(node, np);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        if (!std::isfinite(world[c][r]))
          fail(np, "its world matrix (the product of its ancestors') is not finite");
    const std::string name = node.name.empty() ? np : node.name;
    if (node.mesh >= 0) {
      checkIndex(node.mesh, g_.meshes, key(np, "mesh"), "meshes");
      if (node.skin >= 0)
        warnOnce("skins", key(np, "skin"), "skins are not applied (the bind pose is rendered)");
      for (uint32_t mesh : meshPrimitives(node.mesh))
        out_.instances.push_back(InstanceDesc{mesh, world, name});
    }
    if (node.camera >= 0) {
      checkIndex(node.camera, g_.cameras, key(np, "camera"), "cameras");
      cameras.push_back({ni, node.camera, world});
    }
    for (const auto& [ext, v] : node.extensions) {
      if (ext != "KHR_lights_punctual") {
        unsupportedExtension(ext, key(np, "extensions"));
        continue;
      }
      const std::string lp = key(key(np, "extensions"), ext);
      if (!v.IsObject() || !v.Has("light") || !v.Get("light").IsInt())
        fail(key(lp, "light"), "expected the index of a light");
      readLight(v.Get("light").GetNumberAsInt(), world, name, key(lp, "light"));
    }
    for (size_t k = node.children.size(); k-- > 0;)
      stack.emplace_back(node.children[k], world);
  }
  chooseCamera(cameras);
}

// KHR_lights_punctual states candela (lm/sr) for point and spot lights and lux (lm/m^2) for
// directional ones. Blender 3.4's importer (add-on 3.4.50, io_scene_gltf2/blender/imp/
// gltf2_blender_light.py, read for this: convert_lighting_mode 'SPEC', "Standard", the
// default) sets a point or spot light's energy to intensity / PBR_WATTS_TO_LUMENS * 4 pi
// watts (PBR_WATTS_TO_LUMENS = 683) and a sun's strength to lux / 683 W/m^2, the colour
// separately. A Blender point light of P watts radiates P / (4 pi) W/sr, so the two meet at
// I = colour * cd / 683 W/sr. (A Blender spot's watts are also counted over the full sphere,
// so no cone factor enters.)
void GltfReader::readLight(int li, const glm::dmat4& world, const std::string& nodeName,
                           const std::string& usePath) {
  checkIndex(li, g_.lights, usePath, "the KHR_lights_punctual lights");
  const tinygltf::Light& l = g_.lights[size_t(li)];
  const std::string lp = idx("extensions.KHR_lights_punctual.lights", size_t(li));
  std::vector<double> color = {1.0, 1.0, 1.0};
  if (!l.color.empty()) color = numbers(l.color, 3, key(lp, "color"), 0.0, 1e30);
  const double intensity = inRange(l.intensity, key(lp, "intensity"), 0.0, 1e30);
  const vec3 radiometric = vec3(float(color[0] * intensity / kLumensPerWatt),
                                float(color[1] * intensity / kLumensPerWatt),
                                float(color[2] * intensity / kLumensPerWatt));
  if (l.range > 0.0)
    warnOnce("light range", key(lp, "range"),
             "a light's range is ignored (the light falls off with the square of the distance "
             "everywhere, as in Cycles)");
  const std::string name = l.name.empty() ? nodeName : l.name;
  const dvec3 axis = dvec3(world * glm::dvec4(0.0, 0.0, -1.0, 0.0));
  const auto direction = [&]() {
    const double len = glm::length(axis);
    if (!(len > 0.0)) fail(usePath, "the node's world matrix collapses the light's direction");
    return vec3(axis / len);
  };
  if (l.type == "point" || l.type == "spot") {
    PointLightDesc p;
    p.name = name;
    p.position = dvec3(world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
    p.intensity = radiometric;
    if (l.type == "spot") {
      p.spot = true;
      p.direction = direction();
      const double inner = inRange(l.spot.innerConeAngle, key(lp, "spot.innerConeAngle"), 0.0,
                                   M_PI / 2);
      const double outer = inRange(l.spot.outerConeAngle, key(lp, "spot.outerConeAngle"), 0.0,
                                   M_PI / 2);
      if (!(inner < outer))
        fail(key(lp, "spot"), "innerConeAngle must be smaller than outerConeAngle");
      if (!(outer > 0.0)) fail(key(lp, "spot.outerConeAngle"), "must be greater than 0");
      p.innerConeAngle = float(inner);
      p.outerConeAngle = float(outer);
    }
    out_.pointLights.push_back(p);
  } else if (l.type == "directional") {
    DirectionalLightDesc d;
    d.name = name;
    d.direction = direction();
    d.irradiance = radiometric;
    out_.directionalLights.push_back(d);
  } else {
    fail(key(lp, "type"), "'" + l.type + "' is not a light type (point, spot, directional)");
  }
}

// -- the camera --

void GltfReader::chooseCamera(const std::vector<CameraNode>& all) {
  std::vector<CameraNode> cams;
  for (const CameraNode& c : all) {
    const tinygltf::Camera& cam = g_.cameras[size_t(c.camera)];
    if (cam.type == "perspective")
      cams.push_back(c);
    else
      warnOnce("orthographic", idx("cameras", size_t(c.camera)),
               "'" + cam.type + "' cameras are not supported: skipped");
  }
  const auto nodeName = [&](const CameraNode& c) {
    return g_.nodes[size_t(c.node)].name;
  };
  const CameraNode* chosen = nullptr;
  if (!opt_.camera.empty()) {
    for (const CameraNode& c : cams)
      if (!chosen && nodeName(c) == opt_.camera) chosen = &c;
    for (const CameraNode& c : cams)
      if (!chosen && g_.cameras[size_t(c.camera)].name == opt_.camera) chosen = &c;
    if (!chosen && opt_.camera.find_first_not_of("0123456789") == std::string::npos &&
        opt_.camera.size() < 10) {
      const size_t k = std::stoul(opt_.camera);
      if (k < cams.size()) chosen = &cams[k];
    }
    if (!chosen) {
      std::string list;
      for (size_t k = 0; k < cams.size(); ++k) {
        const CameraNode& c = cams[k];
        const std::string cn = g_.cameras[size_t(c.camera)].name;
        list += (k ? ", " : "") + std::to_string(k) + ": '" + nodeName(cams[k]) + "'" +
                (cn.empty() ? "" : " (camera '" + cn + "')");
      }
      fail("cameras", "no camera '" + opt_.camera + "'; the scene's cameras: " +
                          (list.empty() ? "none" : list));
    }
  } else if (!cams.empty()) {
    chosen = &cams[0];
  }
  if (!chosen) {
    frameBounds();
    return;
  }
  const tinygltf::PerspectiveCamera& pc = g_.cameras[size_t(chosen->camera)].perspective;
  const std::string cp = idx("cameras", size_t(chosen->camera));
  const double yfov = inRange(pc.yfov, key(cp, "perspective.yfov"), 1e-5, 3.124);
  CameraSpec& cam = out_.camera;
  cam.eye = dvec3(chosen->world * glm::dvec4(0, 0, 0, 1));
  const dvec3 fwd(chosen->world * glm::dvec4(0, 0, -1, 0));
  const dvec3 up(chosen->world * glm::dvec4(0, 1, 0, 0));
  const std::string np = idx("nodes", size_t(chosen->node));
  if (!(glm::length(fwd) > 0.0) || !(glm::length(up) > 0.0) ||
      !(glm::length(glm::cross(glm::normalize(fwd), glm::normalize(up))) > 1e-6))
    fail(np, "the camera node's world matrix is degenerate (no view direction)");
  cam.lookAt = cam.eye + glm::normalize(fwd);
  cam.up = vec3(glm::normalize(up));
  cam.vfovDeg = float(yfov * 180.0 / M_PI);
  const int size = std::clamp(opt_.imageSize, 1, 16384);
  cam.width = cam.height = size;
  if (pc.aspectRatio > 0.0) {
    const double a = inRange(pc.aspectRatio, key(cp, "perspective.aspectRatio"), 1e-4, 1e4);
    if (a >= 1.0)
      cam.height = std::max(1, int(std::lround(size / a)));
    else
      cam.width = std::max(1, int(std::lround(size * a)));
  }
}

void GltfReader::frameBounds() {
  dvec3 lo(INFINITY), hi(-INFINITY);
  std::map<uint32_t, std::pair<dvec3, dvec3>> local;
  for (const InstanceDesc& inst : out_.instances) {
    auto it = local.find(inst.mesh);
    if (it == local.end()) {
      dvec3 a(INFINITY), b(-INFINITY);
      for (const dvec3& p : out_.meshes[inst.mesh].positions) a = glm::min(a, p), b = glm::max(b, p);
      it = local.emplace(inst.mesh, std::make_pair(a, b)).first;
    }
    const auto& [a, b] = it->second;
    if (!(a.x <= b.x)) continue;
    for (int c = 0; c < 8; ++c) {
      const dvec3 corner(c & 1 ? b.x : a.x, c & 2 ? b.y : a.y, c & 4 ? b.z : a.z);
      const dvec3 w(inst.toWorld * glm::dvec4(corner, 1.0));
      lo = glm::min(lo, w), hi = glm::max(hi, w);
    }
  }
  CameraSpec& cam = out_.camera;
  cam.vfovDeg = 40.f;
  cam.up = vec3(0.f, 1.f, 0.f);
  cam.width = cam.height = std::clamp(opt_.imageSize, 1, 16384);
  dvec3 centre(0.0);
  double radius = 1.0;
  if (lo.x <= hi.x && std::isfinite(glm::length(hi - lo))) {
    centre = 0.5 * (lo + hi);
    radius = 0.5 * glm::length(hi - lo);
    if (!(radius > 0.0)) radius = 1.0;
  }
  const dvec3 dir = glm::normalize(dvec3(0.0, 0.25, 1.0));
  const double distance = radius / std::sin(0.5 * 40.0 * M_PI / 180.0);
  cam.lookAt = centre;
  cam.eye = centre + dir * distance;
}

}  // namespace paprsek::gltf_detail
