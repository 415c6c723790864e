// Unit tests of the scene: stores, the step (integrate.Verlet + force engines), blocked and
// prescribed degrees of freedom, the boundary stress, errors, energy ledger and determinism.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "core/Errors.hpp"
#include "core/Reduce.hpp"
#include "core/Scene.hpp"
#include "engines/bond/LinearBond.hpp"
#include "test_util.hpp"

using namespace mesolith;
using mtest::contains;
using mtest::kEps;

namespace {

// Two bodies (masses m1, m2) at distance L0 = 1 along the direction `angle`, bonded with the
// given stiffnesses, then body 1 moved by `stretch` along the bond. Engines: Verlet + bond.
std::unique_ptr<Scene> twoBody(double m1, double m2, double Kr, double stretch, double angle = 0.6,
                               double Ks = 0.0, double Km = 0.0) {
    auto s = std::make_unique<Scene>();
    const double nx = std::cos(angle), ny = std::sin(angle);
    s->bodies.add(0.3, -0.2, m1, 0.5);
    s->bodies.add(0.3 + nx, -0.2 + ny, m2, 0.5);
    BondParams p;
    p.Kr = Kr;
    p.Ks = Ks;
    p.Km = Km;
    s->interactions.bond(s->bodies, 0, 1, p, 1.0);
    s->bodies.pos[2] += stretch * nx;
    s->bodies.pos[3] += stretch * ny;
    s->engines.push_back(mtest::make("integrate.Verlet"));
    s->engines.push_back(mtest::make("bond.Linear"));
    return s;
}

// Period of the bond's dr(t) from its zero crossings (linear interpolation between steps)
// over `steps` steps.
double measurePeriod(Scene& s, long steps) {
    std::vector<double> crossings;
    s.linkOutputRequests = 1;  // geom written at every evaluation
    s.computeForces();
    double qPrev = s.interactions.geom[0], tPrev = s.time;
    for (long n = 0; n < steps; ++n) {
        s.advance(1);
        const double q = s.interactions.geom[0];
        if ((qPrev < 0) != (q < 0)) crossings.push_back(tPrev + (s.time - tPrev) * qPrev / (qPrev - q));
        qPrev = q;
        tPrev = s.time;
    }
    EXPECT_GE(crossings.size(), 3u);
    if (crossings.size() < 2) return NAN;
    return 2.0 * (crossings.back() - crossings.front()) / double(crossings.size() - 1);
}

// The period of velocity Verlet for a harmonic oscillator of angular frequency w at step h:
// sin(w_h h / 2) = w h / 2.
double verletPeriod(double w, double h) { return 2 * M_PI / (2.0 / h * std::asin(0.5 * w * h)); }

}  // namespace

// Two bodies bonded with Kr only oscillate with T = 2 pi sqrt(mu / Kr), mu = m1 m2/(m1+m2).
TEST(Scene, TwoBodyOscillatorPeriod) {
    const double m1 = 1.0, m2 = 3.0, Kr = 1000.0, mu = m1 * m2 / (m1 + m2);
    const double T = 2 * M_PI * std::sqrt(mu / Kr);
    auto s = twoBody(m1, m2, Kr, 0.01);
    s->setDt(T / 1000);
    const double Tm = measurePeriod(*s, 5300);  // 5.3 periods, 11 zero crossings
    // The brief's criterion: 0.1 %. Velocity Verlet's period error is (w dt)^2/24 = 1.6e-6
    // here, so 1e-3 leaves a wide margin for the measurement.
    EXPECT_NEAR(Tm, T, 1e-3 * T);
    // Sharper: the measured period is Verlet's discrete period (Verlet from rest gives exactly
    // dr_n = dr_0 cos(w_h n dt)). The linear interpolation of a zero crossing of a sine
    // between samples errs by O((w dt)^2) of a step, ~4e-5 dt = 4e-8 T at worst, and the
    // errors largely cancel in the differences (observed 1e-11 T); tolerance 1e-9 T, while a
    // different scheme (Euler, a lost half kick) is off by >= 1e-6 T.
    EXPECT_NEAR(Tm, verletPeriod(2 * M_PI / T, T / 1000), 1e-9 * T);
    // The stretch was pure radial: no shear, no rotation.
    EXPECT_EQ(s->bodies.omega[0], 0.0);
    EXPECT_EQ(s->bodies.omega[1], 0.0);
}

// A fixed body (all degrees of freedom blocked, zero velocity) does not move at all, and its
// partner oscillates with T = 2 pi sqrt(m2 / Kr).
TEST(Scene, BlockedBodyDoesNotMove) {
    const double m2 = 2.0, Kr = 500.0, T = 2 * M_PI * std::sqrt(m2 / Kr);
    auto s = twoBody(1.0, m2, Kr, 0.02, 1.1, 100.0, 10.0);
    s->bodies.flags[0] = BlockAll;
    s->bodies.vel[0] = s->bodies.vel[1] = s->bodies.omega[0] = 0.0;
    const std::vector<double> p0{s->bodies.pos[0], s->bodies.pos[1]};
    const double th0 = s->bodies.theta[0];
    s->setDt(T / 1000);
    const double Tm = measurePeriod(*s, 4300);
    EXPECT_EQ(s->bodies.pos[0], p0[0]);  // exactly: x += dt * 0
    EXPECT_EQ(s->bodies.pos[1], p0[1]);
    EXPECT_EQ(s->bodies.theta[0], th0);
    EXPECT_EQ(s->bodies.vel[0], 0.0);
    EXPECT_EQ(s->bodies.vel[1], 0.0);
    EXPECT_EQ(s->bodies.omega[0], 0.0);
    // The fixed body still feels the bond force (it is the support reaction's counterpart).
    EXPECT_NE(s->bodies.force[0], 0.0);
    // As in TwoBodyOscillatorPeriod: 0.1 % is far above Verlet's 1.6e-6 period error.
    EXPECT_NEAR(Tm, T, 1e-3 * T);
}

