// The bond kernels with AVX-512 (F, DQ, VL): 16 links per vector (two registers). Compiled with
// -mavx512f -mavx512dq -mavx512vl -ffp-contract=off (CMakeLists.txt); called only when the CPU
// has them (core/Simd.hpp). Includes nothing of the project but the plain-data interface: see
// BondKernelSimd.hpp.
#include <immintrin.h>

#include <cmath>
#include <cstdint>

#include "engines/bond/BondKernelSimd.hpp"

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
namespace {

// Two 8-lane registers per vector (16 links): every primitive issues its instruction for both
// halves side by side, so the out-of-order core always has two independent dependency chains in
// its window (the kernel's chain, gather -> sqrt -> reciprocal -> atan2 -> forces, is longer
// than one block's instructions can cover: the single-register kernel waited on it).
constexpr int W = mesolith::bondsimd::kLanesAvx512;
struct V {
    __m512d a, b;
};
struct I {
    __m256i a, b;
};
using Mask = __mmask16;

inline Mask join(__mmask8 lo, __mmask8 hi) { return Mask(unsigned(lo) | unsigned(hi) << 8); }

inline V vset(double x) { return {_mm512_set1_pd(x), _mm512_set1_pd(x)}; }
inline V vload(const double* p) { return {_mm512_loadu_pd(p), _mm512_loadu_pd(p + 8)}; }
inline void vstore(double* p, V x) { _mm512_storeu_pd(p, x.a), _mm512_storeu_pd(p + 8, x.b); }
inline V vadd(V x, V y) { return {_mm512_add_pd(x.a, y.a), _mm512_add_pd(x.b, y.b)}; }
inline V vsub(V x, V y) { return {_mm512_sub_pd(x.a, y.a), _mm512_sub_pd(x.b, y.b)}; }
inline V vmul(V x, V y) { return {_mm512_mul_pd(x.a, y.a), _mm512_mul_pd(x.b, y.b)}; }
inline V vdiv(V x, V y) { return {_mm512_div_pd(x.a, y.a), _mm512_div_pd(x.b, y.b)}; }
// (masked forms of sqrt and gather: GCC 12 warns about the plain ones' undefined source operand)
inline V vsqrt(V x) { return {_mm512_maskz_sqrt_pd(0xFF, x.a), _mm512_maskz_sqrt_pd(0xFF, x.b)}; }
// fastRecip's seed: double(1.0f / float(r)) per lane (masked forms: see vsqrt).
inline __m512d seed8(__m512d r) {
    return _mm512_maskz_cvtps_pd(0xFF, _mm256_div_ps(_mm256_set1_ps(1.0f), _mm512_maskz_cvtpd_ps(0xFF, r)));
}
inline V vseed(V r) { return {seed8(r.a), seed8(r.b)}; }
inline V vneg(V x) {
    const __m512d m = _mm512_set1_pd(-0.0);
    return {_mm512_xor_pd(x.a, m), _mm512_xor_pd(x.b, m)};
}
inline V vabs(V x) {
    const __m512d m = _mm512_set1_pd(-0.0);
    return {_mm512_andnot_pd(m, x.a), _mm512_andnot_pd(m, x.b)};
}
inline Mask vgt(V x, V y) {
    return join(_mm512_cmp_pd_mask(x.a, y.a, _CMP_GT_OQ), _mm512_cmp_pd_mask(x.b, y.b, _CMP_GT_OQ));
}
inline Mask vle(V x, V y) {
    return join(_mm512_cmp_pd_mask(x.a, y.a, _CMP_LE_OQ), _mm512_cmp_pd_mask(x.b, y.b, _CMP_LE_OQ));
}
inline Mask mand(Mask x, Mask y) { return Mask(x & y); }
inline Mask mor(Mask x, Mask y) { return Mask(x | y); }
inline unsigned mbits(Mask m) { return unsigned(m); }
inline V vkeep(unsigned bits, V x) {
    return {_mm512_maskz_mov_pd(__mmask8(bits & 0xFFu), x.a), _mm512_maskz_mov_pd(__mmask8(bits >> 8 & 0xFFu), x.b)};
}
inline I iload(const int32_t* p) {
    return {_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)),
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 8))};
}
inline I iadd(I x, I y) { return {_mm256_add_epi32(x.a, y.a), _mm256_add_epi32(x.b, y.b)}; }
inline I imuladd(I x, int32_t m, int32_t c) {
    const __m256i vm = _mm256_set1_epi32(m), vc = _mm256_set1_epi32(c);
    return {_mm256_add_epi32(_mm256_mullo_epi32(x.a, vm), vc), _mm256_add_epi32(_mm256_mullo_epi32(x.b, vm), vc)};
}
inline V vgather(const double* base, I idx) {
    return {_mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xFF, idx.a, base, 8),
            _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xFF, idx.b, base, 8)};
}
// The geometry table's lookup (LinkArgs::geoIndex): the 16 links' entries as two vectors of
// 64-bit indices, and one quantity's value per lane from its 32 table entries (four registers):
// two two-register permutes (bits 0-3 of the index) and a blend on bit 4. Exact copies of the
// table's doubles. (masked forms: see vsqrt)
struct TI {
    __m512i a, b;
};
inline TI tindex(const uint8_t* p) {
    return {_mm512_maskz_cvtepu8_epi64(0xFF, _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p))),
            _mm512_maskz_cvtepu8_epi64(0xFF, _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + 8)))};
}
inline __m512d look8(const double* tab, __m512i e) {
    const __m512d lo = _mm512_permutex2var_pd(_mm512_load_pd(tab), e, _mm512_load_pd(tab + 8));
    const __m512d hi = _mm512_permutex2var_pd(_mm512_load_pd(tab + 16), e, _mm512_load_pd(tab + 24));
    return _mm512_mask_blend_pd(_mm512_test_epi64_mask(e, _mm512_set1_epi64(16)), lo, hi);
}
inline V vlook(const double* tab, TI t) { return {look8(tab, t.a), look8(tab, t.b)}; }

