// The linear lattice bond of Wang et al. (2000), eq. 1: radial force Fr = Kr dr, shear force
// Fs = Ks ds (rotations of both particles included), bending moment M = Km dtheta.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "core/Engine.hpp"
#include "core/LinkGeometry.hpp"
#include "engines/bond/BondKernelSimd.hpp"
#include "engines/bond/BondScratch.hpp"

namespace mesolith {

// Result of one bond evaluation: the scalar forces of eq. 1, the deformation, the force on
// body j (the force on i is its opposite), the moments on i and j and the strain energy.
struct BondResult {
    double Fr, Fs, M;           // Fr > 0 in tension
    double dr, ds, dtheta;
    double fjx, fjy;            // force on j
    double ti, tj;              // moments on i and j
    double energy_r, energy_s, energy_m;
};

// The bond evaluator, called per link by LinearBond and directly by the unit tests.
//   d = (dx, dy) = x_j - x_i;  psiI, psiJ: the angles of d against the bodies' reference
//   directions of this link (bondAngles() in core/LinkGeometry.hpp); L0 the equilibrium
//   length; ai, aj the contact-point arms (ai + aj = L0).
// The forces are the exact negative gradient of
//   U = Kr dr^2/2 + Ks ds^2/2 + Km dtheta^2/2,   dr = r - L0,  ds = ai psi_i + aj psi_j,
//   dtheta = psi_i - psi_j,  psi_k = angle from u_k to d,
// so that the scheme conserves energy, and linear and angular momentum balance exactly:
//   f_j = -Fr n - Fs (ai + aj)/r t,  f_i = -f_j,  M_i = Fs ai + M,  M_j = Fs aj - M,
// with n = d/r and t = n rotated by +90 degrees (doc/theory.md, "Bond forces").
inline BondResult linearBondFromAngles(double dx, double dy, double psiI, double psiJ, double L0, double ai, double aj,
                                       double Kr, double Ks, double Km) {
    BondResult o;
    const double r = std::sqrt(dx * dx + dy * dy);
    o.dr = r - L0;
    o.ds = ai * psiI + aj * psiJ;
    o.dtheta = psiI - psiJ;
    o.Fr = Kr * o.dr;
    o.Fs = Ks * o.ds;
    o.M = Km * o.dtheta;
    const double inv = fastRecip(r);
    linkForceOnJ(o.Fr, o.Fs, ai + aj, inv, dx * inv, dy * inv, o.fjx, o.fjy);
    o.ti = o.Fs * ai + o.M;
    o.tj = o.Fs * aj - o.M;
    o.energy_r = 0.5 * Kr * o.dr * o.dr;
    o.energy_s = 0.5 * Ks * o.ds * o.ds;
    o.energy_m = 0.5 * Km * o.dtheta * o.dtheta;
    return o;
}

// The kernel without the physics a scene does not have (bond.Linear picks it once per step
// when every intact link has Ks = 0 (kShear = false) or Km = 0 (kBend = false)). The forces on
// the bodies, their moments and the energy sums are the same bits as linearBondFromAngles with
// those stiffnesses: a term that is zero there (+0 or -0) is left out, and a sum that starts
// from +0 is not changed by adding a zero. The stored Fs = Ks ds and M = Km dtheta keep their
// product (the sign of their zero). energy_s (energy_m) is returned as +0 and must not be summed
// (bondLoop<kShear, kBend>). With neither shear nor bending, psiI and psiJ are not needed (the
// caller skips the angles): ds and dtheta are returned as 0, Fs and M as +0, as bond.Central.
template <bool kShear, bool kBend>
inline BondResult linearBondVariant(double dx, double dy, double psiI, double psiJ, double L0, double ai, double aj,
                                    double Kr, double Ks, double Km) {
    if constexpr (kShear && kBend) {
        return linearBondFromAngles(dx, dy, psiI, psiJ, L0, ai, aj, Kr, Ks, Km);
    } else {
        BondResult o{};
        const double r = std::sqrt(dx * dx + dy * dy);
        o.dr = r - L0;
        o.Fr = Kr * o.dr;
        const double inv = fastRecip(r);
        const double nx = dx * inv, ny = dy * inv;
        if constexpr (!kShear && !kBend) {
            (void)psiI, (void)psiJ, (void)ai, (void)aj, (void)Ks, (void)Km;
            o.fjx = -o.Fr * nx;
            o.fjy = -o.Fr * ny;
        } else {
            o.ds = ai * psiI + aj * psiJ;
            o.dtheta = psiI - psiJ;
            o.Fs = Ks * o.ds;
            o.M = Km * o.dtheta;
            if constexpr (kShear) {  // no bending: M = +-0
                linkForceOnJ(o.Fr, o.Fs, ai + aj, inv, nx, ny, o.fjx, o.fjy);
                o.ti = o.Fs * ai;
                o.tj = o.Fs * aj;
                o.energy_s = 0.5 * Ks * o.ds * o.ds;
            } else {  // no shear: Fs = +-0
                o.fjx = -o.Fr * nx;
                o.fjy = -o.Fr * ny;
                o.ti = o.M;
                o.tj = -o.M;
                o.energy_m = 0.5 * Km * o.dtheta * o.dtheta;
            }
        }
        o.energy_r = 0.5 * Kr * o.dr * o.dr;
        return o;
    }
}

// The same with the reference directions given as unit vectors (uix, uiy), (ujx, ujy): the
// bodies' reference directions of the link rotated by theta_i and theta_j.
inline BondResult linearBond(double dx, double dy, double uix, double uiy, double ujx, double ujy, double L0,
                             double ai, double aj, double Kr, double Ks, double Km) {
    const double psiI = std::atan2(uix * dy - uiy * dx, uix * dx + uiy * dy);
    const double psiJ = std::atan2(ujx * dy - ujy * dx, ujx * dx + ujy * dy);
    return linearBondFromAngles(dx, dy, psiI, psiJ, L0, ai, aj, Kr, Ks, Km);
}

// The columns of the scene the vector bond kernels read (engines/bond/BondKernelSimd.hpp).
bondsimd::LinkArgs linkArgs(const Scene& s);

class LinearBond : public EngineT<LinearBond> {
  public:
    static constexpr const char* kName = "bond.Linear";
    static void declare(Declaration<LinearBond>& d);
    void action(Scene& s) override;
    void writeLinkOutputs(Scene& s) override;
    bool linkGeometry(const Scene& s, std::size_t k, double* geom) const override;

    bool reduced = true;
    std::string geometry_table = "auto";
    void prepare(Scene& s) override;
    // The links' geometry table of the last evaluation (tests, benchmarks).
    const GeometryTable& geometryTable() const { return w_.geometry; }
    // Kernel variant of the last step: 1 shear, 2 bending (3 = the general kernel).
    int lastVariant = 3;

  private:
    // The kernel variant for the scene: 1 shear, 2 bending, 3 both.
    int variant(const Scene& s) const;
    BondScratch w_;
};

}  // namespace mesolith
