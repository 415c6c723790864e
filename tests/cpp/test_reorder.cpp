// Body order and link compaction (core/Reorder.cpp): stable ids, Scene::reorderBodies (every
// column permuted, links re-sorted, engine groups remapped), the curve orders, checkpoints of
// a reordered scene, and Scene::compactLinks (departed bonds parked outside the store and
// returned before they touch again) leaving the run bitwise the same.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <random>

#include "core/Checkpoint.hpp"
#include "test_util.hpp"

using namespace mesolith;

namespace {

// A breakable triangular lattice nx x ny under axial compression (rows moved toward each
// other) with the fracture engines: criterion 7, friction, collider, friction states.
std::unique_ptr<Scene> fractureScene(int nx, int ny, bool viscous = false) {
    auto s = std::make_unique<Scene>();
    IdList top, bottom;
    mtest::heterogeneousLattice(*s, nx, ny, bottom, top, mtest::breakableBond(5.0, 2.5, 0.4), 7, 0.6,
                                1.4);
    s->engines.push_back(mtest::make("integrate.Verlet"));
    s->engines.push_back(mtest::make("load.Velocity", "bodies", bottom, "dofs", std::string("xyt"), "velocity",
                                     Vec2{0.0, 0.02}));
    s->engines.push_back(mtest::make("bond.Linear"));
    s->engines.push_back(mtest::make("friction.Coulomb"));
    s->engines.push_back(mtest::make("load.Velocity", "bodies", top, "dofs", std::string("xyt"), "velocity",
                                     Vec2{0.0, -0.02}, "label", std::string("top")));
    if (viscous) s->engines.push_back(mtest::make("damping.Pairwise", "eta", 0.3));
    s->engines.push_back(mtest::make("fracture.Combined"));
    s->engines.push_back(mtest::make("contact.Grid"));
    s->engines.push_back(mtest::make("friction.States"));
    s->setDt(0.005);
    return s;
}

// A chain of n bodies along a wavy line, neighbours bonded: every body has at most two links,
// so its force sum 0 + c1 + c2 is the same bits in either order (IEEE addition commutes).
std::unique_ptr<Scene> chainScene(int n) {
    auto s = std::make_unique<Scene>();
    for (int k = 0; k < n; ++k) s->bodies.add(k * 1.0, 0.1 * std::sin(0.7 * k), 1.0, 0.5);
    BondParams p;
    p.Kr = 1000;
    p.Ks = 300;
    p.Km = 40;
    for (int k = 0; k + 1 < n; ++k) s->interactions.bond(s->bodies, k, k + 1, p);
    s->engines.push_back(mtest::make("integrate.Verlet"));
    s->engines.push_back(mtest::make("load.Velocity", "bodies", IdList{0}, "dofs", std::string("xyt")));
    s->engines.push_back(mtest::make("bond.Linear"));
    s->engines.push_back(mtest::make("load.Velocity", "bodies", IdList{long(n - 1)}, "dofs", std::string("xyt"),
                                     "velocity", Vec2{0.01, 0.02}, "omega", 0.001));
    s->setDt(0.01);
    return s;
}

std::vector<int64_t> shuffled(std::size_t n, unsigned seed) {
    std::vector<int64_t> o(n);
    std::iota(o.begin(), o.end(), int64_t(0));
    std::mt19937_64 g(seed);
    std::shuffle(o.begin(), o.end(), g);
    return o;
}

// Rows in b of the bodies of a, by id.
std::vector<int64_t> rowsInB(const Scene& a, const Scene& b) {
    return b.bodies.rowsOf(a.bodies.ids().data(), a.bodies.size());
}

// Max |a - b| over a per-body column of width w, b mapped by id.
double maxDiff(const Scene& a, const Scene& b, const Column<double>& ca, const Column<double>& cb, int w) {
    const auto r = rowsInB(a, b);
    double d = 0.0;
    for (std::size_t k = 0; k < a.bodies.size(); ++k)
        for (int c = 0; c < w; ++c) d = std::max(d, std::fabs(ca[w * k + c] - cb[w * std::size_t(r[k]) + c]));
    return d;
}

bool sameBitsById(const Scene& a, const Scene& b, const Column<double>& ca, const Column<double>& cb, int w) {
    const auto r = rowsInB(a, b);
    for (std::size_t k = 0; k < a.bodies.size(); ++k)
        if (std::memcmp(&ca[w * k], &cb[w * std::size_t(r[k])], w * sizeof(double)) != 0) return false;
    return true;
}

using mtest::brokenBonds;
using mtest::expectSameColumns;

}  // namespace

