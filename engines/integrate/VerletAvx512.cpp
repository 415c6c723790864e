// integrate.Verlet's loops compiled for AVX-512 F, DQ, VL (CMakeLists.txt gives this source the flags, with
// -ffp-contract=off); called only when the CPU has them (core/Simd.hpp). Includes nothing of the
// project but the plain-data interface (engines/bond/BondKernelSimd.hpp says why).
#include <cmath>
#include <cstdint>

#include "engines/integrate/VerletSimd.hpp"

namespace {
#include "engines/integrate/VerletKernel.inl"
}  // namespace

void mesolith::verletsimd::kickDriftAvx512(const Args& a, long i0, long i1) { kickDriftAny(a, i0, i1); }
long mesolith::verletsimd::kickCheckAvx512(const Args& a, long i0, long i1, bool kick) {
    return kickCheckAny(a, i0, i1, kick);
}
