// Kinematics of one link, shared by the bond law, the friction law and the state engines
// (doc/theory.md "Bond kinematics"): current length and direction, the angles psi_i, psi_j
// between the bond and its reference direction in each body, and the relative tangential
// velocity at the contact point.
#pragma once
#include <cmath>

#include "BodyStore.hpp"
#include "InteractionStore.hpp"

namespace mesolith {

struct LinkFrame {
    double dx, dy;      // x_j - x_i
    double r, nx, ny;   // length and unit direction
    double psiI, psiJ;  // bond direction against the reference direction in body i, j
};

// atan2(s, c), with a fast path for the small angles of intact links: for c > 0 and
// |s| <= c/16 the odd Taylor polynomial of atan(z = s/c) to degree 15, evaluated by Estrin's
// scheme (short dependency chains); truncation |z|^17/17 < 1.2e-19 |z|, within an ulp of atan2.
inline double fastAtan2(double s, double c) {
    if (c > 0.0 && std::fabs(s) <= 0.0625 * c) {
        const double z = s / c, z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
        // atan z = z (1 - z2/3 + z4/5 - z6/7 + z8/9 - z10/11 + z12/13 - z14/15)
        const double a = 1.0 - z2 * (1.0 / 3.0), b = 1.0 / 5.0 - z2 * (1.0 / 7.0);
        const double c2 = 1.0 / 9.0 - z2 * (1.0 / 11.0), d = 1.0 / 13.0 - z2 * (1.0 / 15.0);
        return z * ((a + z4 * b) + z8 * (c2 + z4 * d));
    }
    return std::atan2(s, c);
}

// 1/r for the bond kernels, without a double division (the divider is what bounds the vector
// bond loop): a single-precision reciprocal as the seed, then two Newton steps
// x <- x + x (1 - r x) in double. The seed's relative error is below 2^-23 (the rounding of r to
// float and of the float quotient); the first step squares it (2^-46), the second leaves the
// rounding of r x, of 1 - r x and of the last sum: within 1.5 ulp of 1/r (doc/theory.md,
// section 3, "1/r without a double division"; test BondKernel.FastReciprocal).
// Outside [1e-30, 1e30] (no float seed there; also 0, inf, NaN) it is the division itself. The
// vector kernels (engines/bond/BondKernelSimd.inl, recipV) do the same operations.
inline double fastRecip(double r) {
    if (!(r >= 1e-30 && r <= 1e30)) return 1.0 / r;
    const double x0 = double(1.0f / float(r));
    const double x1 = x0 + x0 * (1.0 - r * x0);
    return x1 + x1 * (1.0 - r * x1);
}

// x wrapped to (-pi, pi].
inline double wrapAngle(double x) {
    constexpr double kPi = 3.14159265358979323846, kTwoPi = 2.0 * kPi;
    if (x > kPi || x <= -kPi) {
        x -= kTwoPi * std::floor((x + kPi) / kTwoPi);
        if (x <= -kPi) x += kTwoPi;
    }
    return x;
}

// psi_i and psi_j of a link with direction d, anchor direction (n0x, n0y) and body rotations
// since the anchor rotI = theta_i - theta_i0, rotJ = theta_j - theta_j0.
inline void bondAngles(double dx, double dy, double n0x, double n0y, double rotI, double rotJ, double& psiI,
                       double& psiJ) {
    const double beta = fastAtan2(n0x * dy - n0y * dx, n0x * dx + n0y * dy);
    psiI = wrapAngle(beta - rotI);
    psiJ = wrapAngle(beta - rotJ);
}

inline LinkFrame linkFrame(const BodyStore& b, const InteractionStore& L, std::size_t k) {
    LinkFrame f;
    const long i = L.i[k], j = L.j[k];
    f.dx = b.pos[2 * j] - b.pos[2 * i];
    f.dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
    f.r = std::sqrt(f.dx * f.dx + f.dy * f.dy);
    f.nx = f.dx / f.r;
    f.ny = f.dy / f.r;
    bondAngles(f.dx, f.dy, L.n0[2 * k], L.n0[2 * k + 1], b.theta[i] - L.theta0I(k), b.theta[j] - L.theta0J(k),
               f.psiI, f.psiJ);
    return f;
}

// Rate of the shear displacement ds = a_i psi_i + a_j psi_j: the relative tangential velocity
// of the contact point, Vt = (a_i + a_j)/r (v_j - v_i) . t - a_i omega_i - a_j omega_j.
inline double tangentialVelocity(const BodyStore& b, const InteractionStore& L, std::size_t k, const LinkFrame& f) {
    const long i = L.i[k], j = L.j[k];
    const double dvx = b.vel[2 * j] - b.vel[2 * i], dvy = b.vel[2 * j + 1] - b.vel[2 * i + 1];
    const double tx = -f.ny, ty = f.nx;
    return (L.armI(k) + L.armJ(k)) / f.r * (dvx * tx + dvy * ty) - L.armI(k) * b.omega[i] - L.armJ(k) * b.omega[j];
}

// The force on body j of a link carrying the radial force Fr (> 0 in tension) and the shear
// force Fs conjugate to ds = a_i psi_i + a_j psi_j: f_j = -Fr n - Fs (a_i + a_j)/r t, with
// t = n rotated by +90 degrees (doc/theory.md, "Forces"). The force on i is -f_j; the moments
// are a_i Fs (+ M) on i and a_j Fs (- M) on j. inv = 1/r (fastRecip).
inline void linkForceOnJ(double Fr, double Fs, double arms, double inv, double nx, double ny, double& fx, double& fy) {
    const double ft = Fs * arms * inv;
    fx = -Fr * nx + ft * ny;
    fy = -Fr * ny - ft * nx;
}

}  // namespace mesolith