// A body with BlockX | BlockY and a set velocity moves at exactly that velocity whatever the
// bond pulls: its velocity is unchanged bit for bit and its position is x0 + sum of dt v.
TEST(Scene, PrescribedVelocityBody) {
    auto s = twoBody(1.0, 1.0, 1000.0, 0.0, 0.0);
    s->bodies.flags[0] = BlockX | BlockY;
    const double vx = 0.2, vy = -0.1;
    s->bodies.vel[0] = vx;
    s->bodies.vel[1] = vy;
    s->setDt(1e-3);
    double x = s->bodies.pos[0], y = s->bodies.pos[1];
    const double x0 = x, y0 = y;
    const long N = 2000;
    s->advance(N);
    for (long n = 0; n < N; ++n) {  // the same sums as the drift of the integrator
        x += 1e-3 * vx;
        y += 1e-3 * vy;
    }
    EXPECT_EQ(s->bodies.vel[0], vx);
    EXPECT_EQ(s->bodies.vel[1], vy);
    EXPECT_EQ(s->bodies.pos[0], x);
    EXPECT_EQ(s->bodies.pos[1], y);
    // And x0 + t v to the round-off of N additions (N eps |x|).
    EXPECT_NEAR(s->bodies.pos[0], x0 + s->time * vx, N * kEps);
    EXPECT_NEAR(s->bodies.pos[1], y0 + s->time * vy, N * kEps);
    EXPECT_EQ(s->step, N);
    // The free body was dragged along (the bond is stiff: it stays near distance 1).
    EXPECT_NEAR(std::hypot(s->bodies.pos[2] - s->bodies.pos[0], s->bodies.pos[3] - s->bodies.pos[1]), 1.0, 1e-2);
    EXPECT_GT(s->bodies.pos[2] - (x0 + 1.0), 0.2 * s->time * vx);
}

// The same through load.Velocity (dofs x, y and t): the velocity and spin rate hold exactly,
// and the published reaction is minus the engine force on the bodies.
TEST(Scene, VelocityLoadEngine) {
    auto s = twoBody(1.0, 1.0, 1000.0, 0.01, 0.3, 100.0, 5.0);
    s->engines.push_back(mtest::make("load.Velocity", "bodies", IdList{0}, "velocity", Vec2{0.25, -0.1}, "omega", 0.5,
                                     "dofs", std::string("xyt"), "label", std::string("grip")));
    s->setDt(1e-3);
    s->advance(500);
    EXPECT_EQ(s->bodies.flags[0], uint32_t(BlockAll));
    EXPECT_EQ(s->bodies.vel[0], 0.25);
    EXPECT_EQ(s->bodies.vel[1], -0.1);
    EXPECT_EQ(s->bodies.omega[0], 0.5);
    EXPECT_EQ(s->bodies.flags[1], 0u);
    EXPECT_EQ(s->published.at("grip.fx"), -s->bodies.force[0]);
    EXPECT_EQ(s->published.at("grip.fy"), -s->bodies.force[1]);
    // The spin is 0.5 t (500 additions of 0.5e-3 to theta0 = 0: round-off 500 eps).
    EXPECT_NEAR(s->bodies.theta[0], 0.5 * s->time, 500 * kEps);
    // A bad dofs string is refused when the engine is prepared.
    auto bad = mtest::make("load.Velocity", "bodies", IdList{0}, "dofs", std::string("xz"));
    EXPECT_THROW(bad->prepare(*s), ParameterError);
}

// Linear and angular momentum of a free, spinning, tumbling bonded pair (all three
// stiffnesses) are conserved: velocity Verlet with f_i = -f_j and the moment balance of the
// bond conserves both exactly in exact arithmetic (drift keeps x x v, kicks add
// sum x x f + M = 0); only round-off remains.
TEST(Scene, MomentumConservation) {
    const double m1 = 1.0, m2 = 3.0;
    auto s = twoBody(m1, m2, 1000.0, 0.02, 0.6, 300.0, 20.0);
    auto& b = s->bodies;
    b.vel = {0.3, -0.1, -0.05, 0.2};
    b.omega = {2.0, -1.0};
    b.theta[1] = 0.1;
    s->setDt(1e-3);
    auto P = [&](int c) { return m1 * b.vel[c] + m2 * b.vel[2 + c]; };
    auto Lz = [&]() {
        double L = 0;
        for (int k = 0; k < 2; ++k)
            L += b.mass[k] * (b.pos[2 * k] * b.vel[2 * k + 1] - b.pos[2 * k + 1] * b.vel[2 * k]) + b.inertia[k] * b.omega[k];
        return L;
    };
    const double Px = P(0), Py = P(1), L0 = Lz();
    const double pScale = m1 * std::hypot(b.vel[0], b.vel[1]) + m2 * std::hypot(b.vel[2], b.vel[3]);
    double lScale = 0;  // sum of the magnitudes of the terms of Lz
    for (int k = 0; k < 2; ++k)
        lScale += b.mass[k] * std::hypot(b.pos[2 * k], b.pos[2 * k + 1]) * std::hypot(b.vel[2 * k], b.vel[2 * k + 1]) +
                  b.inertia[k] * std::fabs(b.omega[k]);
    double maxDp = 0, maxDL = 0, maxForce = 0;
    const long N = 3000;
    for (long n = 0; n < N; ++n) {
        s->advance(1);
        maxDp = std::max({maxDp, std::fabs(P(0) - Px), std::fabs(P(1) - Py)});
        maxDL = std::max(maxDL, std::fabs(Lz() - L0));
        maxForce = std::max(maxForce, std::fabs(b.force[0]));
        // The engine applies exactly opposite forces.
        ASSERT_EQ(b.force[0], -b.force[2]);
        ASSERT_EQ(b.force[1], -b.force[3]);
    }
    ASSERT_GT(maxForce, 1.0);  // the bond does work: the check is not vacuous
    // Each step rounds v + dt/2 f/m twice per body: the momentum error is a random walk of
    // 4 N roundings of ~eps |m v|, i.e. sqrt(4 N) eps = 2.4e-14 relative for N = 3000.
    // Tolerance 3e-14 relative (observed 6.6e-15).
    EXPECT_LT(maxDp, 3e-14 * pScale) << "relative " << maxDp / pScale;
    // Angular momentum: the same random walk on the terms of Lz (m |x| |v| and I |omega|,
    // lScale ~ 1.4): 3e-14 lScale (observed 4.7e-15 absolute).
    EXPECT_LT(maxDL, 3e-14 * lScale) << "L0 = " << L0 << " lScale = " << lScale;
}

