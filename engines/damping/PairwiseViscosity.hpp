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
    void collect(Scene& s) override;
    void apply(const Scene& s, const std::vector<double>& v, std::vector<double>& out) const override;
    double gershgorin(const Scene& s, double h) const override;
    void sweep(const Scene& s, double h, const std::vector<double>& mass, const std::vector<uint8_t>& freeDof,
               const std::vector<double>& vh, const std::vector<double>& F, const std::vector<double>& x,
               std::vector<double>& xn, double& delta, double& scale) override;

  private:
    // The pairs acted on at the last collect(), per body i in the slots of the scene's adjacency
    // from first_[i] = adjacency.start[i], count_[i] of them, links in increasing index (the
    // order in which a serial loop over the links adds their terms): 3 x the other body's id.
    // Rebuilt at every collect() from the link states and positions: nothing is carried from
    // one step to the next.
    const int64_t* first_ = nullptr;
    std::vector<int32_t> count_;
    std::vector<int32_t> other_;
};

}  // namespace mesolith
