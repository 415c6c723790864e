// Unit tests of the linear lattice bond (Wang et al. 2000, eq. 1): the evaluator linearBond()
// of engines/bond/LinearBond.hpp, and the engine bond.Linear that applies it to a scene.
//
// Sign conventions (checked below, from the header comment of LinearBond.hpp and
// InteractionStore.hpp):
//   d = x_j - x_i, r = |d|, n = d/r, t = n rotated by +90 degrees;
//   psi_k = angle from body k's rotated reference direction u_k to d (counter-clockwise > 0);
//   dr = r - L0 (> 0 in tension, and Fr = Kr dr > 0 in tension);
//   ds = a_i psi_i + a_j psi_j;
//   dtheta = psi_i - psi_j = (theta_j - theta_i) - (theta_j0 - theta_i0);
//   f_j = -Fr n - Fs (a_i + a_j)/r t, f_i = -f_j, M_i = Fs a_i + M, M_j = Fs a_j - M.
// In particular theta_j = -theta_i = phi (from zero spins, positions fixed) gives
// dtheta = +2 phi (not -2 phi), M = 2 Km phi, M_i = +M, M_j = -M: both moments restoring.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "core/Errors.hpp"
#include "core/Scene.hpp"
#include "engines/bond/CentralBond.hpp"
#include "engines/bond/LinearBond.hpp"
#include "test_util.hpp"

using namespace mesolith;
using mtest::kEps;

namespace {

// Degrees of freedom of one bonded pair, in this order: x_i, y_i, x_j, y_j, theta_i, theta_j.
using Dofs = std::array<double, 6>;

struct LinkDef {
    double n0[2], theta0[2];  // bond direction and the bodies' spins at creation
    double L0, ai, aj, Kr, Ks, Km;
};

// The link as InteractionStore::bond stores it for the configuration c: the bond direction at
// creation and the bodies' spins then.
LinkDef makeLink(const Dofs& c, double L0, double ai, double Kr, double Ks, double Km) {
    const double r = std::hypot(c[2] - c[0], c[3] - c[1]);
    LinkDef l;
    l.n0[0] = (c[2] - c[0]) / r;
    l.n0[1] = (c[3] - c[1]) / r;
    l.theta0[0] = c[4];
    l.theta0[1] = c[5];
    l.L0 = L0;
    l.ai = ai;
    l.aj = L0 - ai;
    l.Kr = Kr;
    l.Ks = Ks;
    l.Km = Km;
    return l;
}

// Evaluates the bond at q the way LinearBond::action does: bondAngles() against the anchor,
// then the evaluator.
BondResult eval(const Dofs& q, const LinkDef& l) {
    double psiI, psiJ;
    bondAngles(q[2] - q[0], q[3] - q[1], l.n0[0], l.n0[1], q[4] - l.theta0[0], q[5] - l.theta0[1], psiI, psiJ);
    return linearBondFromAngles(q[2] - q[0], q[3] - q[1], psiI, psiJ, l.L0, l.ai, l.aj, l.Kr, l.Ks, l.Km);
}

// The same through the reference-vector form of the evaluator (atan2 of the rotated
// reference directions): the two forms agree to round-off.
BondResult evalVectors(const Dofs& q, const LinkDef& l) {
    const double aI = std::atan2(l.n0[1], l.n0[0]) - l.theta0[0] + q[4];
    const double aJ = std::atan2(l.n0[1], l.n0[0]) - l.theta0[1] + q[5];
    return linearBond(q[2] - q[0], q[3] - q[1], std::cos(aI), std::sin(aI), std::cos(aJ), std::sin(aJ), l.L0, l.ai,
                      l.aj, l.Kr, l.Ks, l.Km);
}

double energy(const BondResult& o) { return o.energy_r + o.energy_s + o.energy_m; }

// Generalised forces in the order of Dofs (f_i = -f_j by construction of the evaluator).
Dofs genForce(const BondResult& o) { return {-o.fjx, -o.fjy, o.fjx, o.fjy, o.ti, o.tj}; }

struct Sample {
    Dofs creation, current;
    LinkDef link;
};

// A random bonded pair: arbitrary position, direction, length, spins and arms at creation;
// then a rigid motion (any rotation, translation) plus a deformation of a few percent in
// length and up to 0.2 rad in bond direction and in each spin, so |psi| < 0.4 rad (far from
// the +-pi cut of atan2). mode: 0 all stiffnesses, 1 Kr only, 2 Ks only, 3 Km only.
Sample randomSample(std::mt19937_64& g, int mode = 0) {
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    Sample s;
    const double L0 = 1.25 + 0.75 * U(g);
    const double alpha0 = M_PI * U(g);
    auto& c = s.creation;
    c[0] = 5 * U(g);
    c[1] = 5 * U(g);
    c[2] = c[0] + L0 * std::cos(alpha0);
    c[3] = c[1] + L0 * std::sin(alpha0);
    c[4] = 10 * U(g);
    c[5] = 10 * U(g);
    const double Kr = 505 + 495 * U(g);
    double kr = Kr, ks = Kr * (0.5 + 0.5 * U(g)), km = Kr * L0 * L0 * (0.1 + 0.09 * U(g));
    if (mode == 1) ks = km = 0;
    if (mode == 2) kr = km = 0;
    if (mode == 3) kr = ks = 0;
    s.link = makeLink(c, L0, L0 * (0.5 + 0.2 * U(g)), kr, ks, km);
    const double beta = M_PI * U(g);  // rigid rotation
    const double alpha = alpha0 + beta + 0.2 * U(g), r = L0 * (1 + 0.05 * U(g));
    auto& q = s.current;
    q[0] = c[0] + U(g);
    q[1] = c[1] + U(g);
    q[2] = q[0] + r * std::cos(alpha);
    q[3] = q[1] + r * std::sin(alpha);
    q[4] = c[4] + beta + 0.2 * U(g);
    q[5] = c[5] + beta + 0.2 * U(g);
    return s;
}

// Force scale of a link: the force (or moment / L0) of a unit strain.
double forceScale(const LinkDef& l) { return l.Kr * l.L0 + l.Ks * l.L0 + l.Km / l.L0; }

// Rigid rotation by beta about (cx, cy) and translation by (tx, ty); both spins += beta.
Dofs rigid(const Dofs& c, double beta, double cx, double cy, double tx, double ty) {
    const double cb = std::cos(beta), sb = std::sin(beta);
    Dofs q;
    for (int k = 0; k < 2; ++k) {
        const double x = c[2 * k] - cx, y = c[2 * k + 1] - cy;
        q[2 * k] = cx + cb * x - sb * y + tx;
        q[2 * k + 1] = cy + sb * x + cb * y + ty;
    }
    q[4] = c[4] + beta;
    q[5] = c[5] + beta;
    return q;
}

}  // namespace

