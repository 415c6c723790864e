// The vector (AVX2 / AVX-512) bond kernels' interface: plain data only. The per-ISA sources
// (BondKernelAvx2.cpp, BondKernelAvx512.cpp, compiled with -mavx2 / -mavx512f ...) include this
// header, <immintrin.h>, <cmath>, <cstdint> and BondKernelSimd.inl, nothing else: no inline
// function or template of the project's headers may be compiled with those flags, or the linker
// could keep an AVX copy of it for the whole program (doc/performance.md, "SIMD kernels").
#pragma once
#include <cstdint>

namespace mesolith {
namespace bondsimd {

// Links per block: a divisor of kReduceChunk (2048), so that no block straddles two energy chunks.
constexpr long kBlock = 128;
// Lanes of the energy sums (BlockOut::eacc): a multiple of every kernel's vector width and a
// divisor of kBlock, so that a vector's links fall into consecutive lanes.
constexpr long kAccLanes = 16;

// The kernels (the scalar ones they reproduce bit for bit): LinearBond's linearBondVariant<kShear,
// kBend> with bondAngles, and CentralBond's centralBond.
enum Kernel : int { LinearNone = 0, LinearShear = 1, LinearBend = 2, LinearFull = 3, Central = 4 };

// Entries of the links' geometry table (engines/bond/GeometryTable.hpp): the AVX-512 kernel's
// lookup holds each of its three quantities in four 8-double registers.
constexpr int kGeoTableMax = 32;

// The columns the kernels read (raw pointers into the scene's columns).
struct LinkArgs {
    const double* pos;     // 2 per body
    const double* theta;   // 1 per body
    const int32_t* li;     // bodies of each link
    const int32_t* lj;
    const uint8_t* state;  // LinkState: 0 intact (only intact links' results are used)
    const double* n0;      // 2 per link
    const double* theta0;  // 2 per link, or null: every link's is +0
    const double* L0;
    const double* armI;    // or null: 0.5 L0
    const double* armJ;
    // Or, where geoIndex is set, n0 and L0 from the geometry table: link k's n0x, n0y, L0 are
    // geoTable[e], geoTable[kGeoTableMax + e], geoTable[2 kGeoTableMax + e] with e = geoIndex[k]
    // (the same values as the columns; the kernel then reads neither n0 nor L0).
    const uint8_t* geoIndex;
    const double* geoTable;
    const int32_t* material;  // per link, index into mats
    const double* mats;       // the material table, matStride doubles per material
    int32_t matStride, offKr, offKs, offKm;
    int32_t oneMaterial;      // 1: the table has one material (every link's): no gathers
    double* force;            // flag kForce: the links' force column (Fr, Fs, M per link), or null
};

// Per-link results of one block, structure of arrays (entry q is link k0 + q). Filled for the
// intact links; the other entries hold garbage. Fr .. dth only when outputs are asked for.
struct alignas(64) BlockOut {
    double fjx[kBlock], fjy[kBlock], ti[kBlock], tj[kBlock];
    double Fr[kBlock], Fs[kBlock], M[kBlock], dr[kBlock], ds[kBlock], dth[kBlock];
    // The strain energies (radial, shear, bending) of the intact links, summed by residue class:
    // eacc[e][l] += energy of link k for every k with k mod kAccLanes = l, in increasing k. Set to
    // +0 by the caller at the start of a chunk of links, added to by the kernels (not
    // overwritten); the chunk's energy is then eacc[e][0] + eacc[e][1] + ... in that order
    // (engines/bond/BondLoop.hpp). The same sums at every SIMD level and thread count.
    double eacc[3][kAccLanes];
};

// Links per vector of the kernels: both work on two registers at once (see
// BondKernelAvx512.cpp): two 8-lane AVX-512 registers, two 4-lane AVX2 registers.
constexpr int kLanesAvx512 = 16;
constexpr int kLanesAvx2 = 8;

// What a block call fills besides fjx, fjy, ti, tj and the energy sums (its `flags`, or-ed):
// kOutputs the per-link Fr .. dth in BlockOut; kForce Fr, Fs, M of the intact links straight into
// LinkArgs::force (interleaved, 3 per link, by vector stores; the other links' entries untouched).
constexpr int kOutputs = 1, kForce = 2;

// Links k0 .. k0 + n - 1 (n a multiple of the lanes: kLanesAvx2, kLanesAvx512; n <= kBlock).
using BlockFn = void (*)(const LinkArgs& a, int kernel, int flags, long k0, long n, BlockOut& out);
void blockAvx2(const LinkArgs& a, int kernel, int flags, long k0, long n, BlockOut& out);
void blockAvx512(const LinkArgs& a, int kernel, int flags, long k0, long n, BlockOut& out);

}  // namespace bondsimd
}  // namespace mesolith
