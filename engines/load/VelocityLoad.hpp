// Prescribed velocity of a group of bodies (blocked degrees of freedom); with zero velocity,
// fixed bodies.
#pragma once
#include <string>

#include "core/Engine.hpp"
#include "core/Scene.hpp"

namespace mesolith {

class VelocityLoad : public EngineT<VelocityLoad> {
  public:
    static constexpr const char* kName = "load.Velocity";
    static void declare(Declaration<VelocityLoad>& d);
    void prepare(Scene& s) override;
    void action(Scene& s) override;

    IdList bodies;
    Vec2 velocity{0.0, 0.0};
    double omega = 0.0;
    std::string dofs = "xy";

  private:
    uint32_t mask_ = 0;
    void apply(Scene& s) const;
    std::string name_ = std::string(1, '\0'), nameFx_, nameFy_;  // published names (label + ".fx", ...)
    Scene::SlotCache pubFx_, pubFy_;
};

}  // namespace mesolith
