#include "CundallDamping.hpp"

#include <cmath>

#include "core/Reduce.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void CundallDamping::declare(Declaration<CundallDamping>& d) {
    d.summary("local non-viscous damping for quasi-static relaxation (numerical)")
        .role(Role::Force)
        .doc("Local non-viscous damping for quasi-static relaxation: every free degree of freedom gets "
             "F -= alpha |F| sign(v) (and the same for the moment with omega), with the velocity at the "
             "half step. It must stand after the other force engines in the list, since it acts on their "
             "sum. Not part of the paper's model; use it to reach static equilibrium (calibration, initial "
             "states). The energy it removes goes to the ledger as dissipated['damping'].");
    d.param("alpha", &CundallDamping::alpha, 0.7, "1", "damping coefficient").range(0.0, 1.0, true, false);
}

static inline double sgn(double x) { return (x > 0) - (x < 0); }

void CundallDamping::action(Scene& s) {
    BodyStore& b = s.bodies;
    const long n = long(b.size());
    const double dt = s.dt();
    double* f = b.force.data();
    double* tq = b.torque.data();
    const double* v = b.vel.data();
    const double* om = b.omega.data();
    const uint32_t* fl = b.flags.data();
    std::vector<double> removed(n, 0.0);
    parallelFor(n, n >= kParallelMin, [&](long i) {
        double w = 0.0;
        if (!(fl[i] & BlockX)) {
            const double df = -alpha * std::fabs(f[2 * i]) * sgn(v[2 * i]);
            f[2 * i] += df;
            w -= df * v[2 * i] * dt;
        }
        if (!(fl[i] & BlockY)) {
            const double df = -alpha * std::fabs(f[2 * i + 1]) * sgn(v[2 * i + 1]);
            f[2 * i + 1] += df;
            w -= df * v[2 * i + 1] * dt;
        }
        if (!(fl[i] & BlockRotation)) {
            const double dm = -alpha * std::fabs(tq[i]) * sgn(om[i]);
            tq[i] += dm;
            w -= dm * om[i] * dt;
        }
        removed[i] = w;
    });
    s.energy.dissipated["damping"] += deterministicSum(n, [&](std::size_t i) { return removed[i]; });
}

MESOLITH_REGISTER_ENGINE(CundallDamping);

}  // namespace mesolith