TEST(Ids, BodiesAndLinksGetTheirCreationIndex) {
    auto s = chainScene(5);
    for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(s->bodies.ids()[k], int64_t(k));
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(s->interactions.ids()[k], int64_t(k));
    const int64_t ids[] = {3, 0};
    EXPECT_EQ(s->bodies.rowsOf(ids, 2), (std::vector<int64_t>{3, 0}));
    const int64_t bad[] = {7};
    EXPECT_THROW(s->bodies.rowsOf(bad, 1), ParameterError);
    s->reorderBodies({4, 3, 2, 1, 0});
    EXPECT_EQ(s->bodies.ids(), (std::vector<int64_t>{4, 3, 2, 1, 0}));
    EXPECT_EQ(s->bodies.rowsOf(ids, 2), (std::vector<int64_t>{1, 4}));
    EXPECT_THROW(s->bodies.rowsOf(bad, 1), ParameterError);
    // A body added after a reorder gets the next id.
    s->bodies.add(10, 10, 1, 0.5);
    EXPECT_EQ(s->bodies.ids().back(), 5);
}

TEST(Reorder, BadOrdersAreParameterErrorsAndChangeNothing) {
    auto s = chainScene(4);
    const auto pos = s->bodies.pos;
    EXPECT_THROW(s->reorderBodies({0, 1, 2}), ParameterError);
    EXPECT_THROW(s->reorderBodies({0, 1, 2, 2}), ParameterError);
    EXPECT_THROW(s->reorderBodies({0, 1, 2, 4}), ParameterError);
    EXPECT_THROW(s->reorderBodies({0, 1, 2, -1}), ParameterError);
    EXPECT_THROW(s->curveOrder("peano"), ParameterError);
    EXPECT_TRUE(mtest::sameBits(pos, s->bodies.pos));
    s->bodies.pos[0] = std::nan("");
    EXPECT_THROW(s->curveOrder("hilbert"), ParameterError);
}

TEST(Reorder, LinksFollowTheirBodiesAndAreSortedByBody) {
    auto s = fractureScene(8, 8);
    const auto before = s->interactions;
    const auto bid = s->bodies.ids();
    const auto order = s->curveOrder("hilbert");
    const auto linkRow = s->reorderBodies(order);
    const auto& L = s->interactions;
    ASSERT_EQ(L.size(), before.size());
    for (std::size_t k = 0; k < L.size(); ++k) {
        const std::size_t r = std::size_t(linkRow[k]);
        // The same bodies (by id), the same roles i / j, the same columns.
        EXPECT_EQ(s->bodies.ids()[L.i[r]], bid[before.i[k]]);
        EXPECT_EQ(s->bodies.ids()[L.j[r]], bid[before.j[k]]);
        EXPECT_EQ(L.ids()[r], before.ids()[k]);
        EXPECT_EQ(L.L0[r], before.L0[k]);
        EXPECT_EQ(L.n0[2 * r + 1], before.n0[2 * k + 1]);
        EXPECT_EQ(L.material[r], before.material[k]);
    }
    for (std::size_t k = 1; k < L.size(); ++k) {
        const auto key = [&](std::size_t q) {
            return std::make_pair(std::min(L.i[q], L.j[q]), std::max(L.i[q], L.j[q]));
        };
        EXPECT_LT(key(k - 1), key(k));
    }
    // The curve keeps neighbours close: the mean |i - j| of the links is small.
    double gap = 0;
    for (std::size_t k = 0; k < L.size(); ++k) gap += std::abs(L.i[k] - L.j[k]);
    EXPECT_LT(gap / double(L.size()), 8.0);
}

TEST(Reorder, EngineGroupsActOnTheSameBodies) {
    auto s = chainScene(6);
    s->reorderBodies({5, 2, 4, 0, 3, 1});  // old body 0 -> row 3, old 5 -> row 0
    EXPECT_EQ(std::get<IdList>(s->engines[1]->get("bodies")), IdList{3});
    EXPECT_EQ(std::get<IdList>(s->engines[3]->get("bodies")), IdList{0});
    s->advance(10);
    EXPECT_EQ(s->bodies.vel[2 * 0], 0.01);  // the moving end (id 5) moves
    EXPECT_EQ(s->bodies.vel[2 * 3], 0.0);   // the fixed end (id 0) stays
}

