#include "Verlet.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/Checkpoint.hpp"
#include "core/Errors.hpp"
#include "core/Reduce.hpp"
#include "core/Scene.hpp"
#include "core/Simd.hpp"
#include "engines/integrate/VerletSimd.hpp"

namespace mesolith {

void Verlet::declare(Declaration<Verlet>& d) {
    d.summary("velocity-Verlet integration of x, y and spin (eqs. 8-10)")
        .role(Role::Integrator)
        .doc("Velocity-Verlet integrator for x, y and the spin theta of every body (Wang et al. 2000, "
             "eqs. 8-10):\n"
             "x(t+dt) = x + dt v + dt^2/2 a(t+),  a(t-+dt) = F(t-+dt)/m,  v(t+dt) = v + dt/2 [a(t+) + a(t-+dt)],\n"
             "and the same for theta with the moment M and the rotational inertia I. Written as half kick, "
             "drift, force evaluation (all force engines of the list), half kick. A blocked degree of "
             "freedom keeps its velocity (a fixed body, or a prescribed velocity) and still moves with "
             "it; the work the supports do on blocked degrees of freedom (minus the force the engines "
             "apply there, times the displacement, trapezoidal rule) goes to the energy ledger as "
             "work['supports']. Raises InstabilityError naming the step and body when a velocity "
             "becomes NaN or infinite, and, every energy_check_every steps, when the energy books "
             "(balance = kinetic + strain + dissipated + released - boundary work) have grown by more than "
             "energy_growth times the energy the scene had or was given (its initial total energy, the "
             "boundary work, the dissipated and released energy): energy appearing without work, the mark "
             "of a time step above the stability limit (ml.critical_dt). The check is skipped while the list "
             "holds a force engine written in Python, whose work the ledger does not know.");
    d.param("energy_check_every", &Verlet::energy_check_every, 100L, "steps",
            "interval of the energy blow-up check (0 = off; NaN is always caught)")
        .range(0, 1e15);
    d.param("energy_growth", &Verlet::energy_growth, 1.0, "1",
            "growth of the energy balance, relative to the energy put in, reported as a blow-up")
        .positive();
}

void Verlet::refreshBodyCaches(const Scene& s) {
    const BodyStore& b = s.bodies;
    if (inverseEpoch_ == s.epoch() && inverseSize_ == b.size()) return;
    const std::size_t n = b.size();
    // Every body with the same mass and inertia (bit for bit; a lattice of one radius): one
    // 1/m and one 1/I, no columns (16 B per body less to stream in each half kick).
    bool same = n > 0;
    for (std::size_t i = 1; i < n && same; ++i)
        same = std::memcmp(&b.mass[i], &b.mass[0], sizeof(double)) == 0 &&
               std::memcmp(&b.inertia[i], &b.inertia[0], sizeof(double)) == 0;
    if (same) {
        invMass_.clear(), invInertia_.clear();
        invMass_.shrink_to_fit(), invInertia_.shrink_to_fit();
        invMass0_ = 1.0 / b.mass[0];
        invInertia0_ = 1.0 / b.inertia[0];
    } else {
        invMass_.resize(n);
        invInertia_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            invMass_[i] = 1.0 / b.mass[i];
            invInertia_[i] = 1.0 / b.inertia[i];
        }
    }
    // The bodies with a blocked dof, in increasing order (the supports' work visits only them).
    supported_.clear();
    for (std::size_t i = 0; i < n; ++i)
        if (b.flags[i]) supported_.push_back(int32_t(i));
    inverseSize_ = n;
    inverseEpoch_ = s.epoch();
}

