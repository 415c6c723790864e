// Per-engine working memory of the bond loop (engines/bond/BondLoop.hpp): energy partial
// sums, the per-body accumulator and the split of the links over threads.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/InteractionStore.hpp"
#include "core/Reduce.hpp"
#include "engines/bond/GeometryTable.hpp"

namespace mesolith {

// What a bond engine keeps between steps: the energy partial sums, the per-body accumulator
// (used only when the body forces are not zero when the engine runs) and the thread split.
struct BondScratch {
    std::vector<double> partial;  // per chunk of links (e_r, e_s, e_m)
    std::vector<double> acc;      // per body (fx, fy, torque): fx fy interleaved, then torques
    // The split of the links over T threads; rebuilt when the topology, the body or link count or
    // the thread count changes.
    uint64_t version = ~uint64_t(0);
    std::size_t nb = 0, nl = 0;
    int threads = 0;
    std::vector<long> rangeChunk;      // T + 1 chunk boundaries of the ranges
    // Per range r: the chunks [innerChunk[2r], innerChunk[2r + 1]) touch no boundary body, so
    // they need no per-link test of w.boundary (the range's first and last chunks or so do);
    // tailSlot[r]: the first side-buffer slot of the chunks after them.
    std::vector<long> innerChunk;
    std::vector<int64_t> tailSlot;
    std::vector<uint8_t> boundary;     // per body: touched by links of more than one range (T > 1)
    std::vector<int64_t> entryStart;   // T + 1: the first side-buffer slot of each range
    std::vector<int32_t> entryBody;    // the body of each slot
    std::vector<double> side;          // 3 per slot: the contribution (fx, fy, torque)

    // The result of the last evaluation, for a re-evaluation of the same state in the same step
    // (engines/bond/BondLoop.hpp, "Re-evaluation"): its key, and once a re-evaluation has been
    // seen (a scene that breaks or slides; none in a lattice that only deforms), the bodies'
    // sums (fx fy interleaved, then torques) and the three strain energies.
    struct Memo {
        long step = -1;
        uint64_t epoch = 0, topology = 0, leftIntact = 0;
        std::size_t nb = 0, nl = 0;
        int tag = -1;
        bool armed = false, have = false;
        std::vector<double> sums;
        double energy[3] = {0.0, 0.0, 0.0};
    } memo;

    // The links' n0 and L0 as a table for the vector kernels (GeometryTable.hpp), and the
    // engine's geometry_table parameter (GeometryTable::Mode).
    GeometryTable geometry;
    int geometryMode = GeometryTable::Auto;

    void plan(const InteractionStore& L, std::size_t nBodies, int T);
};

inline void BondScratch::plan(const InteractionStore& L, std::size_t nBodies, int T) {
    const long nLinks = long(L.size());
    const long nChunks = long((nLinks + kReduceChunk - 1) / kReduceChunk);
    T = int(std::max(1L, std::min(long(T), nChunks)));
    if (version == L.topologyVersion && nb == nBodies && nl == std::size_t(nLinks) && threads == T) return;
    version = L.topologyVersion;
    nb = nBodies;
    nl = std::size_t(nLinks);
    threads = T;
    rangeChunk.assign(T + 1, 0);
    for (int r = 0; r <= T; ++r) rangeChunk[r] = long(r) * nChunks / T;
    innerChunk.assign(2 * T, 0);
    tailSlot.assign(T, 0);
    entryStart.assign(T + 1, 0);
    entryBody.clear();
    boundary.clear();
    side.clear();
    if (T == 1) return;
    // owner: -1 untouched, r the one range touching it, -2 more than one (ranges in order).
    std::vector<int32_t> owner(nBodies, -1);
    for (int r = 0; r < T; ++r) {
        const long k1 = std::min(nLinks, rangeChunk[r + 1] * long(kReduceChunk));
        for (long k = rangeChunk[r] * long(kReduceChunk); k < k1; ++k)
            for (const int32_t b : {L.i[k], L.j[k]}) owner[b] = owner[b] == -1 ? r : owner[b] == r ? r : -2;
    }
    boundary.assign(nBodies, 0);
    for (std::size_t b = 0; b < nBodies; ++b) boundary[b] = owner[b] == -2;
    for (int r = 0; r < T; ++r) {
        // The inner chunks: after the last chunk of the range's head that has a boundary link
        // end, up to the first of its tail; a range with boundary ends throughout has none.
        const long c0 = rangeChunk[r], c1 = rangeChunk[r + 1];
        std::vector<int64_t> ends;  // per chunk of the range: its link ends on boundary bodies
        for (long c = c0; c < c1; ++c) {
            const std::size_t before = entryBody.size();
            const long k1 = std::min(nLinks, (c + 1) * long(kReduceChunk));
            for (long k = c * long(kReduceChunk); k < k1; ++k) {
                if (boundary[L.i[k]]) entryBody.push_back(L.i[k]);
                if (boundary[L.j[k]]) entryBody.push_back(L.j[k]);
            }
            ends.push_back(int64_t(entryBody.size() - before));
        }
        long head = c0, tail = c1;
        while (head < tail && ends[head - c0]) ++head;
        while (tail > head && ends[tail - 1 - c0]) --tail;
        // Only a run of chunks free of boundary ends is inner; a boundary chunk amid it (not on
        // a lattice) makes the whole range go through the tested path.
        for (long q = head; q < tail; ++q)
            if (ends[q - c0]) head = tail = c1;
        innerChunk[2 * r] = head;
        innerChunk[2 * r + 1] = tail;
        tailSlot[r] = entryStart[r];
        for (long q = c0; q < tail; ++q) tailSlot[r] += ends[q - c0];
        entryStart[r + 1] = int64_t(entryBody.size());
    }
    side.assign(3 * entryBody.size(), 0.0);
}

}  // namespace mesolith
