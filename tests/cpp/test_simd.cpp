// The vector kernels (core/Simd.hpp: AVX2, AVX-512) give the scalar kernels' bits: bond.Linear
// (all four kernel variants), bond.Central and integrate.Verlet, on deformed lattices with large
// rotations and bond angles (the atan2 and wrap fallbacks), broken links, theta0 and arms on
// some links, the links' outputs on and off, 1 and 2 threads, at every level this CPU supports.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/Errors.hpp"
#include "core/Reduce.hpp"
#include "core/LinkGeometry.hpp"
#include "core/Scene.hpp"
#include "core/Simd.hpp"
#include "engines/bond/CentralBond.hpp"
#include "engines/bond/LinearBond.hpp"
#include "test_util.hpp"

using namespace mesolith;
namespace {

// Restores the SIMD level when it goes out of scope.
struct LevelGuard {
    simd::Level saved = simd::active();
    ~LevelGuard() { simd::set(saved); }
};

std::vector<simd::Level> levels() {
    std::vector<simd::Level> v;
    for (int l = 0; l <= int(simd::supported()); ++l) v.push_back(simd::Level(l));
    return v;
}

// An n x n lattice (n = 60: 3600 bodies, ~10 500 links, above kParallelMin, so 2 threads split
// the links; n = 100: 10 000 bodies, so the integrator's loops run on the threads too) with Ks, Km
// as given, deformed: positions perturbed by up to 0.01, and every 11th body by up to `shake`
// (spacing 1: bond angles beyond fastAtan2's 3.6 degrees on some links), spins up to +-12 rad on
// every 5th body (psi beyond +-pi: wrapAngle's slow branch), every 7th link broken, theta0 and
// arms set on some links.
// table: the bond engine's geometry_table (auto: off at these sizes).
std::unique_ptr<Scene> deformed(double Ks, double Km, const std::string& bond, double shake, int n = 60,
                                const std::string& table = "auto") {
    auto s = std::make_unique<Scene>();
    BondParams p;
    p.Kr = 1000;
    p.Ks = Ks;
    p.Km = Km;
    IdList top, bottom;
    mtest::triangularLattice(*s, n, n, bottom, top, [&](long a, long) {
        BondParams q = p;
        q.Kr = 1000 + (a % 3);  // a few materials
        return q;
    });
    auto& b = s->bodies;
    auto& L = s->interactions;
    std::mt19937_64 g(777);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (std::size_t a = 0; a < b.size(); ++a) {
        const double d = a % 11 == 0 ? shake : 0.01;
        b.pos[2 * a] += d * U(g);
        b.pos[2 * a + 1] += d * U(g);
        b.theta[a] = (a % 5 == 0 ? 12.0 : 0.05) * U(g);
        b.vel[2 * a] = 0.05 * U(g);
        b.vel[2 * a + 1] = 0.05 * U(g);
        b.omega[a] = 0.1 * U(g);
        b.mass[a] = 1.0 + 0.3 * U(g);  // not powers of two: 1/m and tq/I round
        b.inertia[a] = 0.15 + 0.05 * U(g);
    }
    for (std::size_t k = 0; k < L.size(); k += 7) L.state[k] = uint8_t(LinkState::Departing);
    L.ensureTheta0();
    for (std::size_t k = 0; k < L.size(); k += 3) L.theta0[2 * k] = 0.3 * U(g), L.theta0[2 * k + 1] = -4.0 * U(g);
    std::vector<int64_t> ids;
    std::vector<double> arms;
    for (std::size_t k = 1; k < L.size(); k += 5) ids.push_back(int64_t(k)), arms.push_back(0.3 + 0.1 * U(g));
    L.setArms(0, ids.data(), ids.size(), arms.data(), arms.size());
    s->engines.push_back(mtest::make("integrate.Verlet"));
    s->engines.push_back(bond == "bond.Linear" ? mtest::make(bond, "reduced", true, "geometry_table", table)
                                               : mtest::make(bond, "geometry_table", table));
    s->engines.push_back(mtest::make("load.Velocity", "bodies", bottom, "dofs", std::string("xyt")));
    s->setDt(0.001);
    return s;
}

// The bond engine's geometry table (engines[1]: bond.Linear or bond.Central).
const GeometryTable& tableOf(const Scene& s) {
    if (auto* e = dynamic_cast<const LinearBond*>(s.engines[1].get())) return e->geometryTable();
    return dynamic_cast<const CentralBond&>(*s.engines[1]).geometryTable();
}

struct Snapshot {
    Column<double> pos, vel, theta, omega, force, torque, lforce, lgeom;
    std::map<std::string, double> energy;
};

Snapshot snap(const Scene& s) {
    return {s.bodies.pos, s.bodies.vel, s.bodies.theta, s.bodies.omega, s.bodies.force, s.bodies.torque,
            s.interactions.force, s.interactions.geom, s.energySummary()};
}

void expectSame(const Snapshot& a, const Snapshot& b) {
    EXPECT_TRUE(mtest::sameBits(a.pos, b.pos));
    EXPECT_TRUE(mtest::sameBits(a.vel, b.vel));
    EXPECT_TRUE(mtest::sameBits(a.theta, b.theta));
    EXPECT_TRUE(mtest::sameBits(a.omega, b.omega));
    EXPECT_TRUE(mtest::sameBits(a.force, b.force));
    EXPECT_TRUE(mtest::sameBits(a.torque, b.torque));
    EXPECT_TRUE(mtest::sameBits(a.lforce, b.lforce));
    EXPECT_TRUE(mtest::sameBits(a.lgeom, b.lgeom));
    ASSERT_EQ(a.energy.size(), b.energy.size());
    for (auto& [k, v] : a.energy) EXPECT_EQ(std::memcmp(&v, &b.energy.at(k), sizeof v), 0) << k;
}

// The scene's forces once (bond engine alone), then `steps` steps of the whole list. outputs: 0
// none, 1 the links' force only (an engine that reads it in the list: the vector kernels write
// it straight into the column, masked where links are broken), 2 force and geom (a request).
// table: the bond engine's geometry_table; tableUsed (if given): whether the last step read it.
Snapshot runAt(simd::Level level, int threads, double Ks, double Km, const std::string& bond, int outputs,
               int steps, int n, const std::string& table = "auto", bool* tableUsed = nullptr) {
    simd::set(level);
    omp_set_num_threads(threads);
    auto s = deformed(Ks, Km, bond, 0.15, n, table);
    s->linkOutputRequests = outputs == 2 ? 1 : 0;
    if (outputs == 1) s->engines.push_back(mtest::make("record.VirialStress"));
    s->computeForces();
    Snapshot first = snap(*s);
    s->advance(steps);
    if (tableUsed) *tableUsed = tableOf(*s).inUse() && tableOf(*s).entries > 0;
    Snapshot last = snap(*s);
    // Both in one snapshot: the first evaluation's forces and the state after the steps.
    last.force.insert(last.force.end(), first.force.begin(), first.force.end());
    last.torque.insert(last.torque.end(), first.torque.begin(), first.torque.end());
    last.lforce.insert(last.lforce.end(), first.lforce.begin(), first.lforce.end());
    for (auto& [k, v] : first.energy) last.energy["first." + k] = v;
    return last;
}

}  // namespace