TEST(Reorder, ChainRunIsBitwiseTheSameMappedById) {
    auto a = chainScene(40);
    auto b = chainScene(40);
    b->reorderBodies(shuffled(40, 3));
    a->advance(2000);
    b->advance(2000);
    EXPECT_TRUE(sameBitsById(*a, *b, a->bodies.pos, b->bodies.pos, 2));
    EXPECT_TRUE(sameBitsById(*a, *b, a->bodies.vel, b->bodies.vel, 2));
    EXPECT_TRUE(sameBitsById(*a, *b, a->bodies.theta, b->bodies.theta, 1));
    EXPECT_TRUE(sameBitsById(*a, *b, a->bodies.force, b->bodies.force, 2));
    // Energies are sums over links in chunks: the same to round-off.
    const auto ea = a->energySummary(), eb = b->energySummary();
    for (auto& [k, v] : ea) EXPECT_NEAR(v, eb.at(k), 1e-12 * (1.0 + std::fabs(v))) << k;
}

TEST(Reorder, FractureRunIsTheSameToRoundOff) {
    // Bodies with up to six links: their force sums are added in another order after the
    // reorder (round-off, ~1e-16 relative per step), which a fracture run may amplify near a
    // break; before the sample fails the runs agree closely.
    auto a = fractureScene(12, 12);
    auto b = fractureScene(12, 12);
    b->reorderBodies(b->curveOrder("hilbert"));
    a->advance(800);  // 92 bonds broken; the positions differ by 3e-13 (1e-14 before the first break)
    b->advance(800);
    EXPECT_GT(brokenBonds(*a), 50);
    EXPECT_EQ(brokenBonds(*a), brokenBonds(*b));
    EXPECT_LT(maxDiff(*a, *b, a->bodies.pos, b->bodies.pos, 2), 1e-9);
    EXPECT_LT(maxDiff(*a, *b, a->bodies.vel, b->bodies.vel, 2), 1e-9);
    const auto ea = a->energySummary(), eb = b->energySummary();
    for (auto& [k, v] : ea) EXPECT_NEAR(v, eb.at(k), 1e-8 * (1.0 + std::fabs(v))) << k;
    // Events name links and bodies by id: the same events (within a step they come in link
    // order, which the reorder changed: compared sorted by (step, link)).
    auto sorted = [](std::vector<LinkEvent> e) {
        std::sort(e.begin(), e.end(), [](const LinkEvent& x, const LinkEvent& y) {
            return std::make_pair(x.step, x.link) < std::make_pair(y.step, y.link);
        });
        return e;
    };
    const auto ev = sorted(a->events), fv = sorted(b->events);
    ASSERT_EQ(ev.size(), fv.size());
    for (std::size_t k = 0; k < ev.size(); ++k) {
        EXPECT_EQ(ev[k].link, fv[k].link);
        EXPECT_EQ(ev[k].i, fv[k].i);
        EXPECT_EQ(ev[k].j, fv[k].j);
        EXPECT_EQ(ev[k].kind, fv[k].kind);
    }
}

TEST(Reorder, CheckpointOfAReorderedSceneRoundTripsBitwise) {
    auto a = fractureScene(8, 8);
    a->reorderBodies(a->curveOrder("morton"));
    a->advance(150);
    const std::string bytes = a->checkpoint().bytes();
    Scene b;
    b.restore(Checkpoint::fromBytes(bytes));
    expectSameColumns(a->bodies, b.bodies, "body");
    expectSameColumns(a->interactions, b.interactions, "link");
    EXPECT_EQ(b.bodies.nextId, a->bodies.nextId);
    EXPECT_EQ(b.interactions.nextId, a->interactions.nextId);
    a->advance(100);
    b.advance(100);
    expectSameColumns(a->bodies, b.bodies, "body");
}

