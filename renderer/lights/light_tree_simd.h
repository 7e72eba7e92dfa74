// The vector arithmetic of the light tree's importance bounds, shared by light_tree.cpp (SSE,
// four children at a time), light_tree_avx2.cpp (AVX, eight at a time; built with -mavx2 and
// called only where the processor has AVX2) and light_tree_avx512.cpp (two leaf blocks, sixteen
// lanes, at a time; called only where it has AVX-512). Internal: include it from those files
// only.
// Everything here is a template or has internal linkage, so no function compiled with AVX
// instructions can stand in for one that runs everywhere.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "lights/light_tree.h"

#if !defined(PAPRSEK_NO_SIMD) && (defined(__SSE2__) || defined(_M_X64))
#include <emmintrin.h>
#define PAPRSEK_LIGHT_TREE_SSE 1
#endif
#if !defined(PAPRSEK_NO_SIMD) && defined(__AVX2__)
#include <immintrin.h>
#define PAPRSEK_LIGHT_TREE_F8 1
#endif

namespace paprsek {
namespace {

// Four floats computed side by side: SSE where there is SSE, a loop of four otherwise (the same
// IEEE operations lane by lane either way: add, sub, mul, div, sqrt, min, max are exact-rounded).
#ifdef PAPRSEK_LIGHT_TREE_SSE
struct F4 {
  __m128 v;
  static F4 load(const float* p) { return {_mm_load_ps(p)}; }
  static F4 all(float x) { return {_mm_set1_ps(x)}; }
  static F4 allBits(uint32_t b) { return {_mm_castsi128_ps(_mm_set1_epi32(int(b)))}; }
  void store(float* p) const { _mm_storeu_ps(p, v); }
};
inline F4 operator+(F4 a, F4 b) { return {_mm_add_ps(a.v, b.v)}; }
inline F4 operator-(F4 a, F4 b) { return {_mm_sub_ps(a.v, b.v)}; }
inline F4 operator*(F4 a, F4 b) { return {_mm_mul_ps(a.v, b.v)}; }
inline F4 operator/(F4 a, F4 b) { return {_mm_div_ps(a.v, b.v)}; }
inline F4 operator&(F4 a, F4 b) { return {_mm_and_ps(a.v, b.v)}; }
/// ~a & b, bit by bit.
inline F4 andnot(F4 a, F4 b) { return {_mm_andnot_ps(a.v, b.v)}; }
inline F4 sqrtv(F4 a) { return {_mm_sqrt_ps(a.v)}; }
inline F4 minv(F4 a, F4 b) { return {_mm_min_ps(a.v, b.v)}; }
inline F4 maxv(F4 a, F4 b) { return {_mm_max_ps(a.v, b.v)}; }
inline F4 lt(F4 a, F4 b) { return {_mm_cmplt_ps(a.v, b.v)}; }
inline F4 le(F4 a, F4 b) { return {_mm_cmple_ps(a.v, b.v)}; }
/// m ? a : b, lane by lane (m: all ones or all zeros).
inline F4 select(F4 m, F4 a, F4 b) {
  return {_mm_or_ps(_mm_and_ps(m.v, a.v), _mm_andnot_ps(m.v, b.v))};
}
#else
struct F4 {
  float v[4];
  static F4 load(const float* p) { return {{p[0], p[1], p[2], p[3]}}; }
  static F4 all(float x) { return {{x, x, x, x}}; }
  static F4 allBits(uint32_t b);
  void store(float* p) const { std::memcpy(p, v, sizeof v); }
};
template <typename Op>
inline F4 lanes(F4 a, F4 b, Op op) {
  F4 r;
  for (int k = 0; k < 4; ++k) r.v[k] = op(a.v[k], b.v[k]);
  return r;
}
inline uint32_t bitsOf(float x) {
  uint32_t u;
  std::memcpy(&u, &x, 4);
  return u;
}
inline float floatOf(uint32_t u) {
  float x;
  std::memcpy(&x, &u, 4);
  return x;
}
inline F4 operator+(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x + y; });
}
inline F4 operator-(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x - y; });
}
inline F4 operator*(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x * y; });
}
inline F4 operator/(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x / y; });
}
inline F4 F4::allBits(uint32_t b) { return all(floatOf(b)); }
inline F4 operator&(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return floatOf(bitsOf(x) & bitsOf(y)); });
}
inline F4 andnot(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return floatOf(~bitsOf(x) & bitsOf(y)); });
}
inline F4 sqrtv(F4 a) {
  return lanes(a, a, [](float x, float) { return std::sqrt(x); });
}
inline F4 minv(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x < y ? x : y; });
}
inline F4 maxv(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return x > y ? x : y; });
}
inline F4 lt(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return floatOf(x < y ? ~0u : 0u); });
}
inline F4 le(F4 a, F4 b) {
  return lanes(a, b, [](float x, float y) { return floatOf(x <= y ? ~0u : 0u); });
}
inline F4 select(F4 m, F4 a, F4 b) {
  F4 r;
  for (int k = 0; k < 4; ++k) r.v[k] = bitsOf(m.v[k]) ? a.v[k] : b.v[k];
  return r;
}
#endif

