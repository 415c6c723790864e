#include "CoulombFriction.hpp"

#include <cmath>
#include <vector>

#include "core/LinkGeometry.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void CoulombFriction::declare(Declaration<CoulombFriction>& d) {
    d.summary("contact forces of broken links: compression only, static (C) and sliding (B) friction (Table 1)")
        .role(Role::Force)
        .readsLinkOutputs()
        .doc("Forces of the links in contact after breaking (and of collider contacts), Table 1 of Wang et al. "
             "(2000): in states B (sliding) and C (locked) the radial force Fr = Kr (r - L0) acts only while "
             "r < L0 (compression); no moment is transmitted. C: static friction from a finite tangential "
             "spring (the DEM shear spring of Figs. 2-3), Fs = Kt ds (Kt per link: the bond's Ks by default, Kr where Ks = 0) with ds = us0 + a_i psi_i + a_j psi_j "
             "measured from the anchor set when the link locked (so it turns with the contact, and a rigid "
             "rotation of the pair gives no force); the state engine friction.States releases it (C -> B) when "
             "|Fs| reaches mu_s |Fr|. B: sliding friction of magnitude mu_d |Fr| against the relative "
             "tangential velocity of the contact point, Vt. The work of the sliding force is booked as dissipated['friction'] by the trapezoidal rule between force evaluations; the part done in slip episodes (from a slip onset, C -> B, until the contact re-locks or departs; friction.States) is also booked per link (the episode's work, which record.Catalog adds to the slip micro-event) and in the ledger's slip_work, a part of dissipated['friction'] (not added again in the balance). The shear force acts on the bodies as in "
             "bond.Linear (f_j = -Fr n - Fs (a_i + a_j)/r t, moments a_i Fs and a_j Fs). Departed links (D) "
             "carry nothing. Strain energies go to the ledger as strain['contact'] (radial compression) and "
             "strain['friction_spring']. "
             "Slip weakening (d_c > 0): in a slip episode the sliding friction coefficient falls linearly "
             "from mu_s to mu_d over the slip distance d_c, mu = mu_s - (mu_s - mu_d) min(D / d_c, 1), with D "
             "the slip of the episode so far (the sum of |increments| of the shear coordinate a_i psi_i + "
             "a_j psi_j between force evaluations, including the present one; per link, column slip_d, "
             "reset at every slip onset); sliding outside an episode (after a touch or a break) uses mu_d. "
             "d_c = 0 (the default): the instant switch of the paper, mu_d from the onset.");
    d.param("d_c", &CoulombFriction::d_c, 0.0, "length",
            "slip-weakening distance: mu goes from mu_s to mu_d linearly over this slip of an episode "
            "(0: instant switch to mu_d at the slip onset, the paper's rule)")
        .range(0.0, 1e300);
}

