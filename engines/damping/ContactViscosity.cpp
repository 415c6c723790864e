#include "ContactViscosity.hpp"

#include <cmath>

#include "core/Scene.hpp"

namespace mesolith {

void ContactViscosity::declare(Declaration<ContactViscosity>& d) {
    d.summary("viscosity on the relative velocity of the contact points, normal and tangential (spins included)")
        .role(Role::Viscous)
        .doc("A viscosity that a script can swap in for damping.Pairwise: on every intact link and every broken "
             "link in contact, the dissipation function D = eta_n Vn^2/2 + eta_t Vt^2/2 of the relative velocity "
             "of the contact points, Vn = (v_j - v_i) . n and Vt = (a_i + a_j)/r (v_j - v_i) . t - a_i omega_i - "
             "a_j omega_j (the rate of the bond's shear displacement), gives the forces and moments -dD/dv. "
             "Unlike eq. 11 it leaves a rigid rotation of a pair undamped (Vn = Vt = 0) and damps the spins "
             "that the pair's rotation does not match (they slide the contact points over each other, Vt != 0); "
             "a counter-rotation that rolls the contact points (centres at rest, a_i omega_i + a_j omega_j = 0) "
             "is left undamped by both engines. Solved implicitly with the velocity update like damping.Pairwise (same "
             "solver parameters); the dissipated energy goes to dissipated['viscous'].");
    d.param("eta_n", &ContactViscosity::eta_n, 0.6, "force time/length", "normal viscosity coefficient")
        .nonNegative();
    d.param("eta_t", &ContactViscosity::eta_t, 0.6, "force time/length", "tangential viscosity coefficient")
        .nonNegative();
    declareSolver(d);
}

void ContactViscosity::collect(Scene& s) {
    const InteractionStore& L = s.interactions;
    const BodyStore& b = s.bodies;
    active_.clear();
    if (eta_n == 0.0 && eta_t == 0.0) return;
    for (std::size_t k = 0; k < L.size(); ++k) {
        const uint8_t st = L.state[k];
        if (st == uint8_t(LinkState::Departing)) continue;
        const long i = L.i[k], j = L.j[k];
        const double dx = b.pos[2 * j] - b.pos[2 * i], dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
        const double r = std::sqrt(dx * dx + dy * dy);
        if (st != uint8_t(LinkState::Intact) && !(r < L.L0[k])) continue;
        active_.push_back(Link{int32_t(i), int32_t(j), dx / r, dy / r, (L.armI(k) + L.armJ(k)) / r, L.armI(k), L.armJ(k)});
    }
}

void ContactViscosity::apply(const Scene&, const std::vector<double>& v, std::vector<double>& out) const {
    out.assign(v.size(), 0.0);
    for (const Link& l : active_) {
        const double* vi = &v[3 * l.i];
        const double* vj = &v[3 * l.j];
        const double dvx = vj[0] - vi[0], dvy = vj[1] - vi[1];
        const double tx = -l.ny, ty = l.nx;
        const double Vn = dvx * l.nx + dvy * l.ny;
        const double Vt = l.g * (dvx * tx + dvy * ty) - l.ai * vi[2] - l.aj * vj[2];
        // C v = dD/dv: on j (eta_n Vn n + eta_t Vt g t), on i its opposite; on the spins -eta_t Vt a.
        const double fx = eta_n * Vn * l.nx + eta_t * Vt * l.g * tx, fy = eta_n * Vn * l.ny + eta_t * Vt * l.g * ty;
        out[3 * l.j] += fx;
        out[3 * l.j + 1] += fy;
        out[3 * l.i] -= fx;
        out[3 * l.i + 1] -= fy;
        out[3 * l.i + 2] -= eta_t * Vt * l.ai;
        out[3 * l.j + 2] -= eta_t * Vt * l.aj;
    }
}

double ContactViscosity::gershgorin(const Scene& s, double h) {
    // Row sums of |C| per body: each link adds at most 2 (eta_n + eta_t g^2 + eta_t g a) to a
    // translational row and 2 eta_t a (g + a) to a spin row.
    const std::size_t nb = s.bodies.size();
    std::vector<double> tr(nb, 0.0), sp(nb, 0.0);
    for (const Link& l : active_) {
        const double t = 2.0 * (eta_n + eta_t * l.g * (l.g + std::fmax(l.ai, l.aj)));
        tr[l.i] += t;
        tr[l.j] += t;
        sp[l.i] += 2.0 * eta_t * l.ai * (l.g + l.ai + l.aj);
        sp[l.j] += 2.0 * eta_t * l.aj * (l.g + l.ai + l.aj);
    }
    double g = 0.0;
    for (std::size_t i = 0; i < nb; ++i)
        g = std::fmax(g, h * std::fmax(tr[i] / s.bodies.mass[i], sp[i] / s.bodies.inertia[i]));
    return g;
}

MESOLITH_REGISTER_ENGINE(ContactViscosity);

}  // namespace mesolith
