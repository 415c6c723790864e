// The Boost.Python module _mesolith: the C++ scene, its columns as zero-copy NumPy views, the
// engine registry with the declared parameters, Python-written engines, and the exception
// classes. The friendly surface (ml.Scene, ml.bond.Linear, ...) is built on this in
// py/mesolith/.
#include <boost/python.hpp>
#include <boost/python/numpy.hpp>

#include <cmath>
#include <cstring>
#include <unordered_map>
#include <memory>

#include "core/Errors.hpp"
#include "core/Scene.hpp"
#include "core/Simd.hpp"

namespace bp = boost::python;
namespace np = boost::python::numpy;
using namespace mesolith;

namespace {

PyObject* gParameterError = nullptr;
PyObject* gInstabilityError = nullptr;
PyObject* gStateError = nullptr;
PyObject* gCheckpointError = nullptr;

PyObject* newException(const char* name, PyObject* base) {
    std::string qual = std::string("mesolith._mesolith.") + name;
    PyObject* e = PyErr_NewException(const_cast<char*>(qual.c_str()), base, nullptr);
    bp::scope().attr(name) = bp::handle<>(bp::borrowed(e));
    return e;
}

template <class E>
void translate(PyObject* type, const E& e) {
    PyErr_SetString(type, e.what());
}

// ---- values -------------------------------------------------------------------------

Value toValue(const ParamInfo& p, const std::string& owner, bp::object o) {
    const std::string where = owner + "." + p.name;
    auto fail = [&](const char* want) -> Value {
        std::string got = bp::extract<std::string>(bp::str(o.attr("__class__").attr("__name__")));
        throw ParameterError(where + " must be " + want + " (got " + got + ")");
    };
    PyObject* ptr = o.ptr();
    switch (p.type) {
        case ParamType::Real:
            if (PyBool_Check(ptr) || !PyNumber_Check(ptr)) return fail("a float");
            return bp::extract<double>(o)();
        case ParamType::Integer: {
            if (PyBool_Check(ptr)) return fail("an int");
            if (PyFloat_Check(ptr)) {
                double x = bp::extract<double>(o);
                if (std::floor(x) != x || !std::isfinite(x)) return fail("an int");
                return long(x);
            }
            bp::extract<long> x(o);
            if (!x.check()) return fail("an int");
            return x();
        }
        case ParamType::Boolean: {
            if (!PyBool_Check(ptr)) return fail("a bool");
            return bool(bp::extract<bool>(o));
        }
        case ParamType::String: {
            bp::extract<std::string> x(o);
            if (!x.check()) return fail("a str");
            return x();
        }
        case ParamType::Vector2: {
            if (!PySequence_Check(ptr) || PyObject_Length(ptr) != 2) return fail("a pair of floats");
            Vec2 v;
            for (int k = 0; k < 2; ++k) {
                bp::extract<double> x(o[k]);
                if (!x.check()) return fail("a pair of floats");
                v[k] = x();
            }
            return v;
        }
        case ParamType::Ids: {
            bp::object seq = o;
            if (!PySequence_Check(ptr)) {
                if (PyObject_HasAttrString(ptr, "tolist")) seq = o.attr("tolist")();
                else return fail("a list of body ids");
            } else if (PyObject_HasAttrString(ptr, "tolist")) {
                seq = o.attr("tolist")();
            }
            IdList ids;
            const long n = bp::len(seq);
            ids.reserve(n);
            for (long k = 0; k < n; ++k) {
                bp::object item = seq[k];
                if (PyBool_Check(item.ptr())) return fail("a list of int body ids");
                bp::extract<long> x(item);
                if (!x.check() || PyFloat_Check(item.ptr())) return fail("a list of int body ids");
                ids.push_back(x());
            }
            return ids;
        }
        case ParamType::Strings: {
            if (PyUnicode_Check(ptr) || !PySequence_Check(ptr)) return fail("a list of str");
            StringList out;
            for (long k = 0; k < bp::len(o); ++k) {
                bp::extract<std::string> x(o[k]);
                if (!x.check()) return fail("a list of str");
                out.push_back(x());
            }
            return out;
        }
    }
    return fail("a value");
}

bp::object fromValue(const Value& v) {
    return std::visit(
        [](auto&& x) -> bp::object {
            using T = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<T, Vec2>) return bp::make_tuple(x[0], x[1]);
            else if constexpr (std::is_same_v<T, IdList> || std::is_same_v<T, StringList>) {
                bp::list l;
                for (auto& e : x) l.append(e);
                return l;
            } else
                return bp::object(x);
        },
        v);
}

