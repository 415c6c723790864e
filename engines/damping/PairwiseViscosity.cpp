#include "PairwiseViscosity.hpp"

#include <cmath>

#include "core/Scene.hpp"

namespace mesolith {

void PairwiseViscosity::declare(Declaration<PairwiseViscosity>& d) {
    d.summary("pairwise viscosity F_ij = -eta (V_i - V_j) on bonded and contacting pairs (eq. 11), implicit")
        .role(Role::Viscous)
        .doc("The viscosity of Wang et al. (2000), eq. 11: on every intact link and every broken link in "
             "contact (states B, C with r < L0), the force -eta (V_i - V_j) on body i and its opposite on j, "
             "with the translational velocities at t + dt. Since the velocity update (eq. 10) then needs the "
             "velocities it computes, the integrator solves (M + dt/2 eta L) v = M v_half + dt/2 F (L: the "
             "graph Laplacian of the pairs) by the paper's fixed-point iteration where it converges "
             "(contraction bound dt/2 max_i 2 eta deg_i / m_i < 1; the iteration converges in practice up to "
             "about eta dt/m = 2/9 on the triangular lattice, see doc/model.md), else by conjugate "
             "gradients; 'solver' forces either. Publishes '<label>.iterations' and '<label>.solver' (0 "
             "fixed point, 1 CG). Raises InstabilityError when no solver converges. Eq. 11 damps the rigid "
             "rotation of a pair and leaves spins undamped; damping.ContactPoint acts on the relative "
             "velocity of the contact points instead. The dissipated energy goes to the ledger as "
             "dissipated['viscous'].");
    d.param("eta", &PairwiseViscosity::eta, 0.6, "force time/length", "viscosity coefficient eta of eq. 11")
        .nonNegative();
    declareSolver(d);
}

void PairwiseViscosity::collect(const Scene& s) {
    const InteractionStore& L = s.interactions;
    const BodyStore& b = s.bodies;
    active_.clear();
    degree_.assign(b.size(), 0);
    if (eta == 0.0) return;
    for (std::size_t k = 0; k < L.size(); ++k) {
        const uint8_t st = L.state[k];
        bool on = st == uint8_t(LinkState::Intact);
        if (!on && (st == uint8_t(LinkState::Sliding) || st == uint8_t(LinkState::Locked))) {
            const long i = L.i[k], j = L.j[k];
            const double dx = b.pos[2 * j] - b.pos[2 * i], dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
            on = dx * dx + dy * dy < L.L0[k] * L.L0[k];
        }
        if (!on) continue;
        active_.push_back(int32_t(k));
        ++degree_[L.i[k]];
        ++degree_[L.j[k]];
    }
}

void PairwiseViscosity::apply(const Scene& s, const std::vector<double>& v, std::vector<double>& out) const {
    // Serial over the active links in increasing index: a fixed summation order.
    out.assign(v.size(), 0.0);
    const InteractionStore& L = s.interactions;
    for (int32_t k : active_) {
        const long i = L.i[k], j = L.j[k];
        const double dvx = eta * (v[3 * i] - v[3 * j]), dvy = eta * (v[3 * i + 1] - v[3 * j + 1]);
        out[3 * i] += dvx;
        out[3 * i + 1] += dvy;
        out[3 * j] -= dvx;
        out[3 * j + 1] -= dvy;
    }
}

double PairwiseViscosity::gershgorin(const Scene& s, double h) const {
    double g = 0.0;
    for (std::size_t i = 0; i < degree_.size(); ++i) {
        const double gi = h * 2.0 * eta * degree_[i] / s.bodies.mass[i];
        if (gi > g) g = gi;
    }
    return g;
}

MESOLITH_REGISTER_ENGINE(PairwiseViscosity);

}  // namespace mesolith
