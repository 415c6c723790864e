#include "LinearBond.hpp"

#include <algorithm>

#include "core/LinkGeometry.hpp"
#include "core/Reduce.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void LinearBond::declare(Declaration<LinearBond>& d) {
    d.summary("linear elastic lattice bond: radial force, shear force and bending moment (eq. 1)")
        .role(Role::Force)
        .doc("Linear elastic lattice bond (Wang et al. 2000, eq. 1) on every intact link (state A): radial "
             "force Fr = Kr dr (positive in tension), shear force Fs = Ks ds and bending moment M = Km dtheta, "
             "with the per-link stiffnesses of the interaction store (calibrated from E and nu by eqs. 2-6, "
             "see ml.calibrate). The shear displacement ds = a_i psi_i + a_j psi_j includes the rotation of "
             "both particles (psi_k: angle between the bond and its reference direction in body k), so a "
             "rigid rotation of the pair gives no force; dtheta = psi_i - psi_j is the relative rotation. "
             "Each particle takes the moment a_k Fs of the shear force (a_k = r0/2 in the lattice) besides "
             "+-M. Forces are the exact gradient of the strain energy, which goes to the ledger as "
             "strain['radial'], strain['shear'], strain['bending']. Link forces are computed per link, then "
             "gathered per body in a fixed order: results do not depend on the thread count.");
}

void LinearBond::action(Scene& s) {
    const BodyStore& b = s.bodies;
    InteractionStore& L = s.interactions;
    const long nb = long(b.size()), nl = long(L.size());
    link_.resize(4 * nl);
    // Links in fixed chunks: each chunk sums its strain energies in order, the chunk sums are
    // added in order (the same bits with any thread count, as deterministicSum).
    const long nChunks = long((nl + kReduceChunk - 1) / kReduceChunk);
    partial_.assign(3 * nChunks, 0.0);
    const double* pos = b.pos.data();
    const double* th = b.theta.data();
#pragma omp parallel for schedule(static) if (nl >= kParallelMin)
    for (long c = 0; c < nChunks; ++c) {
        double er = 0.0, es = 0.0, em = 0.0;
        const long end = std::min(nl, (c + 1) * long(kReduceChunk));
        for (long k = c * long(kReduceChunk); k < end; ++k) {
            double* out = &link_[4 * k];
            if (L.state[k] != uint8_t(LinkState::Intact)) {  // the friction law's business (Table 1)
                out[0] = out[1] = out[2] = out[3] = 0.0;
                continue;
            }
            const long i = L.i[k], j = L.j[k];
            const double dx = pos[2 * j] - pos[2 * i], dy = pos[2 * j + 1] - pos[2 * i + 1];
            double psiI, psiJ;
            bondAngles(dx, dy, L.n0[2 * k], L.n0[2 * k + 1], th[i] - L.theta0[2 * k], th[j] - L.theta0[2 * k + 1], psiI,
                       psiJ);
            const BondResult o =
                linearBondFromAngles(dx, dy, psiI, psiJ, L.L0[k], L.armI[k], L.armJ[k], L.Kr[k], L.Ks[k], L.Km[k]);
            out[0] = o.fjx;
            out[1] = o.fjy;
            out[2] = o.ti;
            out[3] = o.tj;
            er += o.energy_r;
            es += o.energy_s;
            em += o.energy_m;
            L.force[3 * k] = o.Fr;
            L.force[3 * k + 1] = o.Fs;
            L.force[3 * k + 2] = o.M;
            L.geom[3 * k] = o.dr;
            L.geom[3 * k + 1] = o.ds;
            L.geom[3 * k + 2] = o.dtheta;
        }
        partial_[3 * c] = er;
        partial_[3 * c + 1] = es;
        partial_[3 * c + 2] = em;
    }
    // Gather per body, links in fixed order.
    const Adjacency& adj = s.adjacency();
    BodyStore& bw = s.bodies;
#pragma omp parallel for schedule(static) if (nb >= kParallelMin)
    for (long i = 0; i < nb; ++i) {
        double fx = 0.0, fy = 0.0, t = 0.0;
        for (int64_t p = adj.start[i]; p < adj.start[i + 1]; ++p) {
            const double* o = &link_[4 * adj.link[p]];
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
        er += partial_[3 * c];
        es += partial_[3 * c + 1];
        em += partial_[3 * c + 2];
    }
    s.energy.strain["radial"] += er;
    s.energy.strain["shear"] += es;
    s.energy.strain["bending"] += em;
}

MESOLITH_REGISTER_ENGINE(LinearBond);

}  // namespace mesolith
