// Body order for memory locality, and link compaction (doc/ARCHITECTURE.md, "Body order and
// link compaction"). Neither changes the physics: reordering moves every column with its
// rows (bodies and links keep their stable ids), compaction removes only links that carry no
// force and that nothing reads.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "Errors.hpp"
#include "Scene.hpp"

namespace mesolith {

namespace {

// Hilbert index of (x, y) on a 2^bits x 2^bits grid (the classic iterative rotation form).
uint64_t hilbertKey(uint32_t x, uint32_t y, int bits) {
    const uint32_t n = 1u << bits;
    uint64_t d = 0;
    for (uint32_t s = n / 2; s > 0; s /= 2) {
        const uint32_t rx = (x & s) ? 1u : 0u, ry = (y & s) ? 1u : 0u;
        d += uint64_t(s) * uint64_t(s) * ((3u * rx) ^ ry);
        if (ry == 0) {  // rotate the quadrant (flipping the higher bits too is harmless: only lower ones are read)
            if (rx == 1) {
                x = n - 1 - x;
                y = n - 1 - y;
            }
            std::swap(x, y);
        }
    }
    return d;
}

uint64_t spread(uint32_t v) {  // bits of v at the even positions
    uint64_t x = v;
    x = (x | (x << 16)) & 0x0000FFFF0000FFFFull;
    x = (x | (x << 8)) & 0x00FF00FF00FF00FFull;
    x = (x | (x << 4)) & 0x0F0F0F0F0F0F0F0Full;
    x = (x | (x << 2)) & 0x3333333333333333ull;
    x = (x | (x << 1)) & 0x5555555555555555ull;
    return x;
}

}  // namespace

std::vector<int64_t> curveOrderOf(const double* pos, std::size_t n, const std::string& curve, const int64_t* ids) {
    if (curve != "hilbert" && curve != "morton" && curve != "rows")
        throw ParameterError("order = '" + curve + "' is out of range: allowed 'hilbert', 'morton', 'rows' or a permutation of the rows");
    std::vector<int64_t> order(n);
    std::iota(order.begin(), order.end(), int64_t(0));
    double xmin = HUGE_VAL, ymin = HUGE_VAL, xmax = -HUGE_VAL, ymax = -HUGE_VAL;
    for (std::size_t r = 0; r < n; ++r) {
        const double x = pos[2 * r], y = pos[2 * r + 1];
        if (!std::isfinite(x) || !std::isfinite(y))
            throw ParameterError("order = '" + curve + "': body " + std::to_string(ids ? ids[r] : int64_t(r)) +
                                 " (row " + std::to_string(r) + ") has a non-finite position");
        xmin = std::min(xmin, x);
        xmax = std::max(xmax, x);
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
    }
    if (n < 2) return order;
    constexpr int kBits = 16;
    constexpr double kCells = double(1u << kBits);
    // One scale for both axes (square cells), so that the curve follows the geometry.
    const double span = std::max(xmax - xmin, ymax - ymin);
    const double scale = span > 0 && std::isfinite(span) ? (kCells - 1.0) / span : 0.0;
    std::vector<uint64_t> key(n);
    for (std::size_t r = 0; r < n; ++r) {
        const uint32_t qx = uint32_t(std::min(kCells - 1.0, std::floor((pos[2 * r] - xmin) * scale)));
        const uint32_t qy = uint32_t(std::min(kCells - 1.0, std::floor((pos[2 * r + 1] - ymin) * scale)));
        if (curve == "hilbert") key[r] = hilbertKey(qx, qy, kBits);
        else if (curve == "morton") key[r] = spread(qx) | (spread(qy) << 1);
        else key[r] = (uint64_t(qy) << 32) | qx;
    }
    std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return key[a] < key[b]; });
    return order;
}

std::vector<int64_t> Scene::curveOrder(const std::string& curve) const {
    return curveOrderOf(bodies.pos.data(), bodies.size(), curve, bodies.hasIds() ? bodies.id_.data() : nullptr);
}

std::vector<int64_t> Scene::reorderBodies(const std::vector<int64_t>& order) {
    const std::size_t nb = bodies.size();
    if (order.size() != nb)
        throw ParameterError("order: " + std::to_string(order.size()) + " rows given for " + std::to_string(nb) +
                             " bodies; allowed a permutation of 0.." + std::to_string(long(nb) - 1));
    std::vector<int64_t> rowOf(nb, -1);  // new row of each old row
    for (std::size_t r = 0; r < nb; ++r) {
        const int64_t o = order[r];
        if (o < 0 || uint64_t(o) >= nb)
            throw ParameterError("order[" + std::to_string(r) + "] = " + std::to_string(o) +
                                 " is out of range: allowed a permutation of 0.." + std::to_string(long(nb) - 1));
        if (rowOf[std::size_t(o)] >= 0)
            throw ParameterError("order: row " + std::to_string(o) +
                                 " appears twice; allowed a permutation of 0.." + std::to_string(long(nb) - 1));
        rowOf[std::size_t(o)] = int64_t(r);
    }
    std::vector<int64_t> back;  // new row of each link row before the parked links returned
    returnParkedLinks(true, &back);  // every link takes part in the sort
    bodies.permute(order);

    InteractionStore& L = interactions;
    const std::size_t nl = L.size();
    std::vector<uint64_t> key(nl);
    for (std::size_t k = 0; k < nl; ++k) {
        const uint32_t a = uint32_t(rowOf[std::size_t(L.i[k])]), b = uint32_t(rowOf[std::size_t(L.j[k])]);
        L.i[k] = int32_t(a);
        L.j[k] = int32_t(b);
        key[k] = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
    }
    std::vector<int64_t> lorder(nl);
    std::iota(lorder.begin(), lorder.end(), int64_t(0));
    std::stable_sort(lorder.begin(), lorder.end(), [&](int64_t a, int64_t b) { return key[a] < key[b]; });
    std::vector<uint64_t>().swap(key);  // freed before the column copies
    L.permute(lorder);  // bumps topologyVersion: plans, adjacency, pair sets rebuild
    std::vector<int64_t> sortedRow(nl);
    for (std::size_t r = 0; r < nl; ++r) sortedRow[std::size_t(lorder[r])] = int64_t(r);
    for (auto& e : engines)
        if (e) e->remap(*this, rowOf, sortedRow);
    // The returned map is from the rows before the call (before parked links came back).
    std::vector<int64_t> linkRow = sortedRow;
    if (!back.empty()) {
        linkRow.assign(back.size(), -1);
        for (std::size_t k = 0; k < back.size(); ++k) linkRow[k] = sortedRow[std::size_t(back[k])];
    }
    // Forces, torques and the link outputs moved with their rows: they stay the values of the
    // last evaluation (no re-evaluation, so a reordered run starts from the same bits).
    return linkRow;
}

