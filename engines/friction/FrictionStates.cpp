#include "FrictionStates.hpp"

#include <algorithm>
#include <cmath>

#include "CoulombFriction.hpp"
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
             "'friction.episode_work' (the friction work of those open episodes so far), 'friction.episodes_ended' and "
             "'friction.ended_slip' (the slip episodes ended so far and the sum of their slip distances, column slip_d), "
             "'friction.lock_energy' (the spring energy of anchors at the sliding force so far). "
             "A change triggers the force re-evaluation of the step. "
             "Options (their defaults are the paper's rules): relock_steps = n > 1 and/or relock_vt > 0 replace "
             "(c) by a re-lock after n consecutive quiet checks, a check being quiet when Vt vanished as in (c) "
             "or |Vt| <= relock_vt; a check that is not quiet starts the count again (per link, column quiet), "
             "so a sliding contact keeps sliding through a single reversal of Vt. "
             "anchor_on_lock = 'sliding_force': on (c) the static spring is anchored at the sliding force instead of "
             "zero (Cundall-Strack: us0 = mu N dir / Kt, with mu that of friction.Coulomb's law at the episode's slip "
             "(its d_c) and dir the sign of Vt at the check before the first quiet one, the direction the contact "
             "slid in; so Fs = mu N dir right after locking and a re-locked contact keeps its shear stress); the "
             "spring then holds 0.5 Fs^2 / Kt at the lock, booked as friction work not dissipated: dissipated['friction'] decreases by it, and where "
             "the lock ends a slip episode the episode's work (slip_w, the ledger's slip_work) by as much of it "
             "as that work holds (an episode's work stays >= 0), so the energy books close. "
             "(h) still anchors at zero (a touch has no sliding force). "
             "relock = 'cone' (the static-cone re-lock) replaces the quiet test of a sliding contact: a check is "
             "quiet when the tangential force needed to make the contact stick this step lies inside the static "
             "cone, |F0 + Kt Vt dt| <= mu_s N, with F0 the force the static spring would be anchored with "
             "(anchor_on_lock: 0 for 'zero', mu N dir for 'sliding_force', mu and dir as there) and Kt Vt dt the "
             "force the spring would add while the contact point moves on at its present Vt for one step dt: "
             "the elastic predictor of Cundall-Strack, the force a stuck contact would have to carry at the end "
             "of the step. Outside the cone the spring could not hold the contact (it would slip again at once); "
             "inside it the contact sticks (after relock_steps such checks in a row). With 'sliding_force' and Vt "
             "in the direction of the slide: |Vt| <= (mu_s - mu) N / (Kt dt); with 'zero': |Vt| <= mu_s N / "
             "(Kt dt); a reversal of Vt is inside the cone unless Kt |Vt| dt > (mu_s + mu) N. The vanishing of "
             "Vt of (c) is not needed (relock_vt must be 0). "
             "rupture = 'fault' (not the paper's rule; a fault as one frictional unit, the whole-fault rupture "
             "of doc/seismicity.md): the links already broken at the first step form faults, the connected sets "
             "of them (two are connected when they share a body); when a contact of a fault slips by (d), every "
             "other locked and touching contact of that fault slips in the same check, each releasing its static "
             "spring's energy as its own slip onset. Links broken later belong to no fault. With fault_links and "
             "fault_of given (stable link ids and the fault of each), those are the faults instead, so that "
             "crossing faults stay apart. 'contact' (default): each contact by its own rule (d).");
    d.param("relock_steps", &FrictionStates::relock_steps, 1L, "",
            "consecutive quiet checks (Vt vanished, or |Vt| <= relock_vt) after which a sliding contact "
            "re-locks (1: rule (c), at the first vanishing of Vt)")
        .range(1.0, 1e9);
    d.param("relock_vt", &FrictionStates::relock_vt, 0.0, "length/time",
            "|Vt| at or below which a check of a sliding contact counts as quiet for relock_steps "
            "(besides the vanishing of (c); 0: only that)")
        .range(0.0, 1e300);
    d.param("anchor_on_lock", &FrictionStates::anchor_on_lock, std::string("zero"), "",
            "where rule (c) anchors the static spring: 'zero' (zero force at the stick point, the paper) or "
            "'sliding_force' (at the sliding force mu N in the direction of the slide, us0 = mu N dir / Kt)")
        .oneOf({"zero", "sliding_force"});
    d.param("relock", &FrictionStates::relock, std::string("vt"), "",
            "what makes a check of a sliding contact quiet (counted by relock_steps): 'vt' (Vt vanished, or |Vt| "
            "<= relock_vt: rule (c)) or 'cone' (the force needed to stick this step, F0 + Kt Vt dt, inside the "
            "static cone mu_s N; F0 the anchor force of anchor_on_lock)")
        .oneOf({"vt", "cone"});
    d.param("rupture", &FrictionStates::rupture, std::string("contact"), "",
            "'contact' (rule (d) per contact, the paper) or 'fault' (a slip onset on a fault of links broken "
            "at the start makes all its locked contacts slip)")
        .oneOf({"contact", "fault"});
    d.param("fault_links", &FrictionStates::fault_links, IdList{}, "",
            "rupture = 'fault': the stable link ids of the faults' links (empty: the connected sets of the links "
            "broken at the first step)");
    d.param("fault_of", &FrictionStates::fault_of, IdList{}, "",
            "rupture = 'fault': the fault (an index >= 0) of each link of fault_links");
    d.param("vt_tol", &FrictionStates::vt_tol, 1e-9, "length/time",
            "|Vt| at or below which the tangential velocity counts as vanished")
        .nonNegative();
    d.param("log_all", &FrictionStates::log_all, false, "",
            "log every transition in scene.events() (default: slip onsets only; breaks come from fracture)");
}

