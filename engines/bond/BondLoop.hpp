// The loop shared by the bond laws: every intact link evaluated by a kernel, its force and
// moments scattered onto its two bodies, strain energies summed per chunk of links in a fixed
// order (by residue class of the link index, see "Energy sums" below).
// The same bits with any number of threads.
//
// Summation order (what makes it deterministic). For every body the bond loop computes
//     acc = 0 + c_1 + c_2 + ... + c_n,   then force += acc,
// with c_1 .. c_n the contributions of its links in increasing link index (-f_j where the body
// is the link's i, +f_j where it is j; x - y is x + (-y) in IEEE arithmetic). That is the sum
// the earlier per-body gather through the adjacency formed, and it is formed here without a
// per-link buffer:
//   * one thread: the links are visited in increasing index and each result is added at once
//     to its two bodies' accumulators: every body sees its links in increasing order;
//   * T threads: the links are cut into T contiguous ranges (whole chunks of kReduceChunk, so
//     the energy sums are those of one thread). A body whose links all lie in one range is
//     scattered by that range's thread directly, in increasing order as above. A body touched
//     by two or more ranges (a "boundary body": a lattice row or so per cut, found when the
//     topology or the thread count changes) is not written by the threads: its contributions
//     go to a side buffer, one slot per link end on such a body, in (range, link, i before j)
//     order, which is increasing link order; a serial pass then adds the slots in that order.
//   * the accumulator is the body force itself when bond engine runs first among the force
//     engines (Scene::bodyForcesZero: every force and torque is +0, and +0 + acc is acc bit for
//     bit: acc, a sum from +0 in round-to-nearest, is never -0); otherwise a per-body buffer
//     (3 doubles) that is added to the forces afterwards.
// Broken links (not intact) contribute nothing: adding +-0 to a sum that is not -0 leaves it
// unchanged, so skipping them gives the same bits (the split path still fills their slots).
//
// Energy sums. Per chunk of kReduceChunk links and per energy (radial, shear, bending), lane l
// of bondsimd::kAccLanes (16) sums the energies of the chunk's intact links k with
// k mod 16 = l, in increasing k, from +0; the chunk's energy is lane 0 + lane 1 + ... + lane 15,
// and the step's the chunks' in order. The vector kernels add a vector of consecutive links to
// consecutive lanes at once (a 16-link AVX-512 vector to all 16, an 8-link AVX2 vector to 8 of
// them), the scalar kernel one link at a time: the same operations in the same order, so the
// same bits at every level and thread count, without a serial chain of one addition per link.
//
// Vector kernels (core/Simd.hpp level avx2 or avx512, a SimdBlock given): each chunk is cut into
// blocks of bondsimd::kBlock links; a vector kernel (engines/bond/BondKernelAvx*.cpp) computes
// the block's per-link results into small arrays (structure of arrays, the links' bits of the
// scalar kernel: same operations in the same order, no FMA), the last few links of a block that
// do not fill a vector go through the scalar kernel, and the scatter and energy sums below then
// consume the block in link order exactly as they consume the scalar kernel's results: the same
// sums in the same order, so the same bits at every level and thread count.
#pragma once
#include <algorithm>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/LinkGeometry.hpp"
#include "core/Reduce.hpp"
#include "core/Scene.hpp"
#include "core/Simd.hpp"
#include "engines/bond/BondKernelSimd.hpp"
#include "engines/bond/BondScratch.hpp"
#include "engines/bond/LinearBond.hpp"

