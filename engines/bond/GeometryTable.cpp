#include "GeometryTable.hpp"

#include <cstring>

#include "core/Scene.hpp"

namespace mesolith {

const GeometryTable* GeometryTable::current(const Scene& s, bool wanted) {
    if (!wanted) return nullptr;
    const InteractionStore& L = s.interactions;
    if (epoch_ != s.epoch() || topology_ != L.topologyVersion || anchors_ != L.anchorVersion || links_ != L.size()) {
        epoch_ = s.epoch(), topology_ = L.topologyVersion, anchors_ = L.anchorVersion, links_ = L.size();
        seen_ = 0;
        valid_ = failed_ = false;  // (index and tab stay: the rebuild's first guess)
    }
    if (valid_) return this;
    if (failed_ || ++seen_ < kStable) return nullptr;
    valid_ = build(L);
    failed_ = !valid_;
    return valid_ ? this : nullptr;
}

bool GeometryTable::build(const InteractionStore& L) {
    const std::size_t n = L.size();
    // Compared bit for bit: the kernel must read exactly the column's values.
    auto same = [&](std::size_t k, int e) {
        return std::memcmp(&L.n0[2 * k], &tab[e], sizeof(double)) == 0 &&
               std::memcmp(&L.n0[2 * k + 1], &tab[kMax + e], sizeof(double)) == 0 &&
               std::memcmp(&L.L0[k], &tab[2 * kMax + e], sizeof(double)) == 0;
    };
    // Two tries: with the last table's entries (a rebuild after the epoch changed finds every
    // link where it was), then, if that overflows, from an empty table.
    for (int attempt = 0; attempt < 2; ++attempt) {
        const bool hint = attempt == 0 && entries > 0 && index.size() >= n;
        if (!hint) {
            entries = 0;
            for (double& x : tab) x = 0.0;
        }
        if (index.size() != n + kPad) index.resize(n + kPad, 0);
        bool full = false;
        int last = 0;
        for (std::size_t k = 0; k < n && !full; ++k) {
            int e = hint && index[k] < entries ? index[k] : last;
            if (!(e < entries && same(k, e))) {
                e = 0;
                while (e < entries && !same(k, e)) ++e;
                if (e == entries) {
                    if (entries == kMax) {
                        full = true;
                        break;
                    }
                    tab[e] = L.n0[2 * k], tab[kMax + e] = L.n0[2 * k + 1], tab[2 * kMax + e] = L.L0[k];
                    ++entries;
                }
            }
            index[k] = uint8_t(e);
            last = e;
        }
        if (!full) {
            std::fill(index.begin() + std::ptrdiff_t(n), index.end(), uint8_t(0));
            return true;
        }
    }
    entries = 0;
    std::vector<uint8_t>().swap(index);  // (no memory kept for a scene that cannot use it)
    return false;
}

}  // namespace mesolith