void FrictionStates::prepare(Scene& s) {
    // (anchor_on_lock and relock take only their declared values: oneOf. prepare() runs again
    // after any parameter is set, before the next step.)
    anchorSliding_ = anchor_on_lock == "sliding_force";
    if (relock == "cone" && relock_vt != 0.0)
        throw ParameterError(std::string(kName) + ".relock_vt = " + std::to_string(relock_vt) +
                             " is out of range with relock = 'cone': allowed 0 (the cone replaces the quiet test)");
    cone_ = relock == "cone";
    faultRupture_ = rupture == "fault";
    if (fault_links.size() != fault_of.size())
        throw ParameterError(std::string(kName) + ".fault_of has " + std::to_string(fault_of.size()) +
                             " entries, fault_links " + std::to_string(fault_links.size()) + ": allowed one per link");
    for (const long g : fault_of)
        if (g < 0) throw ParameterError(std::string(kName) + ".fault_of = " + std::to_string(g) + " is out of range: allowed >= 0");
    if (!fault_links.empty()) {  // the faults given (set again whenever a parameter is set)
        groupOf_.clear();
        for (std::size_t n = 0; n < fault_links.size(); ++n) groupOf_[fault_links[n]] = int32_t(fault_of[n]);
        groupsBuilt_ = true;
    } else if (faultRupture_ && !groupsBuilt_) {
        buildGroups(s);
    }
}

void FrictionStates::buildGroups(Scene& s) {
    const InteractionStore& L = s.interactions;
    std::vector<int32_t> parent(s.bodies.size());  // union-find over bodies
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = int32_t(i);
    auto find = [&](int32_t a) {
        while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
        return a;
    };
    std::vector<std::size_t> broken;
    for (std::size_t k = 0; k < L.size(); ++k)
        if (L.state[k] != uint8_t(LinkState::Intact)) {
            broken.push_back(k);
            const int32_t a = find(L.i[k]), c = find(L.j[k]);
            if (a != c) parent[std::size_t(std::max(a, c))] = std::min(a, c);
        }
    std::unordered_map<int32_t, int32_t> label;  // root body -> group, numbered in link order
    groupOf_.clear();
    for (std::size_t k : broken) {
        const int32_t r = find(L.i[k]);
        const auto it = label.emplace(r, int32_t(label.size())).first;
        groupOf_[L.idOf(k)] = it->second;
    }
    groupsBuilt_ = true;
}

