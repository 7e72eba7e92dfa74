// The flat picks' leaf-block bounds by AVX-512, two blocks (sixteen lanes) at a time. Built with
// -mavx512f -mavx512dq (renderer/CMakeLists.txt) and called by LightTree::boundLeafW() only
// where the processor has both: as light_tree_avx2.cpp, this file must define nothing but that.
// The walk's wide nodes are eight lanes, one AVX pass each, so they stay in light_tree_avx2.cpp.
// On Zen 4, which runs a 512-bit operation as two 256-bit halves, the gain is in the
// instructions: half as many per emitter, and 32 vector registers instead of 16, so that the
// bound's temporaries are not spilled (docs/measurements/many-lights/avx512.md).
#include "lights/light_tree_simd.h"

namespace paprsek {

#ifdef PAPRSEK_LIGHT_TREE_F16
void LightTree::boundLeaf16Avx512(LeafKind kind, const WideNode* w, uint32_t count,
                                  const vec3& p, const vec3& n, bool hasNormal,
                                  const ReceiverLobe& lobe, float* out, float* sums) {
  static_assert(kWidth == 8);  // a block is half of a 512-bit register
  uint32_t i = 0;
  for (; i + 1 < count; i += 2) {
    const WideNode &a = w[i], &b = w[i + 1];
    const auto ld = [&](const float (WideNode::*f)[kWidth]) { return F16::load2(a.*f, b.*f); };
    const F16 imp = kind == Unoriented
                        ? boundLeafLanes<F16, Unoriented>(ld, p, n, hasNormal, lobe)
                        : boundLeafLanes<F16, Cone0>(ld, p, n, hasNormal, lobe);
    imp.store(out + i * kWidth);  // the two blocks' lanes are consecutive in out
    pairwiseSums(imp, sums + i);
  }
  if (i < count)
    sums[i] = kind == Unoriented
                  ? boundLeafV<F8, Unoriented>(w[i], 0, p, n, hasNormal, lobe, out + i * kWidth)
                  : boundLeafV<F8, Cone0>(w[i], 0, p, n, hasNormal, lobe, out + i * kWidth);
}
#endif

}  // namespace paprsek
