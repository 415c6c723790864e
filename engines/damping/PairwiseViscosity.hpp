// Pairwise viscosity of Wang et al. (2000), eq. 11: F_ij = -eta (V_i - V_j) on bonded and
// contacting pairs, solved implicitly with the velocity update.
#pragma once
#include <vector>

#include "ViscousEngine.hpp"

namespace mesolith {

class PairwiseViscosity : public EngineT<PairwiseViscosity, ViscousBase> {
  public:
    static constexpr const char* kName = "damping.Pairwise";
    static void declare(Declaration<PairwiseViscosity>& d);

    double eta = 0.6;

  protected:
    void collect(const Scene& s) override;
    void apply(const Scene& s, const std::vector<double>& v, std::vector<double>& out) const override;
    double gershgorin(const Scene& s, double h) const override;

  private:
    std::vector<int32_t> active_;  // links acted on, increasing index
    std::vector<int32_t> degree_;  // active links per body
};

}  // namespace mesolith