TEST(Reorder, CheckpointsWithoutIdsLoadWithIdEqualToRow) {
    auto a = fractureScene(6, 6);
    a->advance(20);
    const Checkpoint good = Checkpoint::fromBytes(a->checkpoint().bytes());
    CheckpointWriter w;
    for (auto& n : good.names()) {
        if (n == "bodies/id" || n == "links/id" || n == "bodies/next_id" || n == "links/next_id") continue;
        const auto& arr = good.array(n);
        w.rawCopy(n, arr.type, arr.shape, good.raw(arr), arr.size);
    }
    Scene b;
    b.restore(Checkpoint::fromBytes(w.bytes()));
    for (std::size_t k = 0; k < b.bodies.size(); ++k) EXPECT_EQ(b.bodies.ids()[k], int64_t(k));
    for (std::size_t k = 0; k < b.interactions.size(); ++k) EXPECT_EQ(b.interactions.ids()[k], int64_t(k));
    EXPECT_EQ(b.bodies.nextId, int64_t(b.bodies.size()));
    // Duplicate ids are refused.
    CheckpointWriter w2;
    for (auto& n : good.names()) {
        const auto& arr = good.array(n);
        std::string data(good.raw(arr), arr.size);
        if (n == "bodies/id") std::memcpy(&data[8], &data[0], 8);
        w2.rawCopy(n, arr.type, arr.shape, data.data(), data.size());
    }
    Scene c;
    EXPECT_THROW(c.restore(Checkpoint::fromBytes(w2.bytes())), CheckpointError);
}

namespace {

std::unique_ptr<Scene> compactingScene(int nx, int ny, long every, bool viscous = true) {
    auto s = fractureScene(nx, ny, viscous);
    if (every > 0)
        for (auto& e : s->engines)
            if (e->info().name == std::string("contact.Grid")) e->set("compact_every", Value(every));
    return s;
}

// Every column but vt (friction.States refreshes the tangential velocity of every broken link
// at each call; a parked link keeps its last one, which nothing reads while it departs: the
// first check after it touches again overwrites it), by id.
void expectSameLinks(Scene& a, Scene& b) {
    a.returnParkedLinks(true);
    b.returnParkedLinks(true);
    ASSERT_EQ(a.interactions.size(), b.interactions.size());
    a.interactions.forEachColumn([&](const char* n, auto& col, std::size_t) {
        if (std::string(n) == "vt") return;
        b.interactions.forEachColumn([&](const char* m, auto& c2, std::size_t) {
            if (std::string(m) != n) return;
            EXPECT_TRUE(col.size() == c2.size() &&
                        (col.empty() || std::memcmp(col.data(), c2.data(), col.size() * sizeof(col[0])) == 0))
                << "link column " << n;
        });
    });
}

void expectSameBodies(Scene& a, Scene& b) { expectSameColumns(a.bodies, b.bodies, "body"); }

}  // namespace

TEST(Compaction, RunIsBitwiseTheSameAndLinksComeBack) {
    auto a = compactingScene(12, 12, 0);
    auto b = compactingScene(12, 12, 5);
    std::size_t maxParked = 0;
    for (int k = 0; k < 30; ++k) {
        a->advance(50);
        b->advance(50);
        maxParked = std::max(maxParked, b->parkedLinks.size());
        EXPECT_EQ(a->interactions.size(), b->interactions.size() + b->parkedLinks.size());
    }
    EXPECT_GT(maxParked, 20u);
    expectSameBodies(*a, *b);
    // Strain energies are chunked sums over the links in the store: the same to round-off.
    const auto ea = a->energySummary(), eb = b->energySummary();
    for (auto& [k, v] : ea) EXPECT_NEAR(v, eb.at(k), 1e-12 * (1.0 + std::fabs(v))) << k;
    ASSERT_EQ(a->events.size(), b->events.size());
    for (std::size_t k = 0; k < a->events.size(); ++k) {
        EXPECT_EQ(a->events[k].link, b->events[k].link);
        EXPECT_EQ(a->events[k].step, b->events[k].step);
        EXPECT_EQ(std::memcmp(&a->events[k].energy, &b->events[k].energy, sizeof(double)), 0);
    }
    expectSameLinks(*a, *b);
}

