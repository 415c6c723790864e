#include "GridCollider.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "core/Checkpoint.hpp"
#include "core/Errors.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void GridCollider::declare(Declaration<GridCollider>& d) {
    d.summary("cell-grid collider: frictional contacts between unlinked bodies that touch (fragments)")
        .role(Role::Generic)
        .doc("Finds pairs of bodies that are not linked and whose gap is below margin times the sum of their "
             "radii, and adds them as frictional contacts (state D, departing, until friction.States sees them "
             "touch; then the same states B, C, D as broken bonds). Only bodies with a broken link or with no "
             "link at all are searched around, and nothing runs while every link of the scene is intact and "
             "every body is linked (unless always = True): an intact elastic scene does not pay for it. The "
             "grid (cell = the largest diameter times (1 + margin)) spans the bounding box of the bodies at "
             "each call, so it grows with particles that fly far: a dense array while it has at most "
             "4 nb + 1024 cells, beyond that only the occupied cells (memory O(nb) however far a body goes); a "
             "non-finite position raises InstabilityError naming the body. With skin > 0 (and a dense grid) "
             "the grid is searched only to build neighbour lists (a Verlet list: the pairs not linked within "
             "2 rmax (1 + margin) + skin 2 rmax, rmax the largest radius), rebuilt when a body has moved more than "
             "0.45 skin 2 rmax since, or the links, margin, skin, rmax or the bodies changed; between builds only the "
             "listed pairs are tested, with the grid search's own tests and order, so the contacts found "
             "are the same, in the same order, as with skin = 0 (a search of the grid at every call). Contacts (never bonds) that have "
             "separated beyond the margin are removed. Stiffness and friction of new contacts: Kr, Ks, mu_s, "
             "mu_d; the defaults (0 / -1) take those of the first link of either body (the lattice "
             "material). Run it every few steps (`every`) when the margin covers the motion in between. "
             "Publishes 'contact.found', 'contact.removed' (counts so far) and 'contact.grid_cells' (cells of the last grid).");
    d.param("margin", &GridCollider::margin, 0.1, "1",
            "detection distance beyond contact, as a fraction of the sum of the radii")
        .range(0.0, 10.0);
    d.param("Kr", &GridCollider::Kr, 0.0, "force/length", "normal stiffness of new contacts; 0 = from the lattice")
        .nonNegative();
    d.param("Ks", &GridCollider::Ks, -1.0, "force/length", "shear (friction spring) stiffness; -1 = from the lattice")
        .range(-1.0, 1e300);
    d.param("mu_s", &GridCollider::mu_s, -1.0, "1", "static friction coefficient; -1 = from the lattice")
        .range(-1.0, 1e300);
    d.param("mu_d", &GridCollider::mu_d, -1.0, "1", "sliding friction coefficient; -1 = from the lattice")
        .range(-1.0, 1e300);
    d.param("always", &GridCollider::always, false, "", "search even while every link is intact");
    d.param("skin", &GridCollider::skin, 0.1, "1",
            "neighbour-list skin as a fraction of the largest diameter; 0 = search the grid at every call "
            "(the same contacts either way)")
        .range(0.0, 10.0);
    d.param("compact_every", &GridCollider::compact_every, 0L, "steps",
            "park departed broken bonds farther apart than 1.25 L0 outside the link store (Scene::compactLinks) "
            "at the calls on steps where step % compact_every == 0 (after the search); friction.States returns them "
            "before they can touch, so the run is the same bit for bit; 0 = never")
        .range(0, 1e15);
}

static inline uint64_t pairKey(uint32_t a, uint32_t b) {
    if (a > b) std::swap(a, b);
    return (uint64_t(a) << 32) | b;
}

