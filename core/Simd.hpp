// The SIMD level of the vector kernels (bond loop, integrator), chosen at run time: the best the
// CPU supports (detected once with __builtin_cpu_supports), capped by the environment variable
// MESOLITH_SIMD=scalar|avx2|avx512, and settable from Python (mesolith.set_simd). Every level
// gives the same bits (doc/performance.md, "SIMD kernels"): the level changes speed only.
#pragma once
#include <string>

namespace mesolith {
namespace simd {

enum class Level : int { Scalar = 0, Avx2 = 1, Avx512 = 2 };

// The level the kernels use now.
Level active();
// The best level this CPU (and this build) supports.
Level supported();
// "scalar", "avx2", "avx512".
const char* name(Level l);
// Sets the level by name; ParameterError naming `simd` and the allowed values when the name is
// unknown or the level is above what the CPU supports.
void set(const std::string& level);
void set(Level l);

}  // namespace simd
}  // namespace mesolith
