// Scene::save / Scene::restore: the scene as checkpoint members (doc/checkpoint.md lists them).
#include <cmath>
#include <type_traits>

#include "Scene.hpp"

namespace mesolith {

namespace {

std::string enginePrefix(std::size_t k) { return "engines/" + std::to_string(k) + "/"; }

void saveParam(CheckpointWriter& w, const std::string& name, const ParamInfo& p, const Value& v) {
    switch (p.type) {
        case ParamType::Real: w.real(name, std::get<double>(v)); break;
        case ParamType::Integer: w.integer(name, std::get<long>(v)); break;
        case ParamType::Boolean: w.copy(name, std::vector<uint8_t>{uint8_t(std::get<bool>(v))}); break;
        case ParamType::String: w.text(name, std::get<std::string>(v)); break;
        case ParamType::Vector2: {
            const Vec2& a = std::get<Vec2>(v);
            w.copy(name, std::vector<double>{a[0], a[1]});
            break;
        }
        case ParamType::Ids: {
            const IdList& ids = std::get<IdList>(v);
            w.copy(name, std::vector<int64_t>(ids.begin(), ids.end()));
            break;
        }
        case ParamType::Strings: w.texts(name, std::get<StringList>(v)); break;
    }
}

Value loadParam(const Checkpoint& c, const std::string& name, const ParamInfo& p) {
    switch (p.type) {
        case ParamType::Real: return c.real(name);
        case ParamType::Integer: return long(c.integer(name));
        case ParamType::Boolean: {
            const auto v = c.get<uint8_t>(name, 1);
            if (v[0] > 1) c.fail("member '" + name + "' is not a boolean");
            return bool(v[0]);
        }
        case ParamType::String: return c.text(name);
        case ParamType::Vector2: {
            const auto v = c.get<double>(name, 2);
            return Vec2{v[0], v[1]};
        }
        case ParamType::Ids: {
            const auto v = c.get<int64_t>(name);
            return IdList(v.begin(), v.end());
        }
        case ParamType::Strings: return c.texts(name);
    }
    return 0.0;
}

bool finite(double x) { return std::isfinite(x); }
bool positive(double x) { return x > 0 && std::isfinite(x); }

void checkBodies(const Checkpoint& c, const BodyStore& b) {
    for (std::size_t k = 0; k < b.size(); ++k) {
        auto bad = [&](const char* what) { c.fail("body " + std::to_string(k) + ": " + what); };
        if (!positive(b.mass[k]) || !positive(b.inertia[k]) || !positive(b.radius[k]))
            bad("mass, inertia and radius must be positive and finite");
        if (!finite(b.pos[2 * k]) || !finite(b.pos[2 * k + 1]) || !finite(b.theta[k]))
            bad("non-finite position or rotation (was the checkpoint saved after a blow-up?)");
        if (!finite(b.vel[2 * k]) || !finite(b.vel[2 * k + 1]) || !finite(b.omega[k]))
            bad("non-finite velocity (was the checkpoint saved after a blow-up?)");
        if (b.flags[k] > BlockAll) bad("unknown flag bits");
    }
}

void checkLinks(const Checkpoint& c, const InteractionStore& s, std::size_t nBodies) {
    for (std::size_t k = 0; k < s.size(); ++k) {
        auto bad = [&](const std::string& what) { c.fail("link " + std::to_string(k) + ": " + what); };
        if (s.i[k] < 0 || s.j[k] < 0 || std::size_t(s.i[k]) >= nBodies || std::size_t(s.j[k]) >= nBodies ||
            s.i[k] == s.j[k])
            bad("body ids " + std::to_string(s.i[k]) + ", " + std::to_string(s.j[k]) + " are not two bodies of 0.." +
                std::to_string(long(nBodies) - 1));
        if (s.state[k] > uint8_t(LinkState::Departing)) bad("unknown state");
        if (s.kind[k] > uint8_t(LinkKind::Contact)) bad("unknown kind");
        if (s.hasHistory() && s.slipValid[k] > 3) bad("bad slip flag");
        if (!positive(s.L0[k]) || !finite(s.armI(k)) || !finite(s.armJ(k))) bad("bad length or arms");
        if (s.material[k] < 0 || std::size_t(s.material[k]) >= s.materials.size())
            bad("material " + std::to_string(s.material[k]) + " is not one of 0.." +
                std::to_string(long(s.materials.size()) - 1));
        for (int a = 0; a < 2; ++a)
            if (!finite(s.n0[2 * k + a]) || !finite(s.theta0I(k)) || !finite(s.theta0J(k))) bad("bad anchor");
        if (s.hasHistory() && !finite(s.us0[k])) bad("bad friction spring offset");
    }
}

void checkMaterials(const Checkpoint& c, const InteractionStore& s) {
    for (std::size_t k = 0; k < s.materials.size(); ++k) {
        const Material& m = s.materials[k];
        auto bad = [&](const std::string& what) { c.fail("material " + std::to_string(k) + ": " + what); };
        for (double x : {m.Kr, m.Ks, m.Km, m.mu_s, m.mu_d})
            if (!(x >= 0) || !finite(x)) bad("stiffness or friction coefficient negative or not finite");
        for (double x : {m.Fr0, m.Fs0, m.M0})
            if (!(x > 0)) bad("strength not positive");
        if (!(m.Kt == m.Kt) || std::isinf(m.Kt)) bad("bad friction spring stiffness");
    }
}

// Columns that may be empty (kept only once needed): theta0 (all +0), the arms (all 0.5 * L0),
// the friction history and the bond outputs force, geom (allocated only while something reads
// them).
bool lazyColumn(const std::string& n) {
    return n == "theta0" || n == "arm_i" || n == "arm_j" || n == "force" || n == "geom" || n == "us0" || n == "vt" || n == "slip_s" || n == "slip_f" || n == "slip_valid" || n == "slip_w" ||
           n == "slip_d" || n == "quiet";
}

}  // namespace

CheckpointWriter Scene::checkpoint() {
    // A checkpoint holds every link: parked ones come back first (the physics is the same
    // either way; the next compaction parks them again).
    returnParkedLinks(true);
    // The geom of the last evaluation, where the bond engines wrote only the force (the file
    // holds both; a restart takes them as that evaluation's).
    if (linkOutputsCurrent_ && !linkGeomCurrent_ && interactions.hasOutputs()) refreshLinkOutputs();
    CheckpointWriter w;
    w.text("mesolith/format", kCheckpointFormat);
    w.integer("mesolith/version", kCheckpointVersion);
    w.real("scene/time", time);
    w.real("scene/dt", dt_);
    w.real("scene/time_base", timeBase_);
    w.integer("scene/step", step);
    w.integer("scene/step_base", stepBase_);
    w.integer("scene/reevaluate_forces", reevaluateForces);
    w.integer("scene/forces_valid", forcesValid_);
    w.table("energy/strain", energy.strain);
    w.table("energy/work", energy.work);
    w.table("energy/dissipated", energy.dissipated);
    w.real("energy/released", energy.released);
    w.real("energy/slip_work", energy.slipWork);
    w.table("published", published);

    std::vector<int64_t> evStep;
    std::vector<double> evTime, evEnergy, evX, evY;
    std::vector<int32_t> evLink, evI, evJ;
    std::vector<uint8_t> evKind, evFrom, evTo;
    for (auto& e : events) {
        evStep.push_back(e.step);
        evTime.push_back(e.time);
        evLink.push_back(e.link);
        evI.push_back(e.i);
        evJ.push_back(e.j);
        evKind.push_back(e.kind);
        evFrom.push_back(e.from);
        evTo.push_back(e.to);
        evEnergy.push_back(e.energy);
        evX.push_back(e.x);
        evY.push_back(e.y);
    }
    w.integer("events/count", int64_t(events.size()));
    w.copy("events/step", evStep);
    w.copy("events/time", evTime);
    w.copy("events/link", evLink);
    w.copy("events/i", evI);
    w.copy("events/j", evJ);
    w.copy("events/kind", evKind);
    w.copy("events/from", evFrom);
    w.copy("events/to", evTo);
    w.copy("events/energy", evEnergy);
    w.copy("events/x", evX);
    w.copy("events/y", evY);

    w.integer("bodies/count", int64_t(bodies.size()));
    w.integer("bodies/next_id", bodies.nextId);
    w.integer("links/next_id", interactions.nextId);
    // The ids are written whether stored or not (an id-less store: 0..n-1, made here).
    bodies.forEachColumn([&](const char* n, auto& col, std::size_t cols) {
        if (std::string(n) == "id") w.copy("bodies/id", bodies.ids());
        else w.view(std::string("bodies/") + n, col, cols);
    });
    w.integer("links/count", int64_t(interactions.size()));
    interactions.forEachColumn(
        [&](const char* n, auto& col, std::size_t cols) {
            if (std::string(n) == "id") w.copy("links/id", interactions.ids());
            else w.view(std::string("links/") + n, col, cols);
        });
    w.integer("materials/count", int64_t(interactions.materials.size()));
    for (auto& f : kMaterialFields) w.copy(std::string("materials/") + f.name, interactions.materialColumn(f.name));

    w.integer("engines/count", int64_t(engines.size()));
    for (std::size_t k = 0; k < engines.size(); ++k) {
        Engine& e = *engines[k];
        const std::string pre = enginePrefix(k);
        w.text(pre + "type", e.info().name);
        w.text(pre + "role", roleName(e.info().role));
        for (auto& p : e.info().params) saveParam(w, pre + "param/" + p.name, p, p.get(e));
        e.saveState(*this, w, pre + "state/");
    }
    return w;
}

void Scene::save(const std::string& path, const CheckpointWriter* extra) {
    CheckpointWriter w = checkpoint();
    if (extra) w.merge(*extra);
    w.write(path);
}

std::vector<Scene::SavedEngine> Scene::savedEngines(const Checkpoint& c) {
    const int64_t n = c.integer("engines/count");
    if (n < 0 || n > 100000) c.fail("bad engine count " + std::to_string(n));
    std::vector<SavedEngine> out;
    for (int64_t k = 0; k < n; ++k) {
        const std::string pre = enginePrefix(std::size_t(k));
        SavedEngine s{c.text(pre + "type"), "", c.text(pre + "role")};
        if (c.has(pre + "param/label")) s.label = c.text(pre + "param/label");
        out.push_back(s);
    }
    return out;
}

void Scene::restore(const Checkpoint& c, std::vector<std::shared_ptr<Engine>> given) {
    // Everything goes into a fresh scene first; *this changes only when all of it is read.
    Scene fresh;
    const int64_t nb = c.integer("bodies/count"), nl = c.integer("links/count"), ne = c.integer("events/count");
    if (nb < 0 || nl < 0 || ne < 0) c.fail("negative count");
    // Files written before the stable ids (bodies/id, links/id, */next_id) load with id = row.
    auto readIds = [&](const std::string& name, std::vector<int64_t>& col, int64_t n) {
        if (c.has(name)) {
            c.read(name, col, uint64_t(n), 1);
        } else {
            col.resize(std::size_t(n));
            for (int64_t k = 0; k < n; ++k) col[std::size_t(k)] = k;
        }
    };
    fresh.bodies.forEachColumn([&](const char* n, auto& col, std::size_t cols) {
        if constexpr (std::is_same_v<std::decay_t<decltype(col)>, std::vector<int64_t>>) {
            if (std::string(n) == "id") return readIds("bodies/id", col, nb);
        }
        c.read(std::string("bodies/") + n, col, uint64_t(nb), cols);
    });
    checkBodies(c, fresh.bodies);
    if (c.has("bodies/next_id")) fresh.bodies.nextId = c.integer("bodies/next_id");
    if (std::string e = fresh.bodies.checkIds(); !e.empty()) c.fail("bodies/id: " + e);
    InteractionStore& L = fresh.interactions;
    const bool v1 = c.integer("mesolith/version") == 1;  // parameters per link, every column full
    L.forEachColumn([&](const char* n, auto& col, std::size_t cols) {
        const std::string name = std::string("links/") + n;
        if (v1 && std::string(n) == "material") return;
        if constexpr (std::is_same_v<std::decay_t<decltype(col)>, std::vector<int64_t>>) {
            if (std::string(n) == "id") return readIds(name, col, nl);
        }
        if (lazyColumn(n)) {
            if ((std::string(n) == "slip_w" || std::string(n) == "slip_d" || std::string(n) == "quiet") && !c.has(name))
                return;  // files before issue 5 (slip_w) or before the slip-weakening options: filled below
            c.read(name, col, Checkpoint::kAny, cols);
            if (col.size() != 0 && col.size() != std::size_t(nl) * cols)
                c.fail("member '" + name + "' has " + std::to_string(col.size() / cols) + " rows, expected 0 or " +
                       std::to_string(nl));
        } else {
            c.read(name, col, uint64_t(nl), cols);
        }
    });
    // Files written before the slip episodes (issue 5) have no slip_w: no episode work so far.
    if (!L.us0.empty() && L.slipW.empty() && !c.has("links/slip_w")) L.slipW.assign(L.us0.size(), 0.0);
    // Files written before friction.Coulomb d_c and friction.States relock_steps have no slip_d
    // and no quiet: no slip distance, no quiet checks (the values the defaults never read).
    if (!L.us0.empty() && L.slipD.empty() && !c.has("links/slip_d")) L.slipD.assign(L.us0.size(), 0.0);
    if (!L.us0.empty() && L.quiet.empty() && !c.has("links/quiet")) L.quiet.assign(L.us0.size(), 0);
    if (L.us0.empty() != L.vt.empty() || L.us0.empty() != L.slipS.empty() || L.us0.empty() != L.slipF.empty() ||
        L.us0.empty() != L.slipW.empty() || L.us0.empty() != L.slipD.empty() || L.us0.empty() != L.quiet.empty() ||
        L.us0.empty() != L.slipValid.empty())
        c.fail("the friction history columns (us0, vt, slip_s, slip_f, slip_w, slip_d, slip_valid, quiet) are not all present or all empty");
    if (L.armI_.empty() != L.armJ_.empty()) c.fail("the arm columns (arm_i, arm_j) are not both present or both empty");
    // Files of older versions have every arm: none are kept where they are all 0.5 * L0.
    L.dropHalfArms();
    if (L.force.empty() != L.geom.empty()) c.fail("the link output columns (force, geom) are not both present or both empty");
    if (v1) {
        // Version 1: one value per link of every parameter; the table of the distinct ones.
        std::vector<std::vector<double>> cols;
        for (auto& f : kMaterialFields) cols.push_back(c.get<double>(std::string("links/") + f.name, uint64_t(nl)));
        L.material.resize(std::size_t(nl));
        for (std::size_t k = 0; k < std::size_t(nl); ++k) {
            Material m;
            for (std::size_t q = 0; q < cols.size(); ++q) m.*(kMaterialFields[q].member) = cols[q][k];
            L.material[k] = L.intern(m);
        }
        L.setMaterials(std::vector<Material>(L.materials));  // drops the lookup index
    } else {
        const int64_t nm = c.integer("materials/count");
        if (nm < 0 || nm > INT32_MAX) c.fail("bad material count " + std::to_string(nm));
        std::vector<Material> mats(static_cast<std::size_t>(nm));
        for (auto& f : kMaterialFields) {
            const auto v = c.get<double>(std::string("materials/") + f.name, uint64_t(nm));
            for (std::size_t k = 0; k < mats.size(); ++k) mats[k].*(f.member) = v[k];
        }
        L.setMaterials(std::move(mats));
    }
    checkMaterials(c, L);
    checkLinks(c, fresh.interactions, fresh.bodies.size());
    if (c.has("links/next_id")) L.nextId = c.integer("links/next_id");
    if (std::string e = L.checkIds(); !e.empty()) c.fail("links/id: " + e);
    fresh.interactions.topologyVersion = interactions.topologyVersion + 1;

    const auto evStep = c.get<int64_t>("events/step", uint64_t(ne));
    const auto evTime = c.get<double>("events/time", uint64_t(ne));
    const auto evLink = c.get<int32_t>("events/link", uint64_t(ne));
    const auto evI = c.get<int32_t>("events/i", uint64_t(ne));
    const auto evJ = c.get<int32_t>("events/j", uint64_t(ne));
    const auto evKind = c.get<uint8_t>("events/kind", uint64_t(ne));
    const auto evFrom = c.get<uint8_t>("events/from", uint64_t(ne));
    const auto evTo = c.get<uint8_t>("events/to", uint64_t(ne));
    const auto evEnergy = c.get<double>("events/energy", uint64_t(ne));
    const auto evX = c.get<double>("events/x", uint64_t(ne));
    const auto evY = c.get<double>("events/y", uint64_t(ne));
    for (int64_t k = 0; k < ne; ++k) {
        if (evKind[k] > uint8_t(EventKind::SlipEnd) || evFrom[k] > 3 || evTo[k] > 3)
            c.fail("event " + std::to_string(k) + " has an unknown kind or state");
        fresh.events.push_back(LinkEvent{long(evStep[k]), evTime[k], evLink[k], evI[k], evJ[k], evKind[k], evFrom[k],
                                         evTo[k], evEnergy[k], evX[k], evY[k]});
    }

    fresh.dt_ = c.real("scene/dt");
    fresh.time = c.real("scene/time");
    fresh.timeBase_ = c.real("scene/time_base");
    fresh.step = long(c.integer("scene/step"));
    fresh.stepBase_ = long(c.integer("scene/step_base"));
    if (!positive(fresh.dt_) || !finite(fresh.time) || !finite(fresh.timeBase_) || fresh.step < 0 ||
        fresh.stepBase_ < 0 || fresh.stepBase_ > fresh.step)
        c.fail("bad clock (dt, time or step)");
    fresh.reevaluateForces = c.integer("scene/reevaluate_forces") != 0;
    fresh.forcesValid_ = c.integer("scene/forces_valid") != 0;
    // Saved force and geom are the outputs of the last evaluation before the save.
    fresh.linkOutputsCurrent_ = fresh.linkGeomCurrent_ = fresh.interactions.hasOutputs();
    fresh.energy.strain = c.table("energy/strain");
    fresh.energy.work = c.table("energy/work");
    fresh.energy.dissipated = c.table("energy/dissipated");
    fresh.energy.released = c.real("energy/released");
    fresh.energy.slipWork = c.has("energy/slip_work") ? c.real("energy/slip_work") : 0.0;
    fresh.published = c.table("published");

    const auto saved = savedEngines(c);
    if (!given.empty() && given.size() != saved.size())
        c.fail(std::to_string(saved.size()) + " engines saved, " + std::to_string(given.size()) + " given");
    for (std::size_t k = 0; k < saved.size(); ++k) {
        const std::string pre = enginePrefix(k);
        std::shared_ptr<Engine> e;
        if (given.empty()) {
            if (saved[k].type == "python")
                c.fail("engine " + std::to_string(k) + " ('" + saved[k].label +
                       "') is a Python engine; restore it from Python (Scene.load with python_engines)");
            try {
                e = EngineRegistry::instance().create(saved[k].type);
            } catch (const ParameterError&) {
                c.fail("engine " + std::to_string(k) + " has unknown type '" + saved[k].type + "'");
            }
        } else {
            e = given[k];
            if (!e) c.fail("engine " + std::to_string(k) + " is missing");
        }
        if (e->info().name != saved[k].type || std::string(roleName(e->info().role)) != saved[k].role)
            c.fail("engine " + std::to_string(k) + " was a " + saved[k].type + " (" + saved[k].role + "), given a " +
                   e->info().name + " (" + roleName(e->info().role) + ")");
        const std::string ppre = pre + "param/";
        for (auto& name : c.names())
            if (name.compare(0, ppre.size(), ppre) == 0 && !e->info().find(name.substr(ppre.size())))
                c.fail("engine " + std::to_string(k) + " (" + saved[k].type + ") has no parameter '" +
                       name.substr(ppre.size()) + "'");
        for (auto& p : e->info().params) {
            if (!c.has(ppre + p.name)) continue;  // saved by an older mesolith: the default
            const Value v = loadParam(c, ppre + p.name, p);
            try {
                p.validate(saved[k].type, v);
            } catch (const ParameterError& err) {
                c.fail(std::string("engine ") + std::to_string(k) + ": " + err.what());
            }
            e->set(p.name, v);
        }
        e->loadState(fresh, c, pre + "state/");
        e->needsPrepare = true;
        fresh.engines.push_back(e);
    }
    fresh.checkEngineList();
    *this = std::move(fresh);
}

}  // namespace mesolith
