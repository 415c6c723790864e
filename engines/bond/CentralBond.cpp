#include "CentralBond.hpp"

#include "engines/bond/BondLoop.hpp"

namespace mesolith {

void CentralBond::declare(Declaration<CentralBond>& d) {
    d.summary("central-force bond: radial force only (no shear, no moment)")
        .role(Role::Force)
        .doc("A central-force (truss) lattice bond on every intact link: Fr = Kr (r - L0) along the bond, no "
             "shear force and no moment, so the particles' rotations play no part (block them, or leave them: "
             "nothing drives them). With equal stiffnesses the triangular truss has nu = 1/3 (Wang et al. 2000, "
             "introduction: the lattice's Ks and Km are what lets nu range below 1/3). For scenes that model only "
             "central forces it costs a fraction of bond.Linear (no angles), and it is the like-for-like "
             "comparison with a harmonic-bond molecular-dynamics code. The link's Ks and Km are ignored; the "
             "strain energy goes to strain['radial']. Forces are added to the bodies in increasing link order "
             "and the links' force and geom recorded only when read, as in bond.Linear.");
    declareGeometryTable(d);
}

namespace {
const auto centralKernel = [](const InteractionStore& L, long k, double dx, double dy, double, double) {
    return centralBond(dx, dy, L.L0[k], L.mat(k).Kr);
};


// The kernel's vector version at the active SIMD level (none at level scalar): the same bits.
SimdBlock centralVec(const Scene& s) {
    SimdBlock v;
    v.fn = simdBlockFn(v.lanes);
    v.kernel = bondsimd::Central;
    v.args = linkArgs(s);
    return v;
}
}  // namespace

void CentralBond::prepare(Scene&) {
    w_.geometryMode = geometryMode(geometry_table);
}

void CentralBond::action(Scene& s) {
    // No shear or bending energies (+0 from centralBond): not summed, the same bits.
    const SimdBlock vec = centralVec(s);
    bondLoop<false, false>(s, w_, centralKernel, &vec);
}

bool CentralBond::linkGeometry(const Scene& s, std::size_t k, double* g) const {
    const InteractionStore& L = s.interactions;
    const double* pos = s.bodies.pos.data();
    const long i = L.i[k], j = L.j[k];
    const BondResult o = centralKernel(L, long(k), pos[2 * j] - pos[2 * i], pos[2 * j + 1] - pos[2 * i + 1], 0.0, 0.0);
    g[0] = o.dr, g[1] = o.ds, g[2] = o.dtheta;
    return true;
}

void CentralBond::writeLinkOutputs(Scene& s) {
    const SimdBlock vec = centralVec(s);
    bondOutputs(s, w_, centralKernel, &vec);
}

MESOLITH_REGISTER_ENGINE(CentralBond);

}  // namespace mesolith