#ifdef PAPRSEK_LIGHT_TREE_F8
// Eight floats: AVX (compiled only into light_tree_avx2.cpp, which runs where the processor has
// AVX2). The same IEEE operations as F4's lane by lane, so the same bounds bit for bit.
struct F8 {
  __m256 v;
  static F8 load(const float* p) { return {_mm256_load_ps(p)}; }
  static F8 all(float x) { return {_mm256_set1_ps(x)}; }
  static F8 allBits(uint32_t b) { return {_mm256_castsi256_ps(_mm256_set1_epi32(int(b)))}; }
  void store(float* p) const { _mm256_storeu_ps(p, v); }
};
inline F8 operator+(F8 a, F8 b) { return {_mm256_add_ps(a.v, b.v)}; }
inline F8 operator-(F8 a, F8 b) { return {_mm256_sub_ps(a.v, b.v)}; }
inline F8 operator*(F8 a, F8 b) { return {_mm256_mul_ps(a.v, b.v)}; }
inline F8 operator/(F8 a, F8 b) { return {_mm256_div_ps(a.v, b.v)}; }
inline F8 operator&(F8 a, F8 b) { return {_mm256_and_ps(a.v, b.v)}; }
inline F8 andnot(F8 a, F8 b) { return {_mm256_andnot_ps(a.v, b.v)}; }
inline F8 sqrtv(F8 a) { return {_mm256_sqrt_ps(a.v)}; }
inline F8 minv(F8 a, F8 b) { return {_mm256_min_ps(a.v, b.v)}; }
inline F8 maxv(F8 a, F8 b) { return {_mm256_max_ps(a.v, b.v)}; }
inline F8 lt(F8 a, F8 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_LT_OS)}; }
inline F8 le(F8 a, F8 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_LE_OS)}; }
/// m ? a : b, lane by lane (m: all ones or all zeros).
inline F8 select(F8 m, F8 a, F8 b) { return {_mm256_blendv_ps(b.v, a.v, m.v)}; }
#endif

#if !defined(PAPRSEK_NO_SIMD) && defined(__AVX512F__) && defined(__AVX512DQ__)
#define PAPRSEK_LIGHT_TREE_F16 1
// Sixteen floats: two leaf blocks side by side (AVX-512, compiled only into
// light_tree_avx512.cpp, which runs where the processor has AVX-512 F and DQ). The same IEEE
// operations lane by lane as F4's and F8's. A comparison gives a mask register (M16), which
// select() takes.
struct M16 {
  __mmask16 m;
};
struct F16 {
  __m512 v;
  static F16 all(float x) { return {_mm512_set1_ps(x)}; }
  static F16 allBits(uint32_t b) { return {_mm512_castsi512_ps(_mm512_set1_epi32(int(b)))}; }
  /// Eight lanes from a (aligned), then eight from b.
  static F16 load2(const float* a, const float* b) {
    return {_mm512_insertf32x8(_mm512_zextps256_ps512(_mm256_load_ps(a)), _mm256_load_ps(b), 1)};
  }
  void store(float* p) const { _mm512_storeu_ps(p, v); }
};
inline F16 operator+(F16 a, F16 b) { return {_mm512_add_ps(a.v, b.v)}; }
inline F16 operator-(F16 a, F16 b) { return {_mm512_sub_ps(a.v, b.v)}; }
inline F16 operator*(F16 a, F16 b) { return {_mm512_mul_ps(a.v, b.v)}; }
inline F16 operator/(F16 a, F16 b) { return {_mm512_div_ps(a.v, b.v)}; }
inline F16 operator&(F16 a, F16 b) { return {_mm512_and_ps(a.v, b.v)}; }
inline F16 andnot(F16 a, F16 b) { return {_mm512_andnot_ps(a.v, b.v)}; }
inline F16 sqrtv(F16 a) { return {_mm512_sqrt_ps(a.v)}; }
inline F16 minv(F16 a, F16 b) { return {_mm512_min_ps(a.v, b.v)}; }
inline F16 maxv(F16 a, F16 b) { return {_mm512_max_ps(a.v, b.v)}; }
inline M16 lt(F16 a, F16 b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_LT_OS)}; }
inline M16 le(F16 a, F16 b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_LE_OS)}; }
/// m ? a : b, lane by lane.
inline F16 select(M16 m, F16 a, F16 b) { return {_mm512_mask_blend_ps(m.m, b.v, a.v)}; }
#endif

