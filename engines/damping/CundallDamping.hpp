// Local non-viscous damping (Cundall's scheme, as in PFC and YADE's NewtonIntegrator) for
// quasi-static relaxation. Not part of the paper's model: a numerical device to reach static
// equilibrium quickly (calibration tests, initial states).
#pragma once
#include "core/Engine.hpp"

namespace mesolith {

class CundallDamping : public EngineT<CundallDamping> {
  public:
    static constexpr const char* kName = "damping.Cundall";
    static void declare(Declaration<CundallDamping>& d);
    void action(Scene& s) override;

    double alpha = 0.7;
};

}  // namespace mesolith
