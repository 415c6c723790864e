// Forces of broken links in contact (states B and C of Wang et al. 2000, Table 1): radial
// force only in compression, static friction through a finite shear spring (C), sliding
// friction mu_d |Fr| against the slip (B); no moment.
#pragma once
#include "core/Engine.hpp"
#include "core/Scene.hpp"

namespace mesolith {

class CoulombFriction : public EngineT<CoulombFriction> {
  public:
    static constexpr const char* kName = "friction.Coulomb";
    static void declare(Declaration<CoulombFriction>& d);
    void action(Scene& s) override;

    double d_c = 0.0;  // slip-weakening distance (0: the instant switch mu_s -> mu_d)

  private:
    uint64_t sweptEpoch_ = 0;  // the epoch of the last sweep over every link (see action)
    Scene::SlotCache work_, contact_, spring_;
};

}  // namespace mesolith
