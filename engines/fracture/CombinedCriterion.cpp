#include "CombinedCriterion.hpp"

#include <algorithm>
#include <cmath>

#include "core/Checkpoint.hpp"
#include "core/LinkGeometry.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void CombinedCriterion::declare(Declaration<CombinedCriterion>& d) {
    d.summary("combined fracture criterion Fr/Fr0 + |Fs|/Fs0 + |M|/M0 >= 1 (eq. 7), rules (a), (b)")
        .role(Role::State)
        .readsLinkOutputs()
        .doc("Checks every intact link (state A) after the velocity update with the forces of the step "
             "(t- + dt): it breaks when Fr/Fr0 + |Fs|/Fs0 + |M|/M0 >= 1 (eq. 7), Fr positive in tension, so "
             "compression raises the shear and bending force needed. Strengths per link (Fr0 = Kr r0 eps_m, "
             "Fs0 = C Fr0, M0 = D r0 Fr0 from ml.lattice.triangular). A broken link with r >= r0 departs "
             "(rule b, A -> D: a tensile break); with r < r0 it stays in contact (a shear break): sliding "
             "(rule a, A -> B) when the relative tangential velocity |Vt| > vt_tol, else locked by static "
             "friction (A -> C), the friction spring carrying the bond's shear force, unless that reaches the "
             "static friction mu_s |Fr|, which the lock cannot hold (rule d): then it slides (A -> B), and "
             "friction.States locks it afresh where Vt vanishes. "
             "The strain energy the link held minus what the contact keeps is booked as released energy "
             "and in the link's event (scene.events()). Publishes 'fracture.broken_tension' and "
             "'fracture.broken_shear' (counts so far). A change triggers the force re-evaluation of the "
             "step (scene.reevaluate_forces).");
    d.param("vt_tol", &CombinedCriterion::vt_tol, 1e-9, "length/time",
            "relative tangential velocity at or below which a shear break locks (C) instead of sliding (B)")
        .nonNegative();
}

void CombinedCriterion::action(Scene& s) {
    s.refreshLinkOutputs();  // a no-op in a step: the bond engines wrote them (readsLinkOutputs)
    const InteractionStore& L = s.interactions;
    const std::size_t n = L.size();
    bool changed = false;
    // Serial scan: breaks are rare, and the order of events must not depend on threads. First a
    // branch-free pass over a block of links that only asks whether any intact link of the block
    // meets the criterion (the same expression, so the same decision; breaking a link changes no
    // other link's forces), then the block again, link by link, where one does.
    const uint8_t* st = L.state.data();
    const double* F = L.force.data();
    const int32_t* mat = L.material.data();
    const Material* mats = L.materials.data();
    constexpr std::size_t kBlock = 64;
    for (std::size_t k0 = 0; k0 < n; k0 += kBlock) {
        const std::size_t k1 = std::min(n, k0 + kBlock);
        int hit = 0;
        for (std::size_t k = k0; k < k1; ++k) {
            const Material& m = mats[mat[k]];
            const double c = criterion(F[3 * k], F[3 * k + 1], F[3 * k + 2], m.Fr0, m.Fs0, m.M0);
            hit |= (st[k] == uint8_t(LinkState::Intact)) & !(c < 1.0);
        }
        if (hit) changed |= breakBlock(s, k0, k1);
    }
    s.published["fracture.broken_tension"] = double(broken_tension);
    s.published["fracture.broken_shear"] = double(broken_shear);
    if (changed) s.markLinksChanged();
}

bool CombinedCriterion::breakBlock(Scene& s, std::size_t k0, std::size_t k1) {
    InteractionStore& L = s.interactions;
    const BodyStore& b = s.bodies;
    bool changed = false;
    for (std::size_t k = k0; k < k1; ++k) {
        if (L.state[k] != uint8_t(LinkState::Intact)) continue;
        const double Fr = L.force[3 * k], Fs = L.force[3 * k + 1], M = L.force[3 * k + 2];
        if (criterion(Fr, Fs, M, L.mat(k).Fr0, L.mat(k).Fs0, L.mat(k).M0) < 1.0) continue;
        const double dr = L.geom[3 * k], ds = L.geom[3 * k + 1], dth = L.geom[3 * k + 2];
        const double stored = 0.5 * (L.mat(k).Kr * dr * dr + L.mat(k).Ks * ds * ds + L.mat(k).Km * dth * dth);
        const LinkFrame f = linkFrame(b, L, k);
        L.ensureHistory();  // the link leaves state A
        double kept = 0.0;
        uint8_t to;
        EventKind ev;
        if (f.r >= L.L0[k]) {  // rule (b)
            to = uint8_t(LinkState::Departing);
            ev = EventKind::TensileBreak;
            L.anchor(b, k, 0.0);
            ++broken_tension;
        } else {  // rule (a), or locked when Vt has vanished
            ev = EventKind::ShearBreak;
            ++broken_shear;
            const double Vt = tangentialVelocity(b, L, k, f);
            kept = 0.5 * L.mat(k).Kr * dr * dr;
            // A shear force at or above the static friction mu_s |Fr| cannot be held by the lock
            // (rule d): the link slides, whatever Vt (friction.States locks it again where Vt
            // vanishes, with the spring at zero). Locking it with the spring at the cap would
            // leave it on the slip threshold, slipping or not by round-off.
            const double cap = L.mat(k).mu_s * std::fabs(L.mat(k).Kr * dr);
            if (std::fabs(Vt) > vt_tol || std::fabs(Fs) >= cap) {
                to = uint8_t(LinkState::Sliding);
                L.anchor(b, k, 0.0);
            } else {
                to = uint8_t(LinkState::Locked);
                const double Kt = L.mat(k).Kt;
                const double us = Kt > 0 ? Fs / Kt : 0.0;  // |Fs| < mu_s |Fr|: the spring carries it
                L.anchor(b, k, us);
                kept += 0.5 * Kt * us * us;
            }
            L.vt[k] = Vt;
        }
        L.state[k] = to;
        // What the link carries from now on is the friction law's (zero without one).
        for (int c = 0; c < 3; ++c) L.force[3 * k + c] = L.geom[3 * k + c] = 0.0;
        const double released = stored - kept;
        s.energy.released += released;
        s.addEvent(k, ev, uint8_t(LinkState::Intact), to, released);
        changed = true;
    }
    return changed;
}

// The counts so far (published), so that a restarted run goes on counting.
void CombinedCriterion::saveState(Scene&, CheckpointWriter& w, const std::string& pre) {
    w.integer(pre + "broken_tension", broken_tension);
    w.integer(pre + "broken_shear", broken_shear);
}

void CombinedCriterion::loadState(Scene&, const Checkpoint& c, const std::string& pre) {
    broken_tension = long(c.integer(pre + "broken_tension"));
    broken_shear = long(c.integer(pre + "broken_shear"));
}

MESOLITH_REGISTER_ENGINE(CombinedCriterion);

}  // namespace mesolith