void FrictionStates::action(Scene& s) {
    const double dt = s.dt();
    // The slip-weakening distance of friction.Coulomb (the sliding force of anchor_on_lock).
    double dc = 0.0;
    if (anchorSliding_)
        for (const auto& e : s.engines)
            if (const auto* c = dynamic_cast<const CoulombFriction*>(e.get())) dc = c->d_c;
    s.returnParkedLinks();  // parked departed bonds about to touch come back (Scene::compactLinks)
    InteractionStore& L = s.interactions;
    const BodyStore& b = s.bodies;
    bool changed = false;
    long episodes = 0;
    double openWork = 0.0;
    std::vector<int32_t> ruptured;  // rupture = 'fault': the groups with a slip onset in this check
    // A transition of link k from state st to `to` (event ev, the spring energy it frees): counts,
    // the energy books, the event log and the slip episode.
    auto commit = [&](std::size_t k, uint8_t st, uint8_t to, EventKind ev, double energy, bool episode) {
        L.state[k] = to;
        L.quiet[k] = 0;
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
            L.slipD[k] = 0.0;
            ++episodes;
        } else if (episode) {  // re-locked or departed: the episode ends with the work it did
            s.addEvent(k, EventKind::SlipEnd, st, to, L.slipW[k]);
            ++episodesEnded;
            endedSlip += L.slipD[k];
            L.slipValid[k] = 0;
            L.slipW[k] = 0.0;
            L.slipD[k] = 0.0;
        }
    };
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
                // (c): lock at the first vanishing of Vt (relock_steps = 1, relock_vt = 0), or after
                // relock_steps consecutive quiet checks.
                // quiet: the count of consecutive quiet checks, its sign the direction the contact
                // slid in before the first of them (the sign of Vt at the check before).
                // The sliding friction of friction.Coulomb's law at the episode's slip (d_c).
                auto slidingMu = [&]() {
                    const Material& m = L.mat(k);
                    double mu = m.mu_d;
                    if (dc > 0.0 && episode)
                        mu = L.slipD[k] >= dc ? mu : m.mu_s - (m.mu_s - mu) * (L.slipD[k] / dc);
                    return mu;
                };
                const int32_t slid = L.quiet[k] != 0 ? (L.quiet[k] > 0 ? 1 : -1)
                                     : (vPrev != 0.0 ? (vPrev > 0.0 ? 1 : -1) : (Vt < 0.0 ? -1 : 1));
                bool quietNow;
                if (cone_) {
                    // relock = 'cone': the force the contact needs to stick this step, the anchor
                    // force plus the spring's answer to one step of the present motion, inside
                    // the static cone.
                    const double F0 = anchorSliding_ ? slidingMu() * N * double(slid) : 0.0;
                    quietNow = std::fabs(F0 + Kt * Vt * dt) <= L.mat(k).mu_s * N;
                } else {
                    quietNow = vanished || std::fabs(Vt) <= relock_vt;
                }
                int32_t q = 0;
                if (quietNow) q = L.quiet[k] + slid;
                L.quiet[k] = q;
                if (std::abs(long(q)) >= relock_steps) {
                    to = uint8_t(LinkState::Locked);
                    ev = EventKind::Lock;
                    // The static spring starts from zero at the stick point, or (sliding_force)
                    // from the sliding force of friction.Coulomb's law now (the same positions as
                    // its last evaluation; the slip D of the episode), mu N in the direction the
                    // contact slid in: us0 = mu N dir / Kt.
                    double us = 0.0;
                    if (anchorSliding_ && Kt > 0.0) us = slidingMu() * N * double(q > 0 ? 1 : -1) / Kt;
                    L.anchor(b, k, us);
                    if (us != 0.0) {
                        // The energy the spring starts with is friction work not dissipated.
                        const double e0 = 0.5 * Kt * us * us;
                        s.slot(s.energy.dissipated, "friction", dissipated_) -= e0;
                        if (episode) {
                            const double take = std::min(e0, std::max(L.slipW[k], 0.0));
                            L.slipW[k] -= take;
                            s.energy.slipWork -= take;
                        }
                        lockEnergy += e0;
                    }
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
        commit(k, st, to, ev, energy, episode);
        if (faultRupture_ && ev == EventKind::SlipOnset)
            if (const auto it = groupOf_.find(L.idOf(k)); it != groupOf_.end()) ruptured.push_back(it->second);
    }
    // rupture = 'fault': the faults with an onset slip as a whole, every other locked and touching
    // contact of theirs now (no further cascade is needed: all of the fault slips).
    if (!ruptured.empty()) {
        std::sort(ruptured.begin(), ruptured.end());
        ruptured.erase(std::unique(ruptured.begin(), ruptured.end()), ruptured.end());
        for (const int32_t kk : s.nonIntactLinks()) {
            const std::size_t k = std::size_t(kk);
            if (L.state[k] != uint8_t(LinkState::Locked)) continue;
            const auto it = groupOf_.find(L.idOf(k));
            if (it == groupOf_.end() || !std::binary_search(ruptured.begin(), ruptured.end(), it->second)) continue;
            const LinkFrame f = linkFrame(b, L, k);
            if (!(f.r < L.L0[k])) continue;
            const double ds = L.us0[k] + L.armI(k) * f.psiI + L.armJ(k) * f.psiJ;
            commit(k, uint8_t(LinkState::Locked), uint8_t(LinkState::Sliding), EventKind::SlipOnset,
                   0.5 * L.mat(k).Kt * ds * ds, false);
        }
    }
    s.slot(s.published, "friction.slips", pub_[0]) = double(slips);
    s.slot(s.published, "friction.locks", pub_[1]) = double(locks);
    s.slot(s.published, "friction.departs", pub_[2]) = double(departs);
    s.slot(s.published, "friction.touches", pub_[3]) = double(touches);
    s.slot(s.published, "friction.reanchors", pub_[4]) = double(reanchors);
    s.slot(s.published, "friction.episodes", pub_[5]) = double(episodes);
    s.slot(s.published, "friction.episode_work", pub_[6]) = openWork;
    s.slot(s.published, "friction.episodes_ended", pub_[7]) = double(episodesEnded);
    s.slot(s.published, "friction.ended_slip", pub_[8]) = endedSlip;
    s.slot(s.published, "friction.lock_energy", pub_[9]) = lockEnergy;
    if (changed) s.markLinksChanged();
}

