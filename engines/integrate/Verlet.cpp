#include "Verlet.hpp"

#include <cmath>
#include <sstream>

#include "core/Errors.hpp"
#include "core/Reduce.hpp"
#include "core/Scene.hpp"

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
             "becomes NaN or infinite.");
}

void Verlet::action(Scene& s) {
    BodyStore& b = s.bodies;
    const long n = long(b.size());
    const double dt = s.dt(), h = 0.5 * dt;
    double* pos = b.pos.data();
    double* vel = b.vel.data();
    const double* f = b.force.data();
    double* th = b.theta.data();
    double* om = b.omega.data();
    const double* tq = b.torque.data();
    const double* m = b.mass.data();
    const double* I = b.inertia.data();
    const uint32_t* fl = b.flags.data();

    // Work of the supports at blocked dofs: -F . dx, half with the force at t, half at t+dt.
    auto supportWork = [&]() {
        double w = 0.0;
        for (long i = 0; i < n; ++i) {
            const uint32_t fi = fl[i];
            if (!fi) continue;
            if (fi & BlockX) w -= f[2 * i] * vel[2 * i] * dt;
            if (fi & BlockY) w -= f[2 * i + 1] * vel[2 * i + 1] * dt;
            if (fi & BlockRotation) w -= tq[i] * om[i] * dt;
        }
        return 0.5 * w;
    };
    double work = supportWork();

    // v += dt/2 a on the free degrees of freedom.
    auto halfKick = [&](long i) {
        const uint32_t fi = fl[i];
        const double im = 1.0 / m[i];
        if (!(fi & BlockX)) vel[2 * i] += h * f[2 * i] * im;
        if (!(fi & BlockY)) vel[2 * i + 1] += h * f[2 * i + 1] * im;
        if (!(fi & BlockRotation)) om[i] += h * tq[i] / I[i];
    };

    // Half kick with a(t+), then drift (eq. 8).
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (long i = 0; i < n; ++i) {
        halfKick(i);
        pos[2 * i] += dt * vel[2 * i];
        pos[2 * i + 1] += dt * vel[2 * i + 1];
        th[i] += dt * om[i];
    }

    Engine* visc = s.viscous();
    s.computeForces(visc == nullptr);  // F(t- + dt), eq. 9

    // Second half kick (eq. 10): explicit, or with the implicit viscous force (eq. 11).
    if (visc) s.timed(*visc, [&] { visc->implicitKick(s, h); });
    long bad = n;
#pragma omp parallel for schedule(static) reduction(min : bad) if (n >= kParallelMin)
    for (long i = 0; i < n; ++i) {
        if (!visc) halfKick(i);
        if (!std::isfinite(vel[2 * i] + vel[2 * i + 1] + om[i] + pos[2 * i] + pos[2 * i + 1]) && i < bad) bad = i;
    }
    if (bad < n) {
        std::ostringstream os;
        os << "integrate.Verlet: at step " << s.step << " (t = " << s.time << ") body " << bad
           << " has a non-finite velocity or position (v = (" << vel[2 * bad] << ", " << vel[2 * bad + 1]
           << "), omega = " << om[bad] << "); the time step dt = " << s.dt()
           << " is probably above the stability limit: reduce dt (try dt/2), or check the stiffnesses and masses";
        throw InstabilityError(os.str());
    }
    work += supportWork();
    s.energy.work["supports"] += work;
}

MESOLITH_REGISTER_ENGINE(Verlet);

}  // namespace mesolith
