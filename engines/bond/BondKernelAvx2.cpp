// The bond kernels with AVX2: 8 links per vector (two registers). Compiled with -mavx2 -ffp-contract=off
// (CMakeLists.txt; no -mfma); called only when the CPU has AVX2 (core/Simd.hpp). Includes nothing
// of the project but the plain-data interface: see BondKernelSimd.hpp.
#include <immintrin.h>

#include <cmath>
#include <cstdint>

#include "engines/bond/BondKernelSimd.hpp"

#if defined(__AVX2__)
namespace {

// Two 4-lane registers per vector (8 links), as the AVX-512 kernel: two independent dependency
// chains side by side (BondKernelAvx512.cpp says why).
constexpr int W = mesolith::bondsimd::kLanesAvx2;
struct V {
    __m256d a, b;
};
struct I {
    __m128i a, b;
};
using Mask = V;  // all-ones lanes

inline V vset(double x) { return {_mm256_set1_pd(x), _mm256_set1_pd(x)}; }
inline V vload(const double* p) { return {_mm256_loadu_pd(p), _mm256_loadu_pd(p + 4)}; }
inline void vstore(double* p, V x) { _mm256_storeu_pd(p, x.a), _mm256_storeu_pd(p + 4, x.b); }
inline V vadd(V x, V y) { return {_mm256_add_pd(x.a, y.a), _mm256_add_pd(x.b, y.b)}; }
inline V vsub(V x, V y) { return {_mm256_sub_pd(x.a, y.a), _mm256_sub_pd(x.b, y.b)}; }
inline V vmul(V x, V y) { return {_mm256_mul_pd(x.a, y.a), _mm256_mul_pd(x.b, y.b)}; }
inline V vdiv(V x, V y) { return {_mm256_div_pd(x.a, y.a), _mm256_div_pd(x.b, y.b)}; }
// fastRecip's seed: double(1.0f / float(r)) per lane.
inline __m256d seed4(__m256d r) { return _mm256_cvtps_pd(_mm_div_ps(_mm_set1_ps(1.0f), _mm256_cvtpd_ps(r))); }
inline V vseed(V r) { return {seed4(r.a), seed4(r.b)}; }
inline V vsqrt(V x) { return {_mm256_sqrt_pd(x.a), _mm256_sqrt_pd(x.b)}; }
inline V vneg(V x) {
    const __m256d m = _mm256_set1_pd(-0.0);
    return {_mm256_xor_pd(x.a, m), _mm256_xor_pd(x.b, m)};
}
inline V vabs(V x) {
    const __m256d m = _mm256_set1_pd(-0.0);
    return {_mm256_andnot_pd(m, x.a), _mm256_andnot_pd(m, x.b)};
}
inline Mask vgt(V x, V y) { return {_mm256_cmp_pd(x.a, y.a, _CMP_GT_OQ), _mm256_cmp_pd(x.b, y.b, _CMP_GT_OQ)}; }
inline Mask vle(V x, V y) { return {_mm256_cmp_pd(x.a, y.a, _CMP_LE_OQ), _mm256_cmp_pd(x.b, y.b, _CMP_LE_OQ)}; }
inline Mask mand(Mask x, Mask y) { return {_mm256_and_pd(x.a, y.a), _mm256_and_pd(x.b, y.b)}; }
inline Mask mor(Mask x, Mask y) { return {_mm256_or_pd(x.a, y.a), _mm256_or_pd(x.b, y.b)}; }
inline unsigned mbits(Mask m) { return unsigned(_mm256_movemask_pd(m.a)) | unsigned(_mm256_movemask_pd(m.b)) << 4; }
inline __m256d keep4(unsigned bits, __m256d x) {
    const __m256i lane = _mm256_setr_epi64x(1, 2, 4, 8);
    const __m256i on = _mm256_cmpeq_epi64(_mm256_and_si256(_mm256_set1_epi64x(static_cast<long long>(bits)), lane), lane);
    return _mm256_and_pd(_mm256_castsi256_pd(on), x);
}
inline V vkeep(unsigned bits, V x) { return {keep4(bits & 0xFu, x.a), keep4(bits >> 4 & 0xFu, x.b)}; }
// Bit l of the result: p[l] == 0, for the 8 bytes at p.
inline unsigned stateZeroBits(const uint8_t* p) {
    const __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
    return unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_setzero_si128()))) & 0xFFu;
}

// The geometry table's lookup (LinkArgs::geoIndex): the 8 links' entries, and one quantity's
// value per lane from the table by scalar loads (AVX2 has no two-register double permute).
struct TI {
    const uint8_t* p;
};
inline TI tindex(const uint8_t* p) { return {p}; }
inline V vlook(const double* tab, TI t) {
    const uint8_t* e = t.p;
    return {_mm256_setr_pd(tab[e[0]], tab[e[1]], tab[e[2]], tab[e[3]]),
            _mm256_setr_pd(tab[e[4]], tab[e[5]], tab[e[6]], tab[e[7]])};
}
inline I iload(const int32_t* p) {
    return {_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)), _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 4))};
}
inline I iadd(I x, I y) { return {_mm_add_epi32(x.a, y.a), _mm_add_epi32(x.b, y.b)}; }
inline I imuladd(I x, int32_t m, int32_t c) {
    const __m128i vm = _mm_set1_epi32(m), vc = _mm_set1_epi32(c);
    return {_mm_add_epi32(_mm_mullo_epi32(x.a, vm), vc), _mm_add_epi32(_mm_mullo_epi32(x.b, vm), vc)};
}
// (the masked form: GCC 12 warns about the plain one's undefined source operand)
inline __m256d gather4(const double* base, __m128i idx) {
    return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, idx, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), 8);
}
inline V vgather(const double* base, I idx) { return {gather4(base, idx.a), gather4(base, idx.b)}; }
// 2W interleaved doubles (x0 y0 x1 y1 ...) into x and y.
inline void deint4(const double* p, __m256d& x, __m256d& y) {
    const __m256d lo = _mm256_loadu_pd(p), hi = _mm256_loadu_pd(p + 4);  // x0 y0 x1 y1 | x2 y2 x3 y3
    x = _mm256_permute4x64_pd(_mm256_unpacklo_pd(lo, hi), 0xD8);         // x0 x2 x1 x3 -> x0 x1 x2 x3
    y = _mm256_permute4x64_pd(_mm256_unpackhi_pd(lo, hi), 0xD8);
}
inline void vdeint(const double* p, V& x, V& y) {
    deint4(p, x.a, y.a);
    deint4(p + 8, x.b, y.b);
}

// x, y, z interleaved (x0 y0 z0 x1 ...) at p for the lanes whose bit is set in live.
inline void vstore3(double* p, V x, V y, V z, unsigned live) {
    alignas(32) double xx[W], yy[W], zz[W];
    vstore(xx, x), vstore(yy, y), vstore(zz, z);
    for (int l = 0; l < W; ++l)
        if (live >> l & 1u) p[3 * l] = xx[l], p[3 * l + 1] = yy[l], p[3 * l + 2] = zz[l];
}

#include "engines/bond/BondKernelSimd.inl"

}  // namespace

void mesolith::bondsimd::blockAvx2(const LinkArgs& a, int kernel, int flags, long k0, long n, BlockOut& out) {
    blockAny(a, kernel, flags, k0, n, out);
}
#else
// A compiler without this flag: never called (core/Simd.cpp reports no AVX2 then).
void mesolith::bondsimd::blockAvx2(const LinkArgs&, int, int, long, long, BlockOut&) {}
#endif