void Verlet::action(Scene& s) {
    refreshBodyCaches(s);
    BodyStore& b = s.bodies;
    const long n = long(b.size());
    const double dt = s.dt(), h = 0.5 * dt;
    double* pos = b.pos.data();
    double* vel = b.vel.data();
    const double* f = b.force.data();
    double* th = b.theta.data();
    double* om = b.omega.data();
    const double* tq = b.torque.data();
    const bool uniform = invMass_.empty();  // one 1/m, one 1/I (refreshBodyCaches)
    const double* im = uniform ? nullptr : invMass_.data();
    const double* iI = uniform ? nullptr : invInertia_.data();
    const double im0 = invMass0_, iI0 = invInertia0_;
    const uint32_t* fl = b.flags.data();

    // Work of the supports at blocked dofs: -F . dx, half with the force at t, half at t+dt, over
    // the bodies with a blocked dof in increasing order (refreshBodyCaches lists them; a scan of
    // every body's flags was serial work of the order of a body column per half step).
    auto supportWork = [&]() {
        double w = 0.0;
        for (const int32_t i : supported_) {
            const uint32_t fi = fl[i];
            if (fi & BlockX) w -= f[2 * i] * vel[2 * i] * dt;
            if (fi & BlockY) w -= f[2 * i + 1] * vel[2 * i + 1] * dt;
            if (fi & BlockRotation) w -= tq[i] * om[i] * dt;
        }
        return 0.5 * w;
    };
    double work = supportWork();

    // v += dt/2 a on the free degrees of freedom. Computed for every dof and kept by a select
    // (not a branch); the same bits as the branchy form. The vector loops (VerletKernel.inl) do
    // the same operations: keep them in step.
    auto halfKick = [&](long i) {
        const uint32_t fi = fl[i];
        const double mi = uniform ? im0 : im[i], Ii = uniform ? iI0 : iI[i];
        const double vx = vel[2 * i] + h * f[2 * i] * mi, vy = vel[2 * i + 1] + h * f[2 * i + 1] * mi;
        const double w = om[i] + h * tq[i] * Ii;
        vel[2 * i] = (fi & BlockX) ? vel[2 * i] : vx;
        vel[2 * i + 1] = (fi & BlockY) ? vel[2 * i + 1] : vy;
        om[i] = (fi & BlockRotation) ? om[i] : w;
    };

    // The vector loops of the active SIMD level (core/Simd.hpp; none at level scalar): the same
    // operations on every body, so the same bits (engines/integrate/VerletKernel.inl).
    verletsimd::KickDriftFn kickDrift = nullptr;
    verletsimd::KickCheckFn kickCheck = nullptr;
    switch (simd::active()) {
        case simd::Level::Avx512:
            kickDrift = verletsimd::kickDriftAvx512, kickCheck = verletsimd::kickCheckAvx512;
            break;
        case simd::Level::Avx2: kickDrift = verletsimd::kickDriftAvx2, kickCheck = verletsimd::kickCheckAvx2; break;
        default: break;
    }
    double* fz = b.force.data();
    double* tz = b.torque.data();
    const verletsimd::Args va{pos, vel, th, om, f, tq, im, iI, fl, fz, tz, dt, h, BlockX, BlockY, BlockRotation, im0, iI0};
    constexpr long kPart = 2048;  // bodies per piece of the vector loops on threads
    const long nPart = (n + kPart - 1) / kPart;
    const bool par = n >= kParallelMin;

    // Half kick with a(t+), then drift (eq. 8). Each body's force and torque are set to +0 once
    // read, which is what computeForces would do first (told below that it is done).
    if (kickDrift && !par) {
        kickDrift(va, 0, n);
    } else if (kickDrift) {
#pragma omp parallel for schedule(static)
        for (long p = 0; p < nPart; ++p) kickDrift(va, p * kPart, std::min(n, (p + 1) * kPart));
    } else {
#pragma omp parallel for schedule(static) if (par)
        for (long i = 0; i < n; ++i) {
            halfKick(i);
            pos[2 * i] += dt * vel[2 * i];
            pos[2 * i + 1] += dt * vel[2 * i + 1];
            th[i] += dt * om[i];
            fz[2 * i] = fz[2 * i + 1] = tz[i] = 0.0;
        }
    }

    Engine* visc = s.viscous();
    s.computeForces(visc == nullptr, /*forcesZeroed=*/true);  // F(t- + dt), eq. 9

    // Second half kick (eq. 10): explicit, or with the implicit viscous force (eq. 11).
    if (visc) s.timed(*visc, [&] { visc->implicitKick(s, h); });
    long bad = n;
    if (kickCheck && !par) {
        bad = kickCheck(va, 0, n, !visc);
    } else if (kickCheck) {
#pragma omp parallel for schedule(static) reduction(min : bad)
        for (long p = 0; p < nPart; ++p) {
            const long i1 = std::min(n, (p + 1) * kPart), b = kickCheck(va, p * kPart, i1, !visc);
            if (b < i1 && b < bad) bad = b;
        }
    } else {
#pragma omp parallel for schedule(static) reduction(min : bad) if (par)
        for (long i = 0; i < n; ++i) {
            if (!visc) halfKick(i);
            if (!std::isfinite(vel[2 * i] + vel[2 * i + 1] + om[i] + pos[2 * i] + pos[2 * i + 1]) && i < bad) bad = i;
        }
    }
    if (bad < n) {
        // Name where it started: a body whose position is already non-finite (its velocity went
        // first), rather than a neighbour that its forces have just reached.
        for (long i = 0; i < n; ++i)
            if (!std::isfinite(pos[2 * i] + pos[2 * i + 1])) {
                bad = i;
                break;
            }
        std::ostringstream os;
        os << "integrate.Verlet: at step " << s.step << " (t = " << s.time << ") body " << bad
           << " has a non-finite velocity or position (v = (" << vel[2 * bad] << ", " << vel[2 * bad + 1]
           << "), omega = " << om[bad] << "); the time step dt = " << s.dt()
           << " is probably above the stability limit: reduce dt (try dt = " << 0.5 * s.dt()
           << "; ml.critical_dt(scene) gives the limit), or check the stiffnesses and masses";
        throw InstabilityError(os.str());
    }
    work += supportWork();
    s.energy.work["supports"] += work;
    if (energy_check_every > 0 && s.step % energy_check_every == 0) checkEnergy(s);
}

