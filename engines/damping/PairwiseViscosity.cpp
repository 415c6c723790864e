#include "PairwiseViscosity.hpp"

#include <cmath>

#include "core/Reduce.hpp"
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

void PairwiseViscosity::collect(Scene& s) {
    const InteractionStore& L = s.interactions;
    const BodyStore& b = s.bodies;
    const long nb = long(b.size());
    const long nl = long(L.size());
    if (eta == 0.0) {
        count_.assign(nb, 0);
        listsKey_ = 0;  // (rebuilt when eta is set again)
        return;
    }
    // Per body, the links acted on in the adjacency's (increasing) order, in the body's slots of
    // the adjacency: (first_[i], count_[i]). A link is acted on when intact, or broken and in
    // contact (B, C with r < L0). The lists depend on the adjacency and on that flag per link
    // only: they are rebuilt when either changed, and kept otherwise (most steps: a contact
    // that goes from sliding to locked stays in contact).
    const Adjacency& adj = s.adjacency();
    first_ = adj.start.data();
    const bool sameBase = listsKey_ == s.epoch() && listsVersion_ == adj.version && listsBodies_ == nb &&
                          long(onPrev_.size()) == nl && long(entryOther_.size()) == long(adj.link.size());
    if (!sameBase) {  // the other body of every slot, 3 x its id
        entryOther_.resize(adj.link.size());
        for (long i = 0; i < nb; ++i)
            for (int64_t p = adj.start[i]; p < adj.start[i + 1]; ++p) {
                const int32_t k = adj.link[p];
                entryOther_[p] = 3 * int32_t(adj.side[p] ? L.i[k] : L.j[k]);
            }
    }
    on_.resize(nl);
    const double* pos = b.pos.data();
    const uint8_t* st = L.state.data();
    parallelFor(nl, nl >= kParallelMin, [&](long k) {
        bool on = st[k] == uint8_t(LinkState::Intact);
        if (!on && (st[k] == uint8_t(LinkState::Sliding) || st[k] == uint8_t(LinkState::Locked))) {
            const long li = L.i[k], lj = L.j[k];
            const double dx = pos[2 * lj] - pos[2 * li], dy = pos[2 * lj + 1] - pos[2 * li + 1];
            on = dx * dx + dy * dy < L.L0[k] * L.L0[k];
        }
        on_[k] = on;
    });
    listsChanged_ = !(sameBase && on_ == onPrev_ && long(count_.size()) == nb);
    if (!listsChanged_) return;
    count_.assign(nb, 0);
    other_.resize(adj.link.size());
    parallelFor(nb, nb >= kParallelMin, [&](long i) {
        int64_t q = adj.start[i];
        for (int64_t p = adj.start[i]; p < adj.start[i + 1]; ++p)
            if (on_[adj.link[p]]) other_[q++] = entryOther_[p];
        count_[i] = int32_t(q - adj.start[i]);
    });
    onPrev_.swap(on_);
    listsKey_ = s.epoch();
    listsVersion_ = adj.version;
    listsBodies_ = nb;
}

// (C x) of body i, gathered: the terms of its links in increasing link index, from 0, as a serial
// loop over the links adds them (+eta (x_i - x_j) on i, -eta (x_i - x_j) on j). The term on j is
// written eta (x_j - x_i): the same bits, since a - b = -(b - a) exactly in IEEE arithmetic
// (up to the sign of a zero, which cannot show in a sum that starts from +0).
// A body with 6 pairs (inside a triangular lattice) takes an unrolled copy of the loop: the
// same terms in the same order, without the loop's exit branch (mispredicted where the counts
// vary, at faults and boundaries).
#define MESOLITH_PAIRWISE_GATHER(x, i, c0, c1)                              \
    double c0 = 0.0, c1 = 0.0;                                              \
    {                                                                       \
        const int32_t* o_ = &other_[first_[i]];                             \
        const double xi0 = x[3 * (i)], xi1 = x[3 * (i) + 1];                \
        const int32_t e_ = count_[i];                                       \
        if (e_ == 6) {                                                      \
            c0 += eta * (xi0 - x[o_[0]]), c1 += eta * (xi1 - x[o_[0] + 1]); \
            c0 += eta * (xi0 - x[o_[1]]), c1 += eta * (xi1 - x[o_[1] + 1]); \
            c0 += eta * (xi0 - x[o_[2]]), c1 += eta * (xi1 - x[o_[2] + 1]); \
            c0 += eta * (xi0 - x[o_[3]]), c1 += eta * (xi1 - x[o_[3] + 1]); \
            c0 += eta * (xi0 - x[o_[4]]), c1 += eta * (xi1 - x[o_[4] + 1]); \
            c0 += eta * (xi0 - x[o_[5]]), c1 += eta * (xi1 - x[o_[5] + 1]); \
        } else {                                                            \
            for (int32_t p = 0; p < e_; ++p) {                              \
                c0 += eta * (xi0 - x[o_[p]]);                               \
                c1 += eta * (xi1 - x[o_[p] + 1]);                           \
            }                                                               \
        }                                                                   \
    }

