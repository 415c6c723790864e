#include "StressLoad.hpp"

#include <algorithm>
#include <cmath>

#include "core/Checkpoint.hpp"
#include "core/Errors.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void StressLoad::declare(Declaration<StressLoad>& d) {
    d.summary("prescribed boundary stress: ramps, holds and sinusoidal perturbations")
        .role(Role::Force)
        .doc("Prescribed boundary stress (a traction, force per unit length in 2-D) on a group of bodies: "
             "sigma(t) = sigma0 + rate min(t, hold_after) + amplitude sin(2 pi t / period). The total force "
             "sigma(t) times `length` acts along `direction` and is shared equally by the bodies. The paper's "
             "uniaxial loading is rate = 0.2 on the top row (direction (0, -1)) and on the bottom row "
             "(direction (0, 1)); its confining pressure is rate = 0.2 lambda with hold_after = 10. "
             "Publishes '<label>.stress' (sigma(t)) and '<label>.force' (total force); the work it does "
             "(trapezoidal rule over each step) goes to the energy ledger as work['<label>'].");
    d.param("bodies", &StressLoad::bodies, IdList{}, "", "ids of the loaded bodies (for example sample.top)");
    d.param("direction", &StressLoad::direction, Vec2{0.0, -1.0}, "1",
            "direction of the force on the bodies (normalised; (0, -1) pushes down)")
        .range(-1e300, 1e300);
    d.param("sigma0", &StressLoad::sigma0, 0.0, "force/length", "stress at t = 0").range(-1e300, 1e300);
    d.param("rate", &StressLoad::rate, 0.0, "force/length/time", "stress rate of the ramp").range(-1e300, 1e300);
    d.param("hold_after", &StressLoad::hold_after, HUGE_VAL, "time", "time after which the ramp holds constant")
        .nonNegative();
    d.param("amplitude", &StressLoad::amplitude, 0.0, "force/length", "amplitude of the sinusoidal perturbation")
        .range(-1e300, 1e300);
    d.param("period", &StressLoad::period, 1.0, "time", "period of the sinusoidal perturbation").positive();
    d.param("length", &StressLoad::length, 0.0, "length",
            "loaded boundary length; 0 = the extent of the bodies across `direction` plus one particle "
            "diameter (n r0 for a lattice row of n particles)")
        .nonNegative();
}

double StressLoad::stressAt(double t) const {
    double s = sigma0 + rate * std::min(t, hold_after);
    if (amplitude != 0.0) s += amplitude * std::sin(2.0 * M_PI * t / period);
    return s;
}

void StressLoad::prepare(Scene& s) {
    const double norm = std::hypot(direction[0], direction[1]);
    if (!(norm > 0)) throw ParameterError(std::string(kName) + ".direction must be a non-zero vector");
    unit_ = {direction[0] / norm, direction[1] / norm};
    for (long id : bodies) s.bodies.checkId(id, std::string(kName) + ".bodies");
    if (bodies.empty()) throw ParameterError(std::string(kName) + ".bodies is empty: give the ids of the loaded bodies");
    if (keepLength_) {
        keepLength_ = false;  // restored from a checkpoint: keep the original run's length
    } else if ((loadedLength_ = length) == 0.0) {
        // Extent across the direction, plus one diameter.
        const double tx = -unit_[1], ty = unit_[0];
        double lo = HUGE_VAL, hi = -HUGE_VAL, dsum = 0.0;
        for (long id : bodies) {
            const double p = s.bodies.pos[2 * id] * tx + s.bodies.pos[2 * id + 1] * ty;
            lo = std::min(lo, p);
            hi = std::max(hi, p);
            dsum += 2.0 * s.bodies.radius[id];
        }
        loadedLength_ = (hi - lo) + dsum / double(bodies.size());
    }
    if (lastPos_.size() != 2 * bodies.size()) primed_ = false;  // new body set: restart the work sums
}

void StressLoad::action(Scene& s) {
    const double sigma = stressAt(s.time);
    const double fPer = sigma * loadedLength_ / double(bodies.size());
    double* f = s.bodies.force.data();
    const double* pos = s.bodies.pos.data();
    const std::string name = Scene::labelOf(*this);
    if (lastPos_.size() != 2 * bodies.size()) lastPos_.assign(2 * bodies.size(), 0.0);
    double work = 0.0;
    for (std::size_t k = 0; k < bodies.size(); ++k) {
        const long id = bodies[k];
        f[2 * id] += fPer * unit_[0];
        f[2 * id + 1] += fPer * unit_[1];
        if (primed_) {
            const double dx = pos[2 * id] - lastPos_[2 * k], dy = pos[2 * id + 1] - lastPos_[2 * k + 1];
            work += 0.5 * (lastForce_ + fPer) * (unit_[0] * dx + unit_[1] * dy);
        }
        lastPos_[2 * k] = pos[2 * id];
        lastPos_[2 * k + 1] = pos[2 * id + 1];
    }
    lastForce_ = fPer;
    primed_ = true;
    s.energy.work[name] += work;
    s.published[name + ".stress"] = sigma;
    s.published[name + ".force"] = sigma * loadedLength_;
}

MESOLITH_REGISTER_ENGINE(StressLoad);

void StressLoad::saveState(Scene&, CheckpointWriter& w, const std::string& pre) {
    w.copy(pre + "unit", std::vector<double>{unit_[0], unit_[1]});
    w.real(pre + "loaded_length", loadedLength_);
    w.copy(pre + "last_pos", lastPos_);
    w.real(pre + "last_force", lastForce_);
    w.integer(pre + "primed", primed_);
}

void StressLoad::loadState(Scene&, const Checkpoint& c, const std::string& pre) {
    const auto u = c.get<double>(pre + "unit", 2);
    unit_ = {u[0], u[1]};
    loadedLength_ = c.real(pre + "loaded_length");
    c.read(pre + "last_pos", lastPos_);
    lastForce_ = c.real(pre + "last_force");
    primed_ = c.integer(pre + "primed") != 0;
    keepLength_ = loadedLength_ > 0;  // the length of the original run, not of the restored shape
}

}  // namespace mesolith
