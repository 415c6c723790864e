// Checkpoint and restart (core/Checkpoint.*, core/SceneCheckpoint.cpp): a restarted fracture
// run continues bit for bit; the archive is a valid .npz; and the loader, fed thousands of
// truncated, bit-flipped, spliced and semantically garbled files, either rejects them with
// a mesolith exception or (for a flip in bytes no reader uses) restores the original data,
// and never crashes (this test also runs under ASan/UBSan in build-asan/).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/Checkpoint.hpp"
#include "test_util.hpp"

using namespace mesolith;
namespace fs = std::filesystem;

namespace {

// A 12 x 12 breakable lattice under a fast axial ramp with the fracture engines of the
// paper's experiments (criterion 7, friction states, collider, pairwise viscosity) and the
// recorders that carry state (catalog, with the radiated energy of its micro-events; CSV); about
// 9 bonds broken at step 100, 336 at step 400.
std::unique_ptr<Scene> fractureScene(const std::string& dir) {
    auto s = std::make_unique<Scene>();
    IdList top, bottom;
    mtest::heterogeneousLattice(*s, 12, 12, bottom, top, mtest::breakableBond(5.0, 2.5, 0.4), 7, 0.6,
                                1.4);
    s->engines.push_back(mtest::make("integrate.Verlet"));
    s->engines.push_back(mtest::make("load.Velocity", "bodies", bottom, "dofs", std::string("xyt")));
    s->engines.push_back(mtest::make("bond.Linear"));
    s->engines.push_back(mtest::make("friction.Coulomb"));
    s->engines.push_back(mtest::make("load.Stress", "bodies", top, "rate", 50.0, "label", std::string("axial")));
    s->engines.push_back(mtest::make("damping.Pairwise", "eta", 0.3));
    s->engines.push_back(mtest::make("fracture.Combined"));
    s->engines.push_back(mtest::make("contact.Grid"));
    s->engines.push_back(mtest::make("friction.States"));
    s->engines.push_back(mtest::make("record.Catalog", "path", dir + "/cat.csv", "micro_path", dir + "/micro.csv",
                                     "vt_path", dir + "/vt.csv", "radiation_radius", 2.5));
    s->engines.push_back(mtest::make("record.CSV", "path", dir + "/run.csv", "every", 5L));
    s->setDt(0.005);
    return s;
}

std::string tempDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("mesolith_ckpt_" + name + "_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d.string();
}

using mtest::expectSameColumns;

void expectSameScene(Scene& a, Scene& b) {
    expectSameColumns(a.bodies, b.bodies, "body");
    expectSameColumns(a.interactions, b.interactions, "link");
    EXPECT_EQ(a.energySummary(), b.energySummary());
    EXPECT_EQ(a.published, b.published);
    ASSERT_EQ(a.events.size(), b.events.size());
    for (std::size_t k = 0; k < a.events.size(); ++k) {
        EXPECT_EQ(a.events[k].step, b.events[k].step);
        EXPECT_EQ(a.events[k].link, b.events[k].link);
        EXPECT_EQ(std::memcmp(&a.events[k].energy, &b.events[k].energy, sizeof(double)), 0);
    }
    EXPECT_EQ(a.step, b.step);
    EXPECT_EQ(std::memcmp(&a.time, &b.time, sizeof(double)), 0);
}

}  // namespace

TEST(Checkpoint, RestartedFractureRunIsBitwiseTheSame) {
    const std::string da = tempDir("a"), db = tempDir("b");
    auto a = fractureScene(da);
    a->advance(100);
    const long brokenAtCheckpoint = mtest::brokenBonds(*a);
    ASSERT_GT(brokenAtCheckpoint, 0) << "the checkpoint must be taken during fracture";
    const std::string bytes = a->checkpoint().bytes();
    a->advance(300);
    ASSERT_GT(mtest::brokenBonds(*a), brokenAtCheckpoint + 10) << "and fracture must go on after it";

    // The restart: engines from the registry, recorders pointed at their own folder.
    Scene b;
    b.restore(Checkpoint::fromBytes(bytes));
    EXPECT_EQ(b.step, 100);
    b.advance(300);
    expectSameScene(*a, b);
    fs::remove_all(da);
    fs::remove_all(db);
}

