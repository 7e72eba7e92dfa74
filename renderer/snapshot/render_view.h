// What makes two renders comparable pixel by pixel: the same scene (its fingerprint) seen
// through the same camera (the same primary rays: eye, view direction, up, field of view and
// resolution). Error metrics against a reference mean something only then; `compare` warns and
// the viewer pauses its metrics otherwise. The camera is kept in world coordinates, as the
// `paprsek.camera.*` header attributes of snapshot/snapshot.h give it.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/math.h"
#include "scene/camera.h"

namespace paprsek {

struct RenderView {
  std::string sceneFingerprint;  ///< "" when unknown (then the scene is not compared)
  dvec3 eye{0.0}, lookAt{0.0, 0.0, -1.0}, up{0.0, 1.0, 0.0};  ///< world coordinates
  double vfovDeg = 40.0;
  int width = 0, height = 0;
};

/// The view of a render of a scene with this fingerprint through `camera` (in the scene's
/// local coordinates; `origin` is Scene::origin()).
RenderView renderViewOf(const std::string& sceneFingerprint, const dvec3& origin,
                        const CameraDesc& camera);

/// The view recorded in header attributes (renderMetadata's `paprsek.camera.eye`, `look_at`,
/// `up`, `vfov`, `resolution` and `paprsek.scene_fingerprint`). std::nullopt when there is no
/// `paprsek.camera.eye` (not a paprsek render). A camera attribute that is missing or does not
/// parse sets `*problem` to e.g. "paprsek.camera.vfov = 'abc' is not a number" (and returns
/// std::nullopt).
std::optional<RenderView> renderViewFromMetadata(
    const std::vector<std::pair<std::string, std::string>>& attributes, std::string* problem);

/// "" when `image` shows the same pixels as `reference`, else the first difference, naming it:
/// "a different scene (fingerprint 0123... against the reference's 4567...)",
/// "a different camera.eye (278 273 -790 against the reference's 278 273 -800)", and likewise
/// camera.look_at (the view direction), camera.up, camera.vfov, camera.resolution. Positions
/// agree within 1e-5 of the longer view distance |look_at - eye|, directions within 1e-5
/// radians, the field of view within 1e-5 degrees: float rounding of a camera that went round
/// the viewer's orbit and back stays far inside, the smallest orbit, pan or dolly step far
/// outside. A scene is compared only when both fingerprints are known.
std::string renderViewDifference(const RenderView& reference, const RenderView& image);

}  // namespace paprsek