// Bit l of the result: p[l] == 0, for the 16 bytes at p.
inline unsigned stateZeroBits(const uint8_t* p) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    return unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_setzero_si128())));
}

// 2W interleaved doubles (x0 y0 x1 y1 ...) into x and y.
inline void deint8(const double* p, __m512d& x, __m512d& y) {
    const __m512d lo = _mm512_loadu_pd(p), hi = _mm512_loadu_pd(p + 8);
    x = _mm512_permutex2var_pd(lo, _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), hi);
    y = _mm512_permutex2var_pd(lo, _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15), hi);
}
inline void vdeint(const double* p, V& x, V& y) {
    deint8(p, x.a, y.a);
    deint8(p + 16, x.b, y.b);
}

// kStore3Mask[t][bits]: the 8-bit store mask of register t (doubles 8t .. 8t + 7 of 24, double d
// of link d / 3) for the links' bits from link 0, 2, 5 on (t = 0, 1, 2).
struct Store3Masks {
    unsigned char v[3][16];
    constexpr Store3Masks() : v() {
        const int first[3] = {0, 2, 5};
        for (int t = 0; t < 3; ++t)
            for (int bits = 0; bits < 16; ++bits)
                for (int e = 0; e < 8; ++e) {
                    const int l = (8 * t + e) / 3 - first[t];
                    if (bits >> l & 1) v[t][bits] = static_cast<unsigned char>(v[t][bits] | 1 << e);
                }
    }
    constexpr const unsigned char* operator[](int t) const { return v[t]; }
};
constexpr Store3Masks kStore3Mask{};

// 8 links' x, y, z interleaved (x0 y0 z0 x1 ...) into the 24 doubles at p, by permutes and three
// stores; only the links whose bit is set in m are written (masked stores where some is not).
inline void store3x8(double* p, __m512d x, __m512d y, __m512d z, unsigned m) {
    const __m512d xy0 = _mm512_permutex2var_pd(x, _mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10), y);
    const __m512d o0 = _mm512_permutex2var_pd(xy0, _mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7), z);
    const __m512d xy1 = _mm512_permutex2var_pd(x, _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5), y);
    const __m512d o1 = _mm512_permutex2var_pd(xy1, _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7), z);
    const __m512d xy2 = _mm512_permutex2var_pd(x, _mm512_setr_epi64(13, 0, 6, 14, 0, 7, 15, 0), y);
    const __m512d o2 = _mm512_permutex2var_pd(xy2, _mm512_setr_epi64(0, 13, 2, 3, 14, 5, 6, 15), z);
    if ((m & 0xFFu) == 0xFFu) {
        _mm512_storeu_pd(p, o0), _mm512_storeu_pd(p + 8, o1), _mm512_storeu_pd(p + 16, o2);
        return;
    }
    // Double d of the 24 belongs to link d / 3: the store masks of the three registers from links
    // 0-2, 2-5 and 5-7 of m, by table.
    _mm512_mask_storeu_pd(p, __mmask8(kStore3Mask[0][m & 7u]), o0);
    _mm512_mask_storeu_pd(p + 8, __mmask8(kStore3Mask[1][m >> 2 & 15u]), o1);
    _mm512_mask_storeu_pd(p + 16, __mmask8(kStore3Mask[2][m >> 5 & 7u]), o2);
}
inline void vstore3(double* p, V x, V y, V z, unsigned live) {
    store3x8(p, x.a, y.a, z.a, live & 0xFFu);
    store3x8(p + 24, x.b, y.b, z.b, live >> 8 & 0xFFu);
}

#include "engines/bond/BondKernelSimd.inl"

}  // namespace

void mesolith::bondsimd::blockAvx512(const LinkArgs& a, int kernel, int flags, long k0, long n, BlockOut& out) {
    blockAny(a, kernel, flags, k0, n, out);
}
#else
// A compiler without these flags: never called (core/Simd.cpp reports no AVX-512 then).
void mesolith::bondsimd::blockAvx512(const LinkArgs&, int, int, long, long, BlockOut&) {}
#endif
