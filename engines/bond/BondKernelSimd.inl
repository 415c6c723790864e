// The vector bond kernels, written once over a small set of vector primitives that the including
// source defines for its instruction set (BondKernelAvx2.cpp, BondKernelAvx512.cpp) before it
// includes this file, inside an anonymous namespace:
//   W (lanes), V (doubles), I (int32 indices), Mask, and
//   vset vload vstore vadd vsub vmul vdiv vsqrt vneg vabs vgt vle mand mor mbits
//   iload iadd imuladd vgather vdeint, vseed (the float reciprocal of fastRecip, widened),
//   vkeep (the lanes whose bit is set, +0 in the others), and vstore3 (three vectors interleaved,
//   x0 y0 z0 x1 y1 z1 ..., stored for the lanes whose bit is set, the others' memory untouched).
// Every operation is the scalar code's IEEE operation on the same operands in the same order
// (no FMA: the sources are compiled with -ffp-contract=off), so every lane gives the bits of the
// scalar kernel. The scalar code: linearBondVariant, linearBondFromAngles, linkForceOnJ
// (engines/bond/LinearBond.hpp, core/LinkGeometry.hpp), bondAngles, fastAtan2, fastRecip, wrapAngle
// (core/LinkGeometry.hpp), centralBond (engines/bond/CentralBond.hpp). Keep them in step.
// Lanes outside fastAtan2's small-angle test, and lanes wrapAngle must wrap, are finished by the
// scalar formulas below (std::atan2, the same wrap), for intact links only.

constexpr double kPi = 3.14159265358979323846, kTwoPi = 2.0 * kPi;
constexpr unsigned kFull = (1u << W) - 1u;
constexpr long kAccLanes = mesolith::bondsimd::kAccLanes;
static_assert(kAccLanes % W == 0, "a vector's links must fall into consecutive energy lanes");
constexpr long kAhead = 1024;  // links ahead that blockKernel prefetches

// The scalar wrapAngle's rare branch (x > pi or x <= -pi).
inline double wrapSlow(double x) {
    x -= kTwoPi * std::floor((x + kPi) / kTwoPi);
    if (x <= -kPi) x += kTwoPi;
    return x;
}

// fastAtan2 per lane; `live`: the lanes whose results are used (intact links). Always inlined:
// with the kernels' 60 instantiations GCC 12 otherwise keeps it out of line, and the call (two
// vector registers per argument through memory) made the fracture case's bond loop 7 % slower.
[[gnu::always_inline]] inline V atan2V(V s, V c, unsigned live) {
    const Mask fast = mand(vgt(c, vset(0.0)), vle(vabs(s), vmul(vset(0.0625), c)));
    const V z = vdiv(s, c), z2 = vmul(z, z), z4 = vmul(z2, z2), z8 = vmul(z4, z4);
    const V a = vsub(vset(1.0), vmul(z2, vset(1.0 / 3.0)));
    const V b = vsub(vset(1.0 / 5.0), vmul(z2, vset(1.0 / 7.0)));
    const V c2 = vsub(vset(1.0 / 9.0), vmul(z2, vset(1.0 / 11.0)));
    const V d = vsub(vset(1.0 / 13.0), vmul(z2, vset(1.0 / 15.0)));
    V res = vmul(z, vadd(vadd(a, vmul(z4, b)), vmul(z8, vadd(c2, vmul(z4, d)))));
    const unsigned slow = ~mbits(fast) & live & kFull;
    if (slow) {
        alignas(64) double ss[W], cc[W], rr[W];
        vstore(ss, s), vstore(cc, c), vstore(rr, res);
        for (int l = 0; l < W; ++l)
            if (slow >> l & 1u) rr[l] = std::atan2(ss[l], cc[l]);
        res = vload(rr);
    }
    return res;
}

// fastRecip per lane: the float seed and two Newton steps; the live lanes outside [1e-30, 1e30]
// (and 0, inf, NaN) by the division, as the scalar code.
inline V recipV(V r, unsigned live) {
    const V one = vset(1.0);
    V x = vseed(r);
    x = vadd(x, vmul(x, vsub(one, vmul(r, x))));
    x = vadd(x, vmul(x, vsub(one, vmul(r, x))));
    const unsigned out = ~mbits(mand(vle(vset(1e-30), r), vle(r, vset(1e30)))) & live & kFull;
    if (out) {
        alignas(64) double rr[W], xx[W];
        vstore(rr, r), vstore(xx, x);
        for (int l = 0; l < W; ++l)
            if (out >> l & 1u) xx[l] = 1.0 / rr[l];
        x = vload(xx);
    }
    return x;
}