bp::dict paramDict(const ParamInfo& p) {
    bp::dict d;
    d["name"] = p.name;
    d["type"] = paramTypeName(p.type);
    d["default"] = fromValue(p.defaultValue);
    d["default_text"] = valueToString(p.defaultValue);
    d["unit"] = p.unit;
    d["doc"] = p.doc;
    d["range"] = p.rangeText();
    return d;
}

bp::dict engineInfo(const std::string& name) {
    const EngineInfo& info = EngineRegistry::instance().info(name);
    bp::dict d;
    d["name"] = info.name;
    d["role"] = roleName(info.role);
    d["doc"] = info.doc;
    d["summary"] = info.summary;
    bp::list params;
    for (auto& p : info.params) params.append(paramDict(p));
    d["params"] = params;
    return d;
}

bp::list registeredEngines() {
    bp::list l;
    for (auto& n : EngineRegistry::instance().names()) l.append(n);
    return l;
}

// ---- engines ------------------------------------------------------------------------

std::shared_ptr<Engine> createEngine(const std::string& name) { return EngineRegistry::instance().create(name); }

bp::object engineGet(const Engine& e, const std::string& name) { return fromValue(e.get(name)); }

void engineSet(Engine& e, const std::string& name, bp::object value) {
    const ParamInfo* p = e.info().find(name);
    if (!p) e.set(name, Value(0.0));  // throws the "no parameter" error with the list of names
    e.set(name, toValue(*p, e.info().name, value));
}

std::string engineName(const Engine& e) { return e.info().name; }
double engineSeconds(const Engine& e) { return e.wallSeconds; }
long engineCalls(const Engine& e) { return e.calls; }

// An engine written in Python: subclasses of mesolith.PyEngine override action(scene). The
// role (generic, force, state, output) is chosen at construction.
class PyEngine : public Engine {
  public:
    explicit PyEngine(const std::string& role) {
        info_.name = "python";
        info_.doc = "An engine written in Python (subclass of mesolith.PyEngine).";
        info_.summary = "an engine written in Python";
        if (role == "generic") info_.role = Role::Generic;
        else if (role == "force") info_.role = Role::Force;
        else if (role == "state") info_.role = Role::State;
        else if (role == "output") info_.role = Role::Output;
        else
            throw ParameterError("PyEngine.role = '" + role +
                                 "' is out of range: allowed 'generic', 'force', 'state', 'output'");
        // What a Python engine reads is not known: the bond engines keep the links' force and
        // geom up to date while one is in the list.
        info_.readsLinkOutputs = true;
        info_.readsLinkGeom = true;
        opaque = true;  // and what it changes is not known either (Scene::epoch)
        Declaration<PyEngine> d(info_);
        declareCommon(d);
        for (auto& p : info_.params) p.set(*this, p.defaultValue);
    }
    const EngineInfo& info() const override { return info_; }
    void action(Scene&) override {}

  private:
    EngineInfo info_;
};

class PyEngineWrap : public PyEngine, public bp::wrapper<PyEngine> {
  public:
    explicit PyEngineWrap(const std::string& role) : PyEngine(role) {}
    void action(Scene&) override {
        bp::override f = this->get_override("_dispatch");
        if (!f) throw StateError("PyEngine subclass has no _dispatch method");
        f();
    }
};

// ---- scene ---------------------------------------------------------------------------

template <class T>
np::dtype dtypeOf() {
    return np::dtype::get_builtin<T>();
}

