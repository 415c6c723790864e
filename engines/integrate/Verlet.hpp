// Velocity-Verlet integration of translation and rotation (Wang et al. 2000, eqs. 8-10).
#pragma once
#include <cstdint>
#include <vector>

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
    // What the kicks and the supports' work read of the bodies, rebuilt when the scene's epoch
    // or size changed (a script may have set masses between advance() calls; no engine changes
    // them inside one): 1/mass and 1/inertia per body (the kicks multiply; a division per dof
    // and half kick was a third of the divisions of a step), or, when every body has the same
    // mass and inertia, empty columns and the one value in invMass0_, invInertia0_.
    void refreshBodyCaches(const Scene& s);
    std::vector<double> invMass_, invInertia_;
    // The bodies with a flag set (a blocked dof), rebuilt with the inverses: flags change only
    // outside advance() or in an opaque (Python) engine, both of which change the epoch.
    std::vector<int32_t> supported_;
    double invMass0_ = 0.0, invInertia0_ = 0.0;
    std::size_t inverseSize_ = 0;
    uint64_t inverseEpoch_ = 0;
    bool haveBalance0_ = false;
    double balance0_ = 0.0, scale0_ = 0.0;
};

}  // namespace mesolith
