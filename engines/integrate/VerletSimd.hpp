// The vector (AVX2 / AVX-512) loops of integrate.Verlet: plain data only, for the per-ISA sources
// VerletAvx2.cpp and VerletAvx512.cpp, which include nothing else of the project (the reason:
// engines/bond/BondKernelSimd.hpp).
#pragma once
#include <cstdint>

namespace mesolith {
namespace verletsimd {

// One division per body and kick (doc/performance.md "One division per link"): with p = m I in
// [kOneDivMin, kOneDivMax] (NaN not), q = 1/p gives 1/m = I q and 1/I = m q (q, I q and m q
// normal numbers, a relative rounding of 1.5 ulp at most against 1 ulp for 1/m and tq/I); any
// other body (p outside: extreme or zero masses and inertias, NaN) takes 1/m and tq/I, as
// before. The choice is the body's alone, so the scalar and the vector loops make the same one.
constexpr double kOneDivMin = 1e-300, kOneDivMax = 1e300;

struct Args {
    double* pos;  // 2 per body
    double* vel;  // 2 per body
    double* th;
    double* om;
    const double* f;   // 2 per body
    const double* tq;
    const double* m;
    const double* I;
    const uint32_t* fl;
    double dt, h;                  // time step and dt / 2
    uint32_t blockX, blockY, blockRot;  // BodyFlag bits
};

// Bodies [i0, i1): half kick (v += h F/m, omega += h M/I on the free dofs) and drift
// (x += dt v, theta += dt omega).
using KickDriftFn = void (*)(const Args& a, long i0, long i1);
// Bodies [i0, i1): the half kick if `kick` (every body), and the first body whose
// vel.x + vel.y + omega + pos.x + pos.y is not finite (i1 if none).
using KickCheckFn = long (*)(const Args& a, long i0, long i1, bool kick);

void kickDriftAvx2(const Args& a, long i0, long i1);
long kickCheckAvx2(const Args& a, long i0, long i1, bool kick);
void kickDriftAvx512(const Args& a, long i0, long i1);
long kickCheckAvx512(const Args& a, long i0, long i1, bool kick);

}  // namespace verletsimd
}  // namespace mesolith