// 1(a) Forces and moments are minus the gradient of U = Kr dr^2/2 + Ks ds^2/2 + Km dtheta^2/2
// with respect to x_i, y_i, x_j, y_j, theta_i, theta_j (central differences).
TEST(BondKernel, ForcesAreMinusEnergyGradient) {
    std::mt19937_64 g(20000);
    for (int mode = 0; mode < 4; ++mode) {
        for (int n = 0; n < 50; ++n) {
            const Sample s = randomSample(g, mode);
            const BondResult o = eval(s.current, s.link);
            const Dofs f = genForce(o);
            // Total energy matches its definition from the returned deformations.
            EXPECT_DOUBLE_EQ(o.energy_r, 0.5 * s.link.Kr * o.dr * o.dr);
            EXPECT_DOUBLE_EQ(o.energy_s, 0.5 * s.link.Ks * o.ds * o.ds);
            EXPECT_DOUBLE_EQ(o.energy_m, 0.5 * s.link.Km * o.dtheta * o.dtheta);
            for (int k = 0; k < 6; ++k) {
                // Step 1e-6 (times L0 for lengths). Truncation error h^2/6 |U'''| ~ 1e-12 K
                // L0; round-off eps |U| / h ~ 2e-16 * 1e3 / 1e-6 ~ 2e-7 absolute at most,
                // i.e. ~1e-10 of the force scale (>= 500); observed worst 3e-10. Tolerance
                // 1e-8 of the force scale, while any wrong sign, factor or missing term is
                // an O(1e-2..1) error on the force scale (strains of a few percent).
                const double h = k < 4 ? 1e-6 * s.link.L0 : 1e-6;
                Dofs qp = s.current, qm = s.current;
                qp[k] += h;
                qm[k] -= h;
                const double fd = -(energy(eval(qp, s.link)) - energy(eval(qm, s.link))) / (2 * h);
                const double scale = k < 4 ? forceScale(s.link) : forceScale(s.link) * s.link.L0;
                EXPECT_NEAR(f[k], fd, 1e-8 * scale) << "mode " << mode << " sample " << n << " dof " << k;
            }
        }
    }
}

