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

// psi = angle from u (a unit vector) to d, in (-pi, pi].
inline double angleFrom(double ux, double uy, double dx, double dy) {
    return std::atan2(ux * dy - uy * dx, ux * dx + uy * dy);
}

inline LinkFrame linkFrame(const BodyStore& b, const InteractionStore& L, std::size_t k) {
    LinkFrame f;
    const long i = L.i[k], j = L.j[k];
    f.dx = b.pos[2 * j] - b.pos[2 * i];
    f.dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
    f.r = std::sqrt(f.dx * f.dx + f.dy * f.dy);
    f.nx = f.dx / f.r;
    f.ny = f.dy / f.r;
    const double ci = std::cos(b.theta[i]), si = std::sin(b.theta[i]);
    const double cj = std::cos(b.theta[j]), sj = std::sin(b.theta[j]);
    const double* ri = &L.refI[2 * k];
    const double* rj = &L.refJ[2 * k];
    f.psiI = angleFrom(ci * ri[0] - si * ri[1], si * ri[0] + ci * ri[1], f.dx, f.dy);
    f.psiJ = angleFrom(cj * rj[0] - sj * rj[1], sj * rj[0] + cj * rj[1], f.dx, f.dy);
    return f;
}

// Rate of the shear displacement ds = a_i psi_i + a_j psi_j: the relative tangential velocity
// of the contact point, Vt = (a_i + a_j)/r (v_j - v_i) . t - a_i omega_i - a_j omega_j.
inline double tangentialVelocity(const BodyStore& b, const InteractionStore& L, std::size_t k, const LinkFrame& f) {
    const long i = L.i[k], j = L.j[k];
    const double dvx = b.vel[2 * j] - b.vel[2 * i], dvy = b.vel[2 * j + 1] - b.vel[2 * i + 1];
    const double tx = -f.ny, ty = f.nx;
    return (L.armI[k] + L.armJ[k]) / f.r * (dvx * tx + dvy * ty) - L.armI[k] * b.omega[i] - L.armJ[k] * b.omega[j];
}

// The force on body j of a link carrying the radial force Fr (> 0 in tension) and the shear
// force Fs conjugate to ds = a_i psi_i + a_j psi_j: f_j = -Fr n - Fs (a_i + a_j)/r t, with
// t = n rotated by +90 degrees (doc/theory.md, "Forces"). The force on i is -f_j; the moments
// are a_i Fs (+ M) on i and a_j Fs (- M) on j.
inline void linkForceOnJ(double Fr, double Fs, double arms, double r, double nx, double ny, double& fx, double& fy) {
    const double ft = Fs * arms / r;
    fx = -Fr * nx + ft * ny;
    fy = -Fr * ny - ft * nx;
}

}  // namespace mesolith
