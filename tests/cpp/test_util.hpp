// Small helpers shared by the C++ unit tests (not a test source: the CMake glob takes *.cpp).
#pragma once
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/Engine.hpp"
#include "core/Scene.hpp"

namespace mtest {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// The test scenes are tiny (2 to 900 bodies): OpenMP threads only add barrier waits, which
// cost milliseconds each on a loaded machine with few cores. Every test therefore runs on one
// thread, except Determinism.*, which sets 1 and 2 threads explicitly and compares the bits.
inline const bool kSingleThreaded = [] {
    omp_set_num_threads(1);
    return true;
}();

// Restores the OpenMP thread count when it goes out of scope.
struct ThreadGuard {
    int saved = omp_get_max_threads();
    ~ThreadGuard() { omp_set_num_threads(saved); }
};

inline std::shared_ptr<mesolith::Engine> make(const std::string& name) {
    return mesolith::EngineRegistry::instance().create(name);
}

inline void setAll(mesolith::Engine&) {}
template <class V, class... Rest>
void setAll(mesolith::Engine& e, const std::string& k, V&& v, Rest&&... rest) {
    e.set(k, mesolith::Value(std::forward<V>(v)));
    setAll(e, std::forward<Rest>(rest)...);
}
// Creates an engine through the registry (so the declared defaults are applied) and sets the
// given parameters, name then value, through Engine::set (so they are validated).
template <class... Args>
std::shared_ptr<mesolith::Engine> make(const std::string& name, Args&&... kv) {
    auto e = make(name);
    setAll(*e, std::forward<Args>(kv)...);
    return e;
}

// Bitwise equality of two double arrays (NaN-safe, distinguishes -0 from +0).
template <class A, class B>
inline bool sameBits(const std::vector<double, A>& a, const std::vector<double, B>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// A triangular lattice nx x ny of spacing 1 (unit masses, radius 0.5; odd rows offset by 1/2)
// with every nearest-neighbour pair bonded, in increasing (a, c) order; bond(a, c) gives each
// bond's parameters. The ids of the bottom and top rows go to bottom and top.
template <class BondOf>
void triangularLattice(mesolith::Scene& s, int nx, int ny, mesolith::IdList& bottom, mesolith::IdList& top,
                       BondOf&& bond) {
    auto& b = s.bodies;
    const double h = std::sqrt(3.0) / 2;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const long id = long(b.add(i + 0.5 * (j % 2), j * h, 1.0, 0.5));
            if (j == 0) bottom.push_back(id);
            if (j == ny - 1) top.push_back(id);
        }
    const long n = long(b.size());
    for (long a = 0; a < n; ++a)
        for (long c = a + 1; c < n && c <= a + nx + 1; ++c)
            if (std::hypot(b.pos[2 * c] - b.pos[2 * a], b.pos[2 * c + 1] - b.pos[2 * a + 1]) < 1.01)
                s.interactions.bond(b, a, c, bond(a, c));
}

// The breakable bond of the fracture tests (Kr = 1000, nu = 1/4-like Ks = Kr/3, Km = 40, M0 = 1,
// mu_s = 0.6) with the given strengths and sliding friction.
inline mesolith::BondParams breakableBond(double Fr0, double Fs0, double mu_d) {
    mesolith::BondParams p;
    p.Kr = 1000;
    p.Ks = 1000.0 / 3;
    p.Km = 40;
    p.Fr0 = Fr0;
    p.Fs0 = Fs0;
    p.M0 = 1.0;
    p.mu_s = 0.6;
    p.mu_d = mu_d;
    return p;
}

// triangularLattice with bonds p whose tensile strength Fr0 is scaled by a factor uniform in
// [lo, hi) drawn in bond order from a generator seeded with seed (heterogeneous strengths: the
// breaks spread over many steps).
inline void heterogeneousLattice(mesolith::Scene& s, int nx, int ny, mesolith::IdList& bottom, mesolith::IdList& top,
                                 const mesolith::BondParams& p, unsigned seed, double lo, double hi) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> U(lo, hi);
    triangularLattice(s, nx, ny, bottom, top, [&](long, long) {
        mesolith::BondParams q = p;
        q.Fr0 *= U(g);
        return q;
    });
}

inline bool contains(const std::string& hay, const std::string& needle) {
    return hay.find(needle) != std::string::npos;
}

// Lattice bonds no longer intact (contacts come and go with the collider).
inline long brokenBonds(const mesolith::Scene& s) {
    long k = 0;
    for (std::size_t l = 0; l < s.interactions.size(); ++l)
        k += s.interactions.kind[l] == uint8_t(mesolith::LinkKind::Bond) && s.interactions.state[l] != 0;
    return k;
}

// Every column of two stores (BodyStore, InteractionStore), bit for bit.
template <class Store>
void expectSameColumns(Store& a, Store& b, const char* what) {
    a.forEachColumn([&](const char* n, auto& col, std::size_t) {
        std::vector<std::decay_t<decltype(col[0])>> other;
        b.forEachColumn([&](const char* m, auto& c2, std::size_t) {
            if (std::string(m) == n) other.assign(c2.begin(), c2.end());
        });
        EXPECT_TRUE(col.size() == other.size() &&
                    (col.empty() || std::memcmp(col.data(), other.data(), col.size() * sizeof(col[0])) == 0))
            << what << " column " << n;
    });
}

}  // namespace mtest
