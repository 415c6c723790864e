// The links' geometry as a table: the vector bond kernels' input on scenes far larger than the
// caches. In a lattice of one radius the links' reference direction n0 (2 doubles) and length L0
// (1 double) take a few distinct values only (25 in L(700,1400): three bond directions, rounded a
// little differently from row to row). Where there are at most kMax of them, link k's triple is
// read as entry index[k] (1 byte) of a table the AVX-512 kernel looks up in registers, by
// permutes, instead of streaming 24 B per link from memory. The values are those of the columns,
// so the results are the same bits; only the memory traffic changes (doc/performance.md, "The
// links' geometry table"). The columns n0 and L0 stay what every other code reads and writes.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/Params.hpp"
#include "engines/bond/BondKernelSimd.hpp"

namespace mesolith {

class Scene;
class InteractionStore;

struct GeometryTable {
    static constexpr int kMax = bondsimd::kGeoTableMax;
    // Force evaluations with one key before the table is built: a scene whose columns change at
    // every step (a Python engine, advance(1) calls) keeps reading the columns and pays no
    // rebuilds; a run of advance(n) builds it once, at its third evaluation.
    static constexpr int kStable = 3;
    // bond.Linear's and bond.Central's geometry_table: auto (from kMinBodies bodies, AVX-512), on, off.
    enum Mode : int { Auto = 0, On = 1, Off = 2 };
    static constexpr long kMinBodies = 1L << 16;  // 1.5 MB of positions and angles: beyond the L2

    // The table for the scene's links as they are now, or null: not wanted, the key not yet
    // stable for kStable evaluations, or more than kMax distinct (n0, L0) (then not tried again
    // until the key changes).
    const GeometryTable* current(const Scene& s, bool wanted);

    // Entry e: n0x tab[e], n0y tab[kMax + e], L0 tab[2 kMax + e]; the unused entries are +0.
    alignas(64) double tab[3 * kMax] = {};
    // Per link its entry, and kPad bytes of 0 beyond the last link (whole vectors are loaded).
    std::vector<uint8_t> index;
    static constexpr std::size_t kPad = 64;
    int entries = 0;
    // The table is current (the last current() call returned it).
    bool inUse() const { return valid_; }

  private:
    bool build(const InteractionStore& L);
    // The key: no n0 or L0 changed while the scene's epoch (scripts, Python engines, checkpoint
    // loads), the topology (links added, removed, compacted, reordered), the anchors
    // (InteractionStore::anchorVersion) and the link count stay the same.
    uint64_t epoch_ = 0, topology_ = ~uint64_t(0), anchors_ = ~uint64_t(0);
    std::size_t links_ = ~std::size_t(0);
    int seen_ = 0;
    bool valid_ = false, failed_ = false;
};

// The geometry_table parameter of a bond engine E (bond.Linear, bond.Central; a member
// std::string geometry_table), and its value as a GeometryTable::Mode.
template <class E>
void declareGeometryTable(Declaration<E>& d) {
    d.param("geometry_table", &E::geometry_table, std::string("auto"), "",
            "read the links' n0 and L0 through a table of their distinct values (at most 32; 1 byte per link "
            "instead of 24) in the vector kernels: 'auto' on scenes of 65536 bodies or more at SIMD level avx512, "
            "'on' at any size and vector level, 'off' never. The same values, so the same results; less memory traffic on scenes larger than the "
            "caches. Built after three force evaluations with unchanged columns; a scene with more than 32 "
            "distinct (n0, L0) reads the columns")
        .oneOf({"auto", "on", "off"});
}
// (only the declared values reach it: oneOf)
inline int geometryMode(const std::string& v) {
    return v == "on" ? GeometryTable::On : v == "off" ? GeometryTable::Off : GeometryTable::Auto;
}

}  // namespace mesolith
