#include "Scene.hpp"

#include <atomic>
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <cpuid.h>
#endif
#include <chrono>
#include <cmath>
#include <cstring>
#include <utility>

#include "Errors.hpp"
#include "Reduce.hpp"

namespace mesolith {

void Scene::setDt(double dt) {
    if (!(dt > 0) || !std::isfinite(dt))
        throw ParameterError("dt = " + std::to_string(dt) + " is out of range: allowed 0 < dt < inf [time]");
    dt_ = dt;
    timeBase_ = time;
    stepBase_ = step;
}

void Scene::setTime(double t) {
    if (!std::isfinite(t)) throw ParameterError("time must be finite");
    time = timeBase_ = t;
    stepBase_ = step;
}

std::string Scene::labelOf(const Engine& e) { return e.label.empty() ? e.info().name : e.label; }

void Scene::invalidate() {
    forcesValid_ = false;
    touchColumns();
}

namespace detail {

bool timerUsesTsc() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    unsigned a = 0, b = 0, c = 0, d = 0;
    // CPUID 0x80000007, EDX bit 8: the TSC runs at a constant rate in every power state.
    if (__get_cpuid(0x80000000u, &a, &b, &c, &d) && a >= 0x80000007u && __get_cpuid(0x80000007u, &a, &b, &c, &d))
        return (d >> 8) & 1u;
#endif
    return false;
}

double tickSeconds() {
    static const double spt = [] {
        if (!timerUsesTsc()) return 1e-9;  // steady_clock nanoseconds
        // Ticks against steady_clock over 5 ms, once per process. Each end is a counter read
        // between two clock reads, the tightest of 7 tries (a try the scheduler interrupted is
        // wide and left out): about 1e-5 relative.
        using clk = std::chrono::steady_clock;
        auto pair = [](uint64_t& tick, double& sec) {
            double best = HUGE_VAL;
            for (int n = 0; n < 7; ++n) {
                const auto a = clk::now();
                const uint64_t t = timerTicks();
                const auto b = clk::now();
                const double w = std::chrono::duration<double>(b - a).count();
                if (w < best) {
                    best = w;
                    tick = t;
                    sec = std::chrono::duration<double>(a.time_since_epoch()).count() + 0.5 * w;
                }
            }
        };
        uint64_t t0 = 0, t1 = 0;
        double s0 = 0.0, s1 = 0.0;
        pair(t0, s0);
        const auto start = clk::now();
        while (clk::now() - start < std::chrono::milliseconds(5)) {
        }
        pair(t1, s1);
        return t1 > t0 && s1 > s0 ? (s1 - s0) / double(t1 - t0) : 1e-9;
    }();
    return spt;
}

}  // namespace detail

uint64_t Scene::nextEpoch() {
    static std::atomic<uint64_t> next{1};
    return next.fetch_add(1, std::memory_order_relaxed);
}

const std::vector<int32_t>& Scene::nonIntactLinks() {
    const InteractionStore& L = interactions;
    const std::size_t n = L.size();
    if (nonIntactValid_ && nonIntactEpoch_ == epoch_ && nonIntactTopology_ == L.topologyVersion &&
        nonIntactSize_ == n)
        return nonIntact_;
    nonIntact_.clear();
    const uint8_t* st = L.state.data();
    std::size_t k = 0;
    // 32 states at a time: an intact lattice is a run of zero bytes.
    for (; k + 32 <= n; k += 32) {
        uint64_t w[4];
        std::memcpy(w, st + k, 32);
        if (!(w[0] | w[1] | w[2] | w[3])) continue;
        for (std::size_t q = k; q < k + 32; ++q)
            if (st[q] != uint8_t(LinkState::Intact)) nonIntact_.push_back(int32_t(q));
    }
    for (; k < n; ++k)
        if (st[k] != uint8_t(LinkState::Intact)) nonIntact_.push_back(int32_t(k));
    nonIntactValid_ = true;
    nonIntactEpoch_ = epoch_;
    nonIntactTopology_ = L.topologyVersion;
    nonIntactSize_ = n;
    return nonIntact_;
}

