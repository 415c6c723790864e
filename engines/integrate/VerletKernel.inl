// integrate.Verlet's per-body loops, included (inside an anonymous namespace) by VerletAvx2.cpp
// and VerletAvx512.cpp, whose flags let the compiler vectorise them (checked with objdump: the
// divisions are vdivpd on full vectors, the selects blends). The same operations in the same
// order as Verlet::action's halfKick and drift (engines/integrate/Verlet.cpp: keep them in step),
// and no FMA (-ffp-contract=off): the same bits.

// The columns and constants in locals: no store can alias them, so the compiler vectorises.
#define MESOLITH_VERLET_LOCALS(a)                                                                 \
    double* __restrict vel = (a).vel;                                                             \
    double* __restrict om = (a).om;                                                               \
    const double* __restrict f = (a).f;                                                           \
    const double* __restrict tq = (a).tq;                                                         \
    const double* __restrict im = (a).im;                                                         \
    const double* __restrict iI = (a).iI;                                                         \
    const double im0 = (a).im0, iI0 = (a).iI0;                                                    \
    const uint32_t* __restrict fl = (a).fl;                                                       \
    const double h = (a).h;                                                                       \
    const uint32_t bx = (a).blockX, by = (a).blockY, br = (a).blockRot

// keep ? a : b, as a select of the bits (the compiler keeps it a select, and vectorises it,
// where a ternary may become a branch around the division).
inline double pick(bool keep, double a, double b) {
    uint64_t ua, ub;
    __builtin_memcpy(&ua, &a, 8);
    __builtin_memcpy(&ub, &b, 8);
    const uint64_t mask = uint64_t(0) - uint64_t(keep);
    const uint64_t r = (ua & mask) | (ub & ~mask);
    double d;
    __builtin_memcpy(&d, &r, 8);
    return d;
}

// v += dt/2 a on the free dofs of body i, kept by a select (Verlet::action's halfKick); the new
// velocities in nvx, nvy, nw. kUniform: every body's 1/m and 1/I are im0 and iI0 (the same
// values, so the same bits, without streaming two columns).
#define MESOLITH_VERLET_HALF_KICK(i)                                                              \
    const uint32_t fi = fl[i];                                                                    \
    const double mi = kUniform ? im0 : im[i];                                                     \
    const double Ii = kUniform ? iI0 : iI[i];                                                     \
    const double ox = vel[2 * (i)], oy = vel[2 * (i) + 1], ow = om[i];                            \
    const double vx = ox + h * f[2 * (i)] * mi, vy = oy + h * f[2 * (i) + 1] * mi;                \
    const double w = ow + h * tq[i] * Ii;                                                         \
    const double nvx = pick((fi & bx) != 0, ox, vx), nvy = pick((fi & by) != 0, oy, vy);          \
    const double nw = pick((fi & br) != 0, ow, w);                                                \
    vel[2 * (i)] = nvx, vel[2 * (i) + 1] = nvy, om[i] = nw

template <bool kUniform>
void kickLoop(const mesolith::verletsimd::Args& a, long i0, long i1) {
    MESOLITH_VERLET_LOCALS(a);
    for (long i = i0; i < i1; ++i) {
        MESOLITH_VERLET_HALF_KICK(i);
    }
}

void kickAny(const mesolith::verletsimd::Args& a, long i0, long i1) {
    if (a.im) kickLoop<false>(a, i0, i1);
    else kickLoop<true>(a, i0, i1);
}

void driftAny(const mesolith::verletsimd::Args& a, long i0, long i1) {
    double* __restrict pos = a.pos;
    double* __restrict th = a.th;
    const double* __restrict vel = a.vel;
    const double* __restrict om = a.om;
    const double dt = a.dt;
    for (long i = i0; i < i1; ++i) {
        pos[2 * i] += dt * vel[2 * i];
        pos[2 * i + 1] += dt * vel[2 * i + 1];
        th[i] += dt * om[i];
    }
}

// Forces and torques of [i0, i1) to +0 (after the kick has read them).
void zeroAny(const mesolith::verletsimd::Args& a, long i0, long i1) {
    double* __restrict fz = a.fz;
    double* __restrict tz = a.tz;
    for (long i = i0; i < i1; ++i) {
        fz[2 * i] = 0.0;
        fz[2 * i + 1] = 0.0;
        tz[i] = 0.0;
    }
}

// Half kick, then drift, in blocks that stay in the cache (the drift reads the kicked velocities),
// then the block's forces to +0 while its lines are in the cache.
void kickDriftAny(const mesolith::verletsimd::Args& a, long i0, long i1) {
    constexpr long kB = 256;
    for (long b0 = i0; b0 < i1; b0 += kB) {
        const long b1 = b0 + kB < i1 ? b0 + kB : i1;
        kickAny(a, b0, b1);
        driftAny(a, b0, b1);
        zeroAny(a, b0, b1);
    }
}

// Not finite: not |x| <= DBL_MAX (NaN compares false), as !std::isfinite(x).
inline bool nonFinite(double x) { return !(std::fabs(x) <= 1.7976931348623157e308); }

// Every body of [i0, i1) is kicked (as the scalar loop does, also past a bad one: the state an
// InstabilityError leaves is the same at every level); returns the first non-finite one.
long kickCheckAny(const mesolith::verletsimd::Args& a, long i0, long i1, bool kick) {
    const double* __restrict vel = a.vel;
    const double* __restrict om = a.om;
    const double* __restrict pos = a.pos;
    constexpr long kB = 256;
    long first = i1;
    for (long b0 = i0; b0 < i1; b0 += kB) {
        const long b1 = b0 + kB < i1 ? b0 + kB : i1;
        if (kick) kickAny(a, b0, b1);
        if (first < i1) continue;
        int bad = 0;
        for (long i = b0; i < b1; ++i) bad |= nonFinite(vel[2 * i] + vel[2 * i + 1] + om[i] + pos[2 * i] + pos[2 * i + 1]);
        if (bad)
            for (long i = b0; i < b1 && first == i1; ++i)
                if (nonFinite(vel[2 * i] + vel[2 * i + 1] + om[i] + pos[2 * i] + pos[2 * i + 1])) first = i;
    }
    return first;
}
#undef MESOLITH_VERLET_LOCALS
#undef MESOLITH_VERLET_HALF_KICK
