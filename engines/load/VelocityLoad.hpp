// Prescribed velocity of a group of bodies (blocked degrees of freedom); with zero velocity,
// fixed bodies.
#pragma once
#include "core/Engine.hpp"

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
};

}  // namespace mesolith