// The test scene reaches the vector kernels' rare paths: intact links outside fastAtan2's
// small-angle test (std::atan2) and angles that wrapAngle must wrap.
TEST(Simd, TestSceneHitsTheScalarFallbacks) {
    auto s = deformed(300, 40, "bond.Linear", 0.15);
    const auto& L = s->interactions;
    const auto& b = s->bodies;
    long slowAtan = 0, wraps = 0, intact = 0;
    for (std::size_t k = 0; k < L.size(); ++k) {
        if (L.state[k] != 0) continue;
        ++intact;
        const long i = L.i[k], j = L.j[k];
        const double dx = b.pos[2 * j] - b.pos[2 * i], dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
        const double sn = L.n0[2 * k] * dy - L.n0[2 * k + 1] * dx, c = L.n0[2 * k] * dx + L.n0[2 * k + 1] * dy;
        slowAtan += !(c > 0.0 && std::fabs(sn) <= 0.0625 * c);
        const double beta = fastAtan2(sn, c);
        for (const double x : {beta - (b.theta[i] - L.theta0I(k)), beta - (b.theta[j] - L.theta0J(k))})
            wraps += x > M_PI || x <= -M_PI;
    }
    EXPECT_GT(slowAtan, 100) << "of " << intact;
    EXPECT_LT(slowAtan, intact / 4) << "of " << intact;  // most lanes take the vector path
    EXPECT_GT(wraps, 100);
    EXPECT_GT(L.size(), std::size_t(kParallelMin));
}