TEST(Compaction, ExplicitCompactionKeepsEngineGroupsAndCheckpointsHoldEveryLink) {
    auto a = compactingScene(12, 12, 0);
    a->advance(1000);
    const std::size_t n = a->interactions.size();
    const std::size_t parked = a->compactLinks();
    EXPECT_GT(parked, 0u);
    EXPECT_EQ(a->interactions.size() + a->parkedLinks.size(), n);
    EXPECT_EQ(a->compactLinks(), 0u);  // nothing more to park at the same state
    for (std::size_t k = 0; k < a->interactions.size(); ++k)  // store order kept
        if (k) EXPECT_LT(a->interactions.rank[k - 1], a->interactions.rank[k]);
    // A checkpoint returns the parked links and restarts bitwise.
    const std::string bytes = a->checkpoint().bytes();
    EXPECT_EQ(a->parkedLinks.size(), 0u);
    EXPECT_EQ(a->interactions.size(), n);
    EXPECT_FALSE(a->interactions.ranked);
    Scene b;
    b.restore(Checkpoint::fromBytes(bytes));
    a->compactLinks();
    b.compactLinks();
    a->advance(300);
    b.advance(300);
    expectSameBodies(*a, b);
    expectSameLinks(*a, b);
}

TEST(Compaction, ReorderReturnsParkedLinksFirst) {
    auto a = compactingScene(10, 10, 1, false);
    a->advance(1000);
    ASSERT_GT(a->parkedLinks.size(), 0u);
    const std::size_t total = a->interactions.size() + a->parkedLinks.size();
    const std::size_t before = a->interactions.size();
    const auto linkRow = a->reorderBodies(a->curveOrder("hilbert"));
    EXPECT_EQ(a->parkedLinks.size(), 0u);
    EXPECT_EQ(a->interactions.size(), total);
    EXPECT_EQ(linkRow.size(), before);
    a->advance(200);  // and it goes on (parking again)
    EXPECT_GT(a->linksParkedTotal, 0);
}

TEST(Determinism, CompactedAndReorderedRunsAreTheSameWithOneAndTwoThreads) {
    mtest::ThreadGuard guard;
    auto run = [](int threads) {
        omp_set_num_threads(threads);
        auto s = compactingScene(14, 14, 3);
        s->reorderBodies(s->curveOrder("hilbert"));
        s->advance(1200);
        return s;
    };
    auto a = run(1);
    auto b = run(2);
    expectSameBodies(*a, *b);
    EXPECT_EQ(a->energySummary(), b->energySummary());
    expectSameLinks(*a, *b);
}

// A broken bond pulled apart (parked), then pushed back until the pair touches again: it
// returns before it touches, to its place between the other links of its body, and the run
// (contact, friction states) is the same bits as without compaction.
TEST(Compaction, ParkedBondReturnsBeforeItTouches) {
    auto make = [](long every) {
        auto s = std::make_unique<Scene>();
        auto& b = s->bodies;
        b.add(0, 0, 1, 0.5);
        b.add(1, 0, 1, 0.5);
        b.add(2, 0, 1, 0.5);
        b.add(0.5, std::sqrt(3.0) / 2, 1, 0.5);
        BondParams strong;
        strong.Kr = 1000;
        strong.Ks = 300;
        strong.Km = 40;
        strong.mu_s = 0.6;
        strong.mu_d = 0.4;
        BondParams weak = strong;
        weak.Fr0 = 1.0;
        s->interactions.bond(b, 0, 1, strong);
        s->interactions.bond(b, 1, 2, weak);  // rank 1, between the others of body 1
        s->interactions.bond(b, 1, 3, strong);
        s->interactions.bond(b, 0, 3, strong);
        s->engines.push_back(mtest::make("integrate.Verlet"));
        s->engines.push_back(mtest::make("load.Velocity", "bodies", IdList{0}, "dofs", std::string("xyt")));
        s->engines.push_back(mtest::make("bond.Linear"));
        s->engines.push_back(mtest::make("friction.Coulomb"));
        s->engines.push_back(mtest::make("load.Velocity", "bodies", IdList{2}, "dofs", std::string("xyt"),
                                         "velocity", Vec2{0.05, 0.002}));
        s->engines.push_back(mtest::make("fracture.Combined"));
        s->engines.push_back(mtest::make("contact.Grid", "compact_every", every));
        s->engines.push_back(mtest::make("friction.States", "log_all", true));
        s->setDt(0.01);
        return s;
    };
    auto a = make(0), b = make(1);
    a->advance(800);
    b->advance(800);
    ASSERT_EQ(b->parkedLinks.size(), 1u);
    EXPECT_EQ(b->interactions.size(), 3u);
    for (auto* s : {a.get(), b.get()}) s->engines[4]->set("velocity", Value(Vec2{-0.05, -0.002}));
    a->advance(900);
    b->advance(900);
    EXPECT_EQ(b->parkedLinks.size(), 0u);
    EXPECT_EQ(b->linksReturnedTotal, 1);
    EXPECT_GT(a->published.at("friction.touches"), 0.0) << "the pair must touch again";
    EXPECT_EQ(b->interactions.ids(), (std::vector<int64_t>{0, 1, 2, 3}));
    expectSameBodies(*a, *b);
    expectSameLinks(*a, *b);
    EXPECT_EQ(a->published, b->published);
    ASSERT_EQ(a->events.size(), b->events.size());
}

