// Small helpers shared by the C++ unit tests (not a test source: the CMake glob takes *.cpp).
#pragma once
#include <omp.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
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
inline bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

inline bool contains(const std::string& hay, const std::string& needle) {
    return hay.find(needle) != std::string::npos;
}

}  // namespace mtest