std::size_t Scene::compactLinks() {
    InteractionStore& L = interactions;
    const std::size_t nl = L.size();
    const double* pos = bodies.pos.data();
    std::vector<int64_t> rows;
    for (std::size_t k = 0; k < nl; ++k) {
        if (L.kind[k] != uint8_t(LinkKind::Bond) || L.state[k] != uint8_t(LinkState::Departing)) continue;
        const long a = L.i[k], b = L.j[k];
        const double dx = pos[2 * b] - pos[2 * a], dy = pos[2 * b + 1] - pos[2 * a + 1];
        const double reach = kParkBeyond * L.L0[k];
        if (dx * dx + dy * dy > reach * reach) rows.push_back(int64_t(k));
    }
    if (rows.empty()) return 0;
    InteractionStore& P = parkedLinks;
    L.ensureRank();
    P.ensureRank();
    const std::size_t p0 = P.size();
    P.appendFrom(L, rows);
    // What friction.Coulomb writes for a departing link at every force evaluation: the parked
    // copy holds it, as the link in the store would when it returns.
    for (std::size_t p = p0; p < P.size(); ++p) {
        if (P.hasHistory()) P.slipValid[p] = 0;
        if (!P.force.empty()) P.force[3 * p] = P.force[3 * p + 1] = P.force[3 * p + 2] = 0.0;
    }
    std::vector<uint8_t> drop(nl, 0);
    for (int64_t k : rows) drop[std::size_t(k)] = 1;
    L.remove(drop);
    std::vector<int64_t> linkRow(nl, -1);
    for (std::size_t k = 0, w = 0; k < nl; ++k)
        if (!drop[k]) linkRow[k] = int64_t(w++);
    for (auto& e : engines)
        if (e) e->remap(*this, {}, linkRow);
    linksParkedTotal += long(rows.size());
    return rows.size();
}

std::size_t Scene::returnParkedLinks(bool all, std::vector<int64_t>* linkRowOut) {
    if (linkRowOut) linkRowOut->clear();
    InteractionStore& P = parkedLinks;
    InteractionStore& L = interactions;
    if (P.size() == 0) return 0;
    const double* pos = bodies.pos.data();
    std::vector<int64_t> rows;
    std::vector<uint8_t> drop(P.size(), 0);
    for (std::size_t p = 0; p < P.size(); ++p) {
        bool back = all;
        if (!back) {
            const long a = P.i[p], b = P.j[p];
            const double dx = pos[2 * b] - pos[2 * a], dy = pos[2 * b + 1] - pos[2 * a + 1];
            const double reach = kReturnWithin * P.L0[p];
            back = !(dx * dx + dy * dy >= reach * reach);  // a NaN distance returns it too
        }
        if (back) {
            rows.push_back(int64_t(p));
            drop[p] = 1;
        }
    }
    if (rows.empty()) return 0;
    const std::size_t n0 = L.size();
    L.ensureRank();  // (it is, while links are parked)
    L.appendFrom(P, rows);
    P.remove(drop);
    // Merge by rank: rows [0, n0) are increasing, the returned ones are sorted here.
    std::vector<int64_t> tail(L.size() - n0);
    std::iota(tail.begin(), tail.end(), int64_t(n0));
    std::sort(tail.begin(), tail.end(), [&](int64_t a, int64_t b) { return L.rank[a] < L.rank[b]; });
    std::vector<int64_t> order;
    order.reserve(L.size());
    std::size_t q = 0, t = 0;
    while (q < n0 || t < tail.size()) {
        if (t == tail.size() || (q < n0 && L.rank[q] < L.rank[std::size_t(tail[t])])) order.push_back(int64_t(q++));
        else order.push_back(tail[t++]);
    }
    L.permute(order);
    std::vector<int64_t> linkRow(n0, -1);
    for (std::size_t r = 0; r < order.size(); ++r)
        if (std::size_t(order[r]) < n0) linkRow[std::size_t(order[r])] = int64_t(r);
    for (auto& e : engines)
        if (e) e->remap(*this, {}, linkRow);
    if (P.size() == 0) {
        L.dropRank();
        P.dropRank();
    }
    linksReturnedTotal += long(rows.size());
    if (linkRowOut) *linkRowOut = std::move(linkRow);
    return rows.size();
}

}  // namespace mesolith
