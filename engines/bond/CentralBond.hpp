// A central-force bond: radial force only, no shear force, no moment (the truss lattice the
// paper contrasts its model with; nu = 1/3 for equal stiffnesses).
#pragma once
#include <string>
#include <vector>

#include "core/Engine.hpp"
#include "engines/bond/LinearBond.hpp"

namespace mesolith {

// Radial force Fr = Kr (r - L0) along the bond: f_j = -Fr n.
inline BondResult centralBond(double dx, double dy, double L0, double Kr) {
    BondResult o{};
    const double r = std::sqrt(dx * dx + dy * dy);
    o.dr = r - L0;
    o.Fr = Kr * o.dr;
    const double f = -o.Fr * fastRecip(r);
    o.fjx = f * dx;
    o.fjy = f * dy;
    o.energy_r = 0.5 * Kr * o.dr * o.dr;
    return o;
}

class CentralBond : public EngineT<CentralBond> {
  public:
    static constexpr const char* kName = "bond.Central";
    static void declare(Declaration<CentralBond>& d);
    void action(Scene& s) override;
    void writeLinkOutputs(Scene& s) override;
    bool linkGeometry(const Scene& s, std::size_t k, double* geom) const override;
    void prepare(Scene& s) override;
    // The links' geometry table of the last evaluation (tests, benchmarks).
    const GeometryTable& geometryTable() const { return w_.geometry; }
    std::string geometry_table = "auto";

  private:
    BondScratch w_;
};

}  // namespace mesolith
