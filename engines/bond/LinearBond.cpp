#include "LinearBond.hpp"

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
    rot_.resize(2 * nb);
    link_.assign(7 * nl, 0.0);
#pragma omp parallel for schedule(static) if (nb >= kParallelMin)
    for (long k = 0; k < nb; ++k) {
        rot_[2 * k] = std::cos(b.theta[k]);
        rot_[2 * k + 1] = std::sin(b.theta[k]);
    }
    const double* pos = b.pos.data();
#pragma omp parallel for schedule(static) if (nl >= kParallelMin)
    for (long k = 0; k < nl; ++k) {
        double* out = &link_[7 * k];
        if (L.state[k] != uint8_t(LinkState::Intact)) {
            L.force[3 * k] = L.force[3 * k + 1] = L.force[3 * k + 2] = 0.0;
            continue;
        }
        const long i = L.i[k], j = L.j[k];
        const double ci = rot_[2 * i], si = rot_[2 * i + 1], cj = rot_[2 * j], sj = rot_[2 * j + 1];
        const double ri0 = L.refI[2 * k], ri1 = L.refI[2 * k + 1], rj0 = L.refJ[2 * k], rj1 = L.refJ[2 * k + 1];
        const BondResult o =
            linearBond(pos[2 * j] - pos[2 * i], pos[2 * j + 1] - pos[2 * i + 1], ci * ri0 - si * ri1,
                       si * ri0 + ci * ri1, cj * rj0 - sj * rj1, sj * rj0 + cj * rj1, L.L0[k], L.armI[k], L.armJ[k],
                       L.Kr[k], L.Ks[k], L.Km[k]);
        out[0] = o.fjx;
        out[1] = o.fjy;
        out[2] = o.ti;
        out[3] = o.tj;
        out[4] = o.energy_r;
        out[5] = o.energy_s;
        out[6] = o.energy_m;
        L.force[3 * k] = o.Fr;
        L.force[3 * k + 1] = o.Fs;
        L.force[3 * k + 2] = o.M;
        L.geom[3 * k] = o.dr;
        L.geom[3 * k + 1] = o.ds;
        L.geom[3 * k + 2] = o.dtheta;
    }
    // Gather per body, links in fixed order.
    const Adjacency& adj = s.adjacency();
    BodyStore& bw = s.bodies;
#pragma omp parallel for schedule(static) if (nb >= kParallelMin)
    for (long i = 0; i < nb; ++i) {
        double fx = 0.0, fy = 0.0, t = 0.0;
        for (int64_t p = adj.start[i]; p < adj.start[i + 1]; ++p) {
            const double* o = &link_[7 * adj.link[p]];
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
    s.energy.strain["radial"] += deterministicSum(nl, [&](std::size_t k) { return link_[7 * k + 4]; });
    s.energy.strain["shear"] += deterministicSum(nl, [&](std::size_t k) { return link_[7 * k + 5]; });
    s.energy.strain["bending"] += deterministicSum(nl, [&](std::size_t k) { return link_[7 * k + 6]; });
}

MESOLITH_REGISTER_ENGINE(LinearBond);

}  // namespace mesolith
