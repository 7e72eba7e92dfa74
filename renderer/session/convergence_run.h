// One configuration's convergence measurement: renders progressively and measures the error
// against a reference at 1, 2, 4, ... spp until `settings.timeLimit` seconds of rendering are
// spent (the last point is where the time ran out) or `maxSpp` is reached. The session is
// stopped while the error is computed (RenderSession::continueTo), so the seconds recorded are
// rendering time only.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "metrics/convergence.h"
#include "scene/scene.h"

namespace paprsek {

/// `onPoint` (optional) is called after every measurement, e.g. to print progress.
ConvergenceCurve measureConvergence(
    std::shared_ptr<const Scene> scene, RenderSettings settings, const CameraDesc& camera,
    const std::vector<vec3>& reference, int maxSpp = 0,
    const std::function<void(const ConvergencePoint&)>& onPoint = {});

}  // namespace paprsek