// Links longer than 1e30 or shorter than 1e-30 (no float seed for fastRecip there: the lanes
// are finished by the division) give the scalar bits at every level too. The lengths used lie
// beyond the float range (3e40, 1e-40), where a float seed would be 0 or inf.
TEST(Simd, ReciprocalOutsideTheSeedRangeAtEveryLevel) {
    LevelGuard lg;
    Snapshot ref;
    for (const simd::Level l : levels()) {
        SCOPED_TRACE(simd::name(l));
        simd::set(l);
        auto s = deformed(300, 40, "bond.Linear", 0.01);
        auto& b = s->bodies;
        long far = 0, near = 0;
        for (std::size_t a = 0; a < b.size(); a += 37) b.pos[2 * a] = 3e40 + double(a), ++far;
        for (std::size_t a = 500; a < b.size(); a += 41) {  // onto its neighbour (a + 1) within 1e-40
            b.pos[2 * a] = b.pos[2 * (a + 1)] + 1e-40;
            b.pos[2 * a + 1] = b.pos[2 * (a + 1) + 1];
            ++near;
        }
        s->linkOutputRequests = 1;
        s->computeForces();
        const Snapshot now = snap(*s);
        if (l == simd::Level::Scalar) {
            ref = now;
            EXPECT_GT(far + near, 100);
        } else {
            expectSame(ref, now);
        }
    }
}

// Every supported level gives the scalar level's bits: forces, torques, energies, link outputs
// and 10 steps of motion, for the four bond.Linear kernels and bond.Central, outputs on and off,
// 1 and 2 threads (and 2 threads on a lattice large enough for the integrator's threads), with
// the links' n0 and L0 read from their columns and from the geometry table (geometry_table on:
// built at the third evaluation, so read in steps 3 to 10).
TEST(Simd, EveryLevelGivesTheScalarBits) {
    LevelGuard lg;
    mtest::ThreadGuard tg;
    std::printf("SIMD levels tested: up to %s\n", simd::name(simd::supported()));
    struct Case { double Ks, Km; const char* bond; };
    for (const Case c : {Case{300, 40, "bond.Linear"}, Case{300, 0, "bond.Linear"}, Case{0, 40, "bond.Linear"},
                         Case{0, 0, "bond.Linear"}, Case{300, 40, "bond.Central"}})
        for (const int outputs : {0, 1, 2})
            for (const int threads : {1, 2}) {
                SCOPED_TRACE(testing::Message() << c.bond << " Ks " << c.Ks << " Km " << c.Km << " outputs " << outputs
                                                << " threads " << threads);
                const int n = threads == 2 && outputs == 2 && c.Ks > 0 && c.Km > 0 && c.bond[5] == 'L' ? 100 : 60;
                const Snapshot ref = runAt(simd::Level::Scalar, threads, c.Ks, c.Km, c.bond, outputs, 10, n);
                EXPECT_EQ(ref.lforce.empty(), outputs == 0);
                double fmax = 0;
                for (double f : ref.force) fmax = std::max(fmax, std::fabs(f));
                EXPECT_GT(fmax, 1.0);  // a deformed scene with real forces
                for (const simd::Level l : levels()) {
                    if (l == simd::Level::Scalar) continue;
                    SCOPED_TRACE(simd::name(l));
                    expectSame(ref, runAt(l, threads, c.Ks, c.Km, c.bond, outputs, 10, n));
                    bool used = false;
                    expectSame(ref, runAt(l, threads, c.Ks, c.Km, c.bond, outputs, 10, n, "on", &used));
                    EXPECT_TRUE(used);  // (the deformed lattice's links were bonded in place: few n0, L0)
                }
            }
}

