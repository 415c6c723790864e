// The engines around the bond law in the fracture case (doc/performance.md, "Fracture case:
// the engines around the bond law"): the list of links not intact, the fracture filter, the
// friction engines on that list, and the collider's neighbour lists with a skin. Each of them
// must give the bits of the plain algorithm.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>

#include "core/Errors.hpp"
#include "core/Scene.hpp"
#include "engines/contact/GridCollider.hpp"
#include "engines/fracture/CombinedCriterion.hpp"
#include "test_util.hpp"

using namespace mesolith;

namespace {

// A breakable nx x ny lattice (spacing 1, radius 0.5, heterogeneous strengths) crushed between
// its bottom and top rows moving toward each other at v: it fails, fragments fly and meet, the
// collider adds contacts and removes separated ones. Engines in the order of the benchmark's
// fracture case (scripts/bench/lattice.py).
std::unique_ptr<Scene> crushed(int nx, int ny, double v, double skin, long gridEvery = 1) {
    auto s = std::make_unique<Scene>();
    IdList top, bottom;
    mtest::heterogeneousLattice(*s, nx, ny, bottom, top, mtest::breakableBond(4.0, 2.0, 0.5), 3, 0.5,
                                1.5);
    s->engines.push_back(mtest::make("integrate.Verlet"));
    s->engines.push_back(mtest::make("bond.Linear"));
    s->engines.push_back(mtest::make("friction.Coulomb"));
    s->engines.push_back(mtest::make("load.Velocity", "bodies", bottom, "velocity", Vec2{0.0, v}, "dofs",
                                     std::string("xyt")));
    s->engines.push_back(mtest::make("load.Velocity", "bodies", top, "velocity", Vec2{0.0, -v}, "dofs",
                                     std::string("xyt"), "label", std::string("top")));
    s->engines.push_back(mtest::make("fracture.Combined"));
    s->engines.push_back(mtest::make("contact.Grid", "skin", skin, "every", gridEvery));
    s->engines.push_back(mtest::make("friction.States"));
    s->setDt(0.01);
    return s;
}

template <class T, class A>
bool sameVec(const std::vector<T, A>& a, const std::vector<T, A>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Every column, the energy books, the published values and the events, bit for bit.
void expectSameScene(const Scene& a, const Scene& b) {
    for (auto col : {&BodyStore::pos, &BodyStore::vel, &BodyStore::force, &BodyStore::theta, &BodyStore::omega,
                     &BodyStore::torque})
        EXPECT_TRUE(sameVec(a.bodies.*col, b.bodies.*col));
    const auto& La = a.interactions;
    const auto& Lb = b.interactions;
    EXPECT_TRUE(sameVec(La.i, Lb.i));
    EXPECT_TRUE(sameVec(La.j, Lb.j));
    EXPECT_TRUE(sameVec(La.state, Lb.state));
    EXPECT_TRUE(sameVec(La.kind, Lb.kind));
    EXPECT_TRUE(sameVec(La.material, Lb.material));
    for (auto col : {&InteractionStore::L0, &InteractionStore::n0, &InteractionStore::theta0, &InteractionStore::force,
                     &InteractionStore::geom, &InteractionStore::us0, &InteractionStore::vt, &InteractionStore::slipS,
                     &InteractionStore::slipF})
        EXPECT_TRUE(sameVec(La.*col, Lb.*col));
    EXPECT_TRUE(sameVec(La.slipValid, Lb.slipValid));
    const auto ea = a.energySummary(), eb = b.energySummary();
    ASSERT_EQ(ea.size(), eb.size());
    for (auto& [k, v] : ea) EXPECT_EQ(std::memcmp(&v, &eb.at(k), sizeof v), 0) << k;
    ASSERT_EQ(a.published.size(), b.published.size());
    for (auto& [k, v] : a.published) EXPECT_EQ(std::memcmp(&v, &b.published.at(k), sizeof v), 0) << k;
    ASSERT_EQ(a.events.size(), b.events.size());
    for (std::size_t e = 0; e < a.events.size(); ++e) {
        const LinkEvent &x = a.events[e], &y = b.events[e];
        EXPECT_TRUE(x.step == y.step && x.link == y.link && x.i == y.i && x.j == y.j && x.kind == y.kind &&
                    x.from == y.from && x.to == y.to && std::memcmp(&x.energy, &y.energy, sizeof(double)) == 0 &&
                    std::memcmp(&x.x, &y.x, sizeof(double)) == 0)
            << "event " << e;
    }
}

std::vector<int32_t> scanNotIntact(const InteractionStore& L) {
    std::vector<int32_t> out;
    for (std::size_t k = 0; k < L.size(); ++k)
        if (L.state[k] != uint8_t(LinkState::Intact)) out.push_back(int32_t(k));
    return out;
}

GridCollider& collider(Scene& s) {
    for (auto& e : s.engines)
        if (auto* g = dynamic_cast<GridCollider*>(e.get())) return *g;
    throw std::runtime_error("no collider");
}

}  // namespace

// The collider with neighbour lists (skin > 0) finds exactly the contacts of the grid search
// at every call (skin = 0), in the same order: on a crushed sample whose fragments make and
// lose hundreds of contacts, every column, the events and the published values are the same
// bits, with several skins, advanced in chunks of different sizes, and with the collider
// running every 3 steps. The lists are rebuilt less often than the collider runs (on this
// violent crush, with fragments flying and contacts removed, the larger skin pays).
TEST(ContactGrid, SkinFindsTheContactsOfTheGridSearch) {
    for (const long every : {1L, 3L}) {
        SCOPED_TRACE(testing::Message() << "every " << every);
        auto ref = crushed(14, 14, 0.05, 0.0, every);
        for (int n = 0; n < 60; ++n) ref->advance(25);
        const GridCollider& g0 = collider(*ref);
        EXPECT_GT(g0.found, 50) << g0.found;
        EXPECT_GT(g0.removed, 10) << g0.removed;
        EXPECT_EQ(g0.listBuilds, 0);
        for (const double skin : {0.02, 0.1, 0.5}) {
            SCOPED_TRACE(testing::Message() << "skin " << skin);
            auto s = crushed(14, 14, 0.05, skin, every);
            for (int n = 0; n < 100; ++n) s->advance(15);
            expectSameScene(*ref, *s);
            const GridCollider& g = collider(*s);
            EXPECT_GT(g.listBuilds, 0);
            EXPECT_LT(g.listBuilds, g.calls) << g.listBuilds;
            if (skin == 0.5) EXPECT_LT(2 * g.listBuilds, g.calls) << g.listBuilds << " of " << g.calls;
        }
    }
}

// A skin out of its range is a ParameterError that names the range.
TEST(ContactGrid, SkinIsValidated) {
    auto g = mtest::make("contact.Grid");
    for (const double bad : {-0.1, 10.5, std::nan("")}) {
        try {
            g->set("skin", Value(bad));
            FAIL() << bad;
        } catch (const ParameterError& e) {
            EXPECT_TRUE(mtest::contains(e.what(), "skin")) << e.what();
            EXPECT_TRUE(mtest::contains(e.what(), "10")) << e.what();
        }
    }
    g->set("skin", Value(0.0));
    EXPECT_EQ(std::get<double>(g->get("skin")), 0.0);
}

// Scene::nonIntactLinks is the list of the links not intact in increasing order, through
// breaks, new and removed contacts (checked after every chunk of a crushed run) and changes of
// the states from outside between advance() calls.
TEST(Scene, NonIntactLinksFollowTheStates) {
    auto s = crushed(12, 12, 0.05, 0.1);
    EXPECT_TRUE(s->nonIntactLinks().empty());
    for (int n = 0; n < 60; ++n) {
        s->advance(20);
        ASSERT_EQ(s->nonIntactLinks(), scanNotIntact(s->interactions)) << "chunk " << n;
    }
    EXPECT_GT(s->nonIntactLinks().size(), 50u);
    // From outside: a script writes states; the next advance (or invalidate) sees them.
    auto& L = s->interactions;
    std::size_t k = 0;
    while (L.state[k] != uint8_t(LinkState::Intact)) ++k;
    L.state[k] = uint8_t(LinkState::Departing);
    s->invalidate();
    EXPECT_EQ(s->nonIntactLinks(), scanNotIntact(L));
    L.state[k] = uint8_t(LinkState::Intact);
    s->advance(1);
    EXPECT_EQ(s->nonIntactLinks(), scanNotIntact(L));
}

// The epoch changes on every entry from outside (advance, invalidate, computeForces called
// directly) and is unique across scenes.
TEST(Scene, EpochChangesOnEveryEntryFromOutside) {
    auto a = crushed(4, 4, 0.0, 0.1), b = crushed(4, 4, 0.0, 0.1);
    EXPECT_NE(a->epoch(), b->epoch());
    uint64_t e = a->epoch();
    a->advance(2);
    EXPECT_NE(a->epoch(), e);
    e = a->epoch();
    a->invalidate();
    EXPECT_NE(a->epoch(), e);
    e = a->epoch();
    a->computeForces();
    EXPECT_NE(a->epoch(), e);
}

// The fracture filter only rules out links that certainly do not break: with the forces set
// near the threshold (c = 1 up to a few ulp on either side, in tension, compression, with
// shear and moment), huge, infinite and NaN values, and with one material or one per link, the
// links that break are exactly those whose criterion(), computed as the engine computes it, is
// not below 1.
TEST(Fracture, FilterKeepsTheExactDecisions) {
    for (const bool perLink : {false, true}) {
        SCOPED_TRACE(testing::Message() << "one material per link: " << perLink);
        auto s = crushed(20, 20, 0.0, 0.1);
        auto& L = s->interactions;
        std::mt19937_64 g(perLink ? 5 : 6);
        std::uniform_real_distribution<double> U(0.0, 1.0);
        if (perLink)
            for (std::size_t k = 0; k < L.size(); ++k) {
                L.setParam(k, &Material::Fs0, 1.0 + U(g));
                L.setParam(k, &Material::M0, 0.3 + U(g));
            }
        else
            for (std::size_t k = 0; k < L.size(); ++k) L.setParam(k, &Material::Fr0, 4.0);
        L.pruneMaterials();
        ASSERT_EQ(L.materials.size() == 1, !perLink);
        L.ensureOutputs();
        const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
        std::vector<uint8_t> expect(L.size(), 0);
        long nBreak = 0;
        for (std::size_t k = 0; k < L.size(); ++k) {
            const Material& m = L.mat(k);
            double Fr, Fs, M;
            const int kind = int(k % 11);
            if (kind < 6) {  // on the threshold, up to a few ulp, in tension or compression
                const double wr = kind < 3 ? 0.5 : -0.8, ws = (1 - wr) * U(g);
                Fr = wr * m.Fr0;
                Fs = (kind % 2 ? -1 : 1) * ws * m.Fs0;
                M = (1 - wr - ws) * m.M0;
                const int ulps = int(U(g) * 9) - 4;
                for (int u = 0; u < std::abs(ulps); ++u) M = std::nextafter(M, ulps > 0 ? inf : -inf);
            } else if (kind == 6) {  // far below
                Fr = -50 * m.Fr0, Fs = 0.1 * m.Fs0, M = 0.0;
            } else if (kind == 7) {  // huge compression with huge shear
                Fr = -1e300, Fs = 1e300, M = 0.0;
            } else if (kind == 8) {
                Fr = -inf, Fs = 0.0, M = 0.0;
            } else if (kind == 9) {
                Fr = U(g) < 0.5 ? nan : 0.1, Fs = 0.0, M = U(g) < 0.5 ? inf : 0.0;
            } else {  // a normal link well below
                Fr = 0.3 * m.Fr0 * U(g), Fs = 0.2 * m.Fs0 * U(g), M = 0.1 * m.M0 * U(g);
            }
            L.force[3 * k] = Fr, L.force[3 * k + 1] = Fs, L.force[3 * k + 2] = M;
            expect[k] = !(criterion(Fr, Fs, M, m.Fr0, m.Fs0, m.M0) < 1.0);
            nBreak += expect[k];
        }
        EXPECT_GT(nBreak, 100);
        EXPECT_LT(nBreak, long(L.size()) - 100);
        auto fracture = mtest::make("fracture.Combined");
        s->engines = {fracture};
        fracture->action(*s);
        for (std::size_t k = 0; k < L.size(); ++k)
            EXPECT_EQ(L.state[k] != uint8_t(LinkState::Intact), bool(expect[k])) << "link " << k;
        EXPECT_EQ(s->nonIntactLinks(), scanNotIntact(L));
    }
}

// friction.Coulomb visits only the links not intact; an intact link still gets slipValid = 0
// when a script made a sliding link intact again (it sweeps every link once per epoch), as when
// it visited every link at every call.
TEST(Friction, CoulombClearsTheSlipOfLinksMadeIntactFromOutside) {
    auto s = crushed(12, 12, 0.05, 0.1);
    auto& L = s->interactions;
    long sliding = -1;
    for (int n = 0; n < 200 && sliding < 0; ++n) {
        s->advance(10);
        for (std::size_t k = 0; k < L.size() && sliding < 0; ++k)
            if (L.state[k] == uint8_t(LinkState::Sliding) && L.slipValid[k]) sliding = long(k);
    }
    ASSERT_GE(sliding, 0);
    L.state[std::size_t(sliding)] = uint8_t(LinkState::Intact);
    s->computeForces();  // a static evaluation from outside: friction.Coulomb runs once
    EXPECT_EQ(L.slipValid[std::size_t(sliding)], 0);
}

// The engine timers (a time-stamp counter where there is one, calibrated against steady_clock)
// add up to no more than the wall time of the run and to most of it.
TEST(Scene, EngineTimersAddUpToTheWallTime) {
    auto s = crushed(20, 20, 0.05, 0.1);
    s->advance(10);
    s->resetTiming();
    const auto t0 = std::chrono::steady_clock::now();
    s->advance(1500);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double sum = 0.0;
    for (const TimingEntry& t : s->timing()) {
        EXPECT_GE(t.seconds, 0.0) << t.label;
        sum += t.seconds;
    }
    EXPECT_LE(sum, 1.02 * wall);
    EXPECT_GE(sum, 0.5 * wall);
}