// Energy ledger of the free two-body oscillator at dt = T/100 over 10^4 steps (100 periods).
// Velocity Verlet exactly conserves the modified energy
//     E~ = K + (1 - (w dt)^2 / 4) Kr dr^2 / 2,
// so the ledger's total = K + strain is conserved up to a bounded, non-drifting oscillation of
// relative size (w dt)^2/4 = 9.9e-4 at dt = T/100 (not 1e-6: that bound needs dt < T/5000).
// Both are checked: E~ to round-off (no drift at all), total within its theoretical band.
TEST(Scene, EnergyLedgerTwoBodyOscillator) {
    const double m1 = 1.0, m2 = 3.0, Kr = 1000.0, mu = m1 * m2 / (m1 + m2);
    const double w = std::sqrt(Kr / mu), T = 2 * M_PI / w, dt = T / 100;
    auto s = twoBody(m1, m2, Kr, 0.01);
    s->setDt(dt);
    s->computeForces();
    const double c = 1 - 0.25 * w * w * dt * dt;
    auto summary = s->energySummary();
    const double E0 = summary.at("total");
    EXPECT_EQ(summary.at("kinetic"), 0.0);
    EXPECT_NEAR(E0, 0.5 * Kr * 0.01 * 0.01, 1e-14);  // strain of the 0.01 stretch (eps of |x|)
    EXPECT_EQ(summary.at("strain"), summary.at("strain_radial"));
    const double Es0 = c * E0;  // kinetic is zero at start
    double maxDevShadow = 0, maxDrop = 0, minDrop = 0;
    for (long n = 0; n < 10000; ++n) {
        s->advance(1);
        summary = s->energySummary();
        const double E = summary.at("total");
        const double Es = summary.at("kinetic") + c * summary.at("strain");
        maxDevShadow = std::max(maxDevShadow, std::fabs(Es - Es0));
        maxDrop = std::max(maxDrop, E0 - E);
        minDrop = std::min(minDrop, E0 - E);
        // No supports, no loads, no dissipation: balance = total.
        ASSERT_EQ(summary.at("balance"), E);
    }
    // E~ conserved to round-off. The stretch dr = r - L0 = 0.01 is the difference of
    // positions ~1, so each step rounds it by ~eps |x| = 2e-16, i.e. 2e-14 relative, and the
    // energy by twice that; over N = 1e4 steps a random walk gives sqrt(N) 4e-14 = 4e-12.
    // Bound 1e-11 relative (still 10^5 below the brief's 1e-6).
    EXPECT_LT(maxDevShadow, 1e-11 * E0) << "relative " << maxDevShadow / E0;
    // The raw total never exceeds E0 (the start is a turning point, dr maximal) and drops by
    // at most (w dt)^2/4 E0, reached near dr = 0. Margins: 1e-12 E0 of round-off.
    const double band = 0.25 * w * w * dt * dt * E0;
    EXPECT_GE(minDrop, -1e-12 * E0);
    EXPECT_LE(maxDrop, band * (1 + 1e-9) + 1e-12 * E0);
    // ... and it does reach most of the band (dr passes near 0 every half period: sampled at
    // steps, within (w dt / 2)^2 ~ 1e-3 of the band's edge).
    EXPECT_GT(maxDrop, 0.99 * band);
}

// The step counter, the time and the schedule of engines.
TEST(Scene, StepTimeAndSchedule) {
    auto s = twoBody(1.0, 1.0, 100.0, 0.01);
    s->setDt(0.003);
    auto strain = mtest::make("record.SampleStrain", "top", IdList{1}, "bottom", IdList{0}, "every", 7L);
    s->engines.push_back(strain);
    s->advance(50);
    EXPECT_EQ(s->step, 50);
    // The clock has no round-off drift: t = t_set + (steps since) dt, exactly.
    EXPECT_EQ(s->time, 50 * 0.003);
    s->setDt(0.001);  // a new dt starts a new base at the current time
    s->advance(10);
    EXPECT_EQ(s->time, 50 * 0.003 + 10 * 0.001);
    s->setTime(2.0);
    s->advance(3);
    EXPECT_EQ(s->time, 2.0 + 3 * 0.001);
    EXPECT_THROW(s->setTime(std::nan("")), ParameterError);
    EXPECT_EQ(strain->calls, 63 / 7);  // steps 7, 14, ..., 63
    EXPECT_EQ(s->engines[0]->calls, 63);
    // bond.Linear runs once per step plus the initial evaluation.
    EXPECT_EQ(s->engines[1]->calls, 64);
    EXPECT_TRUE(s->published.count("strain.axial"));
}