void GridCollider::action(Scene& s) {
    BodyStore& b = s.bodies;
    InteractionStore& L = s.interactions;
    const InteractionStore& P = s.parkedLinks;
    const std::size_t nb = b.size();
    if (nb < 2) return;
    // Which bodies have no link at all: derived from the set of links, so cached per topology
    // (interactions.topologyVersion, and the counts), as pairs_ is.
    // The scene too: an engine moved to another scene (whose version may be the same number)
    // starts over.
    if (cacheScene_ != &s) {
        cacheScene_ = &s;
        pairsVersion_ = linkedVersion_ = firstVersion_ = listVersion_ = ~uint64_t(0);
    }
    if (linkedVersion_ != L.topologyVersion || linked_.size() != nb || linkedLinks_ != L.size()) {
        linked_.assign(nb, 0);
        for (std::size_t k = 0; k < L.size(); ++k) linked_[L.i[k]] = linked_[L.j[k]] = 1;
        // Parked links (Scene::compactLinks: departed broken bonds) are links of their bodies;
        // parking and returning change the topology, so this cache follows them.
        for (std::size_t k = 0; k < P.size(); ++k) linked_[P.i[k]] = linked_[P.j[k]] = 1;
        anyUnlinked_ = std::find(linked_.begin(), linked_.end(), uint8_t(0)) != linked_.end();
        linkedVersion_ = L.topologyVersion;
        linkedLinks_ = L.size();
    }
    // Candidates: bodies with a non-intact link or with no link at all (before the removals).
    const std::vector<int32_t>& broken = s.nonIntactLinks();
    const bool any = always || anyUnlinked_ || !broken.empty() || P.size() > 0;
    if (any) {
        cand_.assign(nb, 0);
        if (always) std::fill(cand_.begin(), cand_.end(), 1);
        for (const int32_t k : broken) cand_[L.i[k]] = cand_[L.j[k]] = 1;
        for (std::size_t k = 0; k < P.size(); ++k) cand_[P.i[k]] = cand_[P.j[k]] = 1;  // broken bonds too
        if (anyUnlinked_)
            for (std::size_t i = 0; i < nb; ++i)
                if (!linked_[i]) cand_[i] = 1;
    }

    // Remove separated contacts first (never bonds: a broken bond keeps its history). Contacts
    // are never intact, so the links not intact are all that need looking at.
    bool anyDrop = false;
    for (const int32_t kk : broken) {
        const std::size_t k = std::size_t(kk);
        if (L.kind[k] != uint8_t(LinkKind::Contact) || L.state[k] != uint8_t(LinkState::Departing)) continue;
        const long i = L.i[k], j = L.j[k];
        const double dx = b.pos[2 * j] - b.pos[2 * i], dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
        const double reach = (b.radius[i] + b.radius[j]) * (1.0 + margin);
        if (dx * dx + dy * dy > reach * reach) {
            if (!anyDrop) drop_.assign(L.size(), 0);
            drop_[k] = 1;
            anyDrop = true;
        }
    }
    if (anyDrop) {
        L.remove(drop_);
        for (uint8_t d : drop_) removed += d;
        s.markLinksChanged();
    }
    if (!any) {
        s.slot(s.published, "contact.found", pubFound_) = double(found);
        s.slot(s.published, "contact.removed", pubRemoved_) = double(removed);
        return;
    }
    const std::vector<uint8_t>& cand = cand_;

    if (pairsVersion_ != L.topologyVersion) {
        pairs_.clear();
        pairs_.reserve(2 * L.size());
        for (std::size_t k = 0; k < L.size(); ++k) pairs_.insert(pairKey(L.i[k], L.j[k]));
        for (std::size_t k = 0; k < P.size(); ++k) pairs_.insert(pairKey(P.i[k], P.j[k]));
        pairsVersion_ = L.topologyVersion;
    }

    // Grid over the bounding box.
    double xmin = HUGE_VAL, ymin = HUGE_VAL, xmax = -HUGE_VAL, ymax = -HUGE_VAL, rmax = 0.0;
    bool finite = true;  // std::min and std::max would pass a NaN by
    for (std::size_t i = 0; i < nb; ++i) {
        finite = finite && std::isfinite(b.pos[2 * i]) && std::isfinite(b.pos[2 * i + 1]);
        xmin = std::min(xmin, b.pos[2 * i]);
        xmax = std::max(xmax, b.pos[2 * i]);
        ymin = std::min(ymin, b.pos[2 * i + 1]);
        ymax = std::max(ymax, b.pos[2 * i + 1]);
        rmax = std::max(rmax, b.radius[i]);
    }
    if (!finite || !std::isfinite(xmax - xmin) || !std::isfinite(ymax - ymin)) {
        std::size_t bad = 0;
        while (bad + 1 < nb && std::isfinite(b.pos[2 * bad]) && std::isfinite(b.pos[2 * bad + 1])) ++bad;
        std::ostringstream os;
        os << Scene::labelOf(*this) << ": at step " << s.step << " body " << bad << " is at (" << b.pos[2 * bad] << ", "
           << b.pos[2 * bad + 1] << "), not a finite position (or the bodies span more than the range of a double); "
           << "reduce dt, or remove the bodies that fly off";
        throw InstabilityError(os.str());
    }
    const double cell = 2.0 * rmax * (1.0 + margin);
    // Cells of side `cell` over the bounding box: a dense array while it has at most
    // 4 nb + 1024 cells; beyond that (a body flown far off makes the box huge and nearly empty)
    // only the occupied cells, sorted by key, so that memory stays O(nb) however far a body
    // goes and the search keeps its cost. The same cells and visiting order either way.
    const double cap = 4.0 * double(nb) + 1024.0;
    const double fx = (xmax - xmin) / cell, fy = (ymax - ymin) / cell;
    constexpr double kMaxCell = 2147483647.0;  // cell indices clamped to 2^31 - 1 (still exact: distances decide)
    const bool dense = (std::floor(fx) + 1.0) * (std::floor(fy) + 1.0) <= cap;
    sparseGrid = !dense;
    const long nx = long(std::min(fx, kMaxCell)) + 1, ny = long(std::min(fy, kMaxCell)) + 1;
    auto cellX = [&](std::size_t i) { return long(std::min((b.pos[2 * i] - xmin) / cell, kMaxCell)); };
    auto cellY = [&](std::size_t i) { return long(std::min((b.pos[2 * i + 1] - ymin) / cell, kMaxCell)); };
    // Material of a new contact from the first link of either body (derived from the set of
    // links: cached per topology).
    auto rankOf = [&](int64_t m) { return m >= 0 ? L.rank[std::size_t(m)] : P.rank[std::size_t(-2 - m)]; };
    auto matOf = [&](int64_t m) -> const Material& {
        return m >= 0 ? L.mat(std::size_t(m)) : P.mat(std::size_t(-2 - m));
    };
    if (firstVersion_ != L.topologyVersion || firstLink_.size() != nb || firstLinks_ != L.size()) {
        firstLink_.assign(nb, -1);
        for (std::size_t k = L.size(); k-- > 0;) firstLink_[L.i[k]] = firstLink_[L.j[k]] = int64_t(k);
        // A parked link that ranks before a body's first link in the store is its first link:
        // encoded -2 - (parked row).
        for (std::size_t k = 0; k < P.size(); ++k)
            for (const int32_t body : {P.i[k], P.j[k]}) {
                int64_t& f = firstLink_[std::size_t(body)];
                if (f == -1 || P.rank[k] < rankOf(f)) f = -2 - int64_t(k);
            }
        firstVersion_ = L.topologyVersion;
        firstLinks_ = L.size();
    }
    const std::vector<int64_t>& firstLink = firstLink_;
    bool added = false;
    // A new contact (i, j), i a candidate, within reach and not linked (pairs_ says).
    auto addContact = [&](std::size_t i, std::size_t j) {
        BondParams pr;
        const int64_t m = firstLink[i] != -1 ? firstLink[i] : firstLink[j];
        if (m == -1 && Kr <= 0)
            throw ParameterError(Scene::labelOf(*this) +
                                 ".Kr: bodies without links meet; give the contact stiffness Kr > 0");
        pr.Kr = Kr > 0 ? Kr : matOf(m).Kr;
        pr.Ks = Ks >= 0 ? Ks : (m != -1 ? matOf(m).Kt : 0.0);
        pr.mu_s = mu_s >= 0 ? mu_s : (m != -1 ? matOf(m).mu_s : 0.0);
        pr.mu_d = mu_d >= 0 ? mu_d : (m != -1 ? matOf(m).mu_d : 0.0);
        pr.Kt = pr.Ks > 0 ? pr.Ks : pr.Kr;
        L.contact(b, long(std::min(i, j)), long(std::max(i, j)), pr);
        ++found;
        added = true;
    };

    // With a skin, the neighbour lists (pairs not linked within the reach plus the skin when
    // they were built) replace the search of the grid while no body has moved more than
    // kRebuild skin since; see buildLists for why they find the same contacts in the same order.
    const double skinLength = skin * 2.0 * rmax;
    const double extent =
        std::max(std::max(std::fabs(xmin), std::fabs(xmax)), std::max(std::fabs(ymin), std::fabs(ymax)));
    if (dense && skinLength > 0.0 && skinUsable(extent, cell, skinLength)) {
        gridCells = nx * ny;
        if (!listsCurrent(b, L, rmax, skinLength)) buildLists(b, L, rmax, skinLength, xmin, ymin);
        // Hits of candidate i, in the order of the grid search: cell row, cell column, body id.
        for (std::size_t i = 0; i < nb; ++i) {
            if (!cand[i]) continue;
            hits_.clear();
            const long cx = cellX(i), cy = cellY(i);
            for (int64_t p = listStart_[i]; p < listStart_[i + 1]; ++p) {
                const std::size_t j = std::size_t(listBody_[p]);
                if (cand[j] && j < i) continue;  // each candidate pair once
                const double dx = b.pos[2 * j] - b.pos[2 * i], dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
                const double reach = (b.radius[i] + b.radius[j]) * (1.0 + margin);
                if (dx * dx + dy * dy > reach * reach) continue;
                const long jx = cellX(j), jy = cellY(j);
                if (jx < cx - 1 || jx > cx + 1 || jy < cy - 1 || jy > cy + 1) continue;  // not a neighbour cell
                hits_.push_back({jy, jx, int64_t(j)});
            }
            if (hits_.size() > 1) std::sort(hits_.begin(), hits_.end());
            for (const Hit& h : hits_) {
                const std::size_t j = std::size_t(h.j);
                if (!pairs_.insert(pairKey(uint32_t(i), uint32_t(j))).second) continue;  // already linked
                addContact(i, j);
            }
        }
        if (added) {
            pairsVersion_ = L.topologyVersion;  // pairs_ already holds the new ones
            listVersion_ = L.topologyVersion;   // the lists may keep them: pairs_ rules them out
            s.markLinksChanged();
        }
        if (compact_every > 0 && s.step % compact_every == 0) s.compactLinks();
        s.slot(s.published, "contact.found", pubFound_) = double(found);
        s.slot(s.published, "contact.removed", pubRemoved_) = double(removed);
        s.slot(s.published, "contact.grid_cells", pubCells_) = double(gridCells);
        return;
    }

    // Work arrays kept between calls (no allocation per call once they have grown).
    std::vector<int64_t>& start = start_;
    std::vector<int32_t>& items = items_;
    std::vector<int64_t>& keys = keys_;  // sparse: key of each occupied cell (cy nx + cx), ascending
    items.resize(nb);
    keys.clear();
    if (dense) {
        gridCells = nx * ny;
        start.assign(std::size_t(nx * ny) + 1, 0);
        for (std::size_t i = 0; i < nb; ++i) ++start[cellY(i) * nx + cellX(i) + 1];
        for (long c = 0; c < nx * ny; ++c) start[c + 1] += start[c];
        std::vector<int64_t>& fill = fill_;
        fill.assign(start.begin(), start.end() - 1);
        for (std::size_t i = 0; i < nb; ++i) items[fill[cellY(i) * nx + cellX(i)]++] = int32_t(i);
    } else {
        start.clear();
        std::vector<std::pair<int64_t, int32_t>> kb(nb);
        for (std::size_t i = 0; i < nb; ++i) kb[i] = {int64_t(cellY(i)) * nx + cellX(i), int32_t(i)};
        std::sort(kb.begin(), kb.end());
        for (std::size_t p = 0; p < nb; ++p) {
            if (p == 0 || kb[p].first != kb[p - 1].first) {
                keys.push_back(kb[p].first);
                start.push_back(int64_t(p));
            }
            items[p] = kb[p].second;
        }
        start.push_back(int64_t(nb));
        gridCells = long(keys.size());
    }
    // Range of items in cell (gx, gy): [lo, hi).
    auto cellRange = [&](long gx, long gy, int64_t& lo, int64_t& hi) {
        const int64_t key = int64_t(gy) * nx + gx;
        if (dense) {
            lo = start[key];
            hi = start[key + 1];
            return;
        }
        const auto it = std::lower_bound(keys.begin(), keys.end(), key);
        if (it == keys.end() || *it != key) {
            lo = hi = 0;
            return;
        }
        const std::size_t c = std::size_t(it - keys.begin());
        lo = start[c];
        hi = start[c + 1];
    };

    for (std::size_t i = 0; i < nb; ++i) {
        if (!cand[i]) continue;
        const long cx = cellX(i), cy = cellY(i);
        for (long gy = std::max(0L, cy - 1); gy <= std::min(ny - 1, cy + 1); ++gy)
            for (long gx = std::max(0L, cx - 1); gx <= std::min(nx - 1, cx + 1); ++gx) {
                int64_t lo, hi;
                cellRange(gx, gy, lo, hi);
                for (int64_t p = lo; p < hi; ++p) {
                    const std::size_t j = std::size_t(items[p]);
                    if (j == i || (cand[j] && j < i)) continue;  // each candidate pair once
                    const double dx = b.pos[2 * j] - b.pos[2 * i], dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
                    const double reach = (b.radius[i] + b.radius[j]) * (1.0 + margin);
                    if (dx * dx + dy * dy > reach * reach) continue;
                    if (!pairs_.insert(pairKey(uint32_t(i), uint32_t(j))).second) continue;  // already linked
                    addContact(i, j);
                }
            }
    }
    if (added) {
        pairsVersion_ = L.topologyVersion;  // pairs_ already holds the new ones
        listVersion_ = L.topologyVersion;
        s.markLinksChanged();
    }
    if (compact_every > 0 && s.step % compact_every == 0) s.compactLinks();
    s.slot(s.published, "contact.found", pubFound_) = double(found);
    s.slot(s.published, "contact.removed", pubRemoved_) = double(removed);
    s.slot(s.published, "contact.grid_cells", pubCells_) = double(gridCells);
}

