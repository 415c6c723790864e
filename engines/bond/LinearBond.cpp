#include "LinearBond.hpp"

#include <algorithm>
#include <cstddef>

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
             "strain['radial'], strain['shear'], strain['bending']. Each link's forces are added to its two bodies "
             "in increasing link order (threads split the links and sum the bodies they share in that order): "
             "results do not depend on the thread count. The links' (Fr, Fs, M) and (dr, ds, dtheta) "
             "(interactions.force, geom) are recorded only while an engine that reads them is in the list "
             "(fracture, friction, stress and VTK recorders, Python engines); a script reading them gets them "
             "evaluated at the current state. A scene without shear "
             "(Ks = 0 on every intact link) or without bending (Km = 0) runs a kernel without that physics, "
             "chosen once per step: the same bits on the bodies, the energies and the links' (Fr, Fs, M); with "
             "neither, the bond angles are not computed at all (central forces, rotations kept) and the links "
             "record ds = dtheta = 0 in geom (as bond.Central).");
    declareGeometryTable(d);
    d.param("reduced", &LinearBond::reduced, true, "",
            "use the reduced kernels where the scene has no shear or no bending (False: always the general "
            "kernel, for tests and timing)");
}

// The columns the vector kernels read.
bondsimd::LinkArgs linkArgs(const Scene& s) {
    const InteractionStore& L = s.interactions;
    bondsimd::LinkArgs a{};
    a.pos = s.bodies.pos.data();
    a.theta = s.bodies.theta.data();
    a.li = L.i.data();
    a.lj = L.j.data();
    a.state = L.state.data();
    a.n0 = L.n0.data();
    a.theta0 = L.theta0.empty() ? nullptr : L.theta0.data();  // every link's +0: not subtracted
    a.L0 = L.L0.data();
    a.armI = L.hasArms() ? L.armI_.data() : nullptr;  // 0.5 L0
    a.armJ = L.hasArms() ? L.armJ_.data() : nullptr;
    a.material = L.material.data();
    a.mats = reinterpret_cast<const double*>(L.materials.data());
    a.matStride = int32_t(sizeof(Material) / sizeof(double));
    a.offKr = int32_t(offsetof(Material, Kr) / sizeof(double));
    a.offKs = int32_t(offsetof(Material, Ks) / sizeof(double));
    a.offKm = int32_t(offsetof(Material, Km) / sizeof(double));
    a.oneMaterial = L.materials.size() == 1;
    a.force = nullptr;  // set by the bond loop (engines/bond/BondLoop.hpp) where it writes the force
    return a;
}

namespace {
// The per-link kernel of the variant: (L, k, dx, dy, theta_i, theta_j) -> BondResult.
template <bool kShear, bool kBend>
auto linearKernel(const Scene& s) {
    // theta0 empty: every link's is +0, and theta - (+0) = theta bit for bit.
    const double* t0 = s.interactions.theta0.empty() ? nullptr : s.interactions.theta0.data();
    const Material* mats = s.interactions.materials.data();
    const int32_t* mat = s.interactions.material.data();
    // Arms empty: every link's are 0.5 * L0, the values stored otherwise, bit for bit.
    const double* aI = s.interactions.hasArms() ? s.interactions.armI_.data() : nullptr;
    const double* aJ = s.interactions.hasArms() ? s.interactions.armJ_.data() : nullptr;
    auto kernel = [=](const InteractionStore& L, long k, double dx, double dy, double thI, double thJ) {
        double psiI = 0.0, psiJ = 0.0;
        const Material& m = mats[mat[k]];
        if constexpr (kShear || kBend) {
            if (t0) {
                thI -= t0[2 * k];
                thJ -= t0[2 * k + 1];
            }
            bondAngles(dx, dy, L.n0[2 * k], L.n0[2 * k + 1], thI, thJ, psiI, psiJ);
        }
        const double len = L.L0[k];
        const double ai = aI ? aI[k] : 0.5 * len, aj = aJ ? aJ[k] : 0.5 * len;
        return linearBondVariant<kShear, kBend>(dx, dy, psiI, psiJ, len, ai, aj, m.Kr, m.Ks, m.Km);
    };
    return kernel;
}

// kOutputsOnly: only the links' force and geom (writeLinkOutputs).
template <bool kShear, bool kBend, bool kOutputsOnly = false>
void linearLoop(Scene& s, BondScratch& w) {
    auto kernel = linearKernel<kShear, kBend>(s);
    // Its vector version at the active SIMD level (none at level scalar): the same bits.
    SimdBlock vec;
    vec.fn = simdBlockFn(vec.lanes);
    vec.kernel = kShear && kBend ? bondsimd::LinearFull
                 : kShear        ? bondsimd::LinearShear
                 : kBend         ? bondsimd::LinearBend
                                 : bondsimd::LinearNone;
    vec.args = linkArgs(s);
    if constexpr (kOutputsOnly) bondOutputs(s, w, kernel, &vec);
    else bondLoop<kShear, kBend>(s, w, kernel, &vec);
}
}  // namespace