// Slip episodes across a restart (issue 5): a checkpoint taken while contacts slide in slip
// episodes (their friction work so far in the link column slip_w, the catalog's open episodes)
// continues to the same catalog file, micro-event log and log of the episodes' Vt checks
// (vt_path), byte for byte, and the catalog's energies are the ledger's released + slip_work (to
// round-off of sums in another order).
TEST(Checkpoint, RestartDuringSlipEpisodesGivesTheSameCatalog) {
    const std::string da = tempDir("episodes");
    auto a = fractureScene(da);
    long at = 0;
    for (; at < 400; ++at) {
        a->advance(1);
        if (at > 60 && a->published["friction.episodes"] > 0 && a->published["friction.episode_work"] > 0) break;
    }
    ASSERT_LT(at, 400) << "the checkpoint must be taken during a slip episode";
    const std::string bytes = a->checkpoint().bytes();
    a->advance(200);
    a->flush();
    auto slurp = [](const std::string& p) {
        std::ifstream f(p);
        std::stringstream ss;
        ss << f.rdbuf();
        return ss.str();
    };
    const std::string catA = slurp(da + "/cat.csv"), microA = slurp(da + "/micro.csv"), vtA = slurp(da + "/vt.csv");
    ASSERT_GT(catA.size(), 100u);
    // checks made before the checkpoint and after it (the steps of the log's first and last rows)
    const long firstCheck = std::stol(vtA.substr(vtA.find('\n') + 1));
    const long lastCheck = std::stol(vtA.substr(vtA.rfind('\n', vtA.size() - 2) + 1));
    EXPECT_LT(firstCheck, a->step - 200);
    EXPECT_GT(lastCheck, a->step - 200);
    double sum = 0.0;
    long slipWork = 0;
    {
        std::istringstream in(catA);
        std::string line;
        std::getline(in, line);
        while (std::getline(in, line)) {
            std::vector<std::string> f;
            std::stringstream ls(line);
            for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
            sum += std::stod(f[7]);
            slipWork += std::stod(f[13]) > 0;
        }
    }
    EXPECT_GT(slipWork, 0) << "some earthquakes carry friction work";
    const double ledger = a->energy.released + a->energy.slipWork;
    EXPECT_NEAR(sum, ledger, 1e-9 * ledger);
    // The radiated energy: booked to the micro-events or the background, the ledger's damped energy.
    const double damped = a->energy.dissipated["viscous"];
    EXPECT_GT(a->published["record.Catalog.radiated"], 0.0);
    EXPECT_NEAR(a->published["record.Catalog.radiated"] + a->published["record.Catalog.radiated_background"], damped,
                1e-9 * damped);
    EXPECT_TRUE(mtest::contains(microA.substr(0, microA.find('\n')), ",radiated"));
    for (const char* f : {"/cat.csv", "/micro.csv", "/vt.csv"}) fs::remove(da + f);
    Scene b;
    b.restore(Checkpoint::fromBytes(bytes));
    b.advance(200);
    b.flush();
    expectSameScene(*a, b);
    EXPECT_EQ(slurp(da + "/cat.csv"), catA);
    EXPECT_EQ(slurp(da + "/micro.csv"), microA);
    EXPECT_EQ(slurp(da + "/vt.csv"), vtA);
    fs::remove_all(da);
}

