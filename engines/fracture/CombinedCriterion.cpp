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

namespace {

// A cheap test that a link certainly does not break: with a = 1/Fr0, b = 1/Fs0, m = 1/M0
// (rounded), c' = Fr a + (|Fs| b + |M| m) and S' = |Fr a| + (|Fs| b + |M| m), every one of the
// three quotients of criterion() is within 2 ulp of its product, and each of the two sums adds
// an ulp of S, so |c - c'| <= 8 u S' (u = 2^-53) up to underflow (< 1e-300), where c is the
// criterion exactly as criterion() computes it. So c' + kSlack (S' + 1) < 1 implies c < 1,
// far from the boundary (kSlack = 1e-12 is 1000 times that bound). Overflow or NaN anywhere
// makes c' or S' infinite or NaN and the test false: such links get the exact check. The
// test is a filter only: whether a link breaks is decided by criterion() itself, so the
// decisions (and the bits) are those of the exact check of every link.
constexpr double kSlack = 1e-12;

using Recip = StrengthRecip;

inline Recip recip(const Material& mt) { return {1.0 / mt.Fr0, 1.0 / mt.Fs0, 1.0 / mt.M0}; }

// Flags the blocks of kBlock links of [0, n) in which some link may meet the criterion
// (states not looked at: a broken link only makes its block take the exact check). One
// material: the reciprocals are constants and the loop has no gathers; several: gathered per
// link. Compiled for AVX-512, AVX2 and the baseline (chosen at load time, target_clones): the
// filter's own rounding never reaches a decision (see kSlack), so every variant gives the same
// bits. (The AVX-512 clone was left out on the Xeon of 2026-12-12, whose lower AVX-512 clock
// made bond.Linear 7 % slower; on the AMD Zen 5 of 2026-12-18 it halves the engine's time,
// 2.4 -> 1.1 us per step at L(25,51), and bond.Linear does not change: doc/performance.md.)
constexpr std::size_t kBlock = 256;

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__) && !defined(MESOLITH_NO_CLONES)
#define MESOLITH_FILTER_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define MESOLITH_FILTER_CLONES
#endif

MESOLITH_FILTER_CLONES
void flagBlocks(const double* F, std::size_t n, const Recip r, uint8_t* flag) {
    for (std::size_t k0 = 0, blk = 0; k0 < n; k0 += kBlock, ++blk) {
        const std::size_t k1 = std::min(n, k0 + kBlock);
        int64_t hit = 0;
        for (std::size_t k = k0; k < k1; ++k) {
            const double x = F[3 * k] * r.a;
            const double t = std::fabs(F[3 * k + 1]) * r.b + std::fabs(F[3 * k + 2]) * r.m;
            hit |= int64_t(!((x + t) + kSlack * ((std::fabs(x) + t) + 1.0) < 1.0));
        }
        flag[blk] = hit != 0;
    }
}

MESOLITH_FILTER_CLONES
void flagBlocks(const double* F, const int32_t* mat, const Recip* rec, std::size_t n, uint8_t* flag) {
    for (std::size_t k0 = 0, blk = 0; k0 < n; k0 += kBlock, ++blk) {
        const std::size_t k1 = std::min(n, k0 + kBlock);
        int64_t hit = 0;
        for (std::size_t k = k0; k < k1; ++k) {
            const Recip& r = rec[mat[k]];
            const double x = F[3 * k] * r.a;
            const double t = std::fabs(F[3 * k + 1]) * r.b + std::fabs(F[3 * k + 2]) * r.m;
            hit |= int64_t(!((x + t) + kSlack * ((std::fabs(x) + t) + 1.0) < 1.0));
        }
        flag[blk] = hit != 0;
    }
}

}  // namespace

void CombinedCriterion::action(Scene& s) {
    s.refreshLinkForces();  // a no-op in a step: the bond engines wrote them (readsLinkOutputs)
    const InteractionStore& L = s.interactions;
    const std::size_t n = L.size();
    bool changed = false;
    // Serial scan: breaks are rare, and the order of events must not depend on threads. First a
    // branch-free pass over every link with the filter flagBlocks (which only rules out links
    // that certainly do not break), then each block it did not rule out, link by link, with the
    // exact criterion, in increasing order (breaking a link changes no other link's forces, so
    // each decision is that of a check of every link in order).
    const double* F = L.force.data();
    const int32_t* mat = L.material.data();
    const std::size_t nm = L.materials.size();
    // The reciprocals are computed again only when the material table changed
    // (InteractionStore::materialsVersion, or a new epoch), not at every step: a sample with
    // heterogeneous strengths has one entry per link, three divisions per link and step.
    if (recipEpoch_ != s.epoch() || recipVersion_ != L.materialsVersion || recip_.size() != nm) {
        recip_.resize(nm);
        for (std::size_t q = 0; q < nm; ++q) recip_[q] = recip(L.materials[q]);
        recipEpoch_ = s.epoch();
        recipVersion_ = L.materialsVersion;
    }
    const Recip* rec = recip_.data();
    const std::size_t nBlocks = (n + kBlock - 1) / kBlock;
    flags_.resize(nBlocks);
    if (nm == 1) flagBlocks(F, n, rec[0], flags_.data());
    else if (nm > 1) flagBlocks(F, mat, rec, n, flags_.data());
    for (std::size_t blk = 0; blk < nBlocks; ++blk)
        if (flags_[blk]) changed |= breakBlock(s, blk * kBlock, std::min(n, (blk + 1) * kBlock));
    s.slot(s.published, "fracture.broken_tension", pubTension_) = double(broken_tension);
    s.slot(s.published, "fracture.broken_shear", pubShear_) = double(broken_shear);
    if (changed) {
        s.linksLeftIntact();
        s.markLinksChanged();
    }
}

bool CombinedCriterion::breakBlock(Scene& s, std::size_t k0, std::size_t k1) {
    InteractionStore& L = s.interactions;
    const BodyStore& b = s.bodies;
    bool changed = false;
    for (std::size_t k = k0; k < k1; ++k) {
        if (L.state[k] != uint8_t(LinkState::Intact)) continue;
        const double Fr = L.force[3 * k], Fs = L.force[3 * k + 1], M = L.force[3 * k + 2];
        if (criterion(Fr, Fs, M, L.mat(k).Fr0, L.mat(k).Fs0, L.mat(k).M0) < 1.0) continue;
        // The bond's (dr, ds, dtheta) of this evaluation (the bond engines write the geom only
        // where it is read: this link's alone).
        double g[3];
        s.linkGeometry(k, g);
        const double dr = g[0], ds = g[1], dth = g[2];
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