// Neighbour lists with a skin (a Verlet list): why they find the contacts of the grid search,
// in its order.
//  - The grid search adds (i, j) for a candidate i when j lies in one of the 3 x 3 cells
//    around i's, j != i, not (j a candidate and j < i), |x_j - x_i| <= reach_ij =
//    (r_i + r_j)(1 + margin), and the pair is not linked (pairs_). It visits the cells by row,
//    then column, and the bodies of a cell by increasing id (the counting sort and the sparse
//    sort keep id order within a cell); so the contacts of candidate i are added in the order
//    (cell row, cell column, id) of j, and the candidates by increasing id.
//  - buildLists puts every pair (both ways) that is not linked and lies within
//    D = 2 rmax (1 + margin) + skin >= reach_ij + skin into the lists, at the positions X0 of
//    the build. While no body has moved more than kRebuild skin from X0 (listsCurrent checks
//    it at every call), a pair within reach_ij now was within reach_ij + 2 kRebuild skin <= D
//    then: it is in the lists unless it was linked then. A linked pair stays linked until a
//    link is removed, which changes the topology, and a changed topology (other than by this
//    engine's own new contacts, which pairs_ rules out), rmax, margin, skin or body count
//    rebuilds the lists. The lists depend on nothing else (no state, no epoch), so when they are
//    rebuilt (after a checkpoint load: never saved) does not matter.
//  - The list search applies to each listed j of candidate i the grid search's tests, the
//    neighbour-cell test included (with the cells of the current grid: the same bounding box
//    and cell size, computed by the same code), then sorts the hits by (cell row, cell column,
//    id) and adds them in that order with the same pairs_ test: the same contacts in the same
//    order with the same parameters, so the same links, bits and events.
//  - Rounding: the distances are computed in floating point. The part of the skin the rebuild
//    rule leaves unused, (1 - 2 kRebuild) skin = 0.1 skin, exceeds the sum of their errors (a
//    few ulp of the coordinates) while skinUsable holds (coordinates and cell below 1e7 skin);
//    otherwise the grid search runs. The build's grid cells are 1e-6 wider than D, so that no
//    pair within D falls two cells apart by rounding.
constexpr double kRebuild = 0.45;