const Adjacency& Scene::adjacency() {
    if (!adjacency_.current(bodies.size(), interactions)) adjacency_.build(bodies.size(), interactions);
    return adjacency_;
}

void Scene::runEngine(Engine& e) {
    // Exclusive time: what nested force evaluations took is booked on the force engines.
    timed(e, [&] { e.action(*this); });
    if (e.opaque) touchColumns();  // it may have changed any column
}

void Scene::prepareEngines() {
    for (auto& e : engines)
        if (e->needsPrepare) {
            e->prepare(*this);
            e->needsPrepare = false;
        }
}

void Scene::checkEngineList() const {
    int nIntegrators = 0, nForce = 0, nViscous = 0;
    for (auto& e : engines) {
        if (!e) throw ParameterError("scene.engines contains None");
        const Role r = e->info().role;
        if ((r == Role::Force || r == Role::Integrator || r == Role::Viscous) && e->every != 1)
            throw ParameterError(labelOf(*e) + ".every = " + std::to_string(e->every) + " is out of range: " +
                                 roleName(r) + " engines act at every step (every force evaluation); allowed every = 1");
        if (e->info().role == Role::Integrator) ++nIntegrators;
        if (e->info().role == Role::Force) ++nForce;
        if (e->info().role == Role::Viscous) ++nViscous;
    }
    if (nIntegrators > 1) throw ParameterError("scene.engines has more than one integrator");
    if (nViscous > 1) throw ParameterError("scene.engines has more than one viscous engine");
    if (nViscous > 0 && nIntegrators == 0)
        throw ParameterError("scene.engines has a viscous engine but no integrator: add ml.integrate.Verlet()");
    if (nForce > 0 && nIntegrators == 0)
        throw ParameterError("scene.engines has force engines but no integrator: add ml.integrate.Verlet()");
}

bool Scene::linkOutputsWanted() const {
    if (linkOutputRequests > 0) return true;
    for (auto& e : engines)
        if (e && e->info().readsLinkOutputs) return true;
    return false;
}

bool Scene::linkGeomWanted() const {
    if (linkOutputRequests > 0) return true;
    for (auto& e : engines)
        if (e && e->info().readsLinkGeom) return true;
    return false;
}

void Scene::refreshLinkOutputs() {
    InteractionStore& L = interactions;
    if (linkOutputsCurrent_ && linkGeomCurrent_ && L.hasOutputs()) return;
    L.ensureOutputs();
    for (auto& e : engines)
        if (e->info().role == Role::Force) e->writeLinkOutputs(*this);
    linkOutputsCurrent_ = linkGeomCurrent_ = true;
}

void Scene::linkGeometry(std::size_t k, double* g) {
    const InteractionStore& L = interactions;
    if (!(linkOutputsCurrent_ && linkGeomCurrent_ && L.hasOutputs())) {
        bool any = false;  // every force engine's in list order, as writeLinkOutputs: the last one's
        for (auto& e : engines)
            if (e->info().role == Role::Force && e->linkGeometry(*this, k, g)) any = true;
        if (any) return;
        refreshLinkOutputs();
    }
    for (int c = 0; c < 3; ++c) g[c] = L.geom[3 * k + c];
}

void Scene::refreshLinkForces() {
    if (linkOutputsCurrent_ && interactions.hasOutputs()) return;
    refreshLinkOutputs();
}

void Scene::computeForces(bool withViscous, bool forcesZeroed) {
    if (!inAdvance_) touchColumns();  // a script's static evaluation: the columns may have changed
    prepareEngines();
    const bool outputs = linkOutputsWanted();
    if (outputs) interactions.ensureOutputs();  // also for friction.Coulomb, which writes its links'
    // Zeroed in parallel on large scenes (no sums: the same bits with any thread count); a
    // serial fill was 7 % of a 2-thread step at L(200,400).
    double* f = bodies.force.data();
    double* t = bodies.torque.data();
    const long nb = forcesZeroed ? 0 : long(bodies.torque.size());
    if (nb > 0)
        parallelFor(nb, nb >= kParallelMin, [&](long i) {
            f[2 * i] = 0.0;
            f[2 * i + 1] = 0.0;
            t[i] = 0.0;
        });
    for (auto& kv : energy.strain) kv.second = 0.0;
    forcesZero_ = true;
    for (auto& e : engines)
        if (e->info().role == Role::Force) {
            runEngine(*e);
            forcesZero_ = false;
        }
    forcesZero_ = false;
    linkOutputsCurrent_ = outputs;
    linkGeomCurrent_ = outputs && linkGeomWanted();
    if (withViscous)
        if (Engine* v = viscous()) timed(*v, [&] { v->addForces(*this); });
    forcesValid_ = true;
}

