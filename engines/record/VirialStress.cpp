#include "VirialStress.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/LinkGeometry.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void VirialStress::declare(Declaration<VirialStress>& d) {
    d.summary("average stress from the link forces (bond virial), over the sample or a region")
        .role(Role::Output)
        .readsLinkOutputs()
        .doc("The average Cauchy stress sigma = (1/A) sum f_i (x) (x_j - x_i) over the links (f_i: the force on "
             "body i of the link, from the recorded Fr and Fs; tension positive), over the links whose midpoint "
             "lies in the region x_range x y_range, of area A = the region's. With the default empty ranges all links "
             "count and A is `area`, by default the material area of the sample, the sum of the lattice cells "
             "2 sqrt(3) R^2 of the bodies (R: radius): the mean stress of the whole sample. In an elastic sample "
             "under a boundary stress it reads a little less than the applied stress (0.98 of it for the paper's "
             "25 x 51 sample, whose boundary cells stand half outside the loaded height). Publishes 'stress.xx', 'stress.yy', 'stress.xy' and 'stress.axial' = -stress.yy "
             "(compression positive, as the paper's curves). Unlike the applied stress of load.Stress, it "
             "drops when the sample fails. With a label, the names start with the label instead of 'stress' "
             "(several instances, e.g. over different regions, then publish side by side).\n\n"
             "With cells_x, cells_y > 0 (both, and a region) it also gives the local stress in each cell of a "
             "cells_x x cells_y grid of equal rectangles over the region, fixed in space: a body belongs to the "
             "cell of its centre, each link gives half of its f (x) (x_j - x_i) to the cell of each end, and a "
             "cell's area is the sum of its bodies' lattice cells 2 sqrt(3) R^2, so that in a homogeneous stress "
             "every cell whose bodies have all their links reads that stress exactly, wherever the grid cuts the "
             "lattice (a midpoint count would scatter by up to 30 % in cells of 2.5 r0). Cell (ix, iy), ix from "
             "x0 and iy from y0, publishes '<p>.cell_<ix>_<iy>.xx', '.yy', '.xy' and '.s1', the most compressive "
             "principal stress (compression positive): s1 = -((sxx + syy) / 2 - sqrt(((sxx - syy) / 2)^2 + "
             "sxy^2)); a cell without bodies publishes NaN. Under the paper's stress control the sample's mean "
             "stress follows the load, while a cell's stress drops when links in and around it let go (the "
             "stress drops of Fig. 12; doc/seismicity.md, section 'Local stress drops'). The grid costs one "
             "more pass over the bodies.");
    d.param("x_range", &VirialStress::x_range, Vec2{0.0, 0.0}, "length", "region (x0, x1); empty = the sample")
        .range(-1e300, 1e300);
    d.param("y_range", &VirialStress::y_range, Vec2{0.0, 0.0}, "length", "region (y0, y1); empty = the sample")
        .range(-1e300, 1e300);
    d.param("area", &VirialStress::area, 0.0, "length^2",
            "area of the whole-sample average; 0 = sum of the bodies' lattice cells 2 sqrt(3) R^2")
        .nonNegative();
    d.param("cells_x", &VirialStress::cells_x, 0L, "", "cells of the local-stress grid along x; 0 = no grid")
        .range(0, 10000);
    d.param("cells_y", &VirialStress::cells_y, 0L, "", "cells of the local-stress grid along y; 0 = no grid")
        .range(0, 10000);
}

void VirialStress::prepare(Scene&) {
    const std::string prefix = label.empty() ? std::string("stress") : label;
    const char* total[4] = {".xx", ".yy", ".xy", ".axial"};
    for (int n = 0; n < 4; ++n) {
        keys_[n] = prefix + total[n];
        slots_[n] = Scene::SlotCache{};  // the names may have changed with the label
    }
    cellKeys_.clear();
    cellSlots_.clear();
    cellSums_.clear();
    if (cells_x == 0 && cells_y == 0) return;
    const std::string me = label.empty() ? std::string(kName) : label;
    if (cells_x == 0 || cells_y == 0)
        throw ParameterError(me + ".cells_x = " + std::to_string(cells_x) + ", cells_y = " + std::to_string(cells_y) +
                             " is out of range: a grid needs both >= 1 (or both 0: no grid)");
    if (!(x_range[1] > x_range[0] && y_range[1] > y_range[0]))
        throw ParameterError(me + ".cells_x, cells_y: a grid needs a region, x_range (x0 < x1) and y_range (y0 < y1)");
    if (cells_x * cells_y > 100000)
        throw ParameterError(me + ".cells_x * cells_y = " + std::to_string(cells_x * cells_y) +
                             " is out of range: allowed at most 100000 cells");
    const char* comp[4] = {".xx", ".yy", ".xy", ".s1"};
    for (long iy = 0; iy < cells_y; ++iy)
        for (long ix = 0; ix < cells_x; ++ix)
            for (const char* c : comp)
                cellKeys_.push_back(prefix + ".cell_" + std::to_string(ix) + "_" + std::to_string(iy) + c);
    cellSlots_.assign(cellKeys_.size(), Scene::SlotCache{});
    cellSums_.assign(5 * static_cast<std::size_t>(cells_x * cells_y), 0.0);
}

