// Velocity-Verlet integration of translation and rotation (Wang et al. 2000, eqs. 8-10).
#pragma once
#include "core/Engine.hpp"

namespace mesolith {

class Verlet : public EngineT<Verlet> {
  public:
    static constexpr const char* kName = "integrate.Verlet";
    static void declare(Declaration<Verlet>& d);
    void action(Scene& s) override;
    void saveState(Scene& s, CheckpointWriter& w, const std::string& prefix) override;
    void loadState(Scene& s, const Checkpoint& c, const std::string& prefix) override;

    long energy_check_every = 100;
    double energy_growth = 1.0;

  private:
    void checkEnergy(Scene& s);
    bool haveBalance0_ = false;
    double balance0_ = 0.0, scale0_ = 0.0;
};

}  // namespace mesolith
