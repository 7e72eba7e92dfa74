#include "session/convergence_run.h"

#include "sampling/sampler.h"
#include "session/render_session.h"

namespace paprsek {

ConvergenceCurve measureConvergence(std::shared_ptr<const Scene> scene, RenderSettings s,
                                    const CameraDesc& camera, const std::vector<vec3>& reference,
                                    int maxSpp,
                                    const std::function<void(const ConvergencePoint&)>& onPoint) {
  ConvergenceCurve curve;
  // zsobol lays its pattern out for the count the curve goes to, not for the first pass's one
  // sample (a layout of one sample per block would make every sample a fresh scramble).
  if (s.samplerSpp == 0)
    s.samplerSpp = maxSpp > 0 ? maxSpp : s.spp > 0 ? s.spp : Sampler::kDefaultZSobolSpp;
  s.spp = 1;
  RenderSession session(std::move(scene), s, camera);
  session.start();
  for (;;) {
    session.wait();
    const SessionStats st = session.stats();
    const FilmSnapshot snap = session.snapshot(0);  // mean and counts only
    ConvergencePoint p;
    p.seconds = st.seconds;
    p.spp = st.spp;
    p.error = computeErrorMetrics(snap.mean, reference);
    p.invalidSamples = st.invalidSamples;
    curve.points.push_back(p);
    if (onPoint) onPoint(p);
    const int next = 2 * st.spp;
    if ((maxSpp > 0 && next > maxSpp) || !session.continueTo(next)) break;
  }
  session.stop();
  return curve;
}

}  // namespace paprsek