bool GridCollider::skinUsable(double extent, double cell, double skinLength) {
    return std::isfinite(extent) && (extent + cell) * 1e-9 < 0.01 * skinLength;
}

bool GridCollider::listsCurrent(const BodyStore& b, const InteractionStore& L, double rmax, double skinLength) {
    const std::size_t nb = b.size();
    if (listNb_ != nb || listVersion_ != L.topologyVersion || listRmax_ != rmax || listMargin_ != margin ||
        listSkin_ != skinLength || listX0_.size() != 2 * nb)
        return false;
    const double lim = kRebuild * skinLength, lim2 = lim * lim;
    const double* x = b.pos.data();
    const double* x0 = listX0_.data();
    int64_t far = 0;
    for (std::size_t q = 0; q < nb; ++q) {
        const double dx = x[2 * q] - x0[2 * q], dy = x[2 * q + 1] - x0[2 * q + 1];
        far |= int64_t(!(dx * dx + dy * dy <= lim2));
    }
    return far == 0;
}

void GridCollider::buildLists(const BodyStore& b, const InteractionStore& L, double rmax, double skinLength,
                              double xmin, double ymin) {
    const std::size_t nb = b.size();
    ++listBuilds;
    listX0_.assign(b.pos.begin(), b.pos.end());
    listNb_ = nb;
    listVersion_ = L.topologyVersion;
    listRmax_ = rmax;
    listMargin_ = margin;
    listSkin_ = skinLength;
    const double dist = 2.0 * rmax * (1.0 + margin) + skinLength, dist2 = dist * dist;
    const double cellB = dist * (1.0 + 1e-6);
    // A dense grid of the build cells over the same box (fewer cells than the search grid,
    // which is dense here).
    double xmax = xmin, ymax = ymin;
    for (std::size_t i = 0; i < nb; ++i) {
        xmax = std::max(xmax, b.pos[2 * i]);
        ymax = std::max(ymax, b.pos[2 * i + 1]);
    }
    const long nx = long((xmax - xmin) / cellB) + 1, ny = long((ymax - ymin) / cellB) + 1;
    auto cx = [&](std::size_t i) { return std::min(nx - 1, std::max(0L, long((b.pos[2 * i] - xmin) / cellB))); };
    auto cy = [&](std::size_t i) { return std::min(ny - 1, std::max(0L, long((b.pos[2 * i + 1] - ymin) / cellB))); };
    std::vector<int64_t> start(std::size_t(nx * ny) + 1, 0);
    std::vector<int32_t> items(nb);
    for (std::size_t i = 0; i < nb; ++i) ++start[cy(i) * nx + cx(i) + 1];
    for (long c = 0; c < nx * ny; ++c) start[c + 1] += start[c];
    {
        std::vector<int64_t> fill(start.begin(), start.end() - 1);
        for (std::size_t i = 0; i < nb; ++i) items[fill[cy(i) * nx + cx(i)]++] = int32_t(i);
    }
    std::vector<std::pair<int32_t, int32_t>> pairs;  // (body, neighbour), both ways
    for (std::size_t i = 0; i < nb; ++i) {
        const long gx0 = cx(i), gy0 = cy(i);
        for (long gy = std::max(0L, gy0 - 1); gy <= std::min(ny - 1, gy0 + 1); ++gy)
            for (long gx = std::max(0L, gx0 - 1); gx <= std::min(nx - 1, gx0 + 1); ++gx)
                for (int64_t p = start[gy * nx + gx]; p < start[gy * nx + gx + 1]; ++p) {
                    const std::size_t j = std::size_t(items[p]);
                    if (j <= i) continue;
                    const double dx = b.pos[2 * j] - b.pos[2 * i], dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
                    if (!(dx * dx + dy * dy <= dist2)) continue;
                    if (pairs_.count(pairKey(uint32_t(i), uint32_t(j)))) continue;  // linked
                    pairs.push_back({int32_t(i), int32_t(j)});
                    pairs.push_back({int32_t(j), int32_t(i)});
                }
    }
    listStart_.assign(nb + 1, 0);
    for (auto& pr : pairs) ++listStart_[std::size_t(pr.first) + 1];
    for (std::size_t i = 0; i < nb; ++i) listStart_[i + 1] += listStart_[i];
    listBody_.resize(pairs.size());
    std::vector<int64_t> fill(listStart_.begin(), listStart_.end() - 1);
    for (auto& pr : pairs) listBody_[std::size_t(fill[std::size_t(pr.first)]++)] = pr.second;
}

// The counts so far (published), so that a restarted run goes on counting.
void GridCollider::saveState(Scene&, CheckpointWriter& w, const std::string& pre) {
    w.integer(pre + "found", found);
    w.integer(pre + "removed", removed);
}

void GridCollider::loadState(Scene&, const Checkpoint& c, const std::string& pre) {
    found = long(c.integer(pre + "found"));
    removed = long(c.integer(pre + "removed"));
}

MESOLITH_REGISTER_ENGINE(GridCollider);

}  // namespace mesolith