// load.Stress: the total force sigma(t) * length acts along the (normalised) direction and is
// shared equally by the bodies; sigma(t) = sigma0 + rate min(t, hold_after) + A sin(2 pi t/P).
TEST(Scene, StressLoadForce) {
    Scene s;
    for (int k = 0; k < 4; ++k) s.bodies.add(double(k), 0.0, 1.0, 0.5);
    auto e = mtest::make("load.Stress", "bodies", IdList{0, 1, 2}, "direction", Vec2{3.0, 4.0}, "sigma0", 2.5, "length",
                         6.0, "rate", 0.2, "hold_after", 10.0, "amplitude", 0.5, "period", 4.0, "label",
                         std::string("top"));
    s.engines.push_back(e);
    struct Case {
        double t, sigma;
    };
    // sigma at t = 0; 1 (ramp + the sine at its crest); 3 (ramp + the sine at its trough);
    // 20 (ramp held at t = 10, sine at a zero: 0.5 sin(10 pi) ~ 6e-16, within 4 ulps of 4.5)
    for (Case c : {Case{0.0, 2.5}, Case{1.0, 2.5 + 0.2 + 0.5}, Case{3.0, 2.5 + 0.6 - 0.5}, Case{20.0, 2.5 + 2.0}}) {
        s.setTime(c.t);
        s.computeForces();
        double fx = 0, fy = 0;
        for (int k = 0; k < 3; ++k) {
            // Equal shares: sigma L / 3 along (0.6, 0.8) (a few roundings: 4 ulps).
            EXPECT_DOUBLE_EQ(s.bodies.force[2 * k], c.sigma * 6.0 / 3 * 0.6) << "t " << c.t;
            EXPECT_DOUBLE_EQ(s.bodies.force[2 * k + 1], c.sigma * 6.0 / 3 * 0.8) << "t " << c.t;
            EXPECT_EQ(s.bodies.force[2 * k], s.bodies.force[0]);
            fx += s.bodies.force[2 * k];
            fy += s.bodies.force[2 * k + 1];
        }
        // Total sigma * length along the direction: 3 additions of ~10, 1e-14 * 20.
        EXPECT_NEAR(fx, c.sigma * 6.0 * 0.6, 1e-14 * 20);
        EXPECT_NEAR(fy, c.sigma * 6.0 * 0.8, 1e-14 * 20);
        EXPECT_EQ(s.bodies.force[6], 0.0);  // body 3 is not loaded
        EXPECT_EQ(s.bodies.force[7], 0.0);
        EXPECT_NEAR(s.published.at("top.stress"), c.sigma, 1e-14);
        EXPECT_NEAR(s.published.at("top.force"), c.sigma * 6.0, 1e-13);
    }
    // length = 0: the extent across the direction plus one diameter (3 bodies of diameter 1
    // at x = 0, 1, 2 loaded along -y: n r0 = 3).
    Scene s2;
    for (int k = 0; k < 3; ++k) s2.bodies.add(double(k), 5.0, 1.0, 0.5);
    s2.engines.push_back(mtest::make("load.Stress", "bodies", IdList{0, 1, 2}, "sigma0", 2.0));
    s2.computeForces();
    EXPECT_EQ(s2.published.at("load.Stress.force"), 6.0);
    for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(s2.bodies.force[2 * k], 0.0);
        EXPECT_EQ(s2.bodies.force[2 * k + 1], -2.0);
    }
    // Bad configurations are refused at prepare.
    Scene s3;
    s3.bodies.add(0, 0, 1, 0.5);
    s3.engines.push_back(mtest::make("load.Stress", "bodies", IdList{0}, "direction", Vec2{0.0, 0.0}));
    EXPECT_THROW(s3.computeForces(), ParameterError);
    s3.engines[0] = mtest::make("load.Stress");
    EXPECT_THROW(s3.computeForces(), ParameterError);  // no bodies
    s3.engines[0] = mtest::make("load.Stress", "bodies", IdList{3});
    EXPECT_THROW(s3.computeForces(), ParameterError);  // id out of range
}

// A constant boundary force on a free body: velocity Verlet is exact for a constant force
// (v = F t/m, x = x0 + F t^2/(2m)) and the trapezoidal work equals F dx, so the ledger's work
// equals the kinetic energy to round-off and the balance stays 0.
TEST(Scene, StressLoadWorkBalancesKineticEnergy) {
    Scene s;
    s.bodies.add(0.0, 0.0, 2.0, 0.5);
    s.engines.push_back(mtest::make("integrate.Verlet"));
    s.engines.push_back(mtest::make("load.Stress", "bodies", IdList{0}, "direction", Vec2{1.0, 0.0}, "sigma0", 2.0,
                                    "length", 1.5, "label", std::string("push")));
    s.setDt(0.01);
    s.advance(200);
    const double F = 3.0, m = 2.0, t = s.time;
    // 200 steps: a few hundred roundings of O(1) numbers: 1e-13 relative.
    EXPECT_NEAR(s.bodies.vel[0], F * t / m, 1e-13 * F * t / m);
    EXPECT_NEAR(s.bodies.pos[0], 0.5 * F * t * t / m, 1e-13 * 0.5 * F * t * t / m);
    EXPECT_EQ(s.bodies.vel[1], 0.0);
    const auto e = s.energySummary();
    EXPECT_NEAR(e.at("boundary_work_push"), e.at("kinetic"), 1e-12 * e.at("kinetic"));
    EXPECT_NEAR(e.at("balance"), 0.0, 1e-12 * e.at("kinetic"));
    EXPECT_EQ(e.at("boundary_work_supports"), 0.0);
}

// The work of the supports closes the books: one body pulled at a prescribed velocity
// (load.Velocity, all dofs blocked) drags a bonded free body; kinetic + strain - work of the
// supports (the ledger's balance) stays at its initial value, the kinetic energy of the
// pulled body. With the wrong sign or a missing half of the trapezoidal rule the balance
// would drift by the order of the work itself.
TEST(Scene, SupportWorkClosesTheBooks) {
    const double Kr = 1000.0, m = 1.0, w = std::sqrt(Kr / m), T = 2 * M_PI / w;
    auto s = twoBody(m, m, Kr, 0.0, 0.0, 200.0, 10.0);
    s->engines.push_back(mtest::make("load.Velocity", "bodies", IdList{0}, "velocity", Vec2{0.05, 0.02}, "dofs",
                                     std::string("xyt")));
    s->setDt(T / 200);
    s->advance(1);
    const double b0 = 0.5 * m * (0.05 * 0.05 + 0.02 * 0.02);
    double maxDev = 0, maxWork = 0;
    for (int n = 0; n < 2000; ++n) {  // 10 periods
        s->advance(1);
        const auto e = s->energySummary();
        maxDev = std::max(maxDev, std::fabs(e.at("balance") - b0));
        maxWork = std::max(maxWork, std::fabs(e.at("boundary_work_supports")));
    }
    ASSERT_GT(maxWork, b0);  // the supports do work comparable to the energies involved
    // Verlet's energy error on the oscillation is ~(w dt)^2/4 = 2.5e-4 of its energy (less
    // than the work), the trapezoidal work has an O(dt^2) error of the same order: 5e-4 of
    // the work scale (observed 5.6e-5).
    EXPECT_LT(maxDev, 5e-4 * maxWork) << "maxWork " << maxWork;
}

// A time step far above the stability limit (w dt = 447 >> 2) ends in an InstabilityError
// that names the step and dt.
TEST(Scene, InstabilityErrorWhenDtTooLarge) {
    auto s = twoBody(1.0, 1.0, 1000.0, 0.01);
    s->setDt(10.0);
    try {
        s->advance(100000);
        FAIL() << "no InstabilityError";
    } catch (const InstabilityError& e) {
        const std::string msg = e.what();
        EXPECT_TRUE(contains(msg, "step")) << msg;
        EXPECT_TRUE(contains(msg, "dt")) << msg;
        EXPECT_TRUE(contains(msg, "body")) << msg;
    }
    // The blow-up is geometric (factor ~ (w dt)^2 = 2e5 per step): overflow well before 1000.
    EXPECT_LT(s->step, 1000);
}

