// The loop shared by the bond laws: every intact link evaluated by a kernel, its force and
// moments scattered onto its two bodies, strain energies summed per chunk of links in order.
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
#pragma once
#include <algorithm>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/LinkGeometry.hpp"
#include "core/Reduce.hpp"
#include "core/Scene.hpp"
#include "engines/bond/BondScratch.hpp"
#include "engines/bond/LinearBond.hpp"

namespace mesolith {

namespace detail {

// Links [k0, k1) of one range, in increasing order. kOutputs: write interactions.force and geom
// of the intact links; kScatter: add the forces to the bodies (fo: 2 per body, to: 1 per body);
// kSplit: bodies flagged in w.boundary go to the side buffer from slot `slot` on.
template <bool kOutputs, bool kScatter, bool kSplit, bool kShearEnergy, bool kBendEnergy, class Kernel>
void bondRange(Scene& s, BondScratch& w, long c0, long c1, int64_t slot, double* fo, double* to, Kernel& kernel) {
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
    double* G = kOutputs ? L.geom.data() : nullptr;
    for (long c = c0; c < c1; ++c) {
        double er = 0.0, es = 0.0, em = 0.0;
        const long end = std::min(nl, (c + 1) * long(kReduceChunk));
        for (long k = c * long(kReduceChunk); k < end; ++k) {
            const long i = li[k], j = lj[k];
            if (st[k] != uint8_t(LinkState::Intact)) {  // the friction law's business (Table 1)
                if constexpr (kScatter && kSplit) {      // keep the slots in step: zero contributions
                    for (const long b : {i, j})
                        if (bnd[b]) {
                            sb[3 * slot] = sb[3 * slot + 1] = sb[3 * slot + 2] = 0.0;
                            ++slot;
                        }
                }
                continue;
            }
            const double dx = pos[2 * j] - pos[2 * i], dy = pos[2 * j + 1] - pos[2 * i + 1];
            const BondResult o = kernel(L, k, dx, dy, th[i], th[j]);
            if constexpr (kScatter) {
                er += o.energy_r;
                if constexpr (kShearEnergy) es += o.energy_s;
                if constexpr (kBendEnergy) em += o.energy_m;
                if (kSplit && bnd[i]) {
                    sb[3 * slot] = -o.fjx;
                    sb[3 * slot + 1] = -o.fjy;
                    sb[3 * slot + 2] = o.ti;
                    ++slot;
                } else {
                    fo[2 * i] -= o.fjx;
                    fo[2 * i + 1] -= o.fjy;
                    to[i] += o.ti;
                }
                if (kSplit && bnd[j]) {
                    sb[3 * slot] = o.fjx;
                    sb[3 * slot + 1] = o.fjy;
                    sb[3 * slot + 2] = o.tj;
                    ++slot;
                } else {
                    fo[2 * j] += o.fjx;
                    fo[2 * j + 1] += o.fjy;
                    to[j] += o.tj;
                }
            }
            if constexpr (kOutputs) {
                F[3 * k] = o.Fr;
                F[3 * k + 1] = o.Fs;
                F[3 * k + 2] = o.M;
                G[3 * k] = o.dr;
                G[3 * k + 1] = o.ds;
                G[3 * k + 2] = o.dtheta;
            }
        }
        if constexpr (kScatter) {
            w.partial[3 * c] = er;
            w.partial[3 * c + 1] = es;
            w.partial[3 * c + 2] = em;
        }
    }
}

template <bool kOutputs, bool kShearEnergy, bool kBendEnergy, class Kernel>
void bondForces(Scene& s, BondScratch& w, Kernel& kernel) {
    BodyStore& b = s.bodies;
    const InteractionStore& L = s.interactions;
    const long nb = long(b.size()), nl = long(L.size());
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
        bondRange<kOutputs, true, false, kShearEnergy, kBendEnergy>(s, w, 0, nChunks, 0, fo, to, kernel);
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
            for (int r = tid; r < T; r += nt)
                bondRange<kOutputs, true, true, kShearEnergy, kBendEnergy>(s, w, w.rangeChunk[r], w.rangeChunk[r + 1],
                                                                           w.entryStart[r], fo, to, kernel);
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
    if (!direct) {
        double* f = b.force.data();
        double* t = b.torque.data();
        const double* a = w.acc.data();
#pragma omp parallel for schedule(static) if (nb >= kParallelMin)
        for (long i = 0; i < nb; ++i) {
            f[2 * i] += a[2 * i];
            f[2 * i + 1] += a[2 * i + 1];
            t[i] += a[2 * nb + i];
        }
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
}

}  // namespace detail

// kernel(L, k, dx, dy, theta_i, theta_j) -> BondResult for intact link k. kShearEnergy,
// kBendEnergy = false: the kernel's energy_s (energy_m) is +0 for every link and is not summed
// (a sum from +0 of +0 terms is +0: the same bits). The links' force and geom are written only
// when the scene wants them (Scene::linkOutputsWanted).
template <bool kShearEnergy = true, bool kBendEnergy = true, class Kernel>
void bondLoop(Scene& s, BondScratch& w, Kernel&& kernel) {
    if (s.linkOutputsWanted()) {
        s.interactions.ensureOutputs();
        detail::bondForces<true, kShearEnergy, kBendEnergy>(s, w, kernel);
    } else {
        detail::bondForces<false, kShearEnergy, kBendEnergy>(s, w, kernel);
    }
}

// Only the links' force and geom, from the current state (Scene::refreshLinkOutputs): the same
// kernel, so the same bits as bondLoop writes; bodies and energies untouched.
template <class Kernel>
void bondOutputs(Scene& s, BondScratch& w, Kernel&& kernel) {
    s.interactions.ensureOutputs();
    const long nl = long(s.interactions.size());
    const long nChunks = long((nl + kReduceChunk - 1) / kReduceChunk);
#pragma omp parallel for schedule(static) if (nl >= kParallelMin)
    for (long c = 0; c < nChunks; ++c)
        detail::bondRange<true, false, false, true, true>(s, w, c, c + 1, 0, nullptr, nullptr, kernel);
}

}  // namespace mesolith
