// Sums whose result does not depend on the number of threads: the range is cut into fixed
// chunks, each chunk is summed in order (chunks in parallel), then the chunk sums are added
// in order. Same bits with 1 or N threads.
#pragma once
#include <algorithm>
#include <cstddef>
#include <vector>

namespace mesolith {

constexpr std::size_t kReduceChunk = 2048;
// Loops over fewer items than this run on one thread: below it, starting the threads costs
// more than the loop (and much more on a loaded machine). Results are the same either way.
constexpr long kParallelMin = 8192;

// for (long i = 0; i < n; ++i) body(i): on the OpenMP threads (static schedule) when par, else a
// plain loop. Not `omp parallel for if (par)`: a region whose if clause is false still enters the
// OpenMP runtime, and libgomp ends its team of one with a futex system call, about 1 us on the
// 2-core VM: a tenth of the whole step of a small scene (doc/performance.md, "Serial loops
// outside the OpenMP runtime"). Results are the same either way (no sums across bodies).
template <class F>
inline void parallelFor(long n, bool par, F&& body) {
    if (par) {
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; ++i) body(i);
    } else {
        for (long i = 0; i < n; ++i) body(i);
    }
}

template <class F>
double deterministicSum(std::size_t n, F&& term) {
    const std::size_t nChunks = (n + kReduceChunk - 1) / kReduceChunk;
    if (nChunks <= 1) {
        double s = 0.0;
        for (std::size_t i = 0; i < n; ++i) s += term(i);
        return s;
    }
    std::vector<double> partial(nChunks, 0.0);
    parallelFor(long(nChunks), long(n) >= kParallelMin, [&](long c) {
        double s = 0.0;
        const std::size_t end = std::min(n, (std::size_t(c) + 1) * kReduceChunk);
        for (std::size_t i = std::size_t(c) * kReduceChunk; i < end; ++i) s += term(i);
        partial[c] = s;
    });
    double s = 0.0;
    for (double p : partial) s += p;
    return s;
}

}  // namespace mesolith