// 1(b) A rigid rotation of the pair (positions rotated about an arbitrary point and both
// spins increased by the same angle, including angles beyond pi and many turns) and a rigid
// translation leave dr, ds, dtheta and all forces zero.
TEST(BondKernel, RigidMotionGivesNoDeformationNorForce) {
    std::mt19937_64 g(7);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    const double betas[] = {0.0, 0.5, 2.9, M_PI, -M_PI, 3.3, 4.5, 2 * M_PI, -2 * M_PI + 0.1, 7.0, -7.0, 50.0, 1000.0};
    for (int n = 0; n < 20; ++n) {
        Sample s = randomSample(g);
        for (double beta : betas) {
            for (int translate = 0; translate < 2; ++translate) {
                const double tx = translate ? 123.4 : 0.0, ty = translate ? -56.7 : 0.0;
                const Dofs q = rigid(s.creation, beta, 3 * U(g), 3 * U(g), tx, ty);
                const BondResult o = eval(q, s.link);
                // Round-off: theta + beta and the rotated positions carry an error of a few
                // eps times (|theta| + |beta| + |x| + |translation|); the angles psi inherit
                // it. 8 eps times that magnitude (plus 10 for the O(10) spins and positions);
                // observed worst 0.7 eps times it.
                const double tol = 8 * kEps * (10 + std::fabs(beta) + std::fabs(tx) + std::fabs(ty));
                EXPECT_NEAR(o.dr, 0.0, tol * s.link.L0) << "beta " << beta;
                EXPECT_NEAR(o.ds, 0.0, tol * s.link.L0) << "beta " << beta;
                EXPECT_NEAR(o.dtheta, 0.0, tol) << "beta " << beta;
                const double fs = forceScale(s.link);
                EXPECT_NEAR(o.fjx, 0.0, tol * fs);
                EXPECT_NEAR(o.fjy, 0.0, tol * fs);
                EXPECT_NEAR(o.ti, 0.0, tol * fs * s.link.L0);
                EXPECT_NEAR(o.tj, 0.0, tol * fs * s.link.L0);
                EXPECT_NEAR(energy(o), 0.0, tol * tol * fs * s.link.L0);
            }
        }
    }
}

// 1(c) Balance: f_i = -f_j, and the total moment about any point vanishes:
// x_i x f_i + x_j x f_j + M_i + M_j = 0 (the kernel is rotation invariant).
TEST(BondKernel, ForceAndMomentBalance) {
    std::mt19937_64 g(42);
    for (int n = 0; n < 200; ++n) {
        const Sample s = randomSample(g);
        const Dofs& q = s.current;
        const BondResult o = eval(q, s.link);
        const Dofs f = genForce(o);
        EXPECT_EQ(f[0], -f[2]);
        EXPECT_EQ(f[1], -f[3]);
        // The force is not trivially zero (the check below would then be empty).
        ASSERT_GT(std::hypot(o.fjx, o.fjy), 1e-3);
        const double mom = (q[0] * f[1] - q[1] * f[0]) + (q[2] * f[3] - q[3] * f[2]) + f[4] + f[5];
        // About 10 roundings of terms of size |x| |f| or |M|: 8 eps times the sum of the
        // magnitudes of the terms (observed worst 0.73 eps).
        const double mag = std::fabs(q[0] * f[1]) + std::fabs(q[1] * f[0]) + std::fabs(q[2] * f[3]) +
                           std::fabs(q[3] * f[2]) + std::fabs(f[4]) + std::fabs(f[5]);
        EXPECT_NEAR(mom, 0.0, 8 * kEps * mag) << "sample " << n;
        // Equivalent form: d x f_j + M_i + M_j = 0, i.e. M_i + M_j = Fs (a_i + a_j).
        EXPECT_NEAR(o.ti + o.tj, o.Fs * (s.link.ai + s.link.aj), 8 * kEps * (std::fabs(o.ti) + std::fabs(o.tj)));
    }
}

