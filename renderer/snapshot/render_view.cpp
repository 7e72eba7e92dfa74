#include "snapshot/render_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace paprsek {
namespace {

constexpr double kRelativePosition = 1e-5;  // of the view distance
constexpr double kAngle = 1e-5;             // radians
constexpr double kVfov = 1e-5;              // degrees

const std::string* find(const std::vector<std::pair<std::string, std::string>>& attributes,
                        const std::string& key) {
  for (const auto& [k, v] : attributes)
    if (k == key) return &v;
  return nullptr;
}

// Exactly `n` finite numbers separated by spaces.
bool parseNumbers(const std::string& text, int n, double* out) {
  std::istringstream in(text);
  for (int i = 0; i < n; ++i) {
    std::string word;
    if (!(in >> word)) return false;
    char* end = nullptr;
    out[i] = std::strtod(word.c_str(), &end);
    if (end != word.c_str() + word.size() || !std::isfinite(out[i])) return false;
  }
  std::string rest;
  return !(in >> rest);
}

std::string fmt(const dvec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.6g %.6g %.6g", v.x, v.y, v.z);
  return buf;
}

double angle(const dvec3& a, const dvec3& b) {
  // atan2 of |a x b| and a.b: accurate for tiny angles, unlike acos.
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

dvec3 forward(const RenderView& v) { return glm::normalize(v.lookAt - v.eye); }
// The camera's own up axis: the up vector made orthogonal to the view direction.
dvec3 upAxis(const RenderView& v) {
  const dvec3 f = forward(v);
  return glm::normalize(v.up - glm::dot(v.up, f) * f);
}

}  // namespace

RenderView renderViewOf(const std::string& sceneFingerprint, const dvec3& origin,
                        const CameraDesc& camera) {
  RenderView v;
  v.sceneFingerprint = sceneFingerprint;
  v.eye = dvec3(camera.eye) + origin;
  v.lookAt = dvec3(camera.lookAt) + origin;
  v.up = dvec3(camera.up);
  v.vfovDeg = camera.vfovDeg;
  v.width = camera.width;
  v.height = camera.height;
  return v;
}

std::optional<RenderView> renderViewFromMetadata(
    const std::vector<std::pair<std::string, std::string>>& attributes, std::string* problem) {
  if (problem) problem->clear();
  if (!find(attributes, "paprsek.camera.eye")) return std::nullopt;
  const auto fail = [&](const std::string& key, const std::string* value, const char* what) {
    if (problem)
      *problem = value ? key + " = '" + *value + "' is not " + what : key + " is missing";
    return std::nullopt;
  };
  RenderView v;
  double n[3];
  struct Vec {
    const char* key;
    dvec3* out;
  };
  for (const Vec& e : {Vec{"paprsek.camera.eye", &v.eye}, Vec{"paprsek.camera.look_at", &v.lookAt},
                       Vec{"paprsek.camera.up", &v.up}}) {
    const std::string* s = find(attributes, e.key);
    if (!s || !parseNumbers(*s, 3, n)) return fail(e.key, s, "three numbers");
    *e.out = dvec3(n[0], n[1], n[2]);
  }
  if (!(glm::length(v.lookAt - v.eye) > 0))
    return fail("paprsek.camera.look_at", find(attributes, "paprsek.camera.look_at"),
                "a point other than paprsek.camera.eye");
  if (!(glm::length(glm::cross(v.up, forward(v))) > 0))
    return fail("paprsek.camera.up", find(attributes, "paprsek.camera.up"),
                "a direction across the view");
  const std::string* fov = find(attributes, "paprsek.camera.vfov");
  if (!fov || !parseNumbers(*fov, 1, n) || !(n[0] > 0 && n[0] < 180))
    return fail("paprsek.camera.vfov", fov, "a field of view in (0, 180) degrees");
  v.vfovDeg = n[0];
  const std::string* res = find(attributes, "paprsek.camera.resolution");
  if (!res || !parseNumbers(*res, 2, n) || !(n[0] >= 1 && n[1] >= 1) || n[0] != std::floor(n[0]) ||
      n[1] != std::floor(n[1]) || n[0] > 1e6 || n[1] > 1e6)
    return fail("paprsek.camera.resolution", res, "a width and height");
  v.width = int(n[0]);
  v.height = int(n[1]);
  if (const std::string* fp = find(attributes, "paprsek.scene_fingerprint"))
    v.sceneFingerprint = *fp;
  return v;
}

std::string renderViewDifference(const RenderView& ref, const RenderView& img) {
  if (!ref.sceneFingerprint.empty() && !img.sceneFingerprint.empty() &&
      ref.sceneFingerprint != img.sceneFingerprint)
    return "a different scene (fingerprint " + img.sceneFingerprint + " against the reference's " +
           ref.sceneFingerprint + ")";
  if (ref.width != img.width || ref.height != img.height)
    return "a different camera.resolution (" + std::to_string(img.width) + "x" +
           std::to_string(img.height) + " against the reference's " + std::to_string(ref.width) +
           "x" + std::to_string(ref.height) + ")";
  const auto against = [](const std::string& field, const std::string& a, const std::string& b) {
    return "a different " + field + " (" + a + " against the reference's " + b + ")";
  };
  const double scale =
      std::max(glm::length(ref.lookAt - ref.eye), glm::length(img.lookAt - img.eye));
  if (glm::length(img.eye - ref.eye) > kRelativePosition * scale)
    return against("camera.eye", fmt(img.eye), fmt(ref.eye));
  if (angle(forward(img), forward(ref)) > kAngle)
    return against("camera.look_at", "direction " + fmt(forward(img)),
                   "direction " + fmt(forward(ref)));
  if (angle(upAxis(img), upAxis(ref)) > kAngle)
    return against("camera.up", fmt(upAxis(img)), fmt(upAxis(ref)));
  if (std::abs(img.vfovDeg - ref.vfovDeg) > kVfov) {
    char a[32], b[32];
    std::snprintf(a, sizeof a, "%.6g", img.vfovDeg);
    std::snprintf(b, sizeof b, "%.6g", ref.vfovDeg);
    return against("camera.vfov", a, b);
  }
  return "";
}

}  // namespace paprsek
