// The combined fracture criterion of Wang et al. (2000), eq. 7, and the transitions of an
// intact link on breaking, rules (a) and (b).
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <vector>

#include "core/Engine.hpp"
#include "core/Scene.hpp"

namespace mesolith {

// 1/Fr0, 1/Fs0, 1/M0 of a material (the filter of CombinedCriterion::action).
struct StrengthRecip {
    double a, b, m;
};

class CombinedCriterion : public EngineT<CombinedCriterion> {
  public:
    static constexpr const char* kName = "fracture.Combined";
    static void declare(Declaration<CombinedCriterion>& d);
    void action(Scene& s) override;
    void saveState(Scene& s, CheckpointWriter& w, const std::string& prefix) override;
    void loadState(Scene& s, const Checkpoint& c, const std::string& prefix) override;

    // |Vt| at or below this counts as a vanished tangential velocity (rule a: A -> C instead of B).
    double vt_tol = 1e-9;
    long broken_tension = 0, broken_shear = 0;  // counts so far

  private:
    // Breaks the intact links of [k0, k1) that meet the criterion, in order; true if any.
    bool breakBlock(Scene& s, std::size_t k0, std::size_t k1);
    std::vector<StrengthRecip> recip_;  // 1/Fr0, 1/Fs0, 1/M0 per material, of recipEpoch_
    uint64_t recipEpoch_ = 0, recipVersion_ = ~uint64_t(0);
    std::vector<uint8_t> flags_;  // per block of links: may break (work array of action)
    Scene::SlotCache pubTension_, pubShear_;
};

// The criterion value Fr/Fr0 + |Fs|/Fs0 + |M|/M0 (Fr > 0 in tension); the link breaks at >= 1.
inline double criterion(double Fr, double Fs, double M, double Fr0, double Fs0, double M0) {
    return Fr / Fr0 + std::fabs(Fs) / Fs0 + std::fabs(M) / M0;
}

}  // namespace mesolith
