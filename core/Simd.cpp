#include "Simd.hpp"

#include <atomic>
#include <cstdlib>

#include "core/Errors.hpp"

namespace mesolith {
namespace simd {

namespace {

Level detect() {
#if defined(__x86_64__) && !defined(MESOLITH_NO_SIMD) && (defined(__GNUC__) || defined(__clang__))
    __builtin_cpu_init();
    // The AVX-512 kernels use F, DQ and VL instructions; the AVX2 ones AVX and AVX2 only (no FMA).
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl"))
        return Level::Avx512;
    if (__builtin_cpu_supports("avx2")) return Level::Avx2;
#endif
    return Level::Scalar;
}

bool parse(const std::string& s, Level& l) {
    for (const Level c : {Level::Scalar, Level::Avx2, Level::Avx512})
        if (s == name(c)) {
            l = c;
            return true;
        }
    return false;
}

std::string allowed() {
    std::string a;
    for (int c = 0; c <= int(supported()); ++c) a += std::string(c ? ", " : "") + "'" + name(Level(c)) + "'";
    return a;
}

// The level at start: the CPU's, capped by MESOLITH_SIMD (an unknown value is ignored, the
// Python package warns about it on import).
Level initial() {
    Level l = supported();
    if (const char* e = std::getenv("MESOLITH_SIMD")) {
        Level want;
        if (parse(e, want) && int(want) < int(l)) l = want;
    }
    return l;
}

std::atomic<int>& current() {
    static std::atomic<int> c{int(initial())};
    return c;
}

}  // namespace

Level supported() {
    static const Level s = detect();
    return s;
}

Level active() { return Level(current().load(std::memory_order_relaxed)); }

const char* name(Level l) {
    switch (l) {
        case Level::Avx2: return "avx2";
        case Level::Avx512: return "avx512";
        default: return "scalar";
    }
}

void set(Level l) {
    if (int(l) < 0 || int(l) > int(supported()))
        throw ParameterError(std::string("simd = '") + name(l) + "' is not supported by this CPU: allowed " + allowed());
    current().store(int(l), std::memory_order_relaxed);
}

void set(const std::string& level) {
    Level l;
    if (!parse(level, l))
        throw ParameterError("simd = '" + level + "' is not a SIMD level: allowed " + allowed() +
                             " (the levels are 'scalar', 'avx2', 'avx512'; this CPU supports up to '" +
                             name(supported()) + "')");
    if (int(l) > int(supported()))
        throw ParameterError("simd = '" + level + "' is not supported by this CPU: allowed " + allowed());
    set(l);
}

}  // namespace simd
}  // namespace mesolith
