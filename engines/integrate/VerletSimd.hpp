// The vector (AVX2 / AVX-512) loops of integrate.Verlet: plain data only, for the per-ISA sources
// VerletAvx2.cpp and VerletAvx512.cpp, which include nothing else of the project (the reason:
// engines/bond/BondKernelSimd.hpp).
#pragma once
#include <cstdint>

namespace mesolith {
namespace verletsimd {

struct Args {
    double* pos;  // 2 per body
    double* vel;  // 2 per body
    double* th;
    double* om;
    const double* f;   // 2 per body
    const double* tq;
    const double* im;  // 1 / mass (Verlet's cache); null when every body has the same: im0
    const double* iI;  // 1 / inertia; null when every body has the same: iI0
    const uint32_t* fl;
    double* fz;   // the same columns as f and tq, set to +0 by the kick-drift once read (the
    double* tz;   // zeroing that Scene::computeForces would do next, done while in the cache)
    double dt, h;                  // time step and dt / 2
    uint32_t blockX, blockY, blockRot;  // BodyFlag bits
    double im0, iI0;                    // the common 1 / mass and 1 / inertia (im, iI null)
};

// Bodies [i0, i1): half kick (v += h F (1/m), omega += h M (1/I) on the free dofs) and drift
// (x += dt v, theta += dt omega); then their forces and torques are set to +0.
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