TEST(Checkpoint, SameSceneGivesTheSameBytesAndNumpyLayout) {
    const std::string d = tempDir("bytes");
    auto a = fractureScene(d);
    a->advance(50);
    const std::string x = a->checkpoint().bytes(), y = a->checkpoint().bytes();
    EXPECT_EQ(x, y);
    const Checkpoint c = Checkpoint::fromBytes(x);
    EXPECT_EQ(c.text("mesolith/format"), kCheckpointFormat);
    EXPECT_EQ(c.integer("mesolith/version"), kCheckpointVersion);
    const auto& pos = c.array("bodies/pos");
    ASSERT_EQ(pos.shape.size(), 2u);
    EXPECT_EQ(pos.shape[0], 144u);
    EXPECT_EQ(pos.shape[1], 2u);
    EXPECT_EQ(pos.offset % 64, 0u) << ".npy data 64-byte aligned";
    fs::remove_all(d);
}

TEST(Checkpoint, WriteIsAtomicAndFailsCleanly) {
    const std::string d = tempDir("atomic");
    auto a = fractureScene(d);
    a->advance(20);
    const std::string path = d + "/run.npz";
    a->save(path);
    const std::string first = Checkpoint::fromFile(path).text("mesolith/format");
    EXPECT_EQ(first, kCheckpointFormat);
    // A folder that does not exist (or a path under a regular file): CheckpointError, the
    // scene unchanged, nothing left behind.
    try {
        a->save(path + "/x.npz");
        FAIL() << "saving under a file must fail";
    } catch (const CheckpointError& e) {
        EXPECT_TRUE(mtest::contains(e.what(), "save it to another place")) << e.what();
    }
    for (auto& f : fs::directory_iterator(d))
        EXPECT_FALSE(mtest::contains(f.path().string(), ".tmp.")) << "temporary file left: " << f.path();
    EXPECT_EQ(Checkpoint::fromFile(path).integer("scene/step"), 20);
    fs::remove_all(d);
}

namespace {

// Runs the loader on a byte string; returns 0 when rejected with a mesolith exception, 1 when
// it restored a scene (that then advanced a few steps or stopped with a mesolith exception).
int tryLoad(const std::string& bytes, Scene* out = nullptr) {
    try {
        Checkpoint c = Checkpoint::fromBytes(bytes);
        Scene s;
        s.restore(c);
        for (auto& e : s.engines)  // recorders write nowhere in the fuzzer
            if (e->info().role == Role::Output) e->every = 1000000000;
        try {
            s.advance(2);
        } catch (const ParameterError&) {
        } catch (const StateError&) {
        } catch (const InstabilityError&) {
        }
        if (out) *out = std::move(s);
        return 1;
    } catch (const CheckpointError&) {
        return 0;
    }
}

}  // namespace

// Truncations, bit flips, insertions and deletions of a real checkpoint: every truncation
// and every change of the archive's data is rejected (CRC-32 per member, sizes checked); a
// change the readers do not use (a date, an attribute) may pass, and then the restored scene
// is exactly the original one.
TEST(Checkpoint, FuzzedBytesAreRejectedOrHarmless) {
    const std::string d = tempDir("fuzz");
    auto a = fractureScene(d);
    a->advance(200);
    const std::string good = a->checkpoint().bytes();
    Scene ref;
    ASSERT_EQ(tryLoad(good, &ref), 1);
    std::mt19937_64 g(2026);
    auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(g); };
    int accepted = 0, cases = 0;
    for (int k = 0; k < 3000; ++k, ++cases) {
        std::string m = good;
        const int mode = k % 5;
        if (mode == 0) {
            m.resize(pick(good.size()));  // truncation
        } else if (mode == 1 || mode == 2) {
            const int flips = 1 + int(pick(4));
            for (int f = 0; f < flips; ++f) {
                // mode 2: within the ZIP structures at the end (central directory, end records)
                const std::size_t at = mode == 1 ? pick(m.size()) : m.size() - 1 - pick(std::min<std::size_t>(m.size(), 4000));
                m[at] = char(uint8_t(m[at]) ^ uint8_t(1 + pick(255)));
            }
        } else if (mode == 3) {
            m.insert(pick(m.size()), std::string(1 + pick(16), char(pick(256))));
        } else {
            const std::size_t at = pick(m.size());
            m.erase(at, 1 + pick(std::min<std::size_t>(64, m.size() - at)));
        }
        Scene s;
        const int r = tryLoad(m, &s);
        if (mode == 0) EXPECT_EQ(r, 0) << "truncation to " << m.size() << " bytes accepted";
        if (r) {
            ++accepted;
            EXPECT_TRUE(mtest::sameBits(s.bodies.pos, ref.bodies.pos)) << "case " << k << " restored other data";
        }
    }
    std::printf("fuzzed bytes: %d of %d mutations accepted (each restoring the original scene)\n", accepted, cases);
    EXPECT_LT(accepted, cases / 20) << "almost every change must be caught";
    // Foreign and degenerate inputs.
    for (const std::string& x : {std::string(), std::string("PK\x05\x06", 4), std::string(22, '\0'),
                                 std::string("\x89PNG\r\n\x1a\n", 8) + std::string(100, 'x')})
        EXPECT_EQ(tryLoad(x), 0);
    fs::remove_all(d);
}

