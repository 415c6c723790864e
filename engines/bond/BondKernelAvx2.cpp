// The bond kernels with AVX2: 4 links per vector. Compiled with -mavx2 -ffp-contract=off
// (CMakeLists.txt; no -mfma); called only when the CPU has AVX2 (core/Simd.hpp). Includes nothing
// of the project but the plain-data interface: see BondKernelSimd.hpp.
#include <immintrin.h>

#include <cmath>
#include <cstdint>

#include "engines/bond/BondKernelSimd.hpp"

#if defined(__AVX2__)
namespace {

constexpr int W = 4;
using V = __m256d;
using I = __m128i;
using Mask = __m256d;

inline V vset(double x) { return _mm256_set1_pd(x); }
inline V vload(const double* p) { return _mm256_loadu_pd(p); }
inline void vstore(double* p, V x) { _mm256_storeu_pd(p, x); }
inline V vadd(V a, V b) { return _mm256_add_pd(a, b); }
inline V vsub(V a, V b) { return _mm256_sub_pd(a, b); }
inline V vmul(V a, V b) { return _mm256_mul_pd(a, b); }
inline V vdiv(V a, V b) { return _mm256_div_pd(a, b); }
// fastRecip's seed: double(1.0f / float(r)) per lane.
inline V vseed(V r) { return _mm256_cvtps_pd(_mm_div_ps(_mm_set1_ps(1.0f), _mm256_cvtpd_ps(r))); }
inline V vsqrt(V a) { return _mm256_sqrt_pd(a); }
inline V vneg(V a) { return _mm256_xor_pd(a, _mm256_set1_pd(-0.0)); }
inline V vabs(V a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }
inline Mask vgt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
inline Mask vle(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
inline Mask mand(Mask a, Mask b) { return _mm256_and_pd(a, b); }
inline Mask mor(Mask a, Mask b) { return _mm256_or_pd(a, b); }
inline unsigned mbits(Mask m) { return unsigned(_mm256_movemask_pd(m)); }
inline V vkeep(unsigned bits, V x) {
    const __m256i lane = _mm256_setr_epi64x(1, 2, 4, 8);
    const __m256i on = _mm256_cmpeq_epi64(_mm256_and_si256(_mm256_set1_epi64x(static_cast<long long>(bits)), lane), lane);
    return _mm256_and_pd(_mm256_castsi256_pd(on), x);
}
inline I iload(const int32_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
inline I iadd(I a, I b) { return _mm_add_epi32(a, b); }
inline I imuladd(I a, int32_t m, int32_t c) {
    return _mm_add_epi32(_mm_mullo_epi32(a, _mm_set1_epi32(m)), _mm_set1_epi32(c));
}
// (the masked form: GCC 12 warns about the plain one's undefined source operand)
inline V vgather(const double* base, I idx) {
    return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, idx, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), 8);
}
// 2W interleaved doubles (x0 y0 x1 y1 x2 y2 x3 y3) into x and y.
inline void vdeint(const double* p, V& x, V& y) {
    const V lo = _mm256_loadu_pd(p), hi = _mm256_loadu_pd(p + 4);  // x0 y0 x1 y1 | x2 y2 x3 y3
    x = _mm256_permute4x64_pd(_mm256_unpacklo_pd(lo, hi), 0xD8);   // x0 x2 x1 x3 -> x0 x1 x2 x3
    y = _mm256_permute4x64_pd(_mm256_unpackhi_pd(lo, hi), 0xD8);
}

#include "engines/bond/BondKernelSimd.inl"

}  // namespace

void mesolith::bondsimd::blockAvx2(const LinkArgs& a, int kernel, bool outputs, long k0, long n, BlockOut& out) {
    blockAny(a, kernel, outputs, k0, n, out);
}
#else
// A compiler without this flag: never called (core/Simd.cpp reports no AVX2 then).
void mesolith::bondsimd::blockAvx2(const LinkArgs&, int, bool, long, long, BlockOut&) {}
#endif