// 1(d) Pure radial stretch (and compression): Fr = Kr dr, Fs = M = 0, f_j = -Fr n. Sign:
// Fr > 0 in tension, the force on j then points back to i.
TEST(BondKernel, PureRadialStretch) {
    const double Kr = 1000, Ks = 300, Km = 50, L0 = 2.0;
    for (double alpha : {0.0, 0.3, 1.7, -2.5, M_PI}) {
        for (double dr : {0.01, -0.02, 0.2}) {
            const Dofs c{1.0, -2.0, 1.0 + L0 * std::cos(alpha), -2.0 + L0 * std::sin(alpha), 0.4, -1.1};
            const LinkDef l = makeLink(c, L0, 0.8, Kr, Ks, Km);
            const double r = L0 + dr;
            const Dofs q{1.0, -2.0, 1.0 + r * std::cos(alpha), -2.0 + r * std::sin(alpha), 0.4, -1.1};
            const BondResult o = eval(q, l);
            // dr from r = |d| of rounded coordinates: a few eps of L0.
            EXPECT_NEAR(o.dr, dr, 8 * kEps * L0);
            EXPECT_NEAR(o.Fr, Kr * dr, 8 * kEps * Kr * L0);
            // psi = atan2 of a cross product of parallel vectors: zero up to a few eps.
            EXPECT_NEAR(o.ds, 0.0, 8 * kEps * L0);
            EXPECT_NEAR(o.dtheta, 0.0, 8 * kEps);
            EXPECT_NEAR(o.Fs, 0.0, 8 * kEps * Ks * L0);
            EXPECT_NEAR(o.M, 0.0, 8 * kEps * Km);
            EXPECT_NEAR(o.fjx, -Kr * dr * std::cos(alpha), 16 * kEps * Kr * L0);
            EXPECT_NEAR(o.fjy, -Kr * dr * std::sin(alpha), 16 * kEps * Kr * L0);
            // Tension pulls j back toward i; compression pushes it away.
            const double fjn = o.fjx * std::cos(alpha) + o.fjy * std::sin(alpha);
            EXPECT_EQ(fjn < 0, dr > 0);
        }
    }
    // Along the x axis with zero spins everything transverse is exactly zero.
    const LinkDef l = makeLink({0, 0, 1, 0, 0, 0}, 1.0, 0.5, Kr, Ks, Km);
    const BondResult o = eval({0, 0, 1.25, 0, 0, 0}, l);
    EXPECT_EQ(o.dr, 0.25);
    EXPECT_EQ(o.Fr, 250.0);
    EXPECT_EQ(o.Fs, 0.0);
    EXPECT_EQ(o.M, 0.0);
    EXPECT_EQ(o.fjx, -250.0);
    EXPECT_EQ(o.fjy, 0.0);
    EXPECT_EQ(o.ti, 0.0);
    EXPECT_EQ(o.tj, 0.0);
}

// 1(d) Pure relative rotation: positions fixed, theta_i = -phi, theta_j = +phi from zero spins.
// By the header's convention dtheta = (theta_j - theta_i) - (theta_j0 - theta_i0) = +2 phi,
// ds = a_i psi_i + a_j psi_j = (a_i - a_j) phi (zero for equal arms), M = Km dtheta,
// M_i = Fs a_i + M, M_j = Fs a_j - M (restoring: body j turned by +phi gets a negative moment).
TEST(BondKernel, PureRelativeRotation) {
    const double Kr = 1000, Ks = 300, Km = 50;
    for (double alpha : {0.0, 0.9, -2.2}) {
        for (double ai : {0.5, 0.3}) {
            for (double phi : {0.01, -0.05, 0.3}) {
                const Dofs c{0.5, 0.5, 0.5 + std::cos(alpha), 0.5 + std::sin(alpha), 0.0, 0.0};
                const LinkDef l = makeLink(c, 1.0, ai, Kr, Ks, Km);
                Dofs q = c;
                q[4] = -phi;
                q[5] = +phi;
                const BondResult o = eval(q, l);
                // Angles from atan2 of rotated unit vectors: a few eps (phi <= 0.3).
                const double tol = 16 * kEps;
                EXPECT_NEAR(o.dtheta, 2 * phi, tol);
                EXPECT_NEAR(o.ds, (ai - (1.0 - ai)) * phi, tol);
                EXPECT_NEAR(o.dr, 0.0, tol);
                EXPECT_NEAR(o.M, 2 * Km * phi, tol * Km);
                EXPECT_NEAR(o.ti, Ks * (2 * ai - 1) * phi * ai + 2 * Km * phi, tol * (Km + Ks));
                EXPECT_NEAR(o.tj, Ks * (2 * ai - 1) * phi * (1 - ai) - 2 * Km * phi, tol * (Km + Ks));
                // Restoring moments: opposite to each body's own rotation.
                EXPECT_LT(o.ti * q[4], 0.0);
                EXPECT_LT(o.tj * q[5], 0.0);
                // The header's closed form for arbitrary spins.
                Dofs q2 = c;
                q2[4] = 0.7 * phi;
                q2[5] = -1.9 * phi;
                EXPECT_NEAR(eval(q2, l).dtheta, (q2[5] - q2[4]) - (c[5] - c[4]), tol);
            }
        }
    }
}