void VirialStress::action(Scene& s) {
    s.refreshLinkForces();
    const BodyStore& b = s.bodies;
    const InteractionStore& L = s.interactions;
    const bool region = x_range[1] > x_range[0] && y_range[1] > y_range[0];
    const double x0 = x_range[0], x1 = x_range[1], y0 = y_range[0], y1 = y_range[1];
    double A = region ? (x1 - x0) * (y1 - y0) : area;
    if (!region && A == 0.0)
        for (std::size_t i = 0; i < b.size(); ++i) A += 2.0 * std::sqrt(3.0) * b.radius[i] * b.radius[i];
    double sxx = 0.0, syy = 0.0, sxy = 0.0, syx = 0.0;
    const bool grid = !cellSums_.empty();
    if (grid) {  // the cell of each body (-1 outside the region) and each cell's material area
        std::fill(cellSums_.begin(), cellSums_.end(), 0.0);
        cellOf_.assign(b.size(), -1);
        const double cw = (x1 - x0) / static_cast<double>(cells_x), ch = (y1 - y0) / static_cast<double>(cells_y);
        for (std::size_t i = 0; i < b.size(); ++i) {
            const double x = b.pos[2 * i], y = b.pos[2 * i + 1];
            if (!(x >= x0 && x < x1 && y >= y0 && y < y1)) continue;
            const long ix = std::min(cells_x - 1, static_cast<long>((x - x0) / cw));  // min: round-off at x1
            const long iy = std::min(cells_y - 1, static_cast<long>((y - y0) / ch));
            cellOf_[i] = iy * cells_x + ix;
            cellSums_[5 * static_cast<std::size_t>(cellOf_[i]) + 4] += 2.0 * std::sqrt(3.0) * b.radius[i] * b.radius[i];
        }
    }
    for (std::size_t k = 0; k < L.size(); ++k) {
        const double Fr = L.force[3 * k], Fs = L.force[3 * k + 1];
        if (Fr == 0.0 && Fs == 0.0) continue;
        const long i = L.i[k], j = L.j[k];
        const double dx = b.pos[2 * j] - b.pos[2 * i], dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
        const double mx = b.pos[2 * i] + 0.5 * dx, my = b.pos[2 * i + 1] + 0.5 * dy;
        const bool midIn = !region || (mx >= x0 && mx < x1 && my >= y0 && my < y1);  // the region's average
        const bool toCells =
            grid && (cellOf_[static_cast<std::size_t>(i)] >= 0 || cellOf_[static_cast<std::size_t>(j)] >= 0);
        if (!midIn && !toCells) continue;
        const double r = std::sqrt(dx * dx + dy * dy);
        double fjx, fjy;
        linkForceOnJ(Fr, Fs, L.armI(k) + L.armJ(k), 1.0 / r, dx / r, dy / r, fjx, fjy);
        const double fx = -fjx, fy = -fjy;  // force on i
        if (midIn) {
            sxx += fx * dx;
            syy += fy * dy;
            sxy += fx * dy;
            syx += fy * dx;
        }
        if (toCells)  // half of the link's virial to the cell of each end (none outside the grid)
            for (const long e : {i, j})
                if (const long c = cellOf_[static_cast<std::size_t>(e)]; c >= 0) {
                    double* v = &cellSums_[5 * static_cast<std::size_t>(c)];
                    v[0] += 0.5 * fx * dx;
                    v[1] += 0.5 * fy * dy;
                    v[2] += 0.5 * fx * dy;
                    v[3] += 0.5 * fy * dx;
                }
    }
    // (published through slot caches: one map lookup per name and epoch, not per call)
    auto pub = [&](const std::string& key, Scene::SlotCache& c, double v) { s.slot(s.published, key.c_str(), c) = v; };
    pub(keys_[0], slots_[0], sxx / A);
    pub(keys_[1], slots_[1], syy / A);
    pub(keys_[2], slots_[2], 0.5 * (sxy + syx) / A);
    pub(keys_[3], slots_[3], -syy / A);
    if (!grid) return;
    for (std::size_t c = 0; c < cellSums_.size() / 5; ++c) {
        const double* v = &cellSums_[5 * c];
        const double Ac = v[4] > 0.0 ? v[4] : std::numeric_limits<double>::quiet_NaN();  // no bodies: NaN
        const double xx = v[0] / Ac, yy = v[1] / Ac, xy = 0.5 * (v[2] + v[3]) / Ac;
        const double mean = 0.5 * (xx + yy), half = 0.5 * (xx - yy);
        const double vals[4] = {xx, yy, xy, -(mean - std::sqrt(half * half + xy * xy))};
        for (std::size_t n = 0; n < 4; ++n) pub(cellKeys_[4 * c + n], cellSlots_[4 * c + n], vals[n]);
    }
}

MESOLITH_REGISTER_ENGINE(VirialStress);

}  // namespace mesolith
