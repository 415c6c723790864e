#include "FrictionStates.hpp"

#include <algorithm>
#include <cmath>

#include "core/Checkpoint.hpp"
#include "core/LinkGeometry.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void FrictionStates::declare(Declaration<FrictionStates>& d) {
    d.summary("state transitions of broken links: sliding, locked, departing, rules (c)-(h)")
        .role(Role::State)
        .doc("After the velocity update, for every broken link (and collider contact), with r its length, "
             "L0 = r0 the contact distance and Vt the relative tangential velocity of the contact point: "
             "(c) B -> C when Vt vanishes: it changed sign since the last check, or |Vt| <= vt_tol; the "
             "static spring is anchored at the stick point (zero force; it stores only what the contact does after sticking, so the energy books close); "
             "(d) C -> B when the static friction force reaches mu_s |Fr| (a slip onset, logged as an event "
             "with the spring energy it releases, booked as released energy); (e) B -> D and (f) C -> D when r >= L0; (g) D -> B when "
             "r < L0 and |Vt| > vt_tol; (h) D -> C when r < L0 and |Vt| <= vt_tol (spring anchored at zero). "
             "(The work of sliding friction is booked by friction.Coulomb.) "
             "A slip onset starts a slip episode of the link, which lasts while it slides and ends when it re-locks "
             "(c) or departs (e): friction.Coulomb books the episode's friction work per link and in the ledger's "
             "slip_work (a part of dissipated['friction']), and the end is logged as a 'slip_end' event carrying "
             "that work (the energy the slip dissipated after its onset; record.Catalog adds it to the slip's "
             "micro-event). Sliding that starts from a touch (g) is not an episode. "
             "A locked or sliding contact whose angle psi_i or psi_j to its anchor exceeds pi/2 (a contact that "
             "rolls) is re-anchored at the current direction with its shear displacement kept, so that the wrap "
             "of an angle at pi never makes ds jump. "
             "Publishes counts 'friction.slips', 'friction.locks', 'friction.departs', 'friction.touches', "
             "'friction.reanchors', and 'friction.episodes' (links now in a slip episode) and "
             "'friction.episode_work' (the friction work of those open episodes so far). "
             "A change triggers the force re-evaluation of the step.");
    d.param("vt_tol", &FrictionStates::vt_tol, 1e-9, "length/time",
            "|Vt| at or below which the tangential velocity counts as vanished")
        .nonNegative();
    d.param("log_all", &FrictionStates::log_all, false, "",
            "log every transition in scene.events() (default: slip onsets only; breaks come from fracture)");
}

