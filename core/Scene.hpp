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
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "BodyStore.hpp"
#include "Checkpoint.hpp"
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
    double released = 0.0;                     // strain energy released by breaking links (and slip onsets)
    // A part of dissipated["friction"], not a separate flow (the balance does not add it): the
    // sliding friction work of slip episodes, from a slip onset (C -> B) until the contact
    // re-locks or departs (friction.Coulomb). The seismic energy of the catalog (record.Catalog
    // with slip_work) is released + slipWork.
    double slipWork = 0.0;
};

// A change of one link: a break (criterion 7), a slip onset, or another state transition.
// Engines append them; the seismicity analysis (event catalogs) reads them.
// SlipEnd: the end of a slip episode (the link re-locks or departs after a slip onset), its
// energy the friction work of the episode (booked in EnergyLedger::slipWork).
enum class EventKind : uint8_t { TensileBreak = 0, ShearBreak = 1, SlipOnset = 2, Lock = 3, Depart = 4, Touch = 5, SlipEnd = 6 };
struct LinkEvent {
    long step;
    double time;
    int32_t link, i, j;  // stable ids (interactions.idOf, bodies.idOf) of the link and its bodies
    uint8_t kind;        // EventKind
    uint8_t from, to;    // LinkState before and after
    double energy;       // strain energy released (breaks), stored in the released spring (slip onset),
                         // or the friction work of the slip episode (slip end)
    double x, y;         // midpoint of the link
};

struct TimingEntry {
    std::string label, name;
    double seconds;
    long calls;
};

// The order of a space-filling curve through n positions (x0 y0 x1 y1 ...), as
// Scene::curveOrder; ids (optional) name the bodies in messages.
std::vector<int64_t> curveOrderOf(const double* pos, std::size_t n, const std::string& curve,
                                  const int64_t* ids = nullptr);

class Scene {
  public:
    BodyStore bodies;
    InteractionStore interactions;
    std::vector<std::shared_ptr<Engine>> engines;
    EnergyLedger energy;
    // Named scalars engines publish for recorders ("axial.stress", "strain.axial", ...).
    std::map<std::string, double> published;
    // Link events since the last clear (breaks, slip onsets, ...), in the order they happened.
    std::vector<LinkEvent> events;
    void addEvent(std::size_t link, EventKind kind, uint8_t from, uint8_t to, double energy);

    double time = 0.0;
    long step = 0;
    double dt() const { return dt_; }
    void setDt(double dt);  // ParameterError unless 0 < dt < inf
    // Sets the clock; time then advances as t = t_set + (steps since) dt, without round-off drift.
    void setTime(double t);

    // Re-evaluate forces after state changes within a step (paper's t- -> t+ scheme).
    bool reevaluateForces = true;

    // The links' bond outputs (interactions.force and geom) are written by the bond engines
    // only while something reads them: an engine of the list that declares readsLinkOutputs
    // (fracture, friction, stress and VTK recorders, every Python engine), or a request by a
    // script or test (linkOutputRequests > 0). Otherwise those two columns stay empty (48 B
    // per link not allocated, nor written at every step).
    int linkOutputRequests = 0;
    bool linkOutputsWanted() const;
    // Whether the bond engines write interactions.geom at every evaluation too (an engine of
    // the list reads it at every step: readsLinkGeom, or a script's request); otherwise they
    // write the force only and the geom is evaluated where it is read.
    bool linkGeomWanted() const;
    // Makes interactions.force and geom hold the bond outputs of the last force evaluation:
    // a no-op when that evaluation wrote them; otherwise they are allocated and the force
    // engines' writeLinkOutputs() evaluate them from the current state (the same bits the
    // kernels write; body forces, torques and energies unchanged). Readers call it first.
    void refreshLinkOutputs();
    // The same for interactions.force alone (a no-op after an evaluation that wrote the
    // outputs, whether or not it wrote the geom): for readers of the forces only.
    void refreshLinkForces();
    // Intact link k's geom (dr, ds, dtheta) of the current state, the bits refreshLinkOutputs would
    // put in interactions.geom: read from the column where it is current, else evaluated for this
    // link alone by the force engines (Engine::linkGeometry; a break's stored energy needs one
    // link's, not every link's).
    void linkGeometry(std::size_t k, double* geom);
    // True while computeForces() runs its force engines and none has added anything yet:
    // every body force and torque is +0 (the bond loop then adds straight into them, see
    // engines/bond/BondLoop.hpp).
    bool bodyForcesZero() const { return forcesZero_; }