TEST(Scene, SetDtValidation) {
    Scene s;
    s.setDt(0.5);
    for (double bad : {-1.0, 0.0, std::nan(""), HUGE_VAL, -HUGE_VAL}) {
        try {
            s.setDt(bad);
            ADD_FAILURE() << "setDt(" << bad << ") accepted";
        } catch (const ParameterError& e) {
            EXPECT_TRUE(contains(e.what(), "dt")) << e.what();
            EXPECT_TRUE(contains(e.what(), "0 < dt < inf")) << e.what();
        }
    }
    EXPECT_EQ(s.dt(), 0.5);
    s.setDt(std::numeric_limits<double>::denorm_min());
    EXPECT_GT(s.dt(), 0.0);
}

TEST(Scene, EngineListValidation) {
    Scene s;
    s.bodies.add(0, 0, 1, 0.5);
    s.bodies.add(1, 0, 1, 0.5);
    EXPECT_THROW(s.advance(-1), ParameterError);
    s.engines.push_back(mtest::make("bond.Linear"));
    EXPECT_THROW(s.advance(1), ParameterError);  // force engine, no integrator
    s.engines.push_back(mtest::make("integrate.Verlet"));
    s.engines.push_back(mtest::make("integrate.Verlet"));
    EXPECT_THROW(s.advance(1), ParameterError);  // two integrators
    s.engines.pop_back();
    s.engines.push_back(nullptr);
    EXPECT_THROW(s.advance(1), ParameterError);
    s.engines.pop_back();
    EXPECT_NO_THROW(s.advance(1));
    EXPECT_EQ(s.step, 1);
}

TEST(BodyStore, AddValidation) {
    BodyStore b;
    for (double m : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
        try {
            b.add(0, 0, m, 0.5);
            ADD_FAILURE() << "mass " << m << " accepted";
        } catch (const ParameterError& e) {
            EXPECT_TRUE(contains(e.what(), "mass")) << e.what();
        }
    }
    EXPECT_THROW(b.add(0, 0, 1, 0.0), ParameterError);
    EXPECT_THROW(b.add(0, 0, 1, -1.0), ParameterError);
    EXPECT_THROW(b.add(0, 0, 1, std::nan("")), ParameterError);
    EXPECT_THROW(b.add(std::nan(""), 0, 1, 0.5), ParameterError);
    EXPECT_THROW(b.add(0, HUGE_VAL, 1, 0.5), ParameterError);
    EXPECT_THROW(b.add(0, 0, 1, 0.5, 0.0), ParameterError);  // inertia 0
    EXPECT_THROW(b.add(0, 0, 1, 0.5, std::nan("")), ParameterError);
    EXPECT_THROW(b.add(0, 0, 1, 0.5, -1.0, std::nan("")), ParameterError);  // theta
    EXPECT_EQ(b.size(), 0u);
    EXPECT_TRUE(b.pos.empty());
    // A good body: inertia < 0 means the uniform disc m R^2 / 2.
    EXPECT_EQ(b.add(1, 2, 4.0, 0.5), 0u);
    EXPECT_EQ(b.inertia[0], 0.5);
    EXPECT_EQ(b.add(1, 2, 4.0, 0.5, 3.0, 0.25), 1u);
    EXPECT_EQ(b.inertia[1], 3.0);
    EXPECT_EQ(b.theta[1], 0.25);
    EXPECT_EQ(b.pos.size(), 4u);
    EXPECT_EQ(b.vel.size(), 4u);
    EXPECT_EQ(b.force.size(), 4u);
    EXPECT_THROW(b.checkId(2, "x"), ParameterError);
    EXPECT_THROW(b.checkId(-1, "x"), ParameterError);
    EXPECT_NO_THROW(b.checkId(1, "x"));
}

TEST(InteractionStore, BondValidation) {
    BodyStore b;
    b.add(0, 0, 1, 0.5);
    b.add(1, 0, 1, 0.5);
    b.add(0, 0, 1, 0.5);  // coincides with body 0
    InteractionStore L;
    BondParams p;
    p.Kr = 1;
    auto msgOf = [&](long i, long j, const BondParams& q, double len = -1) -> std::string {
        try {
            L.bond(b, i, j, q, len);
        } catch (const ParameterError& e) {
            return e.what();
        }
        return "(accepted)";
    };
    EXPECT_TRUE(contains(msgOf(-1, 1, p), "out of range")) << msgOf(-1, 1, p);
    EXPECT_TRUE(contains(msgOf(0, 3, p), "body id 3 is out of range 0..2")) << msgOf(0, 3, p);
    EXPECT_TRUE(contains(msgOf(1, 1, p), "different")) << msgOf(1, 1, p);
    EXPECT_TRUE(contains(msgOf(0, 2, p), "coincide")) << msgOf(0, 2, p);
    EXPECT_TRUE(contains(msgOf(0, 1, p, std::nan("")), "L0")) << msgOf(0, 1, p, std::nan(""));
    for (auto setter : {+[](BondParams& q) { q.Kr = -1; }, +[](BondParams& q) { q.Ks = -1e-9; },
                        +[](BondParams& q) { q.Km = -5; }, +[](BondParams& q) { q.Kr = std::nan(""); },
                        +[](BondParams& q) { q.Ks = HUGE_VAL; }, +[](BondParams& q) { q.Fr0 = 0; },
                        +[](BondParams& q) { q.M0 = -1; }, +[](BondParams& q) { q.Fs0 = std::nan(""); }}) {
        BondParams q = p;
        setter(q);
        EXPECT_TRUE(contains(msgOf(0, 1, q), "out of range")) << msgOf(0, 1, q);
    }
    EXPECT_EQ(L.size(), 0u);
    EXPECT_EQ(L.topologyVersion, 0u);
    // A good bond: L0 = distance, arms in proportion to the radii, version bumped.
    EXPECT_EQ(L.bond(b, 0, 1, p), 0u);
    EXPECT_EQ(L.L0[0], 1.0);
    EXPECT_EQ(L.armI(0), 0.5);
    EXPECT_EQ(L.armJ(0), 0.5);
    EXPECT_EQ(L.topologyVersion, 1u);
    EXPECT_TRUE(L.force.empty());  // the bond outputs: allocated only once something reads them
    L.ensureOutputs();
    EXPECT_EQ(L.force.size(), 3u);
    EXPECT_EQ(L.bond(b, 1, 2, p, 0.75), 1u);
    EXPECT_EQ(L.L0[1], 0.75);
    EXPECT_EQ(L.force.size(), 6u);
    EXPECT_EQ(L.geom.size(), 6u);
    EXPECT_FALSE(L.hasArms());  // equal radii 0.5: the arms are 0.5 * L0, none kept
}