// acc[l] += e[l] on the live lanes (+0 on the others: the energies are >= +0 or NaN, so adding
// +0 changes no bit of the sums, which start at +0). acc: the lanes' accumulators of the link
// residue classes k mod kAccLanes (BlockOut::eacc).
inline void vaccum(double* acc, V e, unsigned live) { vstore(acc, vadd(vload(acc), vkeep(live, e))); }

// wrapAngle per lane.
inline V wrapV(V x, unsigned live) {
    const unsigned out = mbits(mor(vgt(x, vset(kPi)), vle(x, vset(-kPi)))) & live;
    if (out) {
        alignas(64) double xx[W];
        vstore(xx, x);
        for (int l = 0; l < W; ++l)
            if (out >> l & 1u) xx[l] = wrapSlow(xx[l]);
        x = vload(xx);
    }
    return x;
}

// The link columns a few blocks ahead of link k (read-only hints: no bits). Added 2026-12-18,
// when it made bond.Linear 7 % faster at L(700,1400); on 2026-12-22 (the same VM kind, after the
// kernel's other changes) any distance from 0 to 4096 links gave the same speed there: the
// hardware prefetchers follow these streams, not the bodies' gathers (BondLoop.hpp's body
// prefetch).
template <bool kTable>
inline void prefetchAhead(const mesolith::bondsimd::LinkArgs& a, long k) {
    if constexpr (kTable) {  // (n0 and L0 not read)
        __builtin_prefetch(a.geoIndex + k + kAhead);
    } else {
        for (int o = 0; o < 2 * W; o += 8) __builtin_prefetch(a.n0 + 2 * (k + kAhead) + o);  // 64-byte lines
        for (int o = 0; o < W; o += 8) __builtin_prefetch(a.L0 + k + kAhead + o);
    }
    __builtin_prefetch(a.li + k + kAhead);
    __builtin_prefetch(a.lj + k + kAhead);
    if (!a.oneMaterial) __builtin_prefetch(a.material + k + kAhead);  // (one material: not read)
}

// Link k's L0 (W links): from the column, or from the geometry table (kTable: the same values).
template <bool kTable>
inline V linkLength(const mesolith::bondsimd::LinkArgs& a, long k) {
    if constexpr (kTable) return vlook(a.geoTable + 2 * mesolith::bondsimd::kGeoTableMax, tindex(a.geoIndex + k));
    else return vload(a.L0 + k);
}

// Bit l set: link k + l is intact (state 0), by one byte compare of the W states (stateZeroBits
// of the ISA's file; a loop of W compares was about 70 instructions per AVX-512 vector).
inline unsigned liveLanes(const mesolith::bondsimd::LinkArgs& a, long k) { return stateZeroBits(a.state + k); }