template <class T, class A>
np::ndarray view(bp::object owner, std::vector<T, A>& col, long rows, long width) {
    // An empty column still gets a valid (zero-length) view.
    static T dummy{};
    T* data = col.empty() ? &dummy : col.data();
    if (width == 1)
        return np::from_data(data, dtypeOf<T>(), bp::make_tuple(rows), bp::make_tuple(sizeof(T)), owner);
    return np::from_data(data, dtypeOf<T>(), bp::make_tuple(rows, width), bp::make_tuple(width * sizeof(T), sizeof(T)),
                         owner);
}

np::ndarray int64Array(const std::vector<int64_t>& v);

np::ndarray bodyColumn(bp::object self, const std::string& name) {
    Scene& s = bp::extract<Scene&>(self);
    auto& b = s.bodies;
    const long n = long(b.size());
    if (name == "pos") return view(self, b.pos, n, 2);
    if (name == "vel") return view(self, b.vel, n, 2);
    if (name == "force") return view(self, b.force, n, 2);
    if (name == "theta") return view(self, b.theta, n, 1);
    if (name == "omega") return view(self, b.omega, n, 1);
    if (name == "torque") return view(self, b.torque, n, 1);
    if (name == "mass") return view(self, b.mass, n, 1);
    if (name == "inertia") return view(self, b.inertia, n, 1);
    if (name == "radius") return view(self, b.radius, n, 1);
    if (name == "flags") return view(self, b.flags, n, 1);
    if (name == "group") return view(self, b.group, n, 1);
    // The ids: a view of the column where it is stored, else 0..n-1 made now (a new array);
    // Python hands both out read-only.
    if (name == "id") return b.hasIds() ? view(self, b.id_, n, 1) : int64Array(b.ids());
    throw ParameterError("unknown body column '" + name + "'");
}

np::ndarray linkColumn(bp::object self, const std::string& name) {
    Scene& s = bp::extract<Scene&>(self);
    auto& L = s.interactions;
    const long n = long(L.size());
    if (name == "i") return view(self, L.i, n, 1);
    if (name == "j") return view(self, L.j, n, 1);
    if (name == "state") return view(self, L.state, n, 1);
    // The bond outputs are kept only while an engine reads them; a script that asks gets them
    // current (evaluated now from the state when the last force evaluation did not write them).
    if (name == "force") return s.refreshLinkForces(), view(self, L.force, n, 3);
    if (name == "geom") return s.refreshLinkOutputs(), view(self, L.geom, n, 3);
    // A script may change L0 through this view: the arms become columns of their own first
    // (while empty they are 0.5 * L0, and changing L0 must not move them).
    if (name == "L0") return L.ensureArms(), view(self, L.L0, n, 1);
    if (name == "material") return view(self, L.material, n, 1);
    // The arms: a view of the column once it exists, else 0.5 * L0 computed now (a new array;
    // Python hands both out read-only and changes them through set_link_arms).
    if (name == "arm_i" || name == "arm_j") {
        if (L.hasArms()) return view(self, name == "arm_i" ? L.armI_ : L.armJ_, n, 1);
        np::ndarray a = np::empty(bp::make_tuple(n), np::dtype::get_builtin<double>());
        double* out = reinterpret_cast<double*>(a.get_data());
        for (long k = 0; k < n; ++k) out[k] = 0.5 * L.L0[std::size_t(k)];
        return a;
    }
    if (name == "kind") return view(self, L.kind, n, 1);
    if (name == "id") return L.hasIds() ? view(self, L.id_, n, 1) : int64Array(L.ids());
    // The friction history exists only once a link is not intact; a script that asks for it
    // gets it (zeros) as a writable view.
    if (name == "us0") return L.ensureHistory(), view(self, L.us0, n, 1);
    if (name == "vt") return L.ensureHistory(), view(self, L.vt, n, 1);
    if (name == "slip_d") return L.ensureHistory(), view(self, L.slipD, n, 1);
    if (name == "quiet") return L.ensureHistory(), view(self, L.quiet, n, 1);
    throw ParameterError("unknown interaction column '" + name + "'");
}

np::ndarray int64Array(const std::vector<int64_t>& v) {
    np::ndarray a = np::empty(bp::make_tuple(long(v.size())), np::dtype::get_builtin<int64_t>());
    if (!v.empty()) std::memcpy(a.get_data(), v.data(), v.size() * sizeof(int64_t));
    return a;
}

