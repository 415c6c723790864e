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
    double r, invR;     // length and its reciprocal 1/r (the link's one division)
    double nx, ny;      // unit direction d/r = d (1/r)
    double psiI, psiJ;  // bond direction against the reference direction in body i, j
};

// The angle beta from the anchor direction n0 (a unit vector) to the link d, given
// s = n0 x d, c = n0 . d and invR = 1/|d| (doc/theory.md "Bond kinematics", "One division per
// link"). Fast path, for the small angles of intact links (c > 0 and |s| <= c/16, |beta| <=
// atan(1/16) = 3.58 degrees): beta = asin(x) with x = s/r = s * invR (as |n0| = 1, r^2 = s^2 +
// c^2 and sin beta = s/r), the odd Taylor polynomial of asin to degree 15 evaluated by Estrin's
// scheme (short dependency chains). No division of its own: the link's 1/r serves the direction,
// the shear term and the angle. Truncation: the next term (6435/557056) x^17 is below
// 6.1e-22 |x| for |x| <= sin(atan(1/16)) = 0.0624; the rounding of x (1/r's 1.5 ulp and the
// product's 0.5, on top of s's) carries into beta one for one (doc/performance.md: 6 ulp at worst,
// 0.9 on average, against 2.8 and 0.4 for the former atan(s/c)). Elsewhere std::atan2(s, c) (c <= 0, large angles, NaN).
inline double bondAngle(double s, double c, double invR) {
    if (c > 0.0 && std::fabs(s) <= 0.0625 * c) {
        const double x = s * invR, x2 = x * x, x4 = x2 * x2, x8 = x4 * x4;
        // asin x = x (1 + x2/6 + 3 x4/40 + 5 x6/112 + 35 x8/1152 + 63 x10/2816 + 231 x12/13312
        //             + 143 x14/10240)
        const double a = 1.0 + x2 * (1.0 / 6.0), b = 3.0 / 40.0 + x2 * (5.0 / 112.0);
        const double c2 = 35.0 / 1152.0 + x2 * (63.0 / 2816.0), d = 231.0 / 13312.0 + x2 * (143.0 / 10240.0);
        return x * ((a + x4 * b) + x8 * (c2 + x4 * d));
    }
    return std::atan2(s, c);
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

// psi_i and psi_j of a link with direction d, invR = 1/|d|, anchor direction (n0x, n0y) and body
// rotations since the anchor rotI = theta_i - theta_i0, rotJ = theta_j - theta_j0.
inline void bondAngles(double dx, double dy, double invR, double n0x, double n0y, double rotI, double rotJ,
                       double& psiI, double& psiJ) {
    const double beta = bondAngle(n0x * dy - n0y * dx, n0x * dx + n0y * dy, invR);
    psiI = wrapAngle(beta - rotI);
    psiJ = wrapAngle(beta - rotJ);
}

// The link's r and 1/r as every kernel computes them: r2 = dx^2 + dy^2, r = sqrt(r2) and
// 1/r = r * (1/r2), the one division independent of the square root (the two run in parallel:
// sqrt, then a division, would be one long chain). Rounding: 1.5 ulp at most on 1/r (0.5 each
// for the division, the root and the product), against 0.5 for 1/sqrt(r2). Range: r2 is the
// same sum as r's (it overflows for r > 1.3e154 and loses bits below 1.5e-154 in either form).
inline double invLength(double r2, double r) { return r * (1.0 / r2); }
inline double linkInvR(double dx, double dy) {
    const double r2 = dx * dx + dy * dy;
    return invLength(r2, std::sqrt(r2));
}

// atan2(s, c) with bondAngle's fast path, for callers without the link's 1/r (1/|(c, s)| computed
// here as linkInvR(c, s): a square root and a division).
inline double fastAtan2(double s, double c) { return bondAngle(s, c, linkInvR(c, s)); }

// The same, 1/r computed from d as the bond kernels do (the same bits as theirs).
inline void bondAngles(double dx, double dy, double n0x, double n0y, double rotI, double rotJ, double& psiI,
                       double& psiJ) {
    bondAngles(dx, dy, linkInvR(dx, dy), n0x, n0y, rotI, rotJ, psiI, psiJ);
}

inline LinkFrame linkFrame(const BodyStore& b, const InteractionStore& L, std::size_t k) {
    LinkFrame f;
    const long i = L.i[k], j = L.j[k];
    f.dx = b.pos[2 * j] - b.pos[2 * i];
    f.dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
    const double r2 = f.dx * f.dx + f.dy * f.dy;
    f.r = std::sqrt(r2);
    f.invR = invLength(r2, f.r);
    f.nx = f.dx * f.invR;
    f.ny = f.dy * f.invR;
    bondAngles(f.dx, f.dy, f.invR, L.n0[2 * k], L.n0[2 * k + 1], b.theta[i] - L.theta0I(k), b.theta[j] - L.theta0J(k),
               f.psiI, f.psiJ);
    return f;
}

// Rate of the shear displacement ds = a_i psi_i + a_j psi_j: the relative tangential velocity
// of the contact point, Vt = (a_i + a_j)/r (v_j - v_i) . t - a_i omega_i - a_j omega_j.
inline double tangentialVelocity(const BodyStore& b, const InteractionStore& L, std::size_t k, const LinkFrame& f) {
    const long i = L.i[k], j = L.j[k];
    const double dvx = b.vel[2 * j] - b.vel[2 * i], dvy = b.vel[2 * j + 1] - b.vel[2 * i + 1];
    const double tx = -f.ny, ty = f.nx;
    return (L.armI(k) + L.armJ(k)) * f.invR * (dvx * tx + dvy * ty) - L.armI(k) * b.omega[i] - L.armJ(k) * b.omega[j];
}

// The force on body j of a link carrying the radial force Fr (> 0 in tension) and the shear
// force Fs conjugate to ds = a_i psi_i + a_j psi_j: f_j = -Fr n - Fs (a_i + a_j)/r t, with
// t = n rotated by +90 degrees (doc/theory.md, "Forces"), 1/r given as invR (no division). The
// force on i is -f_j; the moments are a_i Fs (+ M) on i and a_j Fs (- M) on j.
inline void linkForceOnJ(double Fr, double Fs, double arms, double invR, double nx, double ny, double& fx,
                         double& fy) {
    const double ft = Fs * arms * invR;
    fx = -Fr * nx + ft * ny;
    fy = -Fr * ny - ft * nx;
}

}  // namespace mesolith
