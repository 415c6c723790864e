// Viscosity on the relative velocity of the contact points (normal and tangential, spins
// included): the alternative to eq. 11 that also damps relative spin.
#pragma once
#include <vector>

#include "ViscousEngine.hpp"

namespace mesolith {

class ContactViscosity : public EngineT<ContactViscosity, ViscousBase> {
  public:
    static constexpr const char* kName = "damping.ContactPoint";
    static void declare(Declaration<ContactViscosity>& d);

    double eta_n = 0.6, eta_t = 0.6;

  protected:
    void collect(Scene& s) override;
    void apply(const Scene& s, const std::vector<double>& v, std::vector<double>& out) const override;
    double gershgorin(const Scene& s, double h) override;

  private:
    struct Link {
        int32_t i, j;
        double nx, ny, g, ai, aj;  // direction, (a_i + a_j)/r, arms
    };
    std::vector<Link> active_;
};

}  // namespace mesolith
