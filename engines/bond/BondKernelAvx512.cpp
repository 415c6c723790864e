// The bond kernels with AVX-512 (F, DQ, VL): 8 links per vector. Compiled with
// -mavx512f -mavx512dq -mavx512vl -ffp-contract=off (CMakeLists.txt); called only when the CPU
// has them (core/Simd.hpp). Includes nothing of the project but the plain-data interface: see
// BondKernelSimd.hpp.
#include <immintrin.h>

#include <cmath>
#include <cstdint>

#include "engines/bond/BondKernelSimd.hpp"

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
namespace {

constexpr int W = 8;
using V = __m512d;
using I = __m256i;
using Mask = __mmask8;

inline V vset(double x) { return _mm512_set1_pd(x); }
inline V vload(const double* p) { return _mm512_loadu_pd(p); }
inline void vstore(double* p, V x) { _mm512_storeu_pd(p, x); }
inline V vadd(V a, V b) { return _mm512_add_pd(a, b); }
inline V vsub(V a, V b) { return _mm512_sub_pd(a, b); }
inline V vmul(V a, V b) { return _mm512_mul_pd(a, b); }
inline V vdiv(V a, V b) { return _mm512_div_pd(a, b); }
// (masked forms of sqrt and gather: GCC 12 warns about the plain ones' undefined source operand)
inline V vsqrt(V a) { return _mm512_maskz_sqrt_pd(0xFF, a); }
// fastRecip's seed: double(1.0f / float(r)) per lane (masked forms: see vsqrt).
inline V vseed(V r) {
    return _mm512_maskz_cvtps_pd(0xFF, _mm256_div_ps(_mm256_set1_ps(1.0f), _mm512_maskz_cvtpd_ps(0xFF, r)));
}
inline V vneg(V a) { return _mm512_xor_pd(a, _mm512_set1_pd(-0.0)); }
inline V vabs(V a) { return _mm512_andnot_pd(_mm512_set1_pd(-0.0), a); }
inline Mask vgt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
inline Mask vle(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LE_OQ); }
inline Mask mand(Mask a, Mask b) { return Mask(a & b); }
inline Mask mor(Mask a, Mask b) { return Mask(a | b); }
inline unsigned mbits(Mask m) { return unsigned(m); }
inline I iload(const int32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
inline I iadd(I a, I b) { return _mm256_add_epi32(a, b); }
inline I imuladd(I a, int32_t m, int32_t c) {
    return _mm256_add_epi32(_mm256_mullo_epi32(a, _mm256_set1_epi32(m)), _mm256_set1_epi32(c));
}
inline V vgather(const double* base, I idx) { return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xFF, idx, base, 8); }
// 2W interleaved doubles (x0 y0 x1 y1 ...) into x and y.
inline void vdeint(const double* p, V& x, V& y) {
    const V lo = _mm512_loadu_pd(p), hi = _mm512_loadu_pd(p + 8);
    x = _mm512_permutex2var_pd(lo, _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), hi);
    y = _mm512_permutex2var_pd(lo, _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15), hi);
}

#include "engines/bond/BondKernelSimd.inl"

}  // namespace

void mesolith::bondsimd::blockAvx512(const LinkArgs& a, int kernel, bool outputs, long k0, long n, BlockOut& out) {
    blockAny(a, kernel, outputs, k0, n, out);
}
#else
// A compiler without these flags: never called (core/Simd.cpp reports no AVX-512 then).
void mesolith::bondsimd::blockAvx512(const LinkArgs&, int, bool, long, long, BlockOut&) {}
#endif