// The geometry table follows the columns: a link's L0 changed and a link re-anchored (new n0)
// between advance() calls are read from the rebuilt table (the run keeps the bits of the run that
// reads the columns), an anchor alone (no epoch change, as friction and fracture engines anchor
// inside advance) makes the table stale, and a scene with more than 32 distinct (n0, L0) reads the
// columns. At every vector level (the scalar level has no table).
TEST(Simd, GeometryTableFollowsTheColumns) {
    LevelGuard lg;
    for (const simd::Level l : levels()) {
        if (l == simd::Level::Scalar) continue;
        SCOPED_TRACE(simd::name(l));
        simd::set(l);
        auto on = deformed(300, 40, "bond.Linear", 0.15, 60, "on");
        auto off = deformed(300, 40, "bond.Linear", 0.15, 60, "off");
        const GeometryTable& t = tableOf(*on);
        auto both = [&](auto&& f) { f(*on), f(*off); };
        both([](Scene& s) { s.advance(5); });
        EXPECT_TRUE(t.inUse());
        EXPECT_GT(t.entries, 1);
        EXPECT_LE(t.entries, GeometryTable::kMax);
        expectSame(snap(*off), snap(*on));
        // Link 10's L0 and 14 intact links' anchors changed by a script: more than 16 entries
        // (the AVX-512 lookup's second pair of registers).
        const int before = t.entries;
        std::vector<std::size_t> moved;
        for (std::size_t k = 20; moved.size() < 14; k += 37)
            if (on->interactions.state[k] == uint8_t(LinkState::Intact)) moved.push_back(k);
        both([&](Scene& s) {
            s.interactions.L0[10] *= 1.001;
            for (const std::size_t k : moved) s.interactions.anchor(s.bodies, k, 0.0);
        });
        both([](Scene& s) { s.advance(1); });
        EXPECT_FALSE(t.inUse());  // (rebuilt at the third evaluation with the new columns)
        both([](Scene& s) { s.advance(5); });
        ASSERT_TRUE(t.inUse());
        EXPECT_GT(t.entries, 16);
        EXPECT_GE(t.entries, before + 14);
        const auto& L = on->interactions;
        moved.push_back(10);
        for (const std::size_t k : moved) {
            const int e = t.index[k];
            EXPECT_EQ(std::memcmp(&t.tab[e], &L.n0[2 * k], 8), 0) << k;
            EXPECT_EQ(std::memcmp(&t.tab[GeometryTable::kMax + e], &L.n0[2 * k + 1], 8), 0) << k;
            EXPECT_EQ(std::memcmp(&t.tab[2 * GeometryTable::kMax + e], &L.L0[k], 8), 0) << k;
        }
        expectSame(snap(*off), snap(*on));
        // An anchor without an epoch change: the key changes.
        GeometryTable own;
        for (int q = 0; q < GeometryTable::kStable - 1; ++q) EXPECT_EQ(own.current(*on, true), nullptr);
        EXPECT_EQ(own.current(*on, true), &own);
        EXPECT_EQ(own.current(*on, false), nullptr);  // not wanted
        on->interactions.anchor(on->bodies, 30, 0.0);
        EXPECT_EQ(own.current(*on, true), nullptr);
        // Every 5th link anchored at its deformed direction: hundreds of distinct n0.
        both([](Scene& s) {
            for (std::size_t k = 0; k < s.interactions.size(); k += 5) s.interactions.anchor(s.bodies, k, 0.0);
        });
        both([](Scene& s) { s.advance(5); });
        EXPECT_FALSE(t.inUse());
        EXPECT_EQ(t.entries, 0);
        EXPECT_TRUE(t.index.empty());
        expectSame(snap(*off), snap(*on));
    }
}