// The arm columns stay empty while every link's arms are 0.5 * L0; the first link with other
// arms fills both, with the values the links before had.
TEST(InteractionStore, ArmsAreKeptOnlyWhereTheyAreNotHalves) {
    BodyStore b;
    b.add(0, 0, 1, 0.5);
    b.add(1, 0, 1, 0.5);
    b.add(1, 1.3, 1, 0.5);
    b.add(2, 1.3, 1, 0.8);
    InteractionStore L;
    BondParams p;
    p.Kr = 1;
    L.bond(b, 0, 1, p);
    L.bond(b, 1, 2, p, 0.75);
    L.contact(b, 0, 2, p);
    EXPECT_FALSE(L.hasArms());
    std::vector<double> ai, aj;
    for (std::size_t k = 0; k < L.size(); ++k) {
        ai.push_back(L.armI(k));
        aj.push_back(L.armJ(k));
        EXPECT_EQ(L.armI(k), 0.5 * L.L0[k]);
    }
    L.bond(b, 2, 3, p);  // radii 0.5 and 0.8
    ASSERT_TRUE(L.hasArms());
    ASSERT_EQ(L.armI_.size(), 4u);
    ASSERT_EQ(L.armJ_.size(), 4u);
    for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_EQ(L.armI(k), ai[k]);
        EXPECT_EQ(L.armJ(k), aj[k]);
    }
    EXPECT_EQ(L.armI(3), 1.0 * 0.5 / (0.5 + 0.8));
    EXPECT_EQ(L.armJ(3), 1.0 - 1.0 * 0.5 / (0.5 + 0.8));
    // Removing the odd link keeps the columns (and their values); dropHalfArms empties them.
    L.remove({0, 0, 0, 1});
    EXPECT_TRUE(L.hasArms());
    L.dropHalfArms();
    EXPECT_FALSE(L.hasArms());
    // A first link with other arms in an empty store.
    InteractionStore M;
    M.bond(b, 2, 3, p);
    ASSERT_TRUE(M.hasArms());
    EXPECT_EQ(M.armI_.size(), 1u);
    // setArms: validated, nothing changes on error.
    InteractionStore N;
    N.bond(b, 0, 1, p);
    const double bad = std::nan(""), good = 0.25;
    const int64_t out = 1;
    EXPECT_THROW(N.setArms(0, nullptr, 1, &bad, 1), ParameterError);
    EXPECT_THROW(N.setArms(1, &out, 1, &good, 1), ParameterError);
    EXPECT_FALSE(N.hasArms());
    N.setArms(1, nullptr, 1, &good, 1);
    EXPECT_TRUE(N.hasArms());
    EXPECT_EQ(N.armI(0), 0.5);
    EXPECT_EQ(N.armJ(0), 0.25);
}

// ---- Determinism ----------------------------------------------------------------------------

namespace {

// A triangular lattice nx x ny of spacing r0 = 1 (unit masses, radius 0.5) with all
// nearest-neighbour bonds, then randomly perturbed in position, spin and velocity (fixed
// seed). Engines: Verlet, bond, Cundall damping, a stress on the top row, the bottom row fixed.
std::unique_ptr<Scene> lattice(int nx, int ny) {
    auto s = std::make_unique<Scene>();
    auto& b = s->bodies;
    BondParams p;
    p.Kr = 1000;
    p.Ks = 1000.0 / 3;
    p.Km = 40;
    IdList top, bottom;
    mtest::triangularLattice(*s, nx, ny, bottom, top, [&](long, long) { return p; });
    const long n = long(b.size());
    std::mt19937_64 g(12345);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (long a = 0; a < n; ++a) {
        b.pos[2 * a] += 0.02 * U(g);
        b.pos[2 * a + 1] += 0.02 * U(g);
        b.theta[a] += 0.02 * U(g);
        b.vel[2 * a] = 0.05 * U(g);
        b.vel[2 * a + 1] = 0.05 * U(g);
        b.omega[a] = 0.1 * U(g);
    }
    s->engines.push_back(mtest::make("integrate.Verlet"));
    s->engines.push_back(mtest::make("bond.Linear"));
    s->engines.push_back(mtest::make("load.Stress", "bodies", top, "sigma0", 20.0));
    s->engines.push_back(mtest::make("damping.Cundall", "alpha", 0.1));
    s->engines.push_back(mtest::make("load.Velocity", "bodies", bottom, "dofs", std::string("xyt")));
    s->setDt(0.002);
    return s;
}

void expectSameBits(const Scene& a, const Scene& b) {
    EXPECT_TRUE(mtest::sameBits(a.bodies.pos, b.bodies.pos));
    EXPECT_TRUE(mtest::sameBits(a.bodies.vel, b.bodies.vel));
    EXPECT_TRUE(mtest::sameBits(a.bodies.theta, b.bodies.theta));
    EXPECT_TRUE(mtest::sameBits(a.bodies.omega, b.bodies.omega));
    EXPECT_TRUE(mtest::sameBits(a.bodies.force, b.bodies.force));
    EXPECT_TRUE(mtest::sameBits(a.bodies.torque, b.bodies.torque));
    EXPECT_TRUE(mtest::sameBits(a.interactions.force, b.interactions.force));
    EXPECT_TRUE(mtest::sameBits(a.interactions.geom, b.interactions.geom));
    const auto ea = a.energySummary(), eb = b.energySummary();
    ASSERT_EQ(ea.size(), eb.size());
    for (auto& [k, v] : ea) EXPECT_EQ(std::memcmp(&v, &eb.at(k), sizeof v), 0) << k;
}

}  // namespace