// kTable: n0 and L0 from the geometry table (LinkArgs::geoIndex set), else from their columns.
template <int K, bool kOut, bool kForce, bool kTable>
void blockKernel(const mesolith::bondsimd::LinkArgs& a, long k0, long n, mesolith::bondsimd::BlockOut& o) {
    const V half = vset(0.5), zero = vset(0.0);
    constexpr bool kAngles = K != mesolith::bondsimd::Central && K != mesolith::bondsimd::LinearNone;
    // The gathers of the bodies' positions and angles, one vector ahead: they start while the
    // previous vector's square root, divisions and polynomial run (the same values).
    V nDx, nDy, nThI = zero, nThJ = zero;
    auto gatherAt = [&](long k) {
        const I ii = iload(a.li + k), jj = iload(a.lj + k);
        const I i2 = iadd(ii, ii), j2 = iadd(jj, jj);
        nDx = vsub(vgather(a.pos, j2), vgather(a.pos, i2));
        nDy = vsub(vgather(a.pos + 1, j2), vgather(a.pos + 1, i2));
        if constexpr (kAngles) nThI = vgather(a.theta, ii), nThJ = vgather(a.theta, jj);
    };
    const bool one = a.oneMaterial != 0;
    // The per-link results of the block and its radial energy (every kernel).
    auto finish = [&](long q, long k, unsigned live, V fjx, V fjy, V ti, V tj, V Fr, V Fs, V M, V dr, V ds, V dth,
                      V Kr) {
        vstore(o.fjx + q, fjx);
        vstore(o.fjy + q, fjy);
        vstore(o.ti + q, ti);
        vstore(o.tj + q, tj);
        vaccum(o.eacc[0] + (k & (kAccLanes - 1)), vmul(vmul(vmul(half, Kr), dr), dr), live);
        if constexpr (kForce) vstore3(a.force + 3 * k, Fr, Fs, M, live);
        if constexpr (kOut) {
            vstore(o.Fr + q, Fr);
            vstore(o.Fs + q, Fs);
            vstore(o.M + q, M);
            vstore(o.dr + q, dr);
            vstore(o.ds + q, ds);
            vstore(o.dth + q, dth);
        }
    };
    if (n > 0) gatherAt(k0);
    if constexpr (kAngles) {
        // Two passes over the block. The first has the long chains (gathers, square root,
        // reciprocal, the bond angle's division and polynomial) and keeps their ends, the second
        // the short arithmetic of the forces: the out-of-order window then holds several vectors
        // of each pass, where one pass of both held one and a half (the same operations).
        struct alignas(64) Geometry {
            double dx[mesolith::bondsimd::kBlock], dy[mesolith::bondsimd::kBlock], r[mesolith::bondsimd::kBlock];
            double inv[mesolith::bondsimd::kBlock], psiI[mesolith::bondsimd::kBlock], psiJ[mesolith::bondsimd::kBlock];
            unsigned live[mesolith::bondsimd::kBlock / W];
        } g;
        for (long q = 0; q < n; q += W) {
            const long k = k0 + q;
            const V dx = nDx, dy = nDy;
            V thI = nThI, thJ = nThJ;
            if (q + W < n) gatherAt(k + W);
            prefetchAhead<kTable>(a, k);
            const unsigned live = liveLanes(a, k);
            const V r = vsqrt(vadd(vmul(dx, dx), vmul(dy, dy)));
            const V inv = recipV(r, live);
            if (a.theta0) {
                V t0i, t0j;
                vdeint(a.theta0 + 2 * k, t0i, t0j);
                thI = vsub(thI, t0i);
                thJ = vsub(thJ, t0j);
            }
            V n0x, n0y;
            if constexpr (kTable) {
                const TI e = tindex(a.geoIndex + k);
                n0x = vlook(a.geoTable, e), n0y = vlook(a.geoTable + mesolith::bondsimd::kGeoTableMax, e);
            } else {
                vdeint(a.n0 + 2 * k, n0x, n0y);
            }
            const V beta = atan2V(vsub(vmul(n0x, dy), vmul(n0y, dx)), vadd(vmul(n0x, dx), vmul(n0y, dy)), live);
            vstore(g.psiI + q, wrapV(vsub(beta, thI), live));
            vstore(g.psiJ + q, wrapV(vsub(beta, thJ), live));
            vstore(g.dx + q, dx), vstore(g.dy + q, dy), vstore(g.r + q, r), vstore(g.inv + q, inv);
            g.live[q / W] = live;
        }
        for (long q = 0; q < n; q += W) {
            const long k = k0 + q;
            const unsigned live = g.live[q / W];
            const V dx = vload(g.dx + q), dy = vload(g.dy + q), r = vload(g.r + q), inv = vload(g.inv + q);
            const V psiI = vload(g.psiI + q), psiJ = vload(g.psiJ + q);
            const I mk = imuladd(iload(a.material + k), a.matStride, 0);
            const V len = linkLength<kTable>(a, k);
            const V Kr = one ? vset(a.mats[a.offKr]) : vgather(a.mats + a.offKr, mk);
            const V dr = vsub(r, len);
            const V Fr = vmul(Kr, dr);
            const V nx = vmul(dx, inv), ny = vmul(dy, inv);
            const V ai = a.armI ? vload(a.armI + k) : vmul(half, len);
            const V aj = a.armJ ? vload(a.armJ + k) : vmul(half, len);
            const V ds = vadd(vmul(ai, psiI), vmul(aj, psiJ));
            const V dth = vsub(psiI, psiJ);
            const V Ks = one ? vset(a.mats[a.offKs]) : vgather(a.mats + a.offKs, mk);
            const V Km = one ? vset(a.mats[a.offKm]) : vgather(a.mats + a.offKm, mk);
            const V Fs = vmul(Ks, ds);
            const V M = vmul(Km, dth);
            V fjx, fjy, ti, tj;
            if constexpr (K == mesolith::bondsimd::LinearBend) {  // no shear
                fjx = vmul(vneg(Fr), nx);
                fjy = vmul(vneg(Fr), ny);
                ti = M;
                tj = vneg(M);
                vaccum(o.eacc[2] + (k & (kAccLanes - 1)), vmul(vmul(vmul(half, Km), dth), dth), live);
            } else {  // linkForceOnJ(Fr, Fs, ai + aj, inv, nx, ny)
                const V ft = vmul(vmul(Fs, vadd(ai, aj)), inv);
                fjx = vadd(vmul(vneg(Fr), nx), vmul(ft, ny));
                fjy = vsub(vmul(vneg(Fr), ny), vmul(ft, nx));
                if constexpr (K == mesolith::bondsimd::LinearFull) {
                    ti = vadd(vmul(Fs, ai), M);
                    tj = vsub(vmul(Fs, aj), M);
                    vaccum(o.eacc[2] + (k & (kAccLanes - 1)), vmul(vmul(vmul(half, Km), dth), dth), live);
                } else {
                    ti = vmul(Fs, ai);
                    tj = vmul(Fs, aj);
                }
                vaccum(o.eacc[1] + (k & (kAccLanes - 1)), vmul(vmul(vmul(half, Ks), ds), ds), live);
            }
            finish(q, k, live, fjx, fjy, ti, tj, Fr, Fs, M, dr, ds, dth, Kr);
        }
    } else {  // central forces, or no shear and no bending: one pass
        for (long q = 0; q < n; q += W) {
            const long k = k0 + q;
            const V dx = nDx, dy = nDy;
            if (q + W < n) gatherAt(k + W);
            prefetchAhead<kTable>(a, k);
            const unsigned live = liveLanes(a, k);
            const I mk = imuladd(iload(a.material + k), a.matStride, 0);
            const V len = linkLength<kTable>(a, k);
            const V Kr = one ? vset(a.mats[a.offKr]) : vgather(a.mats + a.offKr, mk);
            const V r = vsqrt(vadd(vmul(dx, dx), vmul(dy, dy)));
            const V dr = vsub(r, len);
            const V Fr = vmul(Kr, dr);
            V fjx, fjy;
            if constexpr (K == mesolith::bondsimd::Central) {
                const V f = vmul(vneg(Fr), recipV(r, live));
                fjx = vmul(f, dx);
                fjy = vmul(f, dy);
            } else {
                const V inv = recipV(r, live);
                const V nx = vmul(dx, inv), ny = vmul(dy, inv);
                fjx = vmul(vneg(Fr), nx);
                fjy = vmul(vneg(Fr), ny);
            }
            finish(q, k, live, fjx, fjy, zero, zero, Fr, zero, zero, dr, zero, zero, Kr);
        }
    }
}

