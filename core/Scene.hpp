// The scene: bodies, interactions, time, and the ordered engine list that advances them.
//
// One step (Wang et al. 2000, eqs. 8-10, and doc/theory.md "The step"):
//   1. time += dt; the integrator moves the bodies to t+dt (eq. 8) and calls computeForces(),
//      which resets forces and runs every force engine of the list, in list order (eq. 9);
//      it then completes the velocities (eq. 10);
//   2. the other engines run in list order where due (state engines: fracture, friction;
//      generic and Python engines; recorders);
//   3. after a run of state engines that changed any link, forces are re-evaluated before the
//      next non-state engine (the paper's t- -> t+ update), unless reevaluateForces is off.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "BodyStore.hpp"
#include "Engine.hpp"
#include "InteractionStore.hpp"

namespace mesolith {

// Energy bookkeeping. Stocks (strain) are overwritten by the force engines at every force
// evaluation; flows (work, dissipation, release) accumulate over the run. Kinetic energy is
// computed from the bodies when asked.
struct EnergyLedger {
    std::map<std::string, double> strain;      // per interaction kind: "radial", "shear", "bending"
    std::map<std::string, double> work;        // work done on the scene, per source (engine label)
    std::map<std::string, double> dissipated;  // per mechanism
    double released = 0.0;                     // strain energy released by breaking links
};

struct TimingEntry {
    std::string label, name;
    double seconds;
    long calls;
};

class Scene {
  public:
    BodyStore bodies;
    InteractionStore interactions;
    std::vector<std::shared_ptr<Engine>> engines;
    EnergyLedger energy;
    // Named scalars engines publish for recorders ("axial.stress", "strain.axial", ...).
    std::map<std::string, double> published;

    double time = 0.0;
    long step = 0;
    double dt() const { return dt_; }
    void setDt(double dt);  // ParameterError unless 0 < dt < inf
    // Sets the clock; time then advances as t = t_set + (steps since) dt, without round-off drift.
    void setTime(double t);

    // Re-evaluate forces after state changes within a step (paper's t- -> t+ scheme).
    bool reevaluateForces = true;

    // Resets forces and torques and runs all force engines (list order), at the current
    // state, without advancing time. Called by the integrator, and by scripts for a static
    // evaluation (forces, moments, strain energy).
    void computeForces();
    // Advances `steps` steps. Throws InstabilityError from the integrator on NaN or blow-up.
    void advance(long steps);
    // Flushes every engine's buffered output (recorders) to disk.
    void flush() {
        for (auto& e : engines) e->flush();
    }
    // Marks forces stale (after a script changed columns in place, or engines changed).
    void invalidate();
    // Called by state engines when they changed any link state.
    void markLinksChanged() { linksChanged_ = true; }

    const Adjacency& adjacency();
    std::vector<TimingEntry> timing() const;
    void resetTiming();
    // The energy ledger as flat names: kinetic, strain, strain_<kind>, boundary_work,
    // boundary_work_<source>, dissipated, dissipated_<mechanism>, released, total
    // (kinetic + strain) and balance (total + dissipated + released - boundary_work, which
    // stays at its initial value when the books close).
    std::map<std::string, double> energySummary() const;
    // Kinetic energy (sum over bodies, deterministic order).
    double kineticEnergy() const { return bodies.kineticEnergy(); }
    // Published name of an engine: its label, or its registry name.
    static std::string labelOf(const Engine& e);

  private:
    void prepareEngines();
    void checkEngineList() const;
    void runEngine(Engine& e);
    double dt_ = 0.01;
    double timeBase_ = 0.0;  // time and step when the clock or dt was last set
    long stepBase_ = 0;
    bool forcesValid_ = false;
    bool linksChanged_ = false;
    Adjacency adjacency_;
    double nestedSeconds_ = 0.0;  // wall time of engine calls so far, for exclusive timing
};

}  // namespace mesolith