TEST(Determinism, SameSceneTwiceSameBits) {
    auto a = twoBody(1.0, 3.0, 1000.0, 0.02, 0.6, 300.0, 20.0);
    auto b = twoBody(1.0, 3.0, 1000.0, 0.02, 0.6, 300.0, 20.0);
    for (auto* s : {a.get(), b.get()}) {
        s->bodies.vel = {0.3, -0.1, -0.05, 0.2};
        s->bodies.omega = {2.0, -1.0};
        s->setDt(1e-3);
        s->advance(1000);
    }
    expectSameBits(*a, *b);
    // And a lattice, run twice with 2 threads.
    mtest::ThreadGuard guard;
    omp_set_num_threads(2);
    auto la = lattice(10, 10), lb = lattice(10, 10);
    la->advance(60);
    lb->advance(60);
    expectSameBits(*la, *lb);
}

// A 100 x 100 perturbed lattice (10 000 bodies, ~29 700 links: above kParallelMin, so every
// loop runs on the threads, and many reduction chunks of 2048) gives identical bits with 1
// and 2 OpenMP threads.
TEST(Determinism, ThreadCountDoesNotChangeBits) {
    mtest::ThreadGuard guard;
    omp_set_num_threads(1);
    auto a = lattice(100, 100);
    ASSERT_GT(long(a->bodies.size()), mesolith::kParallelMin);
    ASSERT_GT(a->interactions.size(), 2048u);
    const Column<double> start = a->bodies.pos;
    a->advance(40);
    omp_set_num_threads(2);
    auto b = lattice(100, 100);
    b->advance(40);
    ASSERT_FALSE(mtest::sameBits(start, a->bodies.pos));  // it moved
    EXPECT_GT(a->energySummary().at("dissipated_damping"), 0.0);
    expectSameBits(*a, *b);
}

// bond.Linear scatters each link's force straight onto its bodies (engines/bond/BondLoop.hpp):
// with 1 and 2 threads, onto zero forces (bond first among the force engines) and onto forces
// already set (a force engine before it: the per-body accumulator), it gives the bits of the
// per-link evaluation gathered per body in increasing link order (the former algorithm, written
// out here), with broken links among them. With 2 threads the split has boundary bodies.
TEST(Determinism, BondScatterEqualsOrderedGather) {
    mtest::ThreadGuard guard;
    for (const int threads : {1, 2, 3})  // 3: a middle range, with boundary bodies at both ends
        for (const bool before : {false, true}) {
            SCOPED_TRACE(testing::Message() << threads << " threads, force engine before: " << before);
            omp_set_num_threads(threads);
            auto s = lattice(100, 100);
            s->advance(20);  // a deformed state with rotations
            auto& L = s->interactions;
            for (std::size_t k = 0; k < L.size(); k += 7) L.state[k] = uint8_t(LinkState::Departing);
            const long nb = long(s->bodies.size());
            mesolith::BondScratch split;
            split.plan(L, std::size_t(nb), threads);
            if (threads > 1) {
                ASSERT_EQ(split.threads, threads);
                EXPECT_GT(split.entryBody.size(), 100u);
                // Every range has inner chunks (no boundary body: no per-link test) beside
                // chunks with boundary link ends: all three paths of the split are taken.
                for (int r = 0; r < threads; ++r) {
                    EXPECT_LT(split.innerChunk[2 * r], split.innerChunk[2 * r + 1]) << r;
                    EXPECT_TRUE(split.innerChunk[2 * r] > split.rangeChunk[r] ||
                                split.innerChunk[2 * r + 1] < split.rangeChunk[r + 1])
                        << r;
                }
            }
            // The body forces before the bond: zero, or a stress on the top rows.
            auto stress = mtest::make("load.Stress", "bodies", IdList{0, 5, 9000, 9999}, "sigma0", 3.0);
            s->engines.clear();
            if (before) s->engines.push_back(stress);
            s->computeForces();
            Column<double> ref = s->bodies.force, refT = s->bodies.torque;
            // The former gather: per-link results, then per body over its links in increasing order.
            std::vector<double> out(4 * L.size(), 0.0);
            for (std::size_t k = 0; k < L.size(); ++k) {
                if (L.state[k] != uint8_t(LinkState::Intact)) continue;
                const long i = L.i[k], j = L.j[k];
                const double dx = s->bodies.pos[2 * j] - s->bodies.pos[2 * i];
                const double dy = s->bodies.pos[2 * j + 1] - s->bodies.pos[2 * i + 1];
                double psiI, psiJ;
                bondAngles(dx, dy, L.n0[2 * k], L.n0[2 * k + 1], s->bodies.theta[i] - L.theta0I(k),
                           s->bodies.theta[j] - L.theta0J(k), psiI, psiJ);
                const BondResult o = linearBondFromAngles(dx, dy, psiI, psiJ, L.L0[k], L.armI(k), L.armJ(k),
                                                          L.mat(k).Kr, L.mat(k).Ks, L.mat(k).Km);
                out[4 * k] = o.fjx, out[4 * k + 1] = o.fjy, out[4 * k + 2] = o.ti, out[4 * k + 3] = o.tj;
            }
            const Adjacency& adj = s->adjacency();
            for (long b = 0; b < nb; ++b) {
                double fx = 0.0, fy = 0.0, t = 0.0;
                for (int64_t p = adj.start[b]; p < adj.start[b + 1]; ++p) {
                    const double* o = &out[4 * adj.link[p]];
                    if (adj.side[p]) fx += o[0], fy += o[1], t += o[3];
                    else fx -= o[0], fy -= o[1], t += o[2];
                }
                ref[2 * b] += fx, ref[2 * b + 1] += fy, refT[b] += t;
            }
            s->engines.push_back(mtest::make("bond.Linear"));
            s->computeForces();
            EXPECT_TRUE(mtest::sameBits(s->bodies.force, ref));
            EXPECT_TRUE(mtest::sameBits(s->bodies.torque, refT));
        }
}

namespace {
// lattice(nx, ny) with every link's shear and bending stiffness replaced, and bond.Linear with
// the reduced kernels allowed or not.
std::unique_ptr<Scene> latticeWith(int nx, int ny, double Ks, double Km, bool reduced) {
    auto s = lattice(nx, ny);
    for (std::size_t k = 0; k < s->interactions.size(); ++k) {
        s->interactions.setParam(k, &mesolith::Material::Ks, Ks);
        s->interactions.setParam(k, &mesolith::Material::Km, Km);
    }
    s->engines[1] = mtest::make("bond.Linear", "reduced", reduced);
    return s;
}
}  // namespace

