// The samples of one tile, as a session's worker renders them: the tile is walked in 4 x 4
// pixel blocks and, per block and sample index, the 16 camera rays go to PathTracer::LiBlock
// as one packet (coherent rays: Embree traces them several times faster together). Sample s
// of pixel p draws from sampler.start(p, s), whose camera dimension jitters the pixel
// position, and each pixel receives its samples in index order. So an image does not depend on
// the thread count or the order tiles are rendered in. (Packet and single-ray hits can differ
// in their last bits, so the grouping of pixels into blocks, fixed by the film's tile size, can.)
#pragma once

#include <cstdint>
#include <functional>

#include "film/film.h"
#include "integrator/path_tracer.h"
#include "sampling/sampler.h"
#include "scene/camera.h"

namespace paprsek {

struct TileCounts {
  uint64_t rays = 0, capped = 0, invalid = 0, samples = 0;
};

/// A learned survival's side of a tile (`--survival adrrs|ears`): the cache of the iteration
/// and where the tile's training goes.
struct TileLearning {
  const learning::RrsState* state = nullptr;
  learning::RrsTraining* training = nullptr;
  const learning::GuideState* guide = nullptr;
  std::vector<learning::GuideRecord>* guideTraining = nullptr;
};

/// Adds samples [firstSample, firstSample + spp) of every pixel of `buf.rect` to `buf`.
/// `stale` is asked after each row of blocks; when it returns true the tile is abandoned and
/// renderTile returns false. Under a learned survival every path is traced alone (its
/// continuations branch), in the same pixel and sample order.
bool renderTile(const PathTracer& tracer, const Camera& camera, int firstSample, int spp,
                const Sampler& sampler, TileBuffer& buf, TileCounts& counts,
                const std::function<bool()>& stale, const TileLearning& learning = {});

}  // namespace paprsek
