// The state transitions of broken links, rules (c)-(h) of Wang et al. (2000).
#pragma once
#include <unordered_map>

#include "core/Engine.hpp"
#include "core/Scene.hpp"

namespace mesolith {

class FrictionStates : public EngineT<FrictionStates> {
  public:
    static constexpr const char* kName = "friction.States";
    static void declare(Declaration<FrictionStates>& d);
    void prepare(Scene& s) override;
    void action(Scene& s) override;
    void saveState(Scene& s, CheckpointWriter& w, const std::string& prefix) override;
    void loadState(Scene& s, const Checkpoint& c, const std::string& prefix) override;

    double vt_tol = 1e-9;
    bool log_all = false;
    long relock_steps = 1;
    double relock_vt = 0.0;
    std::string anchor_on_lock = "zero";
    std::string relock = "vt";  // what makes a check of a sliding contact quiet: "vt" or "cone"
    std::string rupture = "contact";  // "fault": an onset makes every locked contact of its fault slip
    IdList fault_links, fault_of;     // rupture = "fault": the faults given (stable link ids, fault index)
    // The lists hold stable link ids, not rows: nothing to map when bodies or links move.
    void remap(Scene&, const std::vector<int64_t>&, const std::vector<int64_t>&) override {}
    long episodesEnded = 0;  // slip episodes ended so far, and the sum of their slip distances
    double endedSlip = 0.0;
    double lockEnergy = 0.0;  // spring energy of anchors at the sliding force so far
    long slips = 0, locks = 0, departs = 0, touches = 0;
    long reanchors = 0;  // rolling contacts re-anchored (see action)

  private:
    Scene::SlotCache pub_[10], dissipated_;
    bool anchorSliding_ = false;
    bool cone_ = false;
    bool faultRupture_ = false;
    // rupture = "fault": the fault of each link broken when the groups were made (stable link id
    // -> group: the connected sets of those links, two links connected when they share a body).
    bool groupsBuilt_ = false;
    std::unordered_map<int64_t, int32_t> groupOf_;
    void buildGroups(Scene& s);
};

}  // namespace mesolith
