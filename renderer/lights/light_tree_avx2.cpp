// The light tree's bounds by AVX, eight children at a time. Built with -mavx2 (renderer/
// CMakeLists.txt) and called by LightTree::boundW() only where the processor has AVX2: this
// file must define nothing but that, since any inline function it instantiated could be
// linked in place of the SSE build's copy.
#include "lights/light_tree_simd.h"

namespace paprsek {

#ifdef PAPRSEK_LIGHT_TREE_F8
void LightTree::boundW8Avx2(const WideNode* w, uint32_t count, const vec3& p, const vec3& n,
                            bool hasNormal, bool oriented, const ReceiverLobe& lobe, float* out) {
  static_assert(kWidth % 8 == 0);
  for (uint32_t i = 0; i < count; ++i)
    for (int g = 0; g < kWidth; g += 8)
      boundV<F8>(w[i], g, p, n, hasNormal, oriented, lobe, out + i * kWidth + g);
}

void LightTree::boundLeaf8Avx2(LeafKind kind, const WideNode* w, uint32_t count, const vec3& p,
                               const vec3& n, bool hasNormal, const ReceiverLobe& lobe,
                               float* out, float* sums) {
  if (kind == Unoriented)
    for (uint32_t i = 0; i < count; ++i)
      sums[i] = boundLeafV<F8, Unoriented>(w[i], 0, p, n, hasNormal, lobe, out + i * kWidth);
  else
    for (uint32_t i = 0; i < count; ++i)
      sums[i] = boundLeafV<F8, Cone0>(w[i], 0, p, n, hasNormal, lobe, out + i * kWidth);
}
#endif

}  // namespace paprsek