void PairwiseViscosity::apply(const Scene& s, const std::vector<double>& v, std::vector<double>& out) const {
    const long nb = long(s.bodies.size());
    out.resize(v.size());
    const double* x = v.data();
    auto row = [&](long i) {
        MESOLITH_PAIRWISE_GATHER(x, i, c0, c1)
        out[3 * i] = c0;
        out[3 * i + 1] = c1;
        out[3 * i + 2] = 0.0;
    };
    parallelFor(nb, nb >= kParallelMin, row);
}

void PairwiseViscosity::sweep(const Scene& s, double h, const std::vector<double>& mass,
                              const std::vector<uint8_t>& freeDof, const std::vector<double>& vh,
                              const std::vector<double>& F, const std::vector<double>& xv, std::vector<double>& xn,
                              double& delta, double& scale) {
    // apply() and the update of ViscousBase::sweep fused per body, the same expressions. C has no
    // spin rows, so a spin keeps the value of the trial x = vh + h F/m that the iteration starts
    // from (vh + h (F - 0)/m is the same number): it is copied, and counts in the scale only.
    const long nb = long(s.bodies.size());
    xn.resize(xv.size());
    const double* x = xv.data();
    double dm = 0.0, am = 0.0;
    int nan = 0;
    // One body's update, as a macro so that dm, am and nan stay the loop's locals (through a
    // lambda's references they were stored at every body: 30 % slower). The reductions are max
    // and |: the same result in any order. Serial below kParallelMin without entering the OpenMP
    // runtime (core/Reduce.hpp parallelFor says why). y / m is written y where m = 1 (the unit
    // masses of the lattice samples): the same number, without the division's latency.
#define MESOLITH_PAIRWISE_SWEEP_BODY(i)                               \
        MESOLITH_PAIRWISE_GATHER(x, i, c0, c1)                        \
        for (int c = 0; c < 2; ++c) {                                 \
            const long k = 3 * i + c;                                 \
            if (!freeDof[k]) {                                        \
                xn[k] = x[k];                                         \
                continue;                                             \
            }                                                         \
            const double y = h * (F[k] - (c ? c1 : c0)), m = mass[k]; \
            const double v = vh[k] + (m == 1.0 ? y : y / m);          \
            const double d = std::fabs(v - x[k]), a = std::fabs(v);   \
            nan |= !(d == d) || !(a == a);                            \
            dm = d > dm ? d : dm;                                     \
            am = a > am ? a : am;                                     \
            xn[k] = v;                                                \
        }                                                             \
        const long k = 3 * i + 2;                                     \
        xn[k] = x[k];                                                 \
        if (freeDof[k]) {                                             \
            const double a = std::fabs(x[k]);                         \
            nan |= !(a == a);                                         \
            am = a > am ? a : am;                                     \
        }
    if (nb >= kParallelMin) {
#pragma omp parallel for schedule(static) reduction(max : dm, am) reduction(| : nan)
        for (long i = 0; i < nb; ++i) {
            MESOLITH_PAIRWISE_SWEEP_BODY(i)
        }
    } else {
        for (long i = 0; i < nb; ++i) {
            MESOLITH_PAIRWISE_SWEEP_BODY(i)
        }
    }
#undef MESOLITH_PAIRWISE_SWEEP_BODY
    delta = nan ? NAN : dm;
    scale = nan ? NAN : am;
}

#undef MESOLITH_PAIRWISE_GATHER

double PairwiseViscosity::gershgorin(const Scene& s, double h) {
    // The same lists, masses (the epoch) and h as at the last call: the same bound.
    if (!listsChanged_ && boundEpoch_ == s.epoch() && boundH_ == h && boundEta_ == eta) return bound_;
    double g = 0.0;
    for (std::size_t i = 0; i < count_.size(); ++i) {
        const double gi = h * 2.0 * eta * double(count_[i]) / s.bodies.mass[i];
        if (gi > g) g = gi;
    }
    bound_ = g, boundEpoch_ = s.epoch(), boundH_ = h, boundEta_ = eta;
    return g;
}

MESOLITH_REGISTER_ENGINE(PairwiseViscosity);

}  // namespace mesolith