namespace mesolith {

// A vector version of the bond engine's kernel (fn null: the scalar kernel only).
struct SimdBlock {
    bondsimd::BlockFn fn = nullptr;
    int lanes = 1;
    int kernel = 0;  // bondsimd::Kernel
    bondsimd::LinkArgs args{};
};

// The vector function of the active SIMD level (null at level scalar) and its lanes.
inline bondsimd::BlockFn simdBlockFn(int& lanes) {
    switch (simd::active()) {
        case simd::Level::Avx512: lanes = bondsimd::kLanesAvx512; return bondsimd::blockAvx512;
        case simd::Level::Avx2: lanes = bondsimd::kLanesAvx2; return bondsimd::blockAvx2;
        default: lanes = 1; return nullptr;
    }
}

namespace detail {

// A body's force (x, y) as one 16-byte value where SSE2 is there (every x86-64): loaded and
// stored whole, so that the load of a force just stored is forwarded from the store (a 16-byte
// load of two 8-byte stores is not: a stall of about 15 cycles, most of the scatter's time).
// The same IEEE operation per component as x + a, y + b.
#if defined(__SSE2__)
using Pair = __m128d;
inline Pair pairZero() { return _mm_setzero_pd(); }
inline Pair pairLoad(const double* p) { return _mm_loadu_pd(p); }
inline void pairStore(double* p, Pair v) { _mm_storeu_pd(p, v); }
inline Pair pairAdd(Pair v, double a, double b) { return _mm_add_pd(v, _mm_set_pd(b, a)); }
inline Pair pairSub(Pair v, double a, double b) { return _mm_sub_pd(v, _mm_set_pd(b, a)); }
#else
struct Pair {
    double x, y;
};
inline Pair pairZero() { return {0.0, 0.0}; }
inline Pair pairLoad(const double* p) { return {p[0], p[1]}; }
inline void pairStore(double* p, Pair v) { p[0] = v.x, p[1] = v.y; }
inline Pair pairAdd(Pair v, double a, double b) { return {v.x + a, v.y + b}; }
inline Pair pairSub(Pair v, double a, double b) { return {v.x - a, v.y - b}; }
#endif

// The body prefetch of bondRange (see there).
constexpr long kBodyAhead = 64;            // bodies prefetched past the block's last j
constexpr long kBodyPrefetchMin = 1L << 16;  // from this many bodies on (1.5 MB of pos and theta)

// Links [k0, k1) of one range, in increasing order. kOutputs: 1 write interactions.force, 2 force
// and geom
// of the intact links; kScatter: add the forces to the bodies (fo: 2 per body, to: 1 per body);
// kSplit: bodies flagged in w.boundary go to the side buffer from slot `slot` on. kVec: the
// per-link results come block by block from vec (its vector kernel, the scalar kernel for the
// block's last links that do not fill a vector), otherwise from the scalar kernel link by link.
template <int kOutputs, bool kScatter, bool kSplit, bool kShearEnergy, bool kBendEnergy, bool kVec, class Kernel>
void bondRange(Scene& s, BondScratch& w, long c0, long c1, int64_t slot, double* fo, double* to, Kernel& kernel,
               const SimdBlock* vec) {
    InteractionStore& L = s.interactions;
    const long nl = long(L.size());
    const double* pos = s.bodies.pos.data();
    const double* th = s.bodies.theta.data();
    const uint8_t* st = L.state.data();
    const int32_t* li = L.i.data();
    const int32_t* lj = L.j.data();
    const uint8_t* bnd = kSplit ? w.boundary.data() : nullptr;
    double* sb = kSplit ? w.side.data() : nullptr;
    double* F = kOutputs ? L.force.data() : nullptr;
    double* G = kOutputs == 2 ? L.geom.data() : nullptr;
    // The chunk's strain energies by residue class of the link index (bondsimd::BlockOut::eacc);
    // the vector kernels add to them, the scalar kernel's links below.
    alignas(64) bondsimd::BlockOut blk;  // (the rest uninitialised: filled before it is read)
    constexpr long kLanes = bondsimd::kAccLanes;
    auto addEnergies = [&](long k, const BondResult& o) {
        if constexpr (kScatter) {
            blk.eacc[0][k & (kLanes - 1)] += o.energy_r;
            if constexpr (kShearEnergy) blk.eacc[1][k & (kLanes - 1)] += o.energy_s;
            if constexpr (kBendEnergy) blk.eacc[2][k & (kLanes - 1)] += o.energy_m;
        }
    };
    // Body i's force and torque are held in registers (hxy, ht) while successive links have
    // the same i (the links are sorted by body i): the same sums in the same order as adding to
    // memory link by link (no other link end of the run can be body i: a link's j is not its
    // i), without a store-to-load chain through memory per link. `held` is the body in them
    // (-1: none); written back when i changes and at the end of the range.
    long held = -1;
    Pair hxy = pairZero();
    double ht = 0.0;
    auto writeBack = [&]() {
        if (held >= 0) {
            pairStore(fo + 2 * held, hxy);
            to[held] = ht;
        }
    };
    // Link k (intact) with result o: its contributions to its bodies (consumeForces), and its
    // outputs (the energies go to blk.eacc: addEnergies, or the vector kernel).
    auto consumeForces = [&](long i, long j, const BondResult& o) {
        if constexpr (kScatter) {
            if (kSplit && bnd[i]) {
                sb[3 * slot] = -o.fjx;
                sb[3 * slot + 1] = -o.fjy;
                sb[3 * slot + 2] = o.ti;
                ++slot;
            } else {
                if (i != held) {
                    writeBack();
                    held = i;
                    hxy = pairLoad(fo + 2 * i);
                    ht = to[i];
                }
                hxy = pairSub(hxy, o.fjx, o.fjy);
                ht += o.ti;
            }
            if (kSplit && bnd[j]) {
                sb[3 * slot] = o.fjx;
                sb[3 * slot + 1] = o.fjy;
                sb[3 * slot + 2] = o.tj;
                ++slot;
            } else {
                pairStore(fo + 2 * j, pairAdd(pairLoad(fo + 2 * j), o.fjx, o.fjy));
                to[j] += o.tj;
            }
        }
    };
    auto consume = [&](long k, long i, long j, const BondResult& o) {
        consumeForces(i, j, o);
        if constexpr (kOutputs) {
            F[3 * k] = o.Fr;
            F[3 * k + 1] = o.Fs;
            F[3 * k + 2] = o.M;
            if constexpr (kOutputs == 2) {
                G[3 * k] = o.dr;
                G[3 * k + 1] = o.ds;
                G[3 * k + 2] = o.dtheta;
            }
        }
    };
    // A link that is not intact: the friction law's business (Table 1).
    auto skip = [&](long i, long j) {
        if constexpr (kScatter && kSplit) {  // keep the slots in step: zero contributions
            for (const long b : {i, j})
                if (bnd[b]) {
                    sb[3 * slot] = sb[3 * slot + 1] = sb[3 * slot + 2] = 0.0;
                    ++slot;
                }
        }
    };
    constexpr int kBlockFlags = kOutputs == 2 ? bondsimd::kOutputs : kOutputs == 1 ? bondsimd::kForce : 0;
    bondsimd::LinkArgs args{};  // the vector kernel's columns, with the force column as it is now
    if constexpr (kVec) {
        args = vec->args;
        args.force = F;
    }
    // Body prefetch (read-only hints: no bits). The vector kernels gather the bodies' positions
    // and angles; on a scene far larger than the caches the j bodies' lines at the leading edge
    // (the next lattice row) then come from memory unannounced: a prefetch of them kBodyAhead
    // bodies ahead of the block's last j saves 8 % of the step at L(700,1400) (none of the link
    // columns' prefetch distances changed anything there; doc/performance.md, "Serial loops
    // outside the OpenMP runtime ..."). Scenes whose bodies fit the caches skip it (it costs the
    // fracture case 1 %). pre: the next body to prefetch, advancing only (any body order).
    const long nb = long(s.bodies.size());
    const bool bodyAhead = kVec && nb >= kBodyPrefetchMin;
    long pre = bodyAhead && c0 < c1 ? (long(lj[c0 * long(kReduceChunk)]) + kBodyAhead) & ~7L : 0;
    for (long c = c0; c < c1; ++c) {
        for (auto& e : blk.eacc)
            for (double& x : e) x = 0.0;
        const long end = std::min(nl, (c + 1) * long(kReduceChunk));
        if constexpr (kVec) {
            for (long b0 = c * long(kReduceChunk); b0 < end; b0 += bondsimd::kBlock) {
                const long b1 = std::min(end, b0 + bondsimd::kBlock);
                const long nv = (b1 - b0) / vec->lanes * vec->lanes;
                bool any = false;  // (usually the first link says it)
                for (long k = b0; k < b0 + nv && !any; ++k) any = st[k] == uint8_t(LinkState::Intact);
                if (bodyAhead) {  // the positions and angles up to kBodyAhead past the block's last j
                    const long jm = std::min(nb - 1, long(lj[b1 - 1]) + kBodyAhead);
                    for (; pre <= jm; pre += 8) {  // 8 bodies: two lines of pos, one of theta
                        __builtin_prefetch(pos + 2 * pre);
                        __builtin_prefetch(pos + 2 * pre + 8);
                        __builtin_prefetch(th + pre);
                    }
                }
                // kOutputs 1: the vector links' force goes straight to F (flag kForce); 2: all
                // outputs through the block, as the scalar links'.
                if (any) vec->fn(args, vec->kernel, kBlockFlags, b0, nv, blk);
                for (long k = b0 + nv; k < b1; ++k) {  // the scalar kernel for the rest
                    if (st[k] != uint8_t(LinkState::Intact)) continue;
                    const long i = li[k], j = lj[k], q = k - b0;
                    const double dx = pos[2 * j] - pos[2 * i], dy = pos[2 * j + 1] - pos[2 * i + 1];
                    const BondResult o = kernel(L, k, dx, dy, th[i], th[j]);
                    addEnergies(k, o);
                    blk.fjx[q] = o.fjx, blk.fjy[q] = o.fjy, blk.ti[q] = o.ti, blk.tj[q] = o.tj;
                    blk.Fr[q] = o.Fr, blk.Fs[q] = o.Fs, blk.M[q] = o.M;
                    blk.dr[q] = o.dr, blk.ds[q] = o.ds, blk.dth[q] = o.dtheta;
                }
                for (long k = b0; k < b1; ++k) {
                    const long i = li[k], j = lj[k];
                    if (st[k] != uint8_t(LinkState::Intact)) {
                        skip(i, j);
                        continue;
                    }
                    const long q = k - b0;
                    BondResult o;  // the block's result: only the fields consume() reads
                    o.fjx = blk.fjx[q], o.fjy = blk.fjy[q], o.ti = blk.ti[q], o.tj = blk.tj[q];
                    o.energy_r = o.energy_s = o.energy_m = 0.0;  // (summed in blk.eacc)
                    if constexpr (kOutputs == 2) {
                        o.Fr = blk.Fr[q], o.Fs = blk.Fs[q], o.M = blk.M[q];
                        o.dr = blk.dr[q], o.ds = blk.ds[q], o.dtheta = blk.dth[q];
                        consume(k, i, j, o);
                    } else if constexpr (kOutputs == 1) {
                        if (q < nv) {  // its force written by the vector kernel
                            consumeForces(i, j, o);
                        } else {
                            o.Fr = blk.Fr[q], o.Fs = blk.Fs[q], o.M = blk.M[q];
                            consume(k, i, j, o);
                        }
                    } else {
                        o.Fr = o.Fs = o.M = o.dr = o.ds = o.dtheta = 0.0;
                        consume(k, i, j, o);
                    }
                }
            }
        } else {  // the scalar kernel link by link
            for (long k = c * long(kReduceChunk); k < end; ++k) {
                const long i = li[k], j = lj[k];
                if (st[k] != uint8_t(LinkState::Intact)) {
                    skip(i, j);
                    continue;
                }
                const double dx = pos[2 * j] - pos[2 * i], dy = pos[2 * j + 1] - pos[2 * i + 1];
                const BondResult o = kernel(L, k, dx, dy, th[i], th[j]);
                addEnergies(k, o);
                consume(k, i, j, o);
            }
        }
        if constexpr (kScatter) {
            double er = 0.0, es = 0.0, em = 0.0;  // the lanes in order
            for (long l = 0; l < kLanes; ++l) {
                er += blk.eacc[0][l];
                es += blk.eacc[1][l];
                em += blk.eacc[2][l];
            }
            w.partial[3 * c] = er;
            w.partial[3 * c + 1] = es;
            w.partial[3 * c + 2] = em;
        }
    }
    if constexpr (kScatter) writeBack();
}

// The range with the scalar or the vector kernel.
template <int kOutputs, bool kScatter, bool kSplit, bool kShearEnergy, bool kBendEnergy, class Kernel>
void bondRangeAny(Scene& s, BondScratch& w, long c0, long c1, int64_t slot, double* fo, double* to, Kernel& kernel,
                  const SimdBlock* vec) {
    if (vec) bondRange<kOutputs, kScatter, kSplit, kShearEnergy, kBendEnergy, true>(s, w, c0, c1, slot, fo, to, kernel, vec);
    else bondRange<kOutputs, kScatter, kSplit, kShearEnergy, kBendEnergy, false>(s, w, c0, c1, slot, fo, to, kernel, vec);
}

// Re-evaluation. A state engine that changes link states makes the scene evaluate the forces
// again in the same step (Scene::advance), at the same positions. If no link left state A since
// the last evaluation (friction states changed, nothing broke), the bond loop's result is that
// evaluation's, bit for bit: the same kernel on the same columns. So the bodies' sums and the
// energies of the last evaluation are kept, and a re-evaluation with the same key (step, epoch,
// topology, Scene::leftIntactSerial, sizes, kernel variant) adds them instead of running the
// loop: the same bits. The links' force and geom are still those of that evaluation (no engine
// writes an intact link's between evaluations). They are kept only once a re-evaluation has
// been seen (3 doubles per body: none in a scene that never re-evaluates).
inline bool sameEvaluation(const BondScratch::Memo& m, const Scene& s, int tag) {
    return m.step == s.step && m.epoch == s.epoch() && m.topology == s.interactions.topologyVersion &&
           m.leftIntact == s.leftIntactSerial() && m.nb == s.bodies.size() && m.nl == s.interactions.size() &&
           m.tag == tag;
}

template <int kOutputs, bool kShearEnergy, bool kBendEnergy, class Kernel>
void bondForces(Scene& s, BondScratch& w, Kernel& kernel, const SimdBlock* vec) {
    BodyStore& b = s.bodies;
    const InteractionStore& L = s.interactions;
    const long nb = long(b.size()), nl = long(L.size());
    BondScratch::Memo& memo = w.memo;
    const int tag = kOutputs + 3 * int(kShearEnergy) + 6 * int(kBendEnergy) + 12 * (vec ? vec->kernel + 1 : 0);
    const bool again = sameEvaluation(memo, s, tag);
    if (again && memo.have) {
        const double* m = memo.sums.data();
        double* f = b.force.data();
        double* t = b.torque.data();
        if (s.bodyForcesZero()) {  // +0 + acc is acc
            std::copy(m, m + 2 * nb, f);
            std::copy(m + 2 * nb, m + 3 * nb, t);
        } else {
            parallelFor(nb, nb >= kParallelMin, [&](long i) {
                f[2 * i] += m[2 * i];
                f[2 * i + 1] += m[2 * i + 1];
                t[i] += m[2 * nb + i];
            });
        }
        s.energy.strain["radial"] += memo.energy[0];
        s.energy.strain["shear"] += memo.energy[1];
        s.energy.strain["bending"] += memo.energy[2];
        return;
    }
    if (again) memo.armed = true;  // a scene that re-evaluates: keep the sums from now on
    memo.have = false;
    memo.step = s.step, memo.epoch = s.epoch(), memo.topology = L.topologyVersion;
    memo.leftIntact = s.leftIntactSerial(), memo.nb = std::size_t(nb), memo.nl = std::size_t(nl), memo.tag = tag;
    // The links' geometry table (GeometryTable.hpp) where the engine's geometry_table allows it:
    // n0 and L0 read as 1 byte per link instead of 24 (the same values, so the same bits). 'auto':
    // at the AVX-512 level only (its lookup is by permutes; the AVX2 kernel's scalar lookups
    // gained nothing at L(700,1400), doc/performance.md).
    SimdBlock withTable;
    if (vec) {
        const int mode = w.geometryMode;
        const bool wanted = mode == GeometryTable::On ||
                            (mode == GeometryTable::Auto && nb >= GeometryTable::kMinBodies &&
                             vec->lanes == bondsimd::kLanesAvx512);
        if (const GeometryTable* g = w.geometry.current(s, wanted)) {
            withTable = *vec;
            withTable.args.geoIndex = g->index.data();
            withTable.args.geoTable = g->tab;
            vec = &withTable;
        }
    }
    const long nChunks = long((nl + kReduceChunk - 1) / kReduceChunk);
    w.partial.assign(3 * nChunks, 0.0);
    int T = 1;
#ifdef _OPENMP
    if (nl >= kParallelMin) T = omp_get_max_threads();
#endif
    w.plan(L, std::size_t(nb), T);
    T = w.threads;
    // The accumulator: the forces themselves when they are all +0 (see the top of this file).
    const bool direct = s.bodyForcesZero();
    if (!direct) w.acc.assign(3 * std::size_t(nb), 0.0);
    double* fo = direct ? b.force.data() : w.acc.data();
    double* to = direct ? b.torque.data() : w.acc.data() + 2 * nb;
    if (T == 1) {
        bondRangeAny<kOutputs, true, false, kShearEnergy, kBendEnergy>(s, w, 0, nChunks, 0, fo, to, kernel, vec);
    } else {
#pragma omp parallel num_threads(T)
        {
            // Every range is processed by one thread (a thread may get several if the runtime
            // gives fewer than T): the result does not depend on which.
            int tid = 0, nt = 1;
#ifdef _OPENMP
            tid = omp_get_thread_num();
            nt = omp_get_num_threads();
#endif
            // Per range: the chunks that reach boundary bodies through the side buffer, the
            // inner ones (no boundary body: BondScratch::innerChunk) without the per-link test.
            // The same sums in the same order either way.
            for (int r = tid; r < T; r += nt) {
                const long c0 = w.rangeChunk[r], c1 = w.rangeChunk[r + 1];
                const long in0 = w.innerChunk[2 * r], in1 = w.innerChunk[2 * r + 1];
                if (in0 >= in1) {
                    bondRangeAny<kOutputs, true, true, kShearEnergy, kBendEnergy>(s, w, c0, c1, w.entryStart[r], fo, to,
                                                                                  kernel, vec);
                    continue;
                }
                bondRangeAny<kOutputs, true, true, kShearEnergy, kBendEnergy>(s, w, c0, in0, w.entryStart[r], fo, to,
                                                                              kernel, vec);
                bondRangeAny<kOutputs, true, false, kShearEnergy, kBendEnergy>(s, w, in0, in1, 0, fo, to, kernel, vec);
                bondRangeAny<kOutputs, true, true, kShearEnergy, kBendEnergy>(s, w, in1, c1, w.tailSlot[r], fo, to,
                                                                              kernel, vec);
            }
        }
        // Boundary bodies: their slots in link order, onto +0 (nobody else wrote them).
        const int64_t ne = int64_t(w.entryBody.size());
        for (int64_t e = 0; e < ne; ++e) {
            const long i = w.entryBody[e];
            fo[2 * i] += w.side[3 * e];
            fo[2 * i + 1] += w.side[3 * e + 1];
            to[i] += w.side[3 * e + 2];
        }
    }
    if (memo.armed) {  // the bodies' sums of this evaluation (fo, to: the forces or w.acc)
        memo.sums.resize(3 * std::size_t(nb));
        std::copy(fo, fo + 2 * nb, memo.sums.begin());
        std::copy(to, to + nb, memo.sums.begin() + 2 * nb);
    }
    if (!direct) {
        double* f = b.force.data();
        double* t = b.torque.data();
        const double* a = w.acc.data();
        parallelFor(nb, nb >= kParallelMin, [&](long i) {
            f[2 * i] += a[2 * i];
            f[2 * i + 1] += a[2 * i + 1];
            t[i] += a[2 * nb + i];
        });
    }
    double er = 0.0, es = 0.0, em = 0.0;
    for (long c = 0; c < nChunks; ++c) {
        er += w.partial[3 * c];
        es += w.partial[3 * c + 1];
        em += w.partial[3 * c + 2];
    }
    s.energy.strain["radial"] += er;
    s.energy.strain["shear"] += es;
    s.energy.strain["bending"] += em;
    if (memo.armed) {
        memo.energy[0] = er, memo.energy[1] = es, memo.energy[2] = em;
        memo.have = true;
    }
}

}  // namespace detail

// kernel(L, k, dx, dy, theta_i, theta_j) -> BondResult for intact link k. kShearEnergy,
// kBendEnergy = false: the kernel's energy_s (energy_m) is +0 for every link and is not summed
// (a sum from +0 of +0 terms is +0: the same bits). The links' force is written only when the
// scene wants the outputs (Scene::linkOutputsWanted), their geom only when it wants that at
// every evaluation (Scene::linkGeomWanted; otherwise Scene::refreshLinkOutputs evaluates it
// where it is read).
// vec: the kernel's vector version (SimdBlock::fn null or vec null: the scalar kernel only).
template <bool kShearEnergy = true, bool kBendEnergy = true, class Kernel>
void bondLoop(Scene& s, BondScratch& w, Kernel&& kernel, const SimdBlock* vec = nullptr) {
    if (vec && !vec->fn) vec = nullptr;
    if (s.linkOutputsWanted()) {
        s.interactions.ensureOutputs();
        if (s.linkGeomWanted()) detail::bondForces<2, kShearEnergy, kBendEnergy>(s, w, kernel, vec);
        else detail::bondForces<1, kShearEnergy, kBendEnergy>(s, w, kernel, vec);
    } else {
        detail::bondForces<0, kShearEnergy, kBendEnergy>(s, w, kernel, vec);
    }
}

// Only the links' force and geom, from the current state (Scene::refreshLinkOutputs): the same
// kernel, so the same bits as bondLoop writes; bodies and energies untouched.
template <class Kernel>
void bondOutputs(Scene& s, BondScratch& w, Kernel&& kernel, const SimdBlock* vec = nullptr) {
    if (vec && !vec->fn) vec = nullptr;
    s.interactions.ensureOutputs();
    const long nl = long(s.interactions.size());
    const long nChunks = long((nl + kReduceChunk - 1) / kReduceChunk);
    parallelFor(nChunks, nl >= kParallelMin, [&](long c) {
        detail::bondRangeAny<2, false, false, true, true>(s, w, c, c + 1, 0, nullptr, nullptr, kernel, vec);
    });
}

}  // namespace mesolith
