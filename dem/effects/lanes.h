#pragma once
// Several contacts at a time, for an effect's fast kernel, in the registers of the build's
// instruction set (CROSSCUT_ISA): 8 doubles with AVX-512 (x86-64-v4), 4 with AVX2
// (x86-64-v3), 2 with SSE2 (baseline, any x86-64). Arithmetic is GCC's operators on the
// intrinsic types; comparison, selection, min and max are the intrinsics. Each rounds per
// lane as its scalar twin does, and the build forbids contracting a multiply and an add into
// one (-ffp-contract=off), so a lane kernel that does its scalar Compute's operations in the
// same order gives the same bits; every contact effect is held to that
// (tests/dem/effects/lanes_test.cpp).
#include <immintrin.h>

#include <cstring>
#include <utility>

// GCC notes that a function passing these by value would have another ABI on a build with
// wider registers. Lane code is inlined, always, and never crosses a translation unit, so
// the note is silenced for the file that includes this one (the calls are where it fires).
#pragma GCC diagnostic ignored "-Wpsabi"

namespace dem::lanes {

#define CROSSCUT_LANES_INLINE inline __attribute__((always_inline))

#if defined(__AVX512F__)
using Doubles = __m512d;
using Mask = __mmask8;
CROSSCUT_LANES_INLINE Mask LessEqual(Doubles a, Doubles b) {
  return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ);
}
CROSSCUT_LANES_INLINE Mask Less(Doubles a, Doubles b) {
  return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ);
}
// Zero-masked with every lane on: the same instruction and bits as _mm512_sqrt_pd, whose
// undefined pass-through g++ 12 reports as an uninitialised read.
CROSSCUT_LANES_INLINE Doubles Sqrt(Doubles a) { return _mm512_maskz_sqrt_pd(0xFF, a); }
CROSSCUT_LANES_INLINE Doubles Select(Mask m, Doubles yes, Doubles no) {
  return _mm512_mask_blend_pd(m, no, yes);
}
CROSSCUT_LANES_INLINE bool Lane(Mask m, int l) { return (m >> l) & 1; }
CROSSCUT_LANES_INLINE bool Any(Mask m) { return m != 0; }
// std::min(a, b) is b < a ? b : a, and (V)MINPD(x, y) is x < y ? x : y: operands swapped, so
// that a signed zero or a NaN comes out as from the scalar code. Likewise max.
CROSSCUT_LANES_INLINE Doubles Min(Doubles a, Doubles b) { return _mm512_min_pd(b, a); }
CROSSCUT_LANES_INLINE Doubles Max(Doubles a, Doubles b) { return _mm512_max_pd(b, a); }
#elif defined(__AVX2__)
using Doubles = __m256d;
using Mask = __m256d;
CROSSCUT_LANES_INLINE Mask LessEqual(Doubles a, Doubles b) {
  return _mm256_cmp_pd(a, b, _CMP_LE_OQ);
}
CROSSCUT_LANES_INLINE Mask Less(Doubles a, Doubles b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
CROSSCUT_LANES_INLINE Doubles Sqrt(Doubles a) { return _mm256_sqrt_pd(a); }
CROSSCUT_LANES_INLINE Doubles Select(Mask m, Doubles yes, Doubles no) {
  return _mm256_blendv_pd(no, yes, m);
}
CROSSCUT_LANES_INLINE bool Lane(Mask m, int l) { return (_mm256_movemask_pd(m) >> l) & 1; }
CROSSCUT_LANES_INLINE bool Any(Mask m) { return _mm256_movemask_pd(m) != 0; }
CROSSCUT_LANES_INLINE Doubles Min(Doubles a, Doubles b) { return _mm256_min_pd(b, a); }
CROSSCUT_LANES_INLINE Doubles Max(Doubles a, Doubles b) { return _mm256_max_pd(b, a); }
#else
using Doubles = __m128d;
using Mask = __m128d;
CROSSCUT_LANES_INLINE Mask LessEqual(Doubles a, Doubles b) { return _mm_cmple_pd(a, b); }
CROSSCUT_LANES_INLINE Mask Less(Doubles a, Doubles b) { return _mm_cmplt_pd(a, b); }
CROSSCUT_LANES_INLINE Doubles Sqrt(Doubles a) { return _mm_sqrt_pd(a); }
CROSSCUT_LANES_INLINE Doubles Select(Mask m, Doubles yes, Doubles no) {
  return _mm_or_pd(_mm_and_pd(m, yes), _mm_andnot_pd(m, no));
}
CROSSCUT_LANES_INLINE bool Lane(Mask m, int l) { return (_mm_movemask_pd(m) >> l) & 1; }
CROSSCUT_LANES_INLINE bool Any(Mask m) { return _mm_movemask_pd(m) != 0; }
CROSSCUT_LANES_INLINE Doubles Min(Doubles a, Doubles b) { return _mm_min_pd(b, a); }
CROSSCUT_LANES_INLINE Doubles Max(Doubles a, Doubles b) { return _mm_max_pd(b, a); }
#endif

inline constexpr int kWidth = sizeof(Doubles) / sizeof(double);

CROSSCUT_LANES_INLINE Doubles Load(const double* from) {
  Doubles v;
  std::memcpy(&v, from, sizeof v);
  return v;
}
CROSSCUT_LANES_INLINE void Store(double* to, Doubles v) { std::memcpy(to, &v, sizeof v); }
CROSSCUT_LANES_INLINE Doubles Zero() { return Doubles{}; }
CROSSCUT_LANES_INLINE Doubles Broadcast(double x) { return Zero() + x; }

// Lane l = of(l), put together in registers. Not through a stack array: 8-byte stores read
// back by a wider load cannot be forwarded from the store buffer, and the load would wait
// for them to reach the cache (docs/performance.md, "Store-to-load forwarding").
template <typename Of, size_t... L>
CROSSCUT_LANES_INLINE Doubles GatherLanes(const Of& of, std::index_sequence<L...>) {
  return Doubles{of(static_cast<int>(L))...};
}
template <typename Of>
CROSSCUT_LANES_INLINE Doubles Gather(const Of& of) {
  return GatherLanes(of, std::make_index_sequence<kWidth>());
}
// Lane l set where of(l) holds: a per-contact condition (a pair type's rule, say) as a mask.
template <typename Of>
CROSSCUT_LANES_INLINE Mask MaskOf(const Of& of) {
  return Less(Broadcast(0.5), Gather([&](int l) { return of(l) ? 1.0 : 0.0; }));
}

// Three components a lane, of an array of Vec3 (or of records of three doubles).
struct Triple {
  Doubles x, y, z;
};
template <typename Of>
CROSSCUT_LANES_INLINE Triple GatherTriple(const Of& of) {
  return {Gather([&](int l) { return of(l)[0]; }), Gather([&](int l) { return of(l)[1]; }),
          Gather([&](int l) { return of(l)[2]; })};
}
// a.x b.x + a.y b.y + a.z b.z, summed in that order (Eigen's dot of a Vec3).
CROSSCUT_LANES_INLINE Doubles Dot(const Triple& a, const Triple& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

#undef CROSSCUT_LANES_INLINE

}  // namespace dem::lanes