    // Resets forces and torques and runs all force engines (list order), at the current
    // state, without advancing time. Called by the integrator, and by scripts for a static
    // evaluation (forces, moments, strain energy).
    void computeForces() { computeForces(true); }
    // withViscous = false: leave the viscous force out (the integrator solves it implicitly).
    // forcesZeroed: the caller has just set every force and torque to +0 (integrate.Verlet does
    // it in its kick-drift pass, while the columns are in the cache), so the zeroing pass is skipped.
    void computeForces(bool withViscous, bool forcesZeroed = false);
    // The viscous engine of the list, or null.
    Engine* viscous() const {
        for (auto& e : engines)
            if (e->info().role == Role::Viscous) return e.get();
        return nullptr;
    }
    // Runs fn() and books its wall time on engine e (exclusive of nested engine calls).
    template <class F>
    void timed(Engine& e, F&& fn);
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

    // Caches derived from the columns. The engines run inside advance() change the columns
    // only in ways they announce (a link leaving state A: linksLeftIntact(); a change of the
    // set of links: interactions.topologyVersion); anything else (a script or test writing
    // into the columns, a checkpoint load, a Python engine) may change anything. epoch() is a
    // number that changes whenever such an unannounced change may have happened: at every
    // advance() call, invalidate(), computeForces() called from outside advance(), after every
    // opaque engine (Engine::opaque: Python engines) and in a new or restored scene; it is
    // unique over all scenes of the process. A cache built at the same epoch (and, where it
    // depends on them, the same topologyVersion and sizes) is current.
    uint64_t epoch() const { return epoch_; }
    void touchColumns() { epoch_ = nextEpoch(); }
    // The links not in state A (intact), in increasing index order: what the friction engines,
    // the state engines and the collider visit instead of every link. Rebuilt (one scan of the
    // states) when the epoch, the topology or the link count changed, or after
    // linksLeftIntact(). Links only leave state A inside a step (fracture.Combined, a new
    // contact); no engine makes a link intact again.
    const std::vector<int32_t>& nonIntactLinks();
    // Called by an engine that set a link that was intact to another state.
    void linksLeftIntact() {
        nonIntactValid_ = false;
        ++leftIntact_;
    }
    // Changes with every linksLeftIntact() call: with step, epoch and topologyVersion, it says
    // whether the intact links and the positions are those of an earlier force evaluation
    // (positions change only in the integrator, once per step; a re-evaluation after state
    // changes in the same step sees the same ones).
    uint64_t leftIntactSerial() const { return leftIntact_; }
    // A map entry (energy ledger, published values) looked up by name once per epoch: engines
    // that write the same entries at every step keep one SlotCache per entry and write
    // through slot(...) (the entry is created, at 0, where operator[] would create it).
    struct SlotCache {
        uint64_t epoch = 0;
        const std::map<std::string, double>* map = nullptr;
        double* p = nullptr;
    };
    double& slot(std::map<std::string, double>& m, const char* key, SlotCache& c) {
        if (c.epoch != epoch_ || c.map != &m) {
            c.p = &m[key];
            c.map = &m;
            c.epoch = epoch_;
        }
        return *c.p;
    }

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
    // Checkpoint and restart (doc/checkpoint.md, core/SceneCheckpoint.cpp). save() writes
    // everything a run needs to continue bit for bit (bodies, interactions with their states
    // and friction history, clock, energy books, published values, pending events, engines
    // with parameters and internal state) to `path` atomically; CheckpointError if it cannot
    // (the scene is unchanged). `extra` members (Python engines' state) are added as given.
    void save(const std::string& path, const CheckpointWriter* extra = nullptr);
    CheckpointWriter checkpoint();
    // Replaces the whole scene by the checkpoint's. `engines`: the engine objects to restore
    // into, one per saved engine and of the same type (Python makes them so that it keeps its
    // wrappers); empty: created from the registry (a checkpoint with Python engines then
    // fails). Validates everything before it changes anything: on CheckpointError the scene
    // is as it was.
    void restore(const Checkpoint& c, std::vector<std::shared_ptr<Engine>> engines = {});
    // Asks for a checkpoint at the end of the current step, after every engine ran (so that
    // the restart begins exactly at the next step); `done` runs after it was written.
    void requestSave(const std::string& path, std::function<void()> done = {}) {
        pendingSave_ = path;
        pendingSaveDone_ = std::move(done);
    }
    // Types, labels and roles of the engines saved in a checkpoint.
    struct SavedEngine {
        std::string type, label, role;
    };
    static std::vector<SavedEngine> savedEngines(const Checkpoint& c);