std::vector<int64_t> int64Vector(np::ndarray a) {
    const int64_t* p = reinterpret_cast<const int64_t*>(a.get_data());
    return std::vector<int64_t>(p, p + bp::len(a));
}

// Rows of body ids (C-contiguous int64); ParameterError for an unknown id.
np::ndarray bodyRows(Scene& s, np::ndarray ids) {
    const std::vector<int64_t> v = int64Vector(ids);
    return int64Array(s.bodies.rowsOf(v.data(), v.size(), "bodies.rows"));
}

// Reorders the bodies (order: C-contiguous int64, order[r] = old row of new row r); returns
// (new row of each old body row, new row of each old link row).
bp::tuple reorderBodies(Scene& s, np::ndarray order) {
    const std::vector<int64_t> o = int64Vector(order);
    const std::vector<int64_t> linkRow = s.reorderBodies(o);
    std::vector<int64_t> bodyRow(o.size());
    for (std::size_t r = 0; r < o.size(); ++r) bodyRow[std::size_t(o[r])] = int64_t(r);
    return bp::make_tuple(int64Array(bodyRow), int64Array(linkRow));
}

// One column of the material table (one value per material): Kr, Ks, Km, Fr0, Fs0, M0, mu_s,
// mu_d, Kt. Python derives the per-link values as table[material] (read-only arrays).
np::ndarray materialColumn(Scene& s, const std::string& name) {
    const std::vector<double> v = s.interactions.materialColumn(name.c_str());
    np::ndarray a = np::empty(bp::make_tuple(long(v.size())), np::dtype::get_builtin<double>());
    if (!v.empty()) std::memcpy(a.get_data(), v.data(), v.size() * sizeof(double));
    return a;
}

long materialCount(Scene& s) { return long(s.interactions.materials.size()); }

// Sets a material parameter of links: ids (int64, or None for all links), values (float64, one
// or one per link). Validated (ParameterError naming the parameter); nothing changes on error.
void setLinkParam(Scene& s, const std::string& name, bp::object ids, np::ndarray values) {
    const double* v = reinterpret_cast<const double*>(values.get_data());
    const std::size_t nv = std::size_t(bp::len(values));
    if (ids.is_none()) {
        s.interactions.setParam(name, nullptr, s.interactions.size(), v, nv);
    } else {
        np::ndarray a = bp::extract<np::ndarray>(ids);
        s.interactions.setParam(name, reinterpret_cast<const int64_t*>(a.get_data()), std::size_t(bp::len(a)), v, nv);
    }
    s.invalidate();
}

// Sets arm_i or arm_j of links: ids (int64, or None for all links), values (float64, one or one
// per link). Validated (finite values, link ids); nothing changes on error.
void setLinkArms(Scene& s, const std::string& name, bp::object ids, np::ndarray values) {
    if (name != "arm_i" && name != "arm_j") throw ParameterError("'" + name + "' is not an arm column (arm_i, arm_j)");
    const int which = name == "arm_i" ? 0 : 1;
    const double* v = reinterpret_cast<const double*>(values.get_data());
    const std::size_t nv = std::size_t(bp::len(values));
    if (ids.is_none()) {
        s.interactions.setArms(which, nullptr, s.interactions.size(), v, nv);
    } else {
        np::ndarray a = bp::extract<np::ndarray>(ids);
        s.interactions.setArms(which, reinterpret_cast<const int64_t*>(a.get_data()), std::size_t(bp::len(a)), v, nv);
    }
    s.invalidate();
}

long addBody(Scene& s, double x, double y, double mass, double radius, double inertia, double theta) {
    long id = long(s.bodies.add(x, y, mass, radius, inertia, theta));
    s.invalidate();
    return id;
}

void addBodies(Scene& s, np::ndarray pos, np::ndarray mass, np::ndarray radius, np::ndarray inertia) {
    // Bulk add from float64 arrays (already validated for shape by the Python layer).
    const long n = long(bp::len(mass));
    const double* p = reinterpret_cast<const double*>(pos.get_data());
    const double* m = reinterpret_cast<const double*>(mass.get_data());
    const double* r = reinterpret_cast<const double*>(radius.get_data());
    const double* I = reinterpret_cast<const double*>(inertia.get_data());
    s.bodies.reserve(s.bodies.size() + n);
    for (long k = 0; k < n; ++k) s.bodies.add(p[2 * k], p[2 * k + 1], m[k], r[k], I[k], 0.0);
    s.invalidate();
}