template <bool kOut, bool kForce, bool kTable>
void dispatchKernel(const mesolith::bondsimd::LinkArgs& a, int kernel, long k0, long n,
                    mesolith::bondsimd::BlockOut& o) {
    using namespace mesolith::bondsimd;
    switch (kernel) {
        case LinearFull: blockKernel<LinearFull, kOut, kForce, kTable>(a, k0, n, o); break;
        case LinearShear: blockKernel<LinearShear, kOut, kForce, kTable>(a, k0, n, o); break;
        case LinearBend: blockKernel<LinearBend, kOut, kForce, kTable>(a, k0, n, o); break;
        case LinearNone: blockKernel<LinearNone, kOut, kForce, kTable>(a, k0, n, o); break;
        default: blockKernel<Central, kOut, kForce, kTable>(a, k0, n, o);
    }
}

template <bool kOut, bool kForce>
void dispatchTable(const mesolith::bondsimd::LinkArgs& a, int kernel, long k0, long n,
                   mesolith::bondsimd::BlockOut& o) {
    if (a.geoIndex) dispatchKernel<kOut, kForce, true>(a, kernel, k0, n, o);
    else dispatchKernel<kOut, kForce, false>(a, kernel, k0, n, o);
}

inline void blockAny(const mesolith::bondsimd::LinkArgs& a, int kernel, int flags, long k0, long n,
                     mesolith::bondsimd::BlockOut& o) {
    if (flags & mesolith::bondsimd::kOutputs) dispatchTable<true, false>(a, kernel, k0, n, o);
    else if (flags & mesolith::bondsimd::kForce) dispatchTable<false, true>(a, kernel, k0, n, o);
    else dispatchTable<false, false>(a, kernel, k0, n, o);
}