// Same-sense rotation of both bodies by phi with positions fixed: pure shear, psi_i = psi_j =
// -phi, ds = -L0 phi, dtheta = 0; and a transverse displacement delta of j: psi = atan(delta/L0)
// for both, ds = L0 atan(delta / L0), the force on j restoring (along -t).
TEST(BondKernel, PureShear) {
    const double Kr = 1000, Ks = 300, Km = 50, L0 = 1.5, ai = 0.6;
    const double alpha = 0.4, nx = std::cos(alpha), ny = std::sin(alpha), tx = -ny, ty = nx;
    const Dofs c{0, 0, L0 * nx, L0 * ny, 0.2, -0.3};
    const LinkDef l = makeLink(c, L0, ai, Kr, Ks, Km);
    for (double phi : {0.02, -0.1}) {
        Dofs q = c;
        q[4] += phi;
        q[5] += phi;
        const BondResult o = eval(q, l);
        const double tol = 16 * kEps;  // a few roundings of O(1) angles and lengths
        EXPECT_NEAR(o.ds, -L0 * phi, tol * L0);
        EXPECT_NEAR(o.dtheta, 0.0, tol);
        EXPECT_NEAR(o.ti, Ks * o.ds * ai, tol * Ks * L0);
        EXPECT_NEAR(o.tj, Ks * o.ds * (L0 - ai), tol * Ks * L0);
        EXPECT_LT(o.ti * phi, 0.0);  // restoring
    }
    for (double delta : {0.01, -0.03}) {
        Dofs q = c;
        q[2] += delta * tx;
        q[3] += delta * ty;
        const BondResult o = eval(q, l);
        const double tol = 16 * kEps;
        EXPECT_NEAR(o.ds, L0 * std::atan(delta / L0), tol * L0);
        EXPECT_NEAR(o.dtheta, 0.0, tol);
        EXPECT_NEAR(o.dr, std::hypot(L0, delta) - L0, tol * L0);
        // Force on j along t: -Fs (ai + aj)/r, opposite to the displacement.
        const double fjt = o.fjx * tx + o.fjy * ty;
        EXPECT_LT(fjt * delta, 0.0);
        EXPECT_NEAR(fjt, -o.Fs * L0 / std::hypot(L0, delta) * std::cos(std::atan(delta / L0)) -
                             o.Fr * std::sin(std::atan(delta / L0)),
                    1e-12 * Ks * L0);
    }
}

// ---- The engine bond.Linear on a scene ------------------------------------------------------

namespace {

// Three bodies of different radii (unequal arms), bonded as a triangle with all three
// stiffnesses, then deformed and spun.
void buildTriangle(Scene& s) {
    s.bodies.add(0.0, 0.0, 1.0, 0.5, -1.0, 0.3);
    s.bodies.add(1.1, 0.1, 2.0, 0.6, -1.0, -0.2);
    s.bodies.add(0.5, 0.95, 1.5, 0.45, -1.0, 1.0);
    BondParams p;
    p.Kr = 1000;
    p.Ks = 400;
    p.Km = 60;
    s.interactions.bond(s.bodies, 0, 1, p);
    s.interactions.bond(s.bodies, 1, 2, p);
    s.interactions.bond(s.bodies, 2, 0, p, 1.2);  // prestressed: L0 differs from the distance
    s.engines.push_back(mtest::make("bond.Linear"));
    // Deform.
    const double dx[6] = {0.02, -0.01, -0.03, 0.015, 0.01, 0.04};
    for (int k = 0; k < 6; ++k) s.bodies.pos[k] += dx[k];
    s.bodies.theta[0] += 0.05;
    s.bodies.theta[1] -= 0.08;
    s.bodies.theta[2] += 0.11;
}

double sceneEnergy(Scene& s) {
    s.computeForces();
    return s.energy.strain["radial"] + s.energy.strain["shear"] + s.energy.strain["bending"];
}

}  // namespace