void CoulombFriction::action(Scene& s) {
    BodyStore& b = s.bodies;
    InteractionStore& L = s.interactions;
    const std::size_t n = L.size();
    double eContact = 0.0, eSpring = 0.0, work = 0.0, episodeWork = 0.0;
    L.ensureOutputs();  // it writes the force and geom of the links it handles
    // Serial: only the links that are not intact are visited, in increasing index order (the
    // order of the sums). An intact link only gets slipValid = 0 (when there is a history):
    // no engine gives an intact link another value, so once per epoch (Scene::epoch: after
    // anything may have changed the columns) every link is swept as before, and otherwise only
    // the list of the others (Scene::nonIntactLinks) is.
    if (sweptEpoch_ != s.epoch()) {
        if (L.hasHistory())
            for (std::size_t k = 0; k < n; ++k)
                if (L.state[k] == uint8_t(LinkState::Intact)) L.slipValid[k] = 0;
        sweptEpoch_ = s.epoch();
    }
    for (const int32_t kk : s.nonIntactLinks()) {
        const std::size_t k = std::size_t(kk);
        const uint8_t st = L.state[k];
        // Without friction history (every link intact so far) slipValid is 0 everywhere.
        if (st != uint8_t(LinkState::Sliding) && L.hasHistory()) {
            L.slipValid[k] = 0;
            L.slipW[k] = 0.0;
            L.slipD[k] = 0.0;
        }
        if (st != uint8_t(LinkState::Sliding) && st != uint8_t(LinkState::Locked)) {
            if (st == uint8_t(LinkState::Departing)) L.force[3 * k] = L.force[3 * k + 1] = L.force[3 * k + 2] = 0.0;
            continue;
        }
        L.ensureHistory();  // B or C: a link that is not intact
        const LinkFrame f = linkFrame(b, L, k);
        const double dr = f.r - L.L0[k];
        double Fr = 0.0, Fs = 0.0, ds = 0.0;
        // Sliding: the shear coordinate now, and the slip of the episode including this evaluation.
        const bool sliding = st == uint8_t(LinkState::Sliding);
        const double sNow = sliding ? L.armI(k) * f.psiI + L.armJ(k) * f.psiJ : 0.0;
        const bool inEpisode = sliding && (L.slipValid[k] & InteractionStore::kSlipEpisode);
        double slipD = 0.0;
        if (inEpisode) {
            slipD = L.slipD[k];
            if (L.slipValid[k] & InteractionStore::kSlipPoint) slipD += std::fabs(sNow - L.slipS[k]);
        }
        if (dr < 0.0) {
            Fr = L.mat(k).Kr * dr;  // negative: compression
            const double N = -Fr;
            if (st == uint8_t(LinkState::Locked)) {
                const double Kt = L.mat(k).Kt;
                ds = L.us0[k] + L.armI(k) * f.psiI + L.armJ(k) * f.psiJ;
                Fs = Kt * ds;
                eSpring += 0.5 * Kt * ds * ds;
            } else {
                const double Vt = tangentialVelocity(b, L, k, f);
                double mu = L.mat(k).mu_d;
                if (d_c > 0.0 && inEpisode) {
                    const double mus = L.mat(k).mu_s;
                    mu = slipD >= d_c ? mu : mus - (mus - mu) * (slipD / d_c);
                }
                Fs = mu * N * double((Vt > 0) - (Vt < 0));
            }
        }
        if (sliding) {
            // Friction work, trapezoidal between evaluations: Fs is conjugate to the shear
            // coordinate s = a_i psi_i + a_j psi_j (a re-evaluation at the same positions adds 0).
            if (inEpisode) L.slipD[k] = slipD;
            if (L.slipValid[k] & InteractionStore::kSlipPoint) {
                const double w = 0.5 * (L.slipF[k] + Fs) * (sNow - L.slipS[k]);
                work += w;
                // In a slip episode (friction.States): the episode's work so far, and the
                // ledger's seismic part of the friction work (the same terms, in link order).
                if (L.slipValid[k] & InteractionStore::kSlipEpisode) {
                    L.slipW[k] += w;
                    episodeWork += w;
                }
            }
            L.slipS[k] = sNow;
            L.slipF[k] = Fs;
            L.slipValid[k] |= InteractionStore::kSlipPoint;
        }
        if (dr < 0.0) {
            eContact += 0.5 * L.mat(k).Kr * dr * dr;
        }
        L.force[3 * k] = Fr;
        L.force[3 * k + 1] = Fs;
        L.force[3 * k + 2] = 0.0;
        L.geom[3 * k] = dr;
        L.geom[3 * k + 1] = ds;
        L.geom[3 * k + 2] = 0.0;
        if (Fr == 0.0 && Fs == 0.0) continue;
        double fjx, fjy;
        linkForceOnJ(Fr, Fs, L.armI(k) + L.armJ(k), 1.0 / f.r, f.nx, f.ny, fjx, fjy);
        const long i = L.i[k], j = L.j[k];
        b.force[2 * j] += fjx;
        b.force[2 * j + 1] += fjy;
        b.force[2 * i] -= fjx;
        b.force[2 * i + 1] -= fjy;
        b.torque[i] += Fs * L.armI(k);
        b.torque[j] += Fs * L.armJ(k);
    }
    // The ledger entries, looked up by name once per epoch (Scene::slot).
    s.slot(s.energy.dissipated, "friction", work_) += work;
    s.energy.slipWork += episodeWork;
    s.slot(s.energy.strain, "contact", contact_) += eContact;
    s.slot(s.energy.strain, "friction_spring", spring_) += eSpring;
}

MESOLITH_REGISTER_ENGINE(CoulombFriction);

}  // namespace mesolith