// The sum of a vector's lanes in sumOf()'s pairwise order, ((0 + 1) + (2 + 3)) + ..., so the
// same bits as sumOf<lanes>() over its stored lanes.
#ifdef PAPRSEK_LIGHT_TREE_SSE
inline float pairwiseSum(F4 a) {
  const __m128 t = _mm_add_ps(a.v, _mm_shuffle_ps(a.v, a.v, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm_cvtss_f32(_mm_add_ps(t, _mm_shuffle_ps(t, t, _MM_SHUFFLE(1, 0, 3, 2))));
}
#else
inline float pairwiseSum(F4 a) { return (a.v[0] + a.v[1]) + (a.v[2] + a.v[3]); }
#endif
#ifdef PAPRSEK_LIGHT_TREE_F8
inline float pairwiseSum(F8 a) {
  const __m256 t = _mm256_add_ps(a.v, _mm256_permute_ps(a.v, 0b10110001));
  const __m256 u = _mm256_add_ps(t, _mm256_permute_ps(t, 0b01001110));
  return _mm256_cvtss_f32(_mm256_add_ps(u, _mm256_permute2f128_ps(u, u, 1)));
}
#endif
#ifdef PAPRSEK_LIGHT_TREE_F16
/// Each half's (each block's) pairwiseSum() into sums[0] and sums[1].
inline void pairwiseSums(F16 a, float* sums) {
  sums[0] = pairwiseSum(F8{_mm512_castps512_ps256(a.v)});
  sums[1] = pairwiseSum(F8{_mm512_extractf32x8_ps(a.v, 1)});
}
#endif

// The importance from the bound's factor f and the centre's fc2 x d^2 (both boundV()'s and
// boundLeafV()'s): inside the bounding sphere `inside`, the centre's never above the bound
// (rounding), so that exactly the bound's zeros rule out; then weighed kBoundWeight : the rest.
template <class V, class M>
inline V blend(V f, V fc2, V invD2, M outside, V inside, V scale) {
  f = select(outside, f, inside);
  const V fc = minv(select(outside, fc2 * invD2, inside), f);
  return scale * (V::all(LightTree::kBoundWeight) * f + V::all(1.f - LightTree::kBoundWeight) * fc);
}

}  // namespace

// bound() for the children g.. of a wide node, as many as V has lanes, written without
// branches: outside the bounding sphere theta_b is its half-angle (cos, sin), inside it
// cos theta_b = -1 and sin theta_b = 0, for which both orientation factors below are 1, as are
// they for a cone of every direction (cos theta_o = -1, sin theta_o = 0); an empty slot has no
// power. hasNormal: n is not 0.
template <class V>
void LightTree::boundV(const WideNode& w, int g, const vec3& p, const vec3& n, bool hasNormal,
                       bool oriented, const ReceiverLobe& lobe, float* out) {
  const V dx = V::all(p.x) - V::load(w.cx + g), dy = V::all(p.y) - V::load(w.cy + g),
           dz = V::all(p.z) - V::load(w.cz + g);
  const V d2 = dx * dx + dy * dy + dz * dz;
  // The radius's sign bit marks a two-sided slot (|cos theta_w| below).
  const V signedR = V::load(w.radius + g);
  const V twoSided = signedR & V::allBits(0x80000000u);
  const V r = andnot(V::allBits(0x80000000u), signedR), r2 = r * r;
  // power / clamped d^2 first: the division then runs beside the cosines' dependent chain,
  // which the walk's next step waits for, instead of at its end.
  const V clamped = maxv(maxv(d2, V::all(0.25f) * r2), V::all(1e-12f));
  // At most 1e30, as below, and so never infinite (infinity x a cosine of 0 would be NaN).
  const V scale = minv(V::load(w.power + g) / clamped, V::all(1e30f));
  if (!oriented) {
    scale.store(out);
    return;
  }
  // The cosines and sines of the angles below times D = |d| (as dot products with d give
  // them), so that no quotient waits on the square root of d^2: one reciprocal 1 / d^2, which
  // runs beside them, scales the products at the end. Inside the bounding sphere (no direction)
  // every factor is the bound's 1.
  const V zero = V::all(0.f), one = V::all(1.f);
  const V outside = lt(r2, d2);
  const V invD2 = one / maxv(d2, V::all(1e-30f));
  const V dist = sqrtv(d2);
  const V cosBD = sqrtv(maxv(zero, d2 - r2));  // cos theta_b x D; sin theta_b x D = r
  // theta_x = max(0, theta_w - theta_o), then cos theta' = cos max(0, theta_x - theta_b).
  const V cosWD = andnot(
      twoSided, V::load(w.ax + g) * dx + V::load(w.ay + g) * dy + V::load(w.az + g) * dz);
  const V sinWD = sqrtv(maxv(zero, d2 - cosWD * cosWD));
  const V cosO = V::load(w.cosO + g), sinO = sqrtv(maxv(zero, one - cosO * cosO));
  const V cut = lt(cosWD, cosO * dist);
  const V cosXD = select(cut, cosWD * cosO + sinWD * sinO, dist);
  const V sinXD = select(cut, sinWD * cosO - cosWD * sinO, zero);
  // cos theta' x d^2; theta' >= pi/2 (at most 0): nothing below emits towards p.
  const V f2 = maxv(select(le(cosXD, cosBD), cosXD * cosBD + sinXD * r, d2), zero);
  V fc2 = maxv(cosXD, zero);  // the same cosine towards the centre (no theta_b), x D
  V f = f2 * invD2;
  V inside = one;  // every factor inside the bounding sphere, where there is no direction
  if (hasNormal) {
    const V ciD = V::all(-n.x) * dx + V::all(-n.y) * dy + V::all(-n.z) * dz;  // cos theta_i x D
    const V siD = sqrtv(maxv(zero, d2 - ciD * ciD));
    // cos theta'_i x d^2; 0: the node lies under p's horizon.
    const V fi2 = maxv(select(le(ciD, cosBD), ciD * cosBD + siD * r, d2), zero);
    if (lobe.glossy()) {
      // GGX: D(theta_h) for the half-vector angle theta_h >= gamma / 2 (gamma: wi's angle from
      // the mirror direction m), gamma' = max(0, gamma - theta_b) over the node; relative to
      // D(0): (a2 / (a2 + sin^2(gamma / 2) (1 - a2)))^2, sin^2(gamma / 2) = (1 - cos gamma) / 2.
      const V a2 = V::all(lobe.alpha2), k = V::all(1.f - lobe.alpha2), half = V::all(0.5f);
      const V cgD = V::all(-lobe.mirror.x) * dx + V::all(-lobe.mirror.y) * dy +
                    V::all(-lobe.mirror.z) * dz;  // cos gamma x D
      const V sgD = sqrtv(maxv(zero, d2 - cgD * cgD));
      const V g2 = select(le(cgD, cosBD), cgD * cosBD + sgD * r, d2);  // cos gamma' x d^2
      const V t = a2 / (a2 + maxv(zero, (one - g2 * invD2) * half) * k);
      // The lobe sees at most its own solid angle of the node's, 2 pi (1 - cos theta_b): capped
      // at lobe.cap / (1 - cos theta_b) = lobe.cap (d^2 + D cos theta_b D) / r^2; inside the
      // sphere, at lobe.cap (the node fills the hemisphere, 2 pi).
      const V lobeCap = V::all(lobe.cap);
      const V cap = minv(one, lobeCap * (d2 + dist * cosBD) / r2);
      inside = minv(one, lobeCap);
      f = f * select(lt(zero, fi2), minv(t * t, cap), zero);
      const V tc = a2 / (a2 + maxv(zero, (one - cgD * dist * invD2) * half) * k);
      fc2 = fc2 * dist * select(lt(zero, ciD), minv(tc * tc, cap), zero);
    } else {
      f = f * (fi2 * invD2);
      fc2 = fc2 * maxv(ciD, zero);
    }
  } else {
    fc2 = fc2 * dist;
  }
  blend(f, fc2, invD2, outside, inside, scale).store(out);
}

// boundV() for a leaf block of kind K (LightTree::LeafKind; not General), oriented: the same
// bound, without the work that the kind makes constant. Unoriented: cos theta' = 1 outside the
// sphere and cos theta_x = 1 towards the centre, no cone read. Cone0: theta_x = theta_w (sin
// theta_o = 0). w.cosO holds 1 / r^2. One reciprocal, 1 / clamped d^2, for the power's
// quotient and the cosines' (1 / d^2 outside the sphere), and at a GGX receiver one for both
// lobe factors' quotients. `ld(&WideNode::field)` gives the lanes' values of a field: of one
// block (boundLeafV()), or of two side by side (F16).
template <class V, LightTree::LeafKind K, class L>
V LightTree::boundLeafLanes(const L& ld, const vec3& p, const vec3& n, bool hasNormal,
                            const ReceiverLobe& lobe) {
  static_assert(K == Unoriented || K == Cone0);
  const V dx = V::all(p.x) - ld(&WideNode::cx), dy = V::all(p.y) - ld(&WideNode::cy),
          dz = V::all(p.z) - ld(&WideNode::cz);
  const V d2 = dx * dx + dy * dy + dz * dz;
  const V signedR = ld(&WideNode::radius);
  const V r = andnot(V::allBits(0x80000000u), signedR), r2 = r * r;
  const V clamped = maxv(maxv(d2, V::all(0.25f) * r2), V::all(1e-12f));
  // 1 / d^2 outside the sphere (where only it is used; for d^2 < 1e-12, 1e12 instead).
  const V zero = V::all(0.f), one = V::all(1.f);
  const V invD2 = one / clamped;
  const V scale = minv(ld(&WideNode::power) * invD2, V::all(1e30f));
  const auto outside = lt(r2, d2);
  const V dist = sqrtv(d2);
  const V cosBD = sqrtv(maxv(zero, d2 - r2));  // cos theta_b x D; sin theta_b x D = r
  V f, fc2;  // cos theta' (x 1), cos theta_x x D
  if constexpr (K == Unoriented) {
    f = one;
    fc2 = dist;
  } else {
    const V twoSided = signedR & V::allBits(0x80000000u);
    const V cosWD = andnot(
        twoSided, ld(&WideNode::ax) * dx + ld(&WideNode::ay) * dy + ld(&WideNode::az) * dz);
    const V sinWD = sqrtv(maxv(zero, d2 - cosWD * cosWD));
    const auto cut = lt(cosWD, dist);
    const V cosXD = select(cut, cosWD, dist), sinXD = select(cut, sinWD, zero);
    f = maxv(select(le(cosXD, cosBD), cosXD * cosBD + sinXD * r, d2), zero) * invD2;
    fc2 = maxv(cosXD, zero);
  }
  V inside = one;
  if (hasNormal) {
    const V ciD = V::all(-n.x) * dx + V::all(-n.y) * dy + V::all(-n.z) * dz;
    const V siD = sqrtv(maxv(zero, d2 - ciD * ciD));
    const V fi2 = maxv(select(le(ciD, cosBD), ciD * cosBD + siD * r, d2), zero);
    if (lobe.glossy()) {
      const V a2 = V::all(lobe.alpha2), k = V::all(1.f - lobe.alpha2), half = V::all(0.5f);
      const V cgD = V::all(-lobe.mirror.x) * dx + V::all(-lobe.mirror.y) * dy +
                    V::all(-lobe.mirror.z) * dz;
      const V sgD = sqrtv(maxv(zero, d2 - cgD * cgD));
      const V g2 = select(le(cgD, cosBD), cgD * cosBD + sgD * r, d2);
      // t = a2 / A, tc = a2 / B by one reciprocal (A, B >= a2 > 0).
      const V A = a2 + maxv(zero, (one - g2 * invD2) * half) * k;
      const V B = a2 + maxv(zero, (one - cgD * dist * invD2) * half) * k;
      const V inv = one / (A * B);
      const V t = a2 * B * inv, tc = a2 * A * inv;
      const V lobeCap = V::all(lobe.cap);
      const V cap = minv(one, lobeCap * (d2 + dist * cosBD) * ld(&WideNode::cosO));
      inside = minv(one, lobeCap);
      f = f * select(lt(zero, fi2), minv(t * t, cap), zero);
      fc2 = fc2 * dist * select(lt(zero, ciD), minv(tc * tc, cap), zero);
    } else {
      f = f * (fi2 * invD2);
      fc2 = fc2 * maxv(ciD, zero);
    }
  } else {
    fc2 = fc2 * dist;
  }
  return blend(f, fc2, invD2, outside, inside, scale);
}

// boundLeafLanes() of lanes g.. of one block (as many as V has), stored to out; returns their
// sum (in sumOf()'s order).
template <class V, LightTree::LeafKind K>
float LightTree::boundLeafV(const WideNode& w, int g, const vec3& p, const vec3& n, bool hasNormal,
                            const ReceiverLobe& lobe, float* out) {
  const auto ld = [&](const float (WideNode::*f)[kWidth]) { return V::load((w.*f) + g); };
  const V imp = boundLeafLanes<V, K>(ld, p, n, hasNormal, lobe);
  imp.store(out);
  return pairwiseSum(imp);
}

}  // namespace paprsek