// bond.Linear's kernels without shear (Ks = 0), without bending (Km = 0) or without either give
// the same bits on the bodies, in the energy ledger and in the links' forces as the general
// kernel (with neither, geom's ds and dtheta are recorded as 0 and Fs, M as +0).
TEST(BondVariants, ReducedKernelsGiveTheGeneralKernelsBits) {
    struct Case { double Ks, Km; int variant; };
    for (const Case c : {Case{1000.0 / 3, 0.0, 1}, Case{0.0, 40.0, 2}, Case{0.0, 0.0, 0}}) {
        SCOPED_TRACE(testing::Message() << "Ks " << c.Ks << " Km " << c.Km);
        auto a = latticeWith(30, 30, c.Ks, c.Km, true), b = latticeWith(30, 30, c.Ks, c.Km, false);
        // a, b write the links' outputs at every step; d does not (no reader) and evaluates them
        // on demand at the end: the same bits as the kernel wrote.
        auto d = latticeWith(30, 30, c.Ks, c.Km, true);
        a->linkOutputRequests = b->linkOutputRequests = 1;
        a->advance(200);
        b->advance(200);
        d->advance(200);
        EXPECT_TRUE(d->interactions.force.empty());
        d->refreshLinkOutputs();
        EXPECT_TRUE(mtest::sameBits(a->bodies.pos, d->bodies.pos));
        EXPECT_TRUE(mtest::sameBits(a->interactions.force, d->interactions.force));
        EXPECT_TRUE(mtest::sameBits(a->interactions.geom, d->interactions.geom));
        EXPECT_EQ(dynamic_cast<mesolith::LinearBond&>(*a->engines[1]).lastVariant, c.variant);
        EXPECT_EQ(dynamic_cast<mesolith::LinearBond&>(*b->engines[1]).lastVariant, 3);
        EXPECT_TRUE(mtest::sameBits(a->bodies.pos, b->bodies.pos));
        EXPECT_TRUE(mtest::sameBits(a->bodies.vel, b->bodies.vel));
        EXPECT_TRUE(mtest::sameBits(a->bodies.theta, b->bodies.theta));
        EXPECT_TRUE(mtest::sameBits(a->bodies.omega, b->bodies.omega));
        EXPECT_TRUE(mtest::sameBits(a->bodies.force, b->bodies.force));
        EXPECT_TRUE(mtest::sameBits(a->bodies.torque, b->bodies.torque));
        const auto ea = a->energySummary(), eb = b->energySummary();
        for (auto& [k, v] : ea) EXPECT_EQ(std::memcmp(&v, &eb.at(k), sizeof v), 0) << k;
        const auto& La = a->interactions;
        const auto& Lb = b->interactions;
        if (c.variant) {
            EXPECT_TRUE(mtest::sameBits(La.force, Lb.force));
            EXPECT_TRUE(mtest::sameBits(La.geom, Lb.geom));
        } else {
            for (std::size_t k = 0; k < La.size(); ++k) {
                ASSERT_EQ(std::memcmp(&La.force[3 * k], &Lb.force[3 * k], 8), 0);  // Fr
                ASSERT_EQ(std::memcmp(&La.geom[3 * k], &Lb.geom[3 * k], 8), 0);    // dr
                ASSERT_EQ(La.force[3 * k + 1], 0.0);
                ASSERT_EQ(La.force[3 * k + 2], 0.0);
                ASSERT_EQ(La.geom[3 * k + 1], 0.0);
            }
        }
        ASSERT_FALSE(mtest::sameBits(a->bodies.pos, latticeWith(30, 30, c.Ks, c.Km, true)->bodies.pos));  // it moved
    }
    // One intact link with bending makes the general kernel run.
    auto a = latticeWith(10, 10, 1000.0 / 3, 0.0, true);
    a->interactions.setParam(7, &mesolith::Material::Km, 40.0);
    a->advance(1);
    EXPECT_EQ(dynamic_cast<mesolith::LinearBond&>(*a->engines[1]).lastVariant, 3);
}

// The fracture engines (criterion, friction, collider, friction states) and the implicit
// pairwise viscosity (its C x gathered per body over the adjacency, in parallel above
// kParallelMin bodies) on a 100 x 100 lattice whose bonds break: the same bits and the same link
// states with 1 and 2 OpenMP threads.
TEST(Determinism, FractureAndViscosityDoNotDependOnThreadCount) {
    auto make = [] {
        auto s = lattice(100, 100);
        auto& L = s->interactions;
        for (std::size_t k = 0; k < L.size(); ++k) {
            L.setParam(k, &mesolith::Material::Fr0, 12.0);
            L.setParam(k, &mesolith::Material::Fs0, 6.0);
            L.setParam(k, &mesolith::Material::M0, 4.0);
            L.setParam(k, &mesolith::Material::mu_s, 0.6);
            L.setParam(k, &mesolith::Material::mu_d, 0.5);
            L.setParam(k, &mesolith::Material::Kt, L.mat(k).Ks);
        }
        L.pruneMaterials();
        s->engines.erase(s->engines.begin() + 3);  // no Cundall damping: the viscosity instead
        s->engines.insert(s->engines.begin() + 2, mtest::make("friction.Coulomb"));
        s->engines.push_back(mtest::make("damping.Pairwise", "eta", 0.5));
        s->engines.push_back(mtest::make("fracture.Combined"));
        s->engines.push_back(mtest::make("contact.Grid"));
        s->engines.push_back(mtest::make("friction.States"));
        return s;
    };
    mtest::ThreadGuard guard;
    omp_set_num_threads(1);
    auto a = make();
    ASSERT_GT(long(a->bodies.size()), mesolith::kParallelMin);
    a->advance(30);
    omp_set_num_threads(2);
    auto b = make();
    b->advance(30);
    long broken = 0;
    for (uint8_t st : a->interactions.state) broken += st != 0;
    EXPECT_GT(broken, 100) << broken;
    EXPECT_GT(a->energySummary().at("dissipated_viscous"), 0.0);
    EXPECT_TRUE(a->interactions.state == b->interactions.state);
    EXPECT_TRUE(a->interactions.i == b->interactions.i);
    expectSameBits(*a, *b);
}
