#include "VirialStress.hpp"

#include <cmath>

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
             "drops when the sample fails.");
    d.param("x_range", &VirialStress::x_range, Vec2{0.0, 0.0}, "length", "region (x0, x1); empty = the sample")
        .range(-1e300, 1e300);
    d.param("y_range", &VirialStress::y_range, Vec2{0.0, 0.0}, "length", "region (y0, y1); empty = the sample")
        .range(-1e300, 1e300);
    d.param("area", &VirialStress::area, 0.0, "length^2",
            "area of the whole-sample average; 0 = sum of the bodies' lattice cells 2 sqrt(3) R^2")
        .nonNegative();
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
    for (std::size_t k = 0; k < L.size(); ++k) {
        const double Fr = L.force[3 * k], Fs = L.force[3 * k + 1];
        if (Fr == 0.0 && Fs == 0.0) continue;
        const long i = L.i[k], j = L.j[k];
        const double dx = b.pos[2 * j] - b.pos[2 * i], dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
        const double mx = b.pos[2 * i] + 0.5 * dx, my = b.pos[2 * i + 1] + 0.5 * dy;
        if (region && (mx < x0 || mx >= x1 || my < y0 || my >= y1)) continue;
        const double r = std::sqrt(dx * dx + dy * dy);
        double fjx, fjy;
        linkForceOnJ(Fr, Fs, L.armI(k) + L.armJ(k), 1.0 / r, dx / r, dy / r, fjx, fjy);
        const double fx = -fjx, fy = -fjy;  // force on i
        sxx += fx * dx;
        syy += fy * dy;
        sxy += fx * dy;
        syx += fy * dx;
    }
    s.published["stress.xx"] = sxx / A;
    s.published["stress.yy"] = syy / A;
    s.published["stress.xy"] = 0.5 * (sxy + syx) / A;
    s.published["stress.axial"] = -syy / A;
}

MESOLITH_REGISTER_ENGINE(VirialStress);

}  // namespace mesolith