long addBond(Scene& s, long i, long j, double Kr, double Ks, double Km, double Fr0, double Fs0, double M0, double L0,
             double mu_s, double mu_d, double Kt) {
    BondParams p{Kr, Ks, Km, Fr0, Fs0, M0, mu_s, mu_d, Kt};
    long k = long(s.interactions.bond(s.bodies, i, j, p, L0));
    s.invalidate();
    return k;
}

long addContact(Scene& s, long i, long j, double Kr, double Ks, double mu_s, double mu_d, double Kt) {
    BondParams p{Kr, Ks, 0.0, HUGE_VAL, HUGE_VAL, HUGE_VAL, mu_s, mu_d, Kt};
    long k = long(s.interactions.contact(s.bodies, i, j, p));
    s.invalidate();
    return k;
}

void addBonds(Scene& s, np::ndarray ij, np::ndarray Kr, np::ndarray Ks, np::ndarray Km, np::ndarray Fr0,
              np::ndarray Fs0, np::ndarray M0, np::ndarray mu_s, np::ndarray mu_d) {
    // ij: (n, 2) C-contiguous int32 or int64; every parameter array has n values or 1 (the
    // same for all links). Body ids are checked by bond() (ParameterError).
    const long n = long(bp::len(ij));
    const bool i32 = np::equivalent(ij.get_dtype(), np::dtype::get_builtin<int32_t>());
    if (!i32 && !np::equivalent(ij.get_dtype(), np::dtype::get_builtin<int64_t>()))
        throw ParameterError("add_bonds: ij must be int32 or int64");
    if (ij.get_nd() != 2 || ij.shape(1) != 2 || !(ij.get_flags() & np::ndarray::C_CONTIGUOUS))
        throw ParameterError("add_bonds: ij must be a C-contiguous (n, 2) array");
    const int32_t* idx32 = reinterpret_cast<const int32_t*>(ij.get_data());
    const int64_t* idx64 = reinterpret_cast<const int64_t*>(ij.get_data());
    auto id = [&](long q) { return i32 ? long(idx32[q]) : long(idx64[q]); };
    struct Col {
        const double* p;
        long step;
        double operator[](long k) const { return p[k * step]; }
    };
    auto d = [&](np::ndarray& a) {
        return Col{reinterpret_cast<const double*>(a.get_data()), long(bp::len(a)) == 1 ? 0L : 1L};
    };
    const Col kr = d(Kr), ks = d(Ks), km = d(Km), fr = d(Fr0), fs = d(Fs0), m0 = d(M0), us = d(mu_s), ud = d(mu_d);
    s.interactions.reserve(s.interactions.size() + std::size_t(n));
    for (long k = 0; k < n; ++k)
        s.interactions.bond(s.bodies, id(2 * k), id(2 * k + 1),
                            BondParams{kr[k], ks[k], km[k], fr[k], fs[k], m0[k], us[k], ud[k], -1.0});
    s.invalidate();
}

void setEngines(Scene& s, bp::list engines) {
    std::vector<std::shared_ptr<Engine>> v;
    for (long k = 0; k < bp::len(engines); ++k) {
        bp::extract<std::shared_ptr<Engine>> e(engines[k]);
        if (!e.check()) {
            std::string got = bp::extract<std::string>(bp::str(engines[k].attr("__class__").attr("__name__")));
            throw ParameterError("scene.engines[" + std::to_string(k) + "] is a " + got + ", not an engine");
        }
        v.push_back(e());
        if (!v.back()) throw ParameterError("scene.engines[" + std::to_string(k) + "] is None");
    }
    for (auto& e : v) e->needsPrepare = true;
    s.engines = std::move(v);
    s.invalidate();
}