// The engine gathers exactly minus the gradient of the ledger's strain energy onto every body
// (this also checks that the engine builds its reference directions consistently with
// InteractionStore::bond, and that arms follow the radii).
TEST(BondEngine, BodyForcesAreMinusStrainEnergyGradient) {
    Scene s;
    buildTriangle(s);
    s.computeForces();
    const std::vector<double> F(s.bodies.force.begin(), s.bodies.force.end()), T(s.bodies.torque.begin(), s.bodies.torque.end());
    // Arms in proportion to the radii.
    EXPECT_DOUBLE_EQ(s.interactions.armI(0), s.interactions.L0[0] * 0.5 / 1.1);
    EXPECT_EQ(s.interactions.L0[2], 1.2);
    for (std::size_t b = 0; b < 3; ++b) {
        for (int k = 0; k < 3; ++k) {
            double& q = k < 2 ? s.bodies.pos[2 * b + k] : s.bodies.theta[b];
            const double q0 = q, h = 1e-6;
            q = q0 + h;
            const double up = sceneEnergy(s);
            q = q0 - h;
            const double um = sceneEnergy(s);
            q = q0;
            const double fd = -(up - um) / (2 * h);
            const double an = k < 2 ? F[2 * b + k] : T[b];
            // As in BondKernel.ForcesAreMinusEnergyGradient: FD error ~1e-10 of the force
            // scale Kr L0 ~ 1e3 here; tolerance 1e-8 of it.
            EXPECT_NEAR(an, fd, 1e-5) << "body " << b << " dof " << k;
        }
    }
    // Per link results equal the kernel's (at the unperturbed state again). No engine reads
    // them: evaluated on demand (Scene::refreshLinkOutputs).
    s.computeForces();
    EXPECT_TRUE(mtest::sameBits(s.bodies.force, F));
    EXPECT_TRUE(s.interactions.force.empty());
    s.refreshLinkOutputs();
    const auto& L = s.interactions;
    for (std::size_t k = 0; k < L.size(); ++k) {
        const long i = L.i[k], j = L.j[k];
        const double dx = s.bodies.pos[2 * j] - s.bodies.pos[2 * i], dy = s.bodies.pos[2 * j + 1] - s.bodies.pos[2 * i + 1];
        double psiI, psiJ;
        bondAngles(dx, dy, L.n0[2 * k], L.n0[2 * k + 1], s.bodies.theta[i] - L.theta0I(k),
                   s.bodies.theta[j] - L.theta0J(k), psiI, psiJ);
        const BondResult o =
            linearBondFromAngles(dx, dy, psiI, psiJ, L.L0[k], L.armI(k), L.armJ(k), L.mat(k).Kr, L.mat(k).Ks, L.mat(k).Km);
        EXPECT_EQ(L.force[3 * k], o.Fr);
        EXPECT_EQ(L.force[3 * k + 1], o.Fs);
        EXPECT_EQ(L.force[3 * k + 2], o.M);
        EXPECT_EQ(L.geom[3 * k], o.dr);
        EXPECT_EQ(L.geom[3 * k + 1], o.ds);
        EXPECT_EQ(L.geom[3 * k + 2], o.dtheta);
    }
    // Total force and total moment about the origin vanish (round-off of terms ~1e2).
    double fx = 0, fy = 0, m = 0;
    for (std::size_t b = 0; b < 3; ++b) {
        fx += F[2 * b];
        fy += F[2 * b + 1];
        m += s.bodies.pos[2 * b] * F[2 * b + 1] - s.bodies.pos[2 * b + 1] * F[2 * b] + T[b];
    }
    EXPECT_NEAR(fx, 0.0, 1e-12);
    EXPECT_NEAR(fy, 0.0, 1e-12);
    EXPECT_NEAR(m, 0.0, 1e-12);
}

