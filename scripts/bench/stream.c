/* Minimal STREAM-like memory bandwidth probe for doc/performance.md (one thread).
 *   cc -O2 -o /tmp/ml_stream scripts/bench/stream.c && /tmp/ml_stream [MiB per array]
 * Prints one JSON line: best-of-N bandwidth of copy (a = b), scale (a = s b), triad (a = b + s c)
 * and a read-only sum, in bytes/s, counting only the bytes the loop names (no write-allocate).
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

int main(int argc, char** argv) {
    const size_t mib = argc > 1 ? (size_t)atol(argv[1]) : 512;
    const size_t n = mib * 1024 * 1024 / sizeof(double);
    double* a = malloc(n * sizeof(double));
    double* b = malloc(n * sizeof(double));
    double* c = malloc(n * sizeof(double));
    if (!a || !b || !c) return 1;
    for (size_t k = 0; k < n; ++k) a[k] = 1.0, b[k] = 2.0, c[k] = 0.5;
    double best[4] = {1e30, 1e30, 1e30, 1e30};
    volatile double sink = 0.0;
    const int reps = 8;
    for (int r = 0; r < reps; ++r) {
        double t = now();
        for (size_t k = 0; k < n; ++k) a[k] = b[k];
        t = now() - t; if (t < best[0]) best[0] = t;
        t = now();
        for (size_t k = 0; k < n; ++k) a[k] = 3.0 * b[k];
        t = now() - t; if (t < best[1]) best[1] = t;
        t = now();
        for (size_t k = 0; k < n; ++k) a[k] = b[k] + 3.0 * c[k];
        t = now() - t; if (t < best[2]) best[2] = t;
        t = now();
        double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0, s6 = 0, s7 = 0;
        for (size_t k = 0; k + 8 <= n; k += 8) {
            s0 += a[k]; s1 += a[k + 1]; s2 += a[k + 2]; s3 += a[k + 3];
            s4 += a[k + 4]; s5 += a[k + 5]; s6 += a[k + 6]; s7 += a[k + 7];
        }
        sink += s0 + s1 + s2 + s3 + s4 + s5 + s6 + s7;
        t = now() - t; if (t < best[3]) best[3] = t;
    }
    const double B = (double)n * sizeof(double);
    printf("{\"array_MiB\": %zu, \"copy_Bps\": %.4g, \"scale_Bps\": %.4g, \"triad_Bps\": %.4g, \"read_Bps\": %.4g, "
           "\"sink\": %g}\n",
           mib, 2 * B / best[0], 2 * B / best[1], 3 * B / best[2], B / best[3], (double)sink);
    free(a); free(b); free(c);
    return 0;
}