void Scene::advance(long steps) {
    if (steps < 0) throw ParameterError("steps = " + std::to_string(steps) + " is out of range: allowed steps >= 0");
    checkEngineList();
    detail::tickSeconds();  // the timers' calibration (once per process), before any timed call
    touchColumns();  // the columns may have changed since the last call
    prepareEngines();
    struct InAdvance {  // restored on exceptions too
        bool& flag;
        bool before;
        ~InAdvance() { flag = before; }
    } guard{inAdvance_, inAdvance_};
    inAdvance_ = true;
    for (long n = 0; n < steps; ++n) {
        if (!forcesValid_) computeForces();
        ++step;
        time = timeBase_ + double(step - stepBase_) * dt_;
        bool pending = false;
        for (auto& ep : engines) {
            Engine& e = *ep;
            const Role role = e.info().role;
            if (role == Role::Force || role == Role::Viscous) continue;
            if (pending && role != Role::State) {
                computeForces();
                pending = false;
            }
            if (!e.due(step)) continue;
            linksChanged_ = false;
            if (e.needsPrepare) {
                e.prepare(*this);
                e.needsPrepare = false;
            }
            runEngine(e);
            if (role == Role::State && linksChanged_ && reevaluateForces) pending = true;
        }
        if (pending) computeForces();
        if (!pendingSave_.empty()) {
            const std::string path = std::move(pendingSave_);
            pendingSave_.clear();
            save(path);
            if (pendingSaveDone_) std::exchange(pendingSaveDone_, {})();
        }
    }
}

void Scene::addEvent(std::size_t k, EventKind kind, uint8_t from, uint8_t to, double energy) {
    const long a = interactions.i[k], b = interactions.j[k];
    // Links and bodies are named by their stable ids (the rows while nothing was reordered).
    events.push_back(LinkEvent{step, time, int32_t(interactions.idOf(k)), int32_t(bodies.idOf(std::size_t(a))), int32_t(bodies.idOf(std::size_t(b))), uint8_t(kind), from, to, energy,
                               0.5 * (bodies.pos[2 * a] + bodies.pos[2 * b]),
                               0.5 * (bodies.pos[2 * a + 1] + bodies.pos[2 * b + 1])});
}

std::map<std::string, double> Scene::energySummary() const {
    std::map<std::string, double> out;
    const double kin = kineticEnergy();
    double strain = 0.0, work = 0.0, diss = 0.0;
    for (auto& [k, v] : energy.strain) {
        out["strain_" + k] = v;
        strain += v;
    }
    for (auto& [k, v] : energy.work) {
        out["boundary_work_" + k] = v;
        work += v;
    }
    for (auto& [k, v] : energy.dissipated) {
        out["dissipated_" + k] = v;
        diss += v;
    }
    out["kinetic"] = kin;
    out["strain"] = strain;
    out["boundary_work"] = work;
    out["dissipated"] = diss;
    out["released"] = energy.released;
    out["slip_work"] = energy.slipWork;
    out["total"] = kin + strain;
    out["balance"] = kin + strain + diss + energy.released - work;
    return out;
}

std::vector<TimingEntry> Scene::timing() const {
    std::vector<TimingEntry> out;
    for (auto& e : engines) out.push_back({labelOf(*e), e->info().name, e->wallSeconds, e->calls});
    return out;
}

void Scene::resetTiming() {
    for (auto& e : engines) {
        e->wallSeconds = 0.0;
        e->calls = 0;
    }
}

}  // namespace mesolith
