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
    double gershgorin(const Scene& s, double h) override;
    void sweep(const Scene& s, double h, const std::vector<double>& mass, const std::vector<uint8_t>& freeDof,
               const std::vector<double>& vh, const std::vector<double>& F, const std::vector<double>& x,
               std::vector<double>& xn, double& delta, double& scale) override;

  private:
    // The pairs acted on at the last collect(), per body i in the slots of the scene's adjacency
    // from first_[i] = adjacency.start[i], count_[i] of them, links in increasing index (the
    // order in which a serial loop over the links adds their terms): 3 x the other body's id.
    // Rebuilt by collect() when the adjacency or the set of links acted on changed.
    const int64_t* first_ = nullptr;
    std::vector<int32_t> count_;
    std::vector<int32_t> other_;
    // collect()'s caches: 3 x the other body of every adjacency slot (per epoch and adjacency
    // version), the acted-on flag per link now and at the last rebuild of the lists.
    std::vector<int32_t> entryOther_;
    std::vector<uint8_t> on_, onPrev_;
    uint64_t listsKey_ = 0, listsVersion_ = 0;
    long listsBodies_ = -1;
    bool listsChanged_ = true;
    // gershgorin()'s last bound and what it depends on besides the lists.
    double bound_ = 0.0, boundH_ = -1.0, boundEta_ = -1.0;
    uint64_t boundEpoch_ = 0;
};

}  // namespace mesolith