bp::list timing(const Scene& s) {
    bp::list l;
    for (auto& t : s.timing()) {
        bp::dict d;
        d["label"] = t.label;
        d["engine"] = t.name;
        d["seconds"] = t.seconds;
        d["calls"] = t.calls;
        l.append(d);
    }
    return l;
}

bp::dict energy(const Scene& s) {
    bp::dict d;
    for (auto& [k, v] : s.energySummary()) d[k] = v;
    return d;
}

// The link events as a dict of NumPy arrays (copies), in the order they happened.
bp::dict events(const Scene& s) {
    const long n = long(s.events.size());
    auto make = [n](auto tag) {
        using T = decltype(tag);
        return np::zeros(bp::make_tuple(n), np::dtype::get_builtin<T>());
    };
    np::ndarray step = make(int64_t()), time = make(double()), link = make(int32_t()), bi = make(int32_t()),
                bj = make(int32_t()), kind = make(uint8_t()), from = make(uint8_t()), to = make(uint8_t()),
                energy = make(double()), x = make(double()), y = make(double());
    for (long k = 0; k < n; ++k) {
        const LinkEvent& e = s.events[k];
        reinterpret_cast<int64_t*>(step.get_data())[k] = e.step;
        reinterpret_cast<double*>(time.get_data())[k] = e.time;
        reinterpret_cast<int32_t*>(link.get_data())[k] = e.link;
        reinterpret_cast<int32_t*>(bi.get_data())[k] = e.i;
        reinterpret_cast<int32_t*>(bj.get_data())[k] = e.j;
        reinterpret_cast<uint8_t*>(kind.get_data())[k] = e.kind;
        reinterpret_cast<uint8_t*>(from.get_data())[k] = e.from;
        reinterpret_cast<uint8_t*>(to.get_data())[k] = e.to;
        reinterpret_cast<double*>(energy.get_data())[k] = e.energy;
        reinterpret_cast<double*>(x.get_data())[k] = e.x;
        reinterpret_cast<double*>(y.get_data())[k] = e.y;
    }
    bp::dict d;
    d["step"] = step;
    d["time"] = time;
    d["link"] = link;
    d["i"] = bi;
    d["j"] = bj;
    d["kind"] = kind;
    d["from_state"] = from;
    d["to_state"] = to;
    d["energy"] = energy;
    d["x"] = x;
    d["y"] = y;
    return d;
}

void clearEvents(Scene& s) { s.events.clear(); }

// An event from Python (a state engine written in Python, or a test): at the given step and
// time, on link k (its bodies and midpoint taken from the store).
void addEventPy(Scene& s, long step, double time, long k, int kind, double energy) {
    if (k < 0 || k >= long(s.interactions.size()))
        throw ParameterError("event link " + std::to_string(k) + " is out of range 0.." +
                             std::to_string(long(s.interactions.size()) - 1));
    if (kind < 0 || kind > 6) throw ParameterError("event kind = " + std::to_string(kind) + " is out of range: allowed 0..6");
    if (!std::isfinite(energy)) throw ParameterError("event energy must be finite");
    const long saveStep = s.step;
    const double saveTime = s.time;
    s.step = step;
    s.time = time;
    const uint8_t st = s.interactions.state[k];
    s.addEvent(std::size_t(k), EventKind(kind), st, st, energy);
    s.step = saveStep;
    s.time = saveTime;
}

bp::dict published(const Scene& s) {
    bp::dict d;
    for (auto& [k, v] : s.published) d[k] = v;
    return d;
}

double getDt(const Scene& s) { return s.dt(); }
void setDt(Scene& s, double dt) { s.setDt(dt); }
long bodyCount(const Scene& s) { return long(s.bodies.size()); }
long linkCount(const Scene& s) { return long(s.interactions.size()); }
void setState(Scene& s, long k, int state) {
    if (k < 0 || k >= long(s.interactions.size()))
        throw ParameterError("interaction id " + std::to_string(k) + " is out of range 0.." +
                             std::to_string(long(s.interactions.size()) - 1));
    if (state < 0 || state > 3) throw ParameterError("state = " + std::to_string(state) + " is out of range: allowed 0..3");
    if (state != int(LinkState::Intact)) s.interactions.ensureHistory();
    s.interactions.state[k] = uint8_t(state);
    if (s.interactions.hasOutputs())
        for (int c = 0; c < 3; ++c) s.interactions.force[3 * k + c] = s.interactions.geom[3 * k + c] = 0.0;
    s.invalidate();
}