// A rigid rotation of a bonded triangle (any angle, about any point) leaves the engine's
// forces, moments, deformations and strain energy zero.
TEST(BondEngine, RigidRotationOfSceneGivesNoForce) {
    for (double beta : {0.0, 0.7, M_PI, 4.0, -5.5, 12.0, 300.0}) {  // 0: just bonded, only translated
        Scene s;
        s.bodies.add(0.0, 0.0, 1.0, 0.5, -1.0, 0.3);
        s.bodies.add(1.0, 0.0, 1.0, 0.5, -1.0, -2.0);
        s.bodies.add(0.5, 0.8660254037844386, 1.0, 0.5, -1.0, 5.0);
        BondParams p;
        p.Kr = 1000;
        p.Ks = 400;
        p.Km = 60;
        s.interactions.bond(s.bodies, 0, 1, p);
        s.interactions.bond(s.bodies, 1, 2, p);
        s.interactions.bond(s.bodies, 0, 2, p);
        s.engines.push_back(mtest::make("bond.Linear"));
        const double cb = std::cos(beta), sb = std::sin(beta), cx = 2.0, cy = -1.0;
        for (int b = 0; b < 3; ++b) {
            const double x = s.bodies.pos[2 * b] - cx, y = s.bodies.pos[2 * b + 1] - cy;
            s.bodies.pos[2 * b] = cx + cb * x - sb * y + 10.0;
            s.bodies.pos[2 * b + 1] = cy + sb * x + cb * y - 3.0;
            s.bodies.theta[b] += beta;
        }
        s.computeForces();
        s.refreshLinkOutputs();
        // Round-off: as in BondKernel.RigidMotionGivesNoDeformationNorForce, 16 eps times the
        // size of the angles and coordinates involved (|beta| + ~20).
        const double tol = 16 * kEps * (20 + std::fabs(beta));
        for (double g : s.interactions.geom) EXPECT_NEAR(g, 0.0, tol) << "beta " << beta;
        for (double f : s.bodies.force) EXPECT_NEAR(f, 0.0, tol * 1400) << "beta " << beta;
        for (double t : s.bodies.torque) EXPECT_NEAR(t, 0.0, tol * 1400) << "beta " << beta;
        EXPECT_NEAR(s.energy.strain["radial"] + s.energy.strain["shear"] + s.energy.strain["bending"], 0.0,
                    tol * tol * 1400);
    }
}

// Links not in state A (intact) carry no force.
TEST(BondEngine, NonIntactLinksCarryNoForce) {
    Scene s;
    buildTriangle(s);
    s.interactions.state[0] = uint8_t(LinkState::Departing);
    s.interactions.state[1] = uint8_t(LinkState::Departing);
    s.interactions.state[2] = uint8_t(LinkState::Departing);
    s.computeForces();
    s.refreshLinkOutputs();
    for (double f : s.bodies.force) EXPECT_EQ(f, 0.0);
    for (double t : s.bodies.torque) EXPECT_EQ(t, 0.0);
    EXPECT_EQ(s.interactions.force.size(), 9u);
    for (double f : s.interactions.force) EXPECT_EQ(f, 0.0);
    EXPECT_EQ(s.energy.strain["radial"], 0.0);
}


// fastRecip, the bond loop's 1/r (a float seed and two Newton steps), against 1/r in long
// double: within 1.5 ulp of the double 1/r (its error analysis gives 1.25: the float seed's
// 2^-23 is squared twice, leaving the rounding of 1 - r x and of the last sum; a correctly
// rounded quotient is within 0.5); outside [1e-30, 1e30], and at 0, inf and NaN, the division.
TEST(BondKernel, FastReciprocal) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> e10(-30.0, 30.0), mant(1.0, 2.0);
    double worst = 0.0;
    for (int n = 0; n < 2000000; ++n) {
        const double r = n % 2 ? std::pow(10.0, e10(rng)) : std::ldexp(mant(rng), int(e10(rng) * 3.3));
        const double q = 1.0 / r, ulp = std::nextafter(q, HUGE_VAL) - q;
        const double err = double(std::fabs((long double)fastRecip(r) - 1.0L / (long double)r)) / ulp;
        worst = std::max(worst, err);
        ASSERT_LE(err, 1.5) << r;
    }
    EXPECT_GT(worst, 0.5);  // it is not the division (which would be within 0.5)
    for (double r : {0.0, -0.0, 1e-31, 1e31, 1e-300, 1e300, 5e-324, HUGE_VAL, -1.0, -2.5e10})
        EXPECT_EQ(fastRecip(r), 1.0 / r) << r;
    EXPECT_TRUE(std::isnan(fastRecip(std::nan(""))));
}

