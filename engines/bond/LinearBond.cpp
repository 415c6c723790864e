#include "LinearBond.hpp"

#include <algorithm>

#include "core/LinkGeometry.hpp"
#include "core/Reduce.hpp"
#include "core/Scene.hpp"
#include "engines/bond/BondLoop.hpp"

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
    bondLoop(s, link_, partial_, [](const InteractionStore& L, long k, double dx, double dy, double thI, double thJ) {
        double psiI, psiJ;
        bondAngles(dx, dy, L.n0[2 * k], L.n0[2 * k + 1], thI - L.theta0[2 * k], thJ - L.theta0[2 * k + 1], psiI, psiJ);
        return linearBondFromAngles(dx, dy, psiI, psiJ, L.L0[k], L.armI[k], L.armJ[k], L.Kr[k], L.Ks[k], L.Km[k]);
    });
}

MESOLITH_REGISTER_ENGINE(LinearBond);

}  // namespace mesolith