// The links' outputs evaluated on demand (Scene::refreshLinkOutputs: bondOutputs) at every level
// are the bits the scalar kernel writes.
TEST(Simd, OnDemandLinkOutputsAtEveryLevel) {
    LevelGuard lg;
    Column<double> refF, refG;
    for (const simd::Level l : levels()) {
        simd::set(l);
        auto s = deformed(300, 40, "bond.Linear", 0.15);
        s->computeForces();
        EXPECT_TRUE(s->interactions.force.empty());
        s->refreshLinkOutputs();
        if (l == simd::Level::Scalar) {
            refF = s->interactions.force, refG = s->interactions.geom;
            EXPECT_FALSE(refF.empty());
        } else {
            EXPECT_TRUE(mtest::sameBits(refF, s->interactions.force)) << simd::name(l);
            EXPECT_TRUE(mtest::sameBits(refG, s->interactions.geom)) << simd::name(l);
        }
    }
}

// Scene::linkGeometry (one link's geom, by the bond engine's scalar kernel: what a break's stored
// energy reads) gives, for every intact link, the bits refreshLinkOutputs writes into the geom
// column (the vector kernel of the active level): every kernel variant, bond.Central, every level.
TEST(Simd, OneLinkGeometryGivesTheColumnBits) {
    LevelGuard lg;
    struct Case { double Ks, Km; const char* bond; };
    for (const Case c : {Case{300, 40, "bond.Linear"}, Case{300, 0, "bond.Linear"}, Case{0, 40, "bond.Linear"},
                         Case{0, 0, "bond.Linear"}, Case{300, 40, "bond.Central"}})
        for (const simd::Level l : levels()) {
            SCOPED_TRACE(testing::Message() << c.bond << " Ks " << c.Ks << " Km " << c.Km << " " << simd::name(l));
            simd::set(l);
            auto s = deformed(c.Ks, c.Km, c.bond, 0.15);
            s->advance(3);  // the kernel variant of a step (LinearBond::variant) and moved bodies
            std::vector<double> one;
            const auto& L = s->interactions;
            for (std::size_t k = 0; k < L.size(); ++k) {
                if (L.state[k] != uint8_t(LinkState::Intact)) continue;
                double g[3];
                s->linkGeometry(k, g);  // the columns are not current: evaluated for link k alone
                one.insert(one.end(), g, g + 3);
            }
            ASSERT_TRUE(L.geom.empty());  // none of the calls refreshed every link
            s->refreshLinkOutputs();
            std::size_t q = 0, nonzero = 0;
            for (std::size_t k = 0; k < L.size(); ++k) {
                if (L.state[k] != uint8_t(LinkState::Intact)) continue;
                for (int d = 0; d < 3; ++d, ++q) {
                    EXPECT_EQ(std::memcmp(&one[q], &L.geom[3 * k + d], sizeof(double)), 0) << k << " " << d;
                    nonzero += d == 0 && one[q] != 0.0;
                }
            }
            EXPECT_GT(nonzero, q / 6);  // a deformed state: real radial displacements
        }
}

// The vector integrator keeps the scalar one's checks: a non-finite velocity names the body,
// and the state the error leaves (every body kicked) is the same at every level.
TEST(Simd, IntegratorNamesTheNonFiniteBodyAtEveryLevel) {
    LevelGuard lg;
    Column<double> refVel;
    for (const simd::Level l : levels()) {
        SCOPED_TRACE(simd::name(l));
        simd::set(l);
        auto s = deformed(300, 40, "bond.Linear", 0.01);
        s->bodies.vel[2 * 1234 + 1] = std::nan("");
        try {
            s->advance(1);
            ADD_FAILURE() << "no InstabilityError";
        } catch (const InstabilityError& e) {
            EXPECT_TRUE(mtest::contains(e.what(), "body 1234 ")) << e.what();
        }
        // Every NaN as one value: IEEE 754 leaves the sign and payload of a NaN result open when
        // two NaNs meet, and the compiler may swap the operands of an addition (x + y), so the
        // code paths of the levels may give NaNs of either sign; the finite values must match.
        Column<double> v = s->bodies.vel;
        for (double& x : v)
            if (std::isnan(x)) x = std::numeric_limits<double>::quiet_NaN();
        if (l == simd::Level::Scalar) refVel = v;
        else EXPECT_TRUE(mtest::sameBits(refVel, v));
    }
}