void Verlet::checkEnergy(Scene& s) {
    // A force engine written in Python may do work the ledger does not know of: no check then.
    for (auto& e : s.engines)
        if (e->info().role == Role::Force && e->info().name == "python") return;
    const auto e = s.energySummary();
    const double balance = e.at("balance");
    // The energy the scene was given: its initial total and every flow since.
    const double given = std::fabs(e.at("boundary_work")) + std::fabs(e.at("dissipated")) + std::fabs(e.at("released"));
    if (!haveBalance0_) {
        haveBalance0_ = true;
        balance0_ = balance;
        scale0_ = std::fabs(e.at("total"));
        return;
    }
    const double scale = std::max(scale0_, given);
    if (!(balance - balance0_ > energy_growth * scale) || scale == 0.0) return;
    const BodyStore& b = s.bodies;
    std::size_t worst = 0;
    double kmax = -1.0;
    for (std::size_t i = 0; i < b.size(); ++i) {
        const double k = b.mass[i] * (b.vel[2 * i] * b.vel[2 * i] + b.vel[2 * i + 1] * b.vel[2 * i + 1]) +
                         b.inertia[i] * b.omega[i] * b.omega[i];
        if (k > kmax) {
            kmax = k;
            worst = i;
        }
    }
    std::ostringstream os;
    os << "integrate.Verlet: energy blow-up at step " << s.step << " (t = " << s.time << "): the energy books grew by "
       << (balance - balance0_) << " without work, more than " << energy_growth << " x the energy put in (" << scale
       << "); body " << worst << " has the largest kinetic energy (" << 0.5 * kmax << "). The time step dt = " << s.dt()
       << " is probably above the stability limit: reduce dt (try dt = " << 0.5 * s.dt()
       << "; ml.critical_dt(scene) gives the limit)";
    // A run continued from here (after a smaller dt, say) measures growth from this state.
    haveBalance0_ = false;
    throw InstabilityError(os.str());
}

MESOLITH_REGISTER_ENGINE(Verlet);

void Verlet::saveState(Scene&, CheckpointWriter& w, const std::string& pre) {
    w.integer(pre + "have_balance0", haveBalance0_);
    w.real(pre + "balance0", balance0_);
    w.real(pre + "scale0", scale0_);
}

void Verlet::loadState(Scene&, const Checkpoint& c, const std::string& pre) {
    haveBalance0_ = c.integer(pre + "have_balance0") != 0;
    balance0_ = c.real(pre + "balance0");
    scale0_ = c.real(pre + "scale0");
}

}  // namespace mesolith