// Well-formed archives with garbled contents: random values written into the members that
// hold the scene (counts, ids, states, columns, engine state), re-archived with valid CRCs.
// The restore either rejects them with a mesolith exception or gives a scene that steps
// (or stops with a mesolith exception); it never crashes or reads out of bounds. Engine
// parameters are left out: they are validated against their declared ranges, and legitimate
// values (max_iter = 1e9) can make a run long on purpose.
TEST(Checkpoint, FuzzedContentsAreRejectedOrSafe) {
    const std::string d = tempDir("fuzz2");
    auto a = fractureScene(d);
    a->advance(200);
    const Checkpoint good = Checkpoint::fromBytes(a->checkpoint().bytes());
    std::vector<std::string> names;
    for (auto& n : good.names())
        if (n.find("/param/") == std::string::npos) names.push_back(n);
    std::mt19937_64 g(99);
    auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(g); };
    int rejected = 0;
    for (int k = 0; k < 1500; ++k) {
        const std::string target = names[pick(names.size())];
        CheckpointWriter w;
        for (auto& n : good.names()) {
            const auto& arr = good.array(n);
            std::string data(good.raw(arr), arr.size);
            std::vector<uint64_t> shape = arr.shape;
            if (n == target) {
                if (k % 7 == 0 && !shape.empty()) {  // wrong length
                    shape[0] = pick(3);
                    data.resize(shape[0] * (shape.size() > 1 ? shape[1] : 1) * dtypeSize(arr.type));
                } else if (!data.empty()) {
                    const std::size_t item = dtypeSize(arr.type);
                    const int hits = 1 + int(pick(3));
                    for (int h = 0; h < hits; ++h) {
                        const std::size_t at = pick(data.size() / item) * item;
                        for (std::size_t b = 0; b < item; ++b) data[at + b] = char(pick(256));
                    }
                }
            }
            w.rawCopy(n, arr.type, shape, data.data(), data.size());
        }
        rejected += 1 - tryLoad(w.bytes());
    }
    EXPECT_GT(rejected, 300) << "garbled ids, counts and states must be caught by the restore checks";
    fs::remove_all(d);
}

TEST(Checkpoint, PeriodicCheckpointEngineSavesAtTheEndOfTheStep) {
    const std::string d = tempDir("periodic");
    auto a = fractureScene(d);
    // Placed first in the list: it still saves after every engine of the step ran.
    a->engines.insert(a->engines.begin() + 1,
                      mtest::make("record.Checkpoint", "path", d + "/ck_{step}.npz", "every", 50L, "keep", 2L));
    a->advance(250);
    EXPECT_FALSE(fs::exists(d + "/ck_000000150.npz")) << "keep = 2 removes the older ones";
    ASSERT_TRUE(fs::exists(d + "/ck_000000200.npz"));
    ASSERT_TRUE(fs::exists(d + "/ck_000000250.npz"));
    Scene b;
    b.restore(Checkpoint::fromFile(d + "/ck_000000200.npz"));
    b.advance(50);
    expectSameScene(*a, b);
    fs::remove_all(d);
}
