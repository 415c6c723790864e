// A prescribed boundary stress on a group of bodies: the paper's sigma = 0.2 t ramps, a ramp
// that holds after a time (confining pressure sigma2 = lambda sigma1 for t < 10, then
// constant), and an optional sinusoidal perturbation (for load/unload response ratio runs).
#pragma once
#include <vector>

#include "core/Engine.hpp"

namespace mesolith {

class StressLoad : public EngineT<StressLoad> {
  public:
    static constexpr const char* kName = "load.Stress";
    static void declare(Declaration<StressLoad>& d);
    void prepare(Scene& s) override;
    void action(Scene& s) override;
    void saveState(Scene& s, CheckpointWriter& w, const std::string& prefix) override;
    void loadState(Scene& s, const Checkpoint& c, const std::string& prefix) override;
    // sigma(t) = sigma0 + rate min(t, hold_after) + amplitude sin(2 pi t / period)
    double stressAt(double t) const;

    IdList bodies;
    Vec2 direction{0.0, -1.0};
    double sigma0 = 0.0, rate = 0.0, hold_after = HUGE_VAL, amplitude = 0.0, period = 1.0, length = 0.0;

  private:
    Vec2 unit_{0.0, -1.0};
    double loadedLength_ = 0.0;
    std::vector<double> lastPos_;  // positions at the last evaluation, for the work
    double lastForce_ = 0.0;       // force per body at the last evaluation
    bool primed_ = false;
    bool keepLength_ = false;      // set by loadState
};

}  // namespace mesolith