    // Body order and link compaction (core/Reorder.cpp; doc/ARCHITECTURE.md, "Body order").
    // reorderBodies: the body at row order[r] moves to row r, in every body column; link
    // endpoints follow, and the links are re-sorted by (min(i, j), max(i, j)) of the new rows
    // (stable: ties keep their order; i and j keep their roles), every link column with them;
    // every engine's remap() is told both maps. Ids (bodies.id, interactions.id) move with
    // their rows. ParameterError (nothing changes) unless order is a permutation of 0..N-1.
    // Returns the new row of each old link row.
    std::vector<int64_t> reorderBodies(const std::vector<int64_t>& order);
    // The order of a space-filling curve through the body positions: "hilbert", "morton" (Z)
    // or "rows" (by y, then x), on integer keys of the positions quantized to a 2^16 x 2^16
    // grid over their bounding box (ties keep the current order): deterministic.
    // ParameterError on another name or a non-finite position.
    std::vector<int64_t> curveOrder(const std::string& curve) const;

    // Link compaction. A broken bond that has departed (state Departing: no force, nothing
    // reads it until the pair touches again) and is now farther apart than kParkBeyond L0 is
    // parked: moved with all its columns from `interactions` to `parkedLinks`, so that the
    // per-step loops (bond laws, fracture, friction, collider, damping) no longer visit it.
    // friction.States returns a parked link (returnParkedLinks) at its first call where the
    // pair is closer than kReturnWithin L0 (before it could touch: r < L0), to the place it
    // had among the others (InteractionStore::rank), and contact.Grid counts parked links
    // as links of their bodies: the run is the same, bit for bit. Contacts are not parked
    // (contact.Grid removes separated ones). Engines are told the new link rows (remap).
    // Returns the number parked; contact.Grid(compact_every=N) calls it every N steps.
    static constexpr double kParkBeyond = 1.25, kReturnWithin = 1.1;
    InteractionStore parkedLinks;
    long linksParkedTotal = 0, linksReturnedTotal = 0;  // counts so far (diagnostics, not saved)
    std::size_t compactLinks();
    // Returns the parked links whose pair is within kReturnWithin L0 (all = true: every one;
    // done before a checkpoint is written and before a reorder). Returns how many; linkRow
    // (if given) gets the new row of each link row before the call (empty: none returned).
    std::size_t returnParkedLinks(bool all = false, std::vector<int64_t>* linkRow = nullptr);

    // Published name of an engine: its label, or its registry name.
    static std::string labelOf(const Engine& e);
    // The same, without a copy (valid while the engine and its label are).
    static const std::string& labelRef(const Engine& e) { return e.label.empty() ? e.info().name : e.label; }

  private:
    void prepareEngines();
    void checkEngineList() const;
    void runEngine(Engine& e);
    double dt_ = 0.01;
    double timeBase_ = 0.0;  // time and step when the clock or dt was last set
    long stepBase_ = 0;
    bool forcesValid_ = false;
    bool linksChanged_ = false;
    bool forcesZero_ = false;
    bool linkOutputsCurrent_ = false;  // force holds the outputs of the last evaluation
    bool linkGeomCurrent_ = false;     // and geom too
    static uint64_t nextEpoch();
    uint64_t epoch_ = nextEpoch();
    bool inAdvance_ = false;  // advance() is running (its force evaluations keep the epoch)
    std::vector<int32_t> nonIntact_;
    bool nonIntactValid_ = false;
    uint64_t nonIntactEpoch_ = 0, nonIntactTopology_ = 0;
    std::size_t nonIntactSize_ = 0;
    Adjacency adjacency_;
    double nestedSeconds_ = 0.0;
    std::string pendingSave_;
    std::function<void()> pendingSaveDone_;  // wall time of engine calls so far, for exclusive timing
    uint64_t leftIntact_ = 0;  // linksLeftIntact() calls (leftIntactSerial)
};

namespace detail {
// The engine timers' clock: the processor's invariant time-stamp counter where there is one
// (x86-64; a read costs about 10 ns here against 40 ns for steady_clock, and the timers read
// the clock twice per engine call, about 16 times per step of the fracture case), else
// steady_clock in nanoseconds. tickSeconds() converts (calibrated once against steady_clock).
bool timerUsesTsc();
double tickSeconds();
inline uint64_t timerTicks() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    static const bool tsc = timerUsesTsc();
    if (tsc) return __builtin_ia32_rdtsc();
#endif
    return uint64_t(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
            .count());
}
}  // namespace detail

template <class F>
void Scene::timed(Engine& e, F&& fn) {
    const double nested0 = nestedSeconds_;
    const uint64_t t0 = detail::timerTicks();
    fn();
    const uint64_t t1 = detail::timerTicks();
    const double dtWall = double(t1 - t0) * detail::tickSeconds();
    e.wallSeconds += dtWall - (nestedSeconds_ - nested0);
    nestedSeconds_ = nested0 + dtWall;
    ++e.calls;
}

}  // namespace mesolith
