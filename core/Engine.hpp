// The engine base class and the registry. An engine is a kernel over whole columns of the
// scene; it declares itself once (what it models, its role, its parameters) and registers
// with one line in its own source file:
//
//     MESOLITH_REGISTER_ENGINE(LinearBond)
//
// where LinearBond has `static constexpr const char* kName = "bond.Linear";` and
// `static void declare(Declaration<LinearBond>&);`.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "Params.hpp"

namespace mesolith {

class Scene;
class CheckpointWriter;
class Checkpoint;

class Engine {
  public:
    virtual ~Engine() = default;

    // The declaration shared by every instance of the concrete type.
    virtual const EngineInfo& info() const = 0;

    // Called once before the first step that the engine sees in a scene, and again whenever
    // the scene's bodies or interactions were replaced from outside (new sample, new bonds).
    virtual void prepare(Scene&) {}
    // The work of one step, called on the steps where the engine is due.
    virtual void action(Scene&) = 0;
    // Pushes buffered output to disk (recorders); called at the end of every Scene.run().
    virtual void flush() {}

    // Viscous engines only (Role::Viscous): the implicit velocity update of the integrator,
    // v = v_half + h/m (F + F_visc(v)) on the free degrees of freedom, adding F_visc(v) to the
    // body forces and torques; and the explicit viscous force at the current velocities (used
    // when forces are re-evaluated after state changes).
    virtual void implicitKick(Scene&, double /*h*/) {}
    virtual void addForces(Scene&) {}
    // Force engines that produce the links' bond outputs (bond laws): evaluates them from the
    // current state into interactions.force and interactions.geom (allocated by the caller),
    // the same bits as action() writes when outputs are wanted, without touching the body
    // forces, torques or the energy ledger (Scene::refreshLinkOutputs).
    virtual void writeLinkOutputs(Scene&) {}
    // The same for one intact link: its (dr, ds, dtheta) from the current state into geom[3], the
    // bits writeLinkOutputs writes for it (Scene::linkGeometry); false: the engine writes none.
    virtual bool linkGeometry(const Scene&, std::size_t /*k*/, double* /*geom*/) const { return false; }

    // Checkpoint and restart (doc/checkpoint.md). The scene saves the parameters from the
    // declaration; an engine saves here the internal state it carries from one step to the
    // next (sums, reference values, file positions), as members whose names start with
    // `prefix`. loadState runs on a fresh engine after its parameters are set and before its
    // prepare(); together they must make the restarted run continue bit for bit.
    virtual void saveState(Scene&, CheckpointWriter&, const std::string& /*prefix*/) {}
    virtual void loadState(Scene&, const Checkpoint&, const std::string& /*prefix*/) {}

    // Called by Scene::reorderBodies and Scene::compactLinks after bodies or links moved:
    // bodyRow[old row] = new row of that body (empty: the bodies did not move); linkRow[old
    // row] = new row of that link, or -1 where it was removed (empty: the links did not move).
    // The default maps every declared body-list parameter (ParamType::Ids, the groups such as
    // load.Velocity.bodies: they hold rows), keeping the list order, so that an engine goes on
    // acting on the same bodies. An engine that keeps other body or link rows between steps
    // overrides it and calls Engine::remap too. Derived data keyed on
    // InteractionStore::topologyVersion (plans, adjacency, pair sets) rebuilds by itself.
    virtual void remap(Scene&, const std::vector<int64_t>& bodyRow, const std::vector<int64_t>& linkRow);

    // Generic parameter access through the declaration (used by Python and the docs).
    Value get(const std::string& name) const;
    void set(const std::string& name, const Value& v);

    // Schedule: the engine runs on steps where step % every == 0 (step counted from 1 for
    // the first step of a scene). Declared for every engine, see Engine::declareCommon.
    long every = 1;
    // A free name, used in published quantities and timing reports; defaults to the type name.
    std::string label;

    bool due(long step) const { return every <= 1 || step % every == 0; }

    // Wall time spent in action() and the number of calls (Scene::timing()).
    double wallSeconds = 0.0;
    long calls = 0;
    // Set by the scene when prepare() must run before the next action().
    bool needsPrepare = true;
    // The engine may change any column of the scene without announcing it (Python engines):
    // the scene drops the caches derived from the columns after each of its calls
    // (Scene::epoch).
    bool opaque = false;
};

// Parameters every engine has (every, label), appended to each declaration.
template <class E>
void declareCommon(Declaration<E>& d) {
    d.param("every", &Engine::every, 1L, "steps",
            "run on the steps where step % every == 0 (integrator, force and viscous engines: 1 only)")
        .range(1, 1e15);
    d.param("label", &Engine::label, std::string(), "",
            "free name used in published quantities and timing reports (default: the type name)");
}

// CRTP helper giving a concrete engine its static declaration (Base: Engine, or an
// intermediate class derived from it that holds shared machinery).
template <class E, class Base = Engine>
class EngineT : public Base {
  public:
    static const EngineInfo& staticInfo() {
        static const EngineInfo info = [] {
            EngineInfo i;
            i.name = E::kName;
            Declaration<E> d(i);
            E::declare(d);
            declareCommon(d);
            return i;
        }();
        return info;
    }
    const EngineInfo& info() const override { return staticInfo(); }
};

class EngineRegistry {
  public:
    using Factory = std::function<std::shared_ptr<Engine>()>;
    static EngineRegistry& instance();
    void add(const EngineInfo& info, Factory f);
    // Throws ParameterError listing the known names when `name` is unknown.
    std::shared_ptr<Engine> create(const std::string& name) const;
    const EngineInfo& info(const std::string& name) const;
    std::vector<std::string> names() const;

  private:
    std::map<std::string, std::pair<const EngineInfo*, Factory>> entries_;
};

template <class E>
struct EngineRegistrar {
    EngineRegistrar() {
        EngineRegistry::instance().add(E::staticInfo(), [] {
            auto e = std::make_shared<E>();
            // Defaults come from the declaration, so that the table is the only source.
            for (auto& p : E::staticInfo().params) p.set(*e, p.defaultValue);
            return std::static_pointer_cast<Engine>(e);
        });
    }
};

#define MESOLITH_REGISTER_ENGINE(E) \
    static const ::mesolith::EngineRegistrar<E> mesolith_registrar_##E {}

}  // namespace mesolith
