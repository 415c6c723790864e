// The loop shared by the bond laws: every intact link evaluated by a kernel (in fixed chunks,
// strain energies summed per chunk in order), per-link results gathered per body through the
// adjacency in increasing link order. The same bits with any number of threads.
#pragma once
#include <algorithm>
#include <vector>

#include "core/LinkGeometry.hpp"
#include "core/Reduce.hpp"
#include "core/Scene.hpp"
#include "engines/bond/LinearBond.hpp"

namespace mesolith {

// kernel(L, k, dx, dy, theta_i, theta_j) -> BondResult for intact link k. kShearEnergy,
// kBendEnergy = false: the kernel's energy_s (energy_m) is +0 for every link and is not summed
// (a sum from +0 of +0 terms is +0: the same bits).
template <bool kShearEnergy = true, bool kBendEnergy = true, class Kernel>
void bondLoop(Scene& s, std::vector<double>& scratch, std::vector<double>& partial, Kernel&& kernel) {
    const BodyStore& b = s.bodies;
    InteractionStore& L = s.interactions;
    const long nb = long(b.size()), nl = long(L.size());
    scratch.resize(4 * nl);
    // Links in fixed chunks: each chunk sums its strain energies in order, the chunk sums are
    // added in order (the same bits with any thread count, as deterministicSum).
    const long nChunks = long((nl + kReduceChunk - 1) / kReduceChunk);
    partial.assign(3 * nChunks, 0.0);
    const double* pos = b.pos.data();
    const double* th = b.theta.data();
#pragma omp parallel for schedule(static) if (nl >= kParallelMin)
    for (long c = 0; c < nChunks; ++c) {
        double er = 0.0, es = 0.0, em = 0.0;
        const long end = std::min(nl, (c + 1) * long(kReduceChunk));
        for (long k = c * long(kReduceChunk); k < end; ++k) {
            double* out = &scratch[4 * k];
            if (L.state[k] != uint8_t(LinkState::Intact)) {  // the friction law's business (Table 1)
                out[0] = out[1] = out[2] = out[3] = 0.0;
                continue;
            }
            const long i = L.i[k], j = L.j[k];
            const double dx = pos[2 * j] - pos[2 * i], dy = pos[2 * j + 1] - pos[2 * i + 1];
            const BondResult o = kernel(L, k, dx, dy, th[i], th[j]);
            out[0] = o.fjx;
            out[1] = o.fjy;
            out[2] = o.ti;
            out[3] = o.tj;
            er += o.energy_r;
            if constexpr (kShearEnergy) es += o.energy_s;
            if constexpr (kBendEnergy) em += o.energy_m;
            L.force[3 * k] = o.Fr;
            L.force[3 * k + 1] = o.Fs;
            L.force[3 * k + 2] = o.M;
            L.geom[3 * k] = o.dr;
            L.geom[3 * k + 1] = o.ds;
            L.geom[3 * k + 2] = o.dtheta;
        }
        partial[3 * c] = er;
        partial[3 * c + 1] = es;
        partial[3 * c + 2] = em;
    }
    // Gather per body, links in fixed order.
    const Adjacency& adj = s.adjacency();
    BodyStore& bw = s.bodies;
#pragma omp parallel for schedule(static) if (nb >= kParallelMin)
    for (long i = 0; i < nb; ++i) {
        double fx = 0.0, fy = 0.0, t = 0.0;
        for (int64_t p = adj.start[i]; p < adj.start[i + 1]; ++p) {
            const double* o = &scratch[4 * adj.link[p]];
            if (adj.side[p]) {
                fx += o[0];
                fy += o[1];
                t += o[3];
            } else {
                fx -= o[0];
                fy -= o[1];
                t += o[2];
            }
        }
        bw.force[2 * i] += fx;
        bw.force[2 * i + 1] += fy;
        bw.torque[i] += t;
    }
    double er = 0.0, es = 0.0, em = 0.0;
    for (long c = 0; c < nChunks; ++c) {
        er += partial[3 * c];
        es += partial[3 * c + 1];
        em += partial[3 * c + 2];
    }
    s.energy.strain["radial"] += er;
    s.energy.strain["shear"] += es;
    s.energy.strain["bending"] += em;
}

}  // namespace mesolith