// ---- checkpoints ----------------------------------------------------------------------

std::shared_ptr<Checkpoint> readCheckpoint(const std::string& path) {
    return std::make_shared<Checkpoint>(Checkpoint::fromFile(path));
}

// From a bytes object (tests and fuzzing).
std::shared_ptr<Checkpoint> checkpointFromBytes(bp::object data) {
    char* p = nullptr;
    Py_ssize_t n = 0;
    if (PyBytes_AsStringAndSize(data.ptr(), &p, &n) != 0) bp::throw_error_already_set();
    return std::make_shared<Checkpoint>(Checkpoint::fromBytes(std::string(p, std::size_t(n)), "checkpoint bytes"));
}

bp::list checkpointEngines(const Checkpoint& c) {
    bp::list l;
    for (auto& e : Scene::savedEngines(c)) {
        bp::dict d;
        d["type"] = e.type;
        d["label"] = e.label;
        d["role"] = e.role;
        l.append(d);
    }
    return l;
}

bp::list checkpointNames(const Checkpoint& c) {
    bp::list l;
    for (auto& n : c.names()) l.append(n);
    return l;
}

// A float64 member as a NumPy array (a copy).
np::ndarray checkpointReals(const Checkpoint& c, const std::string& name) {
    const auto v = c.get<double>(name);
    np::ndarray a = np::empty(bp::make_tuple(long(v.size())), np::dtype::get_builtin<double>());
    if (!v.empty()) std::memcpy(a.get_data(), v.data(), v.size() * sizeof(double));
    return a;
}

// extra: {member name: 1-D float64 array} (Python engines' state), saved beside the scene.
void sceneSave(Scene& s, const std::string& path, bp::dict extra) {
    CheckpointWriter w;
    bp::list keys = extra.keys();
    for (long k = 0; k < bp::len(keys); ++k) {
        const std::string name = bp::extract<std::string>(keys[k]);
        np::ndarray a = np::from_object(extra[keys[k]], np::dtype::get_builtin<double>(), 1, 1,
                                        np::ndarray::C_CONTIGUOUS);
        const double* d = reinterpret_cast<const double*>(a.get_data());
        w.copy(name, std::vector<double>(d, d + bp::len(a)));
    }
    s.save(path, &w);
}

void sceneRestore(Scene& s, const Checkpoint& c, bp::list engines) {
    std::vector<std::shared_ptr<Engine>> v;
    for (long k = 0; k < bp::len(engines); ++k) {
        bp::extract<std::shared_ptr<Engine>> e(engines[k]);
        if (!e.check()) throw ParameterError("restore: engines[" + std::to_string(k) + "] is not an engine");
        v.push_back(e());
    }
    s.restore(c, v);
}
}  // namespace