// The counts so far (published), so that a restarted run goes on counting.
void FrictionStates::saveState(Scene&, CheckpointWriter& w, const std::string& pre) {
    w.integer(pre + "slips", slips);
    w.integer(pre + "locks", locks);
    w.integer(pre + "departs", departs);
    w.integer(pre + "touches", touches);
    w.integer(pre + "reanchors", reanchors);
    w.integer(pre + "episodes_ended", episodesEnded);
    w.real(pre + "ended_slip", endedSlip);
    w.real(pre + "lock_energy", lockEnergy);
    if (groupsBuilt_) {  // the faults of rupture = 'fault', by stable link id (sorted)
        std::vector<int64_t> ids, groups;
        for (const auto& [id, g] : groupOf_) ids.push_back(id);
        std::sort(ids.begin(), ids.end());
        for (const int64_t id : ids) groups.push_back(groupOf_.at(id));
        w.integer(pre + "groups_built", 1);
        w.copy(pre + "group_link", ids);
        w.copy(pre + "group_of", groups);
    }
}

void FrictionStates::loadState(Scene&, const Checkpoint& c, const std::string& pre) {
    slips = long(c.integer(pre + "slips"));
    locks = long(c.integer(pre + "locks"));
    departs = long(c.integer(pre + "departs"));
    touches = long(c.integer(pre + "touches"));
    reanchors = long(c.integer(pre + "reanchors"));
    // Files before the slip-weakening options have none of these.
    episodesEnded = c.has(pre + "episodes_ended") ? long(c.integer(pre + "episodes_ended")) : 0;
    endedSlip = c.has(pre + "ended_slip") ? c.real(pre + "ended_slip") : 0.0;
    lockEnergy = c.has(pre + "lock_energy") ? c.real(pre + "lock_energy") : 0.0;
    groupOf_.clear();
    groupsBuilt_ = c.has(pre + "groups_built") && c.integer(pre + "groups_built") != 0;
    if (groupsBuilt_) {
        const auto ids = c.get<int64_t>(pre + "group_link");
        const auto groups = c.get<int64_t>(pre + "group_of", ids.size());
        for (std::size_t n = 0; n < ids.size(); ++n) groupOf_[ids[n]] = int32_t(groups[n]);
    }
}

MESOLITH_REGISTER_ENGINE(FrictionStates);

}  // namespace mesolith