TEST(Reorder, EveryBodyGroupParameterIsRemappedInItsOrder) {
    auto s = chainScene(6);
    s->engines.push_back(mtest::make("record.SampleStrain", "top", IdList{5, 4}, "bottom", IdList{0, 1}, "left",
                                     IdList{0}, "right", IdList{5}));
    s->engines.push_back(mtest::make("load.Stress", "bodies", IdList{4, 5}, "sigma0", 0.0));
    s->advance(5);
    const auto order = shuffled(6, 11);
    std::vector<long> rowOf(6);
    for (std::size_t r = 0; r < 6; ++r) rowOf[std::size_t(order[r])] = long(r);
    s->reorderBodies(order);
    auto& strain = *s->engines[4];
    EXPECT_EQ(std::get<IdList>(strain.get("top")), (IdList{rowOf[5], rowOf[4]}));
    EXPECT_EQ(std::get<IdList>(strain.get("bottom")), (IdList{rowOf[0], rowOf[1]}));
    EXPECT_EQ(std::get<IdList>(strain.get("left")), (IdList{rowOf[0]}));
    EXPECT_EQ(std::get<IdList>(strain.get("right")), (IdList{rowOf[5]}));
    EXPECT_EQ(std::get<IdList>(s->engines[5]->get("bodies")), (IdList{rowOf[4], rowOf[5]}));
    EXPECT_FALSE(strain.needsPrepare);  // prepared state (h0, w0) kept: the same bodies
    s->advance(5);
}

// Lazy ids: no id column while every id is its row (and nextId == size); stored from the first
// reorder, removal or compaction that makes them differ, with the right values; dropped again
// when they are the rows again. Checkpoints hold every id in both states and round-trip bitwise.
TEST(LazyIds, StoreStaysIdLessThroughBuildSteppingAndCheckpoints) {
    auto s = chainScene(6);
    s->advance(50);
    EXPECT_FALSE(s->bodies.hasIds());
    EXPECT_FALSE(s->interactions.hasIds());
    EXPECT_EQ(s->bodies.nextId, 6);
    EXPECT_EQ(s->interactions.nextId, 5);
    for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(s->bodies.idOf(k), int64_t(k));
    const std::string bytes = s->checkpoint().bytes();
    const Checkpoint c = Checkpoint::fromBytes(bytes);
    EXPECT_EQ(c.get<int64_t>("bodies/id", 6), (std::vector<int64_t>{0, 1, 2, 3, 4, 5}));
    EXPECT_EQ(c.get<int64_t>("links/id", 5), (std::vector<int64_t>{0, 1, 2, 3, 4}));
    Scene b;
    b.restore(c);
    EXPECT_FALSE(b.bodies.hasIds());
    EXPECT_FALSE(b.interactions.hasIds());
    EXPECT_EQ(b.checkpoint().bytes(), bytes);
    // Adding keeps a store id-less.
    b.bodies.add(10, 10, 1, 0.5);
    BondParams p;
    p.Kr = 1000;
    b.interactions.bond(b.bodies, 5, 6, p);
    EXPECT_FALSE(b.bodies.hasIds());
    EXPECT_FALSE(b.interactions.hasIds());
}