// The fast path of the bond angle agrees with atan2 to an ulp or two (|s| <= c/8), and the
// wrapped angle lies in (-pi, pi] and differs from the input by a multiple of 2 pi.
TEST(BondKernel, FastAngleAndWrap) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int n = 0; n < 100000; ++n) {
        const double c = 0.1 + std::fabs(u(rng)) * 10.0, s = u(rng) * 0.125 * c * (n % 2 ? 1.0 : 1e-6);
        const double exact = std::atan2(s, c), fast = fastAtan2(s, c);
        EXPECT_LE(std::fabs(fast - exact), 4e-16 * std::fabs(exact) + 1e-300) << s << " " << c;
    }
    for (double x : {0.0, 1.0, -3.0, 3.2, -3.2, 7.0, 100.0, -1000.0, 3.14159265358979323846, -3.14159265358979323846}) {
        const double w = wrapAngle(x);
        EXPECT_GT(w, -3.14159265358979323846);
        EXPECT_LE(w, 3.14159265358979323846);
        const double turns = (x - w) / (2.0 * 3.14159265358979323846);
        EXPECT_NEAR(turns, std::round(turns), 1e-12) << x;
    }
}

// The engine's angle path (anchor direction and spin offsets) and the reference-vector form
// of the evaluator agree for random configurations (relative 1e-12: different round-off).
TEST(BondKernel, AnchorAndVectorFormsAgree) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int n = 0; n < 1000; ++n) {
        Dofs c{u(rng), u(rng), 4.0 + u(rng), u(rng), 3.0 * u(rng), 3.0 * u(rng)};
        LinkDef l = makeLink(c, 4.0, 2.0, 1000.0, 300.0, 2000.0);
        Dofs q = c;
        for (int k = 0; k < 6; ++k) q[k] += 0.05 * u(rng);
        const BondResult a = eval(q, l), b = evalVectors(q, l);
        EXPECT_NEAR(a.Fs, b.Fs, 1e-9 * (1.0 + std::fabs(b.Fs)));
        EXPECT_NEAR(a.M, b.M, 1e-9 * (1.0 + std::fabs(b.M)));
        EXPECT_NEAR(a.fjx, b.fjx, 1e-9 * (1.0 + std::fabs(b.fjx)));
        EXPECT_NEAR(a.tj, b.tj, 1e-9 * (1.0 + std::fabs(b.tj)));
    }
}

// bond.Central's evaluator: the force is minus the gradient of Kr dr^2/2, along the bond.
TEST(CentralBondKernel, ForceIsMinusEnergyGradientAlongTheBond) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int n = 0; n < 200; ++n) {
        const double dx = 4.0 + 0.3 * u(rng), dy = 0.3 * u(rng), L0 = 4.0, Kr = 1000.0, h = 1e-6;
        const BondResult o = centralBond(dx, dy, L0, Kr);
        const double gx = (centralBond(dx + h, dy, L0, Kr).energy_r - centralBond(dx - h, dy, L0, Kr).energy_r) / (2 * h);
        const double gy = (centralBond(dx, dy + h, L0, Kr).energy_r - centralBond(dx, dy - h, L0, Kr).energy_r) / (2 * h);
        // Central differences of a quadratic-in-r energy: error ~h^2 * 1e3, far below 1e-6.
        EXPECT_NEAR(o.fjx, -gx, 1e-6);
        EXPECT_NEAR(o.fjy, -gy, 1e-6);
        EXPECT_NEAR(o.fjx * dy - o.fjy * dx, 0.0, 1e-9);  // central: no moment about i
        EXPECT_EQ(o.ti, 0.0);
        EXPECT_EQ(o.tj, 0.0);
        EXPECT_EQ(o.Fs, 0.0);
    }
}