int LinearBond::variant(const Scene& s) const {
    // The physics the scene has: a shear (bending) stiffness on some intact link. Checked every
    // step (the stiffness columns can be changed at any time), in blocks that stop at the first
    // block holding both: in a scene with shear and bending that is the first block or so.
    const InteractionStore& L = s.interactions;
    const long nl = long(L.size());
    const uint8_t* st = L.state.data();
    const int32_t* mat = L.material.data();
    const Material* mats = L.materials.data();
    int shear = !reduced, bend = !reduced;
    for (long k0 = 0; k0 < nl && !(shear & bend); k0 += 256) {
        const long k1 = std::min(nl, k0 + 256);
        for (long k = k0; k < k1; ++k) {
            const int in = st[k] == uint8_t(LinkState::Intact);
            const Material& m = mats[mat[k]];
            shear |= in & (m.Ks != 0.0);
            bend |= in & (m.Km != 0.0);
        }
    }
    return shear + 2 * bend;
}

void LinearBond::prepare(Scene&) {
    w_.geometryMode = geometryMode(geometry_table);
}

void LinearBond::action(Scene& s) {
    lastVariant = variant(s);
    switch (lastVariant) {
        case 3: linearLoop<true, true>(s, w_); break;
        case 1: linearLoop<true, false>(s, w_); break;
        case 2: linearLoop<false, true>(s, w_); break;
        default: linearLoop<false, false>(s, w_);
    }
}

namespace {
// Link k's geom by the scalar kernel of the variant writeLinkOutputs picks: the bits it writes
// (the vector kernels give the scalar kernel's bits).
template <bool kShear, bool kBend>
void oneLinkGeometry(const Scene& s, std::size_t k, double* g) {
    const InteractionStore& L = s.interactions;
    const double* pos = s.bodies.pos.data();
    const double* th = s.bodies.theta.data();
    const long i = L.i[k], j = L.j[k];
    const double dx = pos[2 * j] - pos[2 * i], dy = pos[2 * j + 1] - pos[2 * i + 1];
    const BondResult o = linearKernel<kShear, kBend>(s)(L, long(k), dx, dy, th[i], th[j]);
    g[0] = o.dr, g[1] = o.ds, g[2] = o.dtheta;
}
}  // namespace

bool LinearBond::linkGeometry(const Scene& s, std::size_t k, double* g) const {
    switch (variant(s)) {
        case 3: oneLinkGeometry<true, true>(s, k, g); break;
        case 1: oneLinkGeometry<true, false>(s, k, g); break;
        case 2: oneLinkGeometry<false, true>(s, k, g); break;
        default: oneLinkGeometry<false, false>(s, k, g);
    }
    return true;
}

// The same kernel variant as action() picks for this state, so the same output bits.
void LinearBond::writeLinkOutputs(Scene& s) {
    switch (variant(s)) {
        case 3: linearLoop<true, true, true>(s, w_); break;
        case 1: linearLoop<true, false, true>(s, w_); break;
        case 2: linearLoop<false, true, true>(s, w_); break;
        default: linearLoop<false, false, true>(s, w_);
    }
}

MESOLITH_REGISTER_ENGINE(LinearBond);

}  // namespace mesolith