BOOST_PYTHON_MODULE(_mesolith) {
    np::initialize();
    gParameterError = newException("ParameterError", PyExc_ValueError);
    gInstabilityError = newException("InstabilityError", PyExc_RuntimeError);
    gStateError = newException("StateError", PyExc_RuntimeError);
    bp::register_exception_translator<ParameterError>([](const ParameterError& e) { translate(gParameterError, e); });
    bp::register_exception_translator<InstabilityError>(
        [](const InstabilityError& e) { translate(gInstabilityError, e); });
    bp::register_exception_translator<StateError>([](const StateError& e) { translate(gStateError, e); });
    // Registered after StateError, so that it is tried first.
    gCheckpointError = newException("CheckpointError", gStateError);
    bp::register_exception_translator<CheckpointError>(
        [](const CheckpointError& e) { translate(gCheckpointError, e); });

    bp::class_<Checkpoint, std::shared_ptr<Checkpoint>, boost::noncopyable>("Checkpoint", bp::no_init)
        .def("engines", checkpointEngines)
        .def("names", checkpointNames)
        .def("has", &Checkpoint::has)
        .def("reals", checkpointReals);
    bp::def("read_checkpoint", readCheckpoint);
    bp::def("checkpoint_from_bytes", checkpointFromBytes);

    // The SIMD level of the vector kernels (core/Simd.hpp): the same bits at every level.
    bp::def("simd", +[] { return std::string(simd::name(simd::active())); });
    bp::def("simd_supported", +[] { return std::string(simd::name(simd::supported())); });
    bp::def("set_simd", +[](const std::string& level) { simd::set(level); });

    bp::def("registered_engines", registeredEngines);
    // The curve order of positions (a C-contiguous (N, 2) float64 array): lattice builders.
    bp::def("curve_order_of", +[](np::ndarray pos, const std::string& curve) {
        if (pos.get_nd() != 2 || pos.shape(1) != 2 || pos.get_dtype() != np::dtype::get_builtin<double>() ||
            !(pos.get_flags() & np::ndarray::C_CONTIGUOUS))
            throw ParameterError("curve_order_of: pos must be a C-contiguous (N, 2) float64 array");
        return int64Array(curveOrderOf(reinterpret_cast<const double*>(pos.get_data()), std::size_t(pos.shape(0)), curve));
    });
    bp::def("engine_info", engineInfo);

    bp::class_<Engine, std::shared_ptr<Engine>, boost::noncopyable>("Engine", bp::no_init)
        .def("__init__", bp::make_constructor(&createEngine))
        .def("_get", engineGet)
        .def("_set", engineSet)
        .def("flush", &Engine::flush)
        .add_property("_type", engineName)
        .add_property("_seconds", engineSeconds)
        .add_property("_calls", engineCalls);

    bp::class_<PyEngineWrap, bp::bases<Engine>, boost::noncopyable>("PyEngineBase", bp::init<std::string>());

    bp::class_<Scene, std::shared_ptr<Scene>, boost::noncopyable>("Scene")
        .add_property("dt", getDt, setDt)
        .add_property("time", +[](const Scene& s) { return s.time; }, &Scene::setTime)
        .def_readwrite("step", &Scene::step)
        .def_readwrite("reevaluate_forces", &Scene::reevaluateForces)
        .def("body_column", bodyColumn)
        .def("link_column", linkColumn)
        .def("add_body", addBody)
        .def("add_bodies", addBodies)
        .def("add_bond", addBond)
        .def("add_bonds", addBonds)
        .def("material_column", materialColumn)
        .def("material_count", materialCount)
        .def("set_link_param", setLinkParam)
        .def("set_link_arms", setLinkArms)
        .def("link_arms_stored", +[](const Scene& s) { return s.interactions.hasArms(); })
        .def("body_ids_stored", +[](const Scene& s) { return s.bodies.hasIds(); })
        .def("link_ids_stored", +[](const Scene& s) { return s.interactions.hasIds(); })
        .def("add_contact", addContact)
        .def("body_rows", bodyRows)
        .def("reorder_bodies", reorderBodies)
        .def("compact_links", +[](Scene& s) { return long(s.compactLinks()); })
        .def("return_parked_links", +[](Scene& s) { return long(s.returnParkedLinks(true)); })
        .def("parked_link_count", +[](const Scene& s) { return long(s.parkedLinks.size()); })
        .def("parked_totals", +[](const Scene& s) { return bp::make_tuple(s.linksParkedTotal, s.linksReturnedTotal); })
        .def("curve_order", +[](const Scene& s, const std::string& c) { return int64Array(s.curveOrder(c)); })
        .def("events", events)
        .def("clear_events", clearEvents)
        .def("add_event", addEventPy)
        .def("body_count", bodyCount)
        .def("link_count", linkCount)
        .def("set_link_state", setState)
        .def("set_engines", setEngines)
        .def("compute_forces", +[](Scene& s) { s.computeForces(); })
        .def("flush", &Scene::flush)
        .def("advance", &Scene::advance)
        .def("invalidate", &Scene::invalidate)
        .def("timing", timing)
        .def("reset_timing", &Scene::resetTiming)
        .def("energy", energy)
        .def("published", published)
        .def("save", sceneSave)
        .def("restore", sceneRestore);
}