TEST(LazyIds, ReorderStoresTheIdsAndTheReverseOrderDropsThem) {
    auto s = chainScene(5);
    s->advance(10);
    s->reorderBodies({4, 3, 2, 1, 0});
    ASSERT_TRUE(s->bodies.hasIds());
    ASSERT_TRUE(s->interactions.hasIds());
    EXPECT_EQ(s->bodies.ids(), (std::vector<int64_t>{4, 3, 2, 1, 0}));
    EXPECT_EQ(s->interactions.ids(), (std::vector<int64_t>{3, 2, 1, 0}));
    s->advance(10);
    // Round trip of a scene with stored ids.
    const std::string bytes = s->checkpoint().bytes();
    Scene b;
    b.restore(Checkpoint::fromBytes(bytes));
    EXPECT_TRUE(b.bodies.hasIds());
    EXPECT_TRUE(b.interactions.hasIds());
    EXPECT_EQ(b.bodies.ids(), s->bodies.ids());
    EXPECT_EQ(b.interactions.ids(), s->interactions.ids());
    EXPECT_EQ(b.checkpoint().bytes(), bytes);
    // Back to the creation order: the ids are the rows again, the columns go.
    s->reorderBodies({4, 3, 2, 1, 0});
    EXPECT_FALSE(s->bodies.hasIds());
    EXPECT_FALSE(s->interactions.hasIds());
    EXPECT_EQ(s->bodies.ids(), (std::vector<int64_t>{0, 1, 2, 3, 4}));
    // A body added after a reorder gets the next id, stored where the others are.
    b.bodies.add(10, 10, 1, 0.5);
    EXPECT_EQ(b.bodies.ids(), (std::vector<int64_t>{4, 3, 2, 1, 0, 5}));
}

TEST(LazyIds, RemovalStoresTheIdsOfTheLinksLeft) {
    auto s = chainScene(6);  // links 0..4
    InteractionStore& L = s->interactions;
    L.remove(std::vector<uint8_t>(5, 0));  // nothing removed: still id-less
    EXPECT_FALSE(L.hasIds());
    L.remove({0, 1, 0, 1, 0});
    ASSERT_TRUE(L.hasIds());
    EXPECT_EQ(L.ids(), (std::vector<int64_t>{0, 2, 4}));
    BondParams p;
    p.Kr = 1000;
    L.bond(s->bodies, 0, 2, p);
    EXPECT_EQ(L.ids(), (std::vector<int64_t>{0, 2, 4, 5}));
    // Removing the last links: the ids left are the rows but nextId is not the size.
    auto t = chainScene(6);
    t->interactions.remove({0, 0, 0, 1, 1});
    EXPECT_EQ(t->interactions.ids(), (std::vector<int64_t>{0, 1, 2}));
    EXPECT_EQ(t->interactions.nextId, 5);
    t->interactions.bond(t->bodies, 0, 2, p);
    EXPECT_EQ(t->interactions.ids(), (std::vector<int64_t>{0, 1, 2, 5}));
    // Every link removed, then one added: its id is nextId, not its row.
    auto u = chainScene(3);
    u->interactions.remove({1, 1});
    EXPECT_FALSE(u->interactions.hasIds());
    u->interactions.bond(u->bodies, 0, 2, p);
    EXPECT_EQ(u->interactions.ids(), (std::vector<int64_t>{2}));
    // Events name links and bodies by id.
    s->addEvent(1, EventKind::TensileBreak, 0, 1, 0.0);
    EXPECT_EQ(s->events.back().link, 2);
    EXPECT_EQ(s->events.back().i, 2);
    EXPECT_EQ(s->events.back().j, 3);
}

TEST(LazyIds, CompactionStoresTheIdsAndReturningEveryLinkRestoresThem) {
    auto a = compactingScene(12, 12, 0);
    a->advance(1000);
    const bool had = a->interactions.hasIds();
    const std::vector<int64_t> before = a->interactions.ids();
    ASSERT_GT(a->compactLinks(), 0u);
    EXPECT_TRUE(a->interactions.hasIds());
    std::vector<int64_t> all = a->interactions.ids(), parked = a->parkedLinks.ids();
    ASSERT_EQ(parked.size(), a->parkedLinks.size());
    all.insert(all.end(), parked.begin(), parked.end());
    std::sort(all.begin(), all.end());
    std::vector<int64_t> sorted = before;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(all, sorted);
    a->returnParkedLinks(true);
    EXPECT_EQ(a->interactions.ids(), before);
    EXPECT_EQ(a->interactions.hasIds(), had);
}