void FrictionStates::action(Scene& s) {
    s.returnParkedLinks();  // parked departed bonds about to touch come back (Scene::compactLinks)
    InteractionStore& L = s.interactions;
    const BodyStore& b = s.bodies;
    bool changed = false;
    long episodes = 0;
    double openWork = 0.0;
    // The links that are not intact, in increasing order (Scene::nonIntactLinks): the rules
    // move links among B, C and D only, so the list does not change while it is walked.
    for (const int32_t kk : s.nonIntactLinks()) {
        const std::size_t k = std::size_t(kk);
        const uint8_t st = L.state[k];
        if (st == uint8_t(LinkState::Intact)) continue;
        L.ensureHistory();
        const LinkFrame f = linkFrame(b, L, k);
        const double Vt = tangentialVelocity(b, L, k, f);
        const double vPrev = L.vt[k];
        L.vt[k] = Vt;
        const bool touching = f.r < L.L0[k];
        const double N = touching ? -L.mat(k).Kr * (f.r - L.L0[k]) : 0.0;
        const double Kt = L.mat(k).Kt;
        const bool vanished = std::fabs(Vt) <= vt_tol || (vPrev != 0.0 && Vt * vPrev < 0.0);
        uint8_t to = st;
        EventKind ev = EventKind::Touch;
        double energy = 0.0;
        const bool episode = st == uint8_t(LinkState::Sliding) && (L.slipValid[k] & InteractionStore::kSlipEpisode);
        if (st == uint8_t(LinkState::Sliding)) {
            if (!touching) {  // (e)
                to = uint8_t(LinkState::Departing);
                ev = EventKind::Depart;
            } else {
                if (vanished) {  // (c): lock; the static spring starts from zero at the stick point
                    to = uint8_t(LinkState::Locked);
                    ev = EventKind::Lock;
                    L.anchor(b, k, 0.0);
                }
            }
        } else if (st == uint8_t(LinkState::Locked)) {
            if (!touching) {  // (f)
                to = uint8_t(LinkState::Departing);
                ev = EventKind::Depart;
                const double ds = L.us0[k] + L.armI(k) * f.psiI + L.armJ(k) * f.psiJ;
                energy = 0.5 * Kt * ds * ds;
            } else {
                const double ds = L.us0[k] + L.armI(k) * f.psiI + L.armJ(k) * f.psiJ;
                if (std::fabs(Kt * ds) >= L.mat(k).mu_s * N) {  // (d)
                    to = uint8_t(LinkState::Sliding);
                    ev = EventKind::SlipOnset;
                    energy = 0.5 * Kt * ds * ds;
                }
            }
        } else {  // Departing
            if (touching) {  // (g), (h)
                ev = EventKind::Touch;
                if (std::fabs(Vt) <= vt_tol) {
                    to = uint8_t(LinkState::Locked);
                    L.anchor(b, k, 0.0);
                } else {
                    to = uint8_t(LinkState::Sliding);
                }
            }
        }
        if (to == st) {
            // A contact that rolls (the two bodies turn in opposite senses, ds nearly constant)
            // turns psi_i and psi_j without bound; each is wrapped to (-pi, pi], so the sum
            // a_i psi_i + a_j psi_j would jump by 2 pi a when one of them wraps: a spring
            // stretched from nothing (an energy of 0.5 Kt (2 pi a)^2 appearing without work).
            // Re-anchor before that, keeping the shear displacement: ds is unchanged (to
            // round-off), psi restarts from 0.
            constexpr double kHalfPi = 1.57079632679489662;
            if ((st == uint8_t(LinkState::Locked) || st == uint8_t(LinkState::Sliding)) &&
                std::max(std::fabs(f.psiI), std::fabs(f.psiJ)) > kHalfPi) {
                const double s = L.armI(k) * f.psiI + L.armJ(k) * f.psiJ;
                if (st == uint8_t(LinkState::Locked)) {
                    L.anchor(b, k, L.us0[k] + s);
                } else {
                    L.anchor(b, k, 0.0);
                    L.slipS[k] -= s;  // the friction work's shear coordinate, on the new anchor
                }
                ++reanchors;
            }
            if (episode) {
                ++episodes;
                openWork += L.slipW[k];
            }
            continue;
        }
        L.state[k] = to;
        changed = true;
        switch (ev) {
            case EventKind::SlipOnset: ++slips; break;
            case EventKind::Lock: ++locks; break;
            case EventKind::Depart: ++departs; break;
            default: ++touches; break;
        }
        // The energy of a released static spring leaves the stored strain energy here: at a slip
        // onset it is strain energy released (a seismic micro-event, as a break's), on
        // separation it is lost to friction.
        if (energy > 0.0) {
            if (ev == EventKind::SlipOnset) s.energy.released += energy;
            else s.slot(s.energy.dissipated, "friction", dissipated_) += energy;
        }
        if (ev == EventKind::SlipOnset || log_all) s.addEvent(k, ev, st, to, energy);
        if (ev == EventKind::SlipOnset) {  // a slip episode starts: its work from the next evaluation on
            L.slipValid[k] = InteractionStore::kSlipEpisode;
            L.slipW[k] = 0.0;
            ++episodes;
        } else if (episode) {  // re-locked or departed: the episode ends with the work it did
            s.addEvent(k, EventKind::SlipEnd, st, to, L.slipW[k]);
            L.slipValid[k] = 0;
            L.slipW[k] = 0.0;
        }
    }
    s.slot(s.published, "friction.slips", pub_[0]) = double(slips);
    s.slot(s.published, "friction.locks", pub_[1]) = double(locks);
    s.slot(s.published, "friction.departs", pub_[2]) = double(departs);
    s.slot(s.published, "friction.touches", pub_[3]) = double(touches);
    s.slot(s.published, "friction.reanchors", pub_[4]) = double(reanchors);
    s.slot(s.published, "friction.episodes", pub_[5]) = double(episodes);
    s.slot(s.published, "friction.episode_work", pub_[6]) = openWork;
    if (changed) s.markLinksChanged();
}

// The counts so far (published), so that a restarted run goes on counting.
void FrictionStates::saveState(Scene&, CheckpointWriter& w, const std::string& pre) {
    w.integer(pre + "slips", slips);
    w.integer(pre + "locks", locks);
    w.integer(pre + "departs", departs);
    w.integer(pre + "touches", touches);
    w.integer(pre + "reanchors", reanchors);
}

void FrictionStates::loadState(Scene&, const Checkpoint& c, const std::string& pre) {
    slips = long(c.integer(pre + "slips"));
    locks = long(c.integer(pre + "locks"));
    departs = long(c.integer(pre + "departs"));
    touches = long(c.integer(pre + "touches"));
    reanchors = long(c.integer(pre + "reanchors"));
}

MESOLITH_REGISTER_ENGINE(FrictionStates);

}  // namespace mesolith