// A position that is not finite is caught even where no velocity is: a free body with no links,
// at rest, moved to +inf by hand, is named at the next step at every level (the check after the
// second half kick tests the positions too, not only the velocities and spins).
TEST(Simd, IntegratorNamesTheNonFinitePositionAtEveryLevel) {
    LevelGuard lg;
    for (const simd::Level l : levels()) {
        SCOPED_TRACE(simd::name(l));
        simd::set(l);
        auto s = deformed(300, 40, "bond.Linear", 0.01);
        const std::size_t far = s->bodies.size();
        s->bodies.add(1e6, 1e6, 2.5, 1.0, 0.5);
        s->bodies.pos[2 * far] = std::numeric_limits<double>::infinity();
        try {
            s->advance(1);
            ADD_FAILURE() << "no InstabilityError";
        } catch (const InstabilityError& e) {
            EXPECT_TRUE(mtest::contains(e.what(), "body " + std::to_string(far) + " ")) << e.what();
        }
        for (std::size_t k = 0; k < 2 * far; ++k)  // the others untouched by it: all finite
            ASSERT_TRUE(std::isfinite(s->bodies.pos[k]) && std::isfinite(s->bodies.vel[k])) << k / 2;
    }
}

// integrate.Verlet keeps one 1/m and one 1/I when every body has the same mass and inertia
// (no columns): the bits of the per-body columns. Scene B is scene A plus a far, unlinked body of
// another mass (so B takes the columns); the first n bodies must agree bit for bit at every
// level, also after a script changes one body's mass between advance() calls (A must notice and
// leave the uniform path: a stale 1/m would give body 7 other bits).
TEST(Simd, UniformMassesGiveTheColumnBits) {
    LevelGuard lg;
    for (const simd::Level l : levels()) {
        SCOPED_TRACE(simd::name(l));
        simd::set(l);
        auto a = deformed(300, 40, "bond.Linear", 0.15);
        auto b = deformed(300, 40, "bond.Linear", 0.15);
        for (Scene* s : {a.get(), b.get()})
            for (std::size_t k = 0; k < s->bodies.size(); ++k) s->bodies.mass[k] = 1.3, s->bodies.inertia[k] = 0.17;
        const std::size_t n = a->bodies.size();
        b->bodies.add(1e6, 1e6, 2.5, 0.5, 0.3);
        auto first = [n](const Column<double>& v, std::size_t per) {
            return std::vector<double>(v.begin(), v.begin() + long(per * n));
        };
        auto same = [&](const char* when) {
            SCOPED_TRACE(when);
            EXPECT_TRUE(mtest::sameBits(first(a->bodies.pos, 2), first(b->bodies.pos, 2)));
            EXPECT_TRUE(mtest::sameBits(first(a->bodies.vel, 2), first(b->bodies.vel, 2)));
            EXPECT_TRUE(mtest::sameBits(first(a->bodies.omega, 1), first(b->bodies.omega, 1)));
        };
        a->advance(5), b->advance(5);
        same("uniform");
        a->bodies.mass[7] = 2.1, b->bodies.mass[7] = 2.1;
        a->advance(5), b->advance(5);
        same("one mass changed");
        double vmax = 0;
        for (double v : a->bodies.vel) vmax = std::max(vmax, std::fabs(v));
        EXPECT_GT(vmax, 0.01);  // the bodies move
    }
}

TEST(Simd, LevelNamesAndErrors) {
    LevelGuard lg;
    EXPECT_STREQ(simd::name(simd::Level::Scalar), "scalar");
    EXPECT_STREQ(simd::name(simd::Level::Avx2), "avx2");
    EXPECT_STREQ(simd::name(simd::Level::Avx512), "avx512");
    EXPECT_LE(int(simd::active()), int(simd::supported()));
    simd::set("scalar");
    EXPECT_EQ(simd::active(), simd::Level::Scalar);
    try {
        simd::set("sse9");
        ADD_FAILURE() << "no ParameterError";
    } catch (const ParameterError& e) {
        EXPECT_TRUE(mtest::contains(e.what(), "simd = 'sse9'")) << e.what();
        EXPECT_TRUE(mtest::contains(e.what(), "'scalar'")) << e.what();
    }
    EXPECT_EQ(simd::active(), simd::Level::Scalar);  // unchanged on error
    if (simd::supported() != simd::Level::Avx512) EXPECT_THROW(simd::set("avx512"), ParameterError);
}
