// The state transitions of broken links, rules (c)-(h) of Wang et al. (2000).
#pragma once
#include "core/Engine.hpp"
#include "core/Scene.hpp"

namespace mesolith {

class FrictionStates : public EngineT<FrictionStates> {
  public:
    static constexpr const char* kName = "friction.States";
    static void declare(Declaration<FrictionStates>& d);
    void action(Scene& s) override;
    void saveState(Scene& s, CheckpointWriter& w, const std::string& prefix) override;
    void loadState(Scene& s, const Checkpoint& c, const std::string& prefix) override;

    double vt_tol = 1e-9;
    bool log_all = false;
    long slips = 0, locks = 0, departs = 0, touches = 0;
    long reanchors = 0;  // rolling contacts re-anchored (see action)

  private:
    Scene::SlotCache pub_[7], dissipated_;
};

}  // namespace mesolith
